#include "retime/impl/compact.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <stdexcept>

#include "retime/impl/deviation.hpp"
#include "retime/error.hpp"
#include "retime/impl/evaluate.hpp"
#include "retime/format.hpp"
#include "retime/impl/hemisphere.hpp"
#include "retime/impl/metric.hpp"
#include "retime/impl/quantize.hpp"
#include "measure/pose_player.hpp"
#include "transform/meshopt_encode.hpp"
#include "core/parallel.hpp"

namespace retime {

namespace {

// How far from each node the vertices it moves reach (bind pose), and how many animated joints stand
// between a vertex and the root at most: what turns a vertex tolerance into per-node tolerances.
struct Reach {
    std::vector<double> distance;
    int depth = 1;
};

// A mesh without a skin that the animation moves, as the pose figures pick them (pose_deviation.cpp):
// on a node that a track animates (its transform or its morph weights) or below one, with a sample.
struct MovedMesh {
    int node = -1;
    const RigidMesh* mesh = nullptr;
    double diagonal = 0.0;  // as MeshDeviation::diagonal: its bounding box through the node's rest world matrix
};

std::vector<bool> animatedNodes(const std::vector<Track>& tracks, std::size_t nodeCount) {
    std::vector<bool> animated(nodeCount, false);
    for (const Track& t : tracks)
        if (const auto target = nodeTarget(t); target && target->node >= 0 && std::size_t(target->node) < nodeCount)
            animated[std::size_t(target->node)] = true;
    return animated;
}

// (the meshes are decoded here, on the calling thread, before any measurement asks for them)
std::vector<MovedMesh> movedMeshes(const std::vector<Track>& tracks, const CompactScene& scene,
                                   const std::vector<glm::dmat4>& restWorld) {
    const Rig& rig = *scene.rig;
    const std::vector<bool> animated = animatedNodes(tracks, rig.nodes.size());
    std::vector<bool> moved(rig.nodes.size(), false);
    for (int i : rig.order) {
        const std::size_t k = std::size_t(i);
        const int parent = rig.nodes[k].parent;
        moved[k] = animated[k] || (parent >= 0 && moved[std::size_t(parent)]);
    }
    std::vector<MovedMesh> out;
    for (std::size_t i = 0; i < rig.nodes.size(); ++i) {
        const RestNode& n = rig.nodes[i];
        if (n.mesh < 0 || n.skin >= 0 || !moved[i]) continue;
        const RigidMesh& m = scene.rigidMeshes(n.mesh);
        if (m.samples.empty()) continue;
        out.push_back({int(i), &m, glm::length(glm::dmat3(restWorld[i]) * (m.hi - m.lo))});
    }
    return out;
}

Reach reachOf(const Rig& rig, const Skins* skins, const std::vector<MovedMesh>& meshes,
              const std::vector<bool>& animated, const std::vector<glm::dmat4>& restWorld) {
    Reach r;
    r.distance.assign(rig.nodes.size(), 0.0);
    // A mesh without a skin: each animated node at or above it moves its sampled vertices (at rest, in the
    // world) by up to their distance from it times its rotation; the errors of those nodes add up.
    for (const MovedMesh& m : meshes) {
        int depth = 0;
        for (int n = m.node; n >= 0; n = rig.nodes[std::size_t(n)].parent) {
            if (!animated[std::size_t(n)]) continue;
            const glm::dvec3 origin(restWorld[std::size_t(n)][3]);
            double& reach = r.distance[std::size_t(n)];
            for (const glm::dvec3& p : m.mesh->samples)
                reach = std::max(reach,
                                 glm::length(glm::dvec3(restWorld[std::size_t(m.node)] * glm::dvec4(p, 1.0)) - origin));
            ++depth;
        }
        r.depth = std::max(r.depth, depth);
    }
    if (!skins) return r;
    for (const SkinnedMesh& m : skins->meshes) {
        const Skin& s = skins->skins[std::size_t(m.skin)];
        std::vector<glm::dvec3> origin(s.joints.size());
        for (std::size_t j = 0; j < s.joints.size(); ++j) origin[j] = glm::dvec3(glm::inverse(s.inverseBind[j])[3]);
        for (std::size_t v = 0; v < m.positions.size(); ++v)
            for (int i = 0; i < m.influences; ++i) {
                if (m.weights[v][std::size_t(i)] == 0.0f) continue;
                const std::size_t j = m.joints[v][std::size_t(i)];
                // the joint and every ancestor that is a joint of this skin move the vertex
                int depth = 0;
                for (int n = s.joints[j]; n >= 0; n = rig.nodes[std::size_t(n)].parent) {
                    auto at = std::find(s.joints.begin(), s.joints.end(), n);
                    const glm::dvec3 o = at != s.joints.end() ? origin[std::size_t(at - s.joints.begin())] : origin[j];
                    r.distance[std::size_t(n)] = std::max(r.distance[std::size_t(n)], glm::length(m.positions[v] - o));
                    ++depth;
                }
                r.depth = std::max(r.depth, depth);
            }
    }
    return r;
}

// Constant channels become one key, or are dropped when they hold their node's rest value and either
// `dropRest` or no other animation of the file moves that property of the node (RestNode::animatedBy): then
// it shows its rest value whenever this animation does not move it, so a player shows the drop nowhere
// (gltfpack drops those too). Except where that would change the clip's range: a channel that alone reaches
// the clip's first or last time keeps its ends. An animation keeps at least one channel.
void collapseConstants(std::vector<Track>& tracks, const std::vector<double>& tolerance, const Rig& rig, bool dropRest,
                       std::vector<ChannelCompaction>& reports) {
    double start = 1e300, end = -1e300;
    for (const Track& t : tracks)
        if (t.keyCount()) start = std::min(start, t.startTime()), end = std::max(end, t.endTime());
    std::vector<bool> constant(tracks.size(), false);
    for (std::size_t i = 0; i < tracks.size(); ++i)
        constant[i] = tracks[i].keyCount() > 1 && isConstant(tracks[i], tolerance[i]);
    auto reachedByOthers = [&](std::size_t self, bool atStart) {
        for (std::size_t i = 0; i < tracks.size(); ++i) {
            if (i == self || tracks[i].dropped || tracks[i].keyCount() == 0)
                continue;  // collapsed ones as they are now
            if (atStart ? tracks[i].startTime() == start : tracks[i].endTime() == end) return true;
        }
        return false;
    };
    // Whether track `self` is the clip's only channel on its node property (of two, a player shows one).
    auto onlyChannelOn = [&](std::size_t self) {
        const std::optional<NodeTarget> own = nodeTarget(tracks[self]);
        for (std::size_t i = 0; i < tracks.size(); ++i) {
            if (i == self || !own) continue;
            const std::optional<NodeTarget> other = nodeTarget(tracks[i]);
            if (other && other->node == own->node && other->path == own->path) return false;
        }
        return true;
    };
    std::size_t kept = 0;
    for (const Track& t : tracks) kept += !t.dropped;
    for (std::size_t i = 0; i < tracks.size(); ++i) {
        if (!constant[i]) continue;
        Track& t = tracks[i];
        reports[i].constant = true;
        const bool spansStart = t.startTime() == start && !reachedByOthers(i, true);
        const bool spansEnd = t.endTime() == end && !reachedByOthers(i, false);
        const std::size_t nc = std::size_t(t.components);
        const int node = t.node;
        const bool onlyThisAnimation =
            node >= 0 && std::size_t(node) < rig.nodes.size() && t.path != TargetPath::Pointer &&
            rig.nodes[std::size_t(node)].animatedBy[std::size_t(t.path)] <= 1 && onlyChannelOn(i);
        if ((dropRest || onlyThisAnimation) && !spansStart && !spansEnd && kept > 1 && node >= 0 &&
            std::size_t(node) < rig.nodes.size() && t.path != TargetPath::Pointer) {
            const std::vector<float> rest = restValue(rig.nodes[std::size_t(node)], t);
            if (rest.size() == nc && valueDifference(t, t.value(0), rest.data()) <= tolerance[i]) {
                t.dropped = true, reports[i].dropped = true, --kept;
                continue;
            }
        }
        std::vector<float> value(t.value(0), t.value(0) + nc);
        const float first = t.times.front(), last = t.times.back();
        if (spansStart && spansEnd) t.times = {first, last};
        else if (spansEnd) t.times = {last};
        else t.times = {first};
        t.values.clear();
        for (std::size_t k = 0; k < t.times.size(); ++k) t.values.insert(t.values.end(), value.begin(), value.end());
    }
}

// What a key of a track costs in the output's binary data once stored as `bits` (rotations; 0: floats).
// Elements are padded to 4 bytes, as glTF asks of vertex-attribute-like accessors.
std::size_t valueBytesPerKey(const Track& t, int bits) {
    const std::size_t nc = std::size_t(t.components) * std::size_t(t.elementsPerKey());
    if (!t.rotation || bits == 0) return nc * 4;
    return (nc * std::size_t(bits / 8) + 3) / 4 * 4;
}

// A times accessor's JSON (with its min and max) is about this many bytes: what one more grid costs
// besides its floats.
constexpr std::size_t kTimesAccessorBytes = 112;

bool storesOwnGrid(const Track& t) { return !t.dropped && !t.keepSource && t.keyCount() > 0; }

// The bytes an animation's tracks take as the encoder lays them out: each distinct times array once,
// with its accessor, and every kept track's values.
std::size_t layoutBytes(const std::vector<Track>& tracks, int bits) {
    std::vector<const std::vector<float>*> grids;
    std::size_t bytes = 0;
    for (const Track& t : tracks) {
        if (!storesOwnGrid(t)) continue;
        bytes += t.keyCount() * valueBytesPerKey(t, bits);
        bool seen = false;
        for (const auto* g : grids) seen = seen || *g == t.times;
        if (!seen) grids.push_back(&t.times), bytes += t.keyCount() * 4 + kTimesAccessorBytes;
    }
    return bytes;
}

// The set bits of a word, inline (without a popcount instruction in the target, the builtin is a call
// into libgcc, and the grid merging below counts unions of every pair of groups).
inline std::size_t bitCount(std::uint64_t x) {
    x = x - ((x >> 1) & 0x5555555555555555ull);
    x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
    x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0full;
    return std::size_t((x * 0x0101010101010101ull) >> 56);
}

// Reduction keeps each channel's own subset of the grid, so each would get its own times accessor.
// Channels whose kept sets are alike share one instead: the union of their sets, the channel's curve
// evaluated at the times it did not keep (on a LINEAR or STEP curve an inserted key changes nothing).
// Greedy, cheapest merge first, while a merge saves bytes; each group's cost is its union's times plus
// every member's values at them. The pairwise search is bounded (a file with very many distinct grids
// gets the all-or-nothing choice between one shared grid and each its own).
void shareTimeGrids(std::vector<Track>& tracks, int bits) {
    std::vector<std::size_t> members;
    for (std::size_t i = 0; i < tracks.size(); ++i)
        if (storesOwnGrid(tracks[i]) && tracks[i].keyCount() > 1 &&
            tracks[i].interpolation != Interpolation::CubicSpline)
            members.push_back(i);
    if (members.size() < 2) return;
    // Every time of the members, once: the union of their (sorted) key times, each distinct array taken
    // once and the arrays merged pairwise, which on a big clip is several times faster than sorting them
    // all together.
    std::vector<std::vector<float>> unions;
    const std::vector<float>* previous = nullptr;
    for (std::size_t i : members) {
        if (previous && *previous == tracks[i].times) continue;
        previous = &tracks[i].times;
        unions.push_back(tracks[i].times);
    }
    while (unions.size() > 1) {
        std::vector<std::vector<float>> next((unions.size() + 1) / 2);
        for (std::size_t k = 0; k + 1 < unions.size(); k += 2) {
            next[k / 2].reserve(unions[k].size() + unions[k + 1].size());
            std::set_union(unions[k].begin(), unions[k].end(), unions[k + 1].begin(), unions[k + 1].end(),
                           std::back_inserter(next[k / 2]));
        }
        if (unions.size() % 2) next.back() = std::move(unions.back());
        unions = std::move(next);
    }
    std::vector<float> all = std::move(unions.front());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    const std::size_t words = (all.size() + 63) / 64;
    struct Group {
        std::vector<std::uint64_t> keys;  // bit k: all[k] is a time of this group
        std::size_t count = 0;            // its popcount
        std::size_t valueBytes = 0;       // per key, over the members
        std::vector<std::size_t> tracks;
        bool live = true;
        float first = 0, last = 0;  // only groups over the same range merge: a channel's ends stay its own
    };
    std::vector<Group> groups;
    for (std::size_t i : members) {
        const Track& t = tracks[i];
        Group* same = nullptr;
        for (Group& g : groups)
            if (tracks[g.tracks.front()].times == t.times) same = &g;
        if (!same) {
            groups.push_back(Group{
                std::vector<std::uint64_t>(words, 0), t.keyCount(), 0, {}, true, t.times.front(), t.times.back()});
            same = &groups.back();
            for (float time : t.times) {
                const std::size_t k = std::size_t(std::lower_bound(all.begin(), all.end(), time) - all.begin());
                same->keys[k / 64] |= std::uint64_t(1) << (k % 64);
            }
        }
        same->tracks.push_back(i);
        same->valueBytes += valueBytesPerKey(t, bits);
    }
    auto unionCount = [&](const Group& a, const Group& b) {
        std::size_t n = 0;
        for (std::size_t w = 0; w < words; ++w) n += bitCount(a.keys[w] | b.keys[w]);
        return n;
    };
    // bytes saved by merging (negative: it would cost)
    auto saving = [&](const Group& a, const Group& b) {
        if (a.first != b.first || a.last != b.last) return 0.0;
        const double before =
            double(a.count * (4 + a.valueBytes) + b.count * (4 + b.valueBytes) + 2 * kTimesAccessorBytes);
        const double after = double(unionCount(a, b) * (4 + a.valueBytes + b.valueBytes) + kTimesAccessorBytes);
        return before - after;
    };
    // At most what merging saves: the union holds at least the larger group's keys. Where that cannot beat
    // the best saving found, the union need not be counted.
    auto savingBound = [&](const Group& a, const Group& b) {
        if (a.first != b.first || a.last != b.last) return 0.0;
        const double before =
            double(a.count * (4 + a.valueBytes) + b.count * (4 + b.valueBytes) + 2 * kTimesAccessorBytes);
        return before - double(std::max(a.count, b.count) * (4 + a.valueBytes + b.valueBytes) + kTimesAccessorBytes);
    };
    auto merge = [&](Group& into, Group& from) {
        for (std::size_t w = 0; w < words; ++w) into.keys[w] |= from.keys[w];
        into.count = unionCount(into, into);
        into.valueBytes += from.valueBytes;
        into.tracks.insert(into.tracks.end(), from.tracks.begin(), from.tracks.end());
        from.live = false;
    };
    const double pairWork = double(groups.size()) * double(groups.size()) * double(words);
    if (groups.size() > 1 && pairWork <= 4e8) {
        // each group's best partner, kept up to date as groups merge
        std::vector<std::pair<double, std::size_t>> best(groups.size(), {0.0, 0});
        auto findBest = [&](std::size_t g) {
            best[g] = {0.0, g};
            for (std::size_t h = 0; h < groups.size(); ++h)
                if (h != g && groups[h].live && savingBound(groups[g], groups[h]) > best[g].first) {
                    const double s = saving(groups[g], groups[h]);
                    if (s > best[g].first) best[g] = {s, h};
                }
        };
        for (std::size_t g = 0; g < groups.size(); ++g) findBest(g);
        for (;;) {
            std::size_t g = groups.size();
            for (std::size_t i = 0; i < groups.size(); ++i)
                if (groups[i].live && best[i].first > 0 && (g == groups.size() || best[i].first > best[g].first)) g = i;
            if (g == groups.size()) break;
            const std::size_t h = best[g].second;
            merge(groups[g], groups[h]);
            findBest(g);
            for (std::size_t i = 0; i < groups.size(); ++i) {
                if (!groups[i].live || i == g) continue;
                if (best[i].second == g || best[i].second == h) findBest(i);
                else if (savingBound(groups[i], groups[g]) > best[i].first) {
                    if (const double s = saving(groups[i], groups[g]); s > best[i].first) best[i] = {s, g};
                }
            }
        }
    } else {
        Group one = groups.front();
        one.live = true;
        double own = 0.0;
        for (const Group& g : groups) own += double(g.count * (4 + g.valueBytes) + kTimesAccessorBytes);
        for (std::size_t i = 1; i < groups.size(); ++i)
            if (groups[i].first == one.first && groups[i].last == one.last) merge(one, groups[i]);
            else own -= double(groups[i].count * (4 + groups[i].valueBytes) + kTimesAccessorBytes);
        if (double(one.count * (4 + one.valueBytes) + kTimesAccessorBytes) >= own) return;
        groups.front() = std::move(one);
    }
    for (const Group& g : groups) {
        if (!g.live || g.tracks.size() < 2) continue;
        std::vector<float> times;
        for (std::size_t k = 0; k < all.size(); ++k)
            if (g.keys[k / 64] >> (k % 64) & 1) times.push_back(all[k]);
        for (std::size_t i : g.tracks) {
            Track& t = tracks[i];
            if (t.times == times) continue;
            Track shared = t;
            shared.times = times;
            shared.values.resize(times.size() * std::size_t(t.components));
            Cursor cursor(t);
            std::vector<double> v(std::size_t(t.components));
            for (std::size_t k = 0; k < times.size(); ++k) {
                cursor.evaluate(times[k], v.data());
                for (int c = 0; c < t.components; ++c)
                    shared.values[k * std::size_t(t.components) + std::size_t(c)] = float(v[std::size_t(c)]);
            }
            t = std::move(shared);
        }
    }
}

double worldScaleOf(const Track& t, const std::vector<double>& worldScales) {
    return t.node >= 0 && std::size_t(t.node) < worldScales.size() ? worldScales[std::size_t(t.node)] : 1.0;
}

// The tolerance of each track, in its own units: the options' by kind, or from the vertex tolerance per
// node (a rotation of a node whose vertices reach r moves them by up to r * angle; the budget is split
// over the joints that can add up along a chain). `floor`: the kinds' tolerances stay the least a
// channel gets (the default vertex bound). Translations are world tolerances over the node's world
// scale. Rotations leave room for quantization.
std::vector<double> tolerancesFor(const std::vector<Track>& tracks, const Tolerances& base,
                                  const std::vector<double>& worldScales, const Reach* reach, double vertex, bool floor,
                                  double quantization) {
    std::vector<double> tol(tracks.size());
    for (std::size_t i = 0; i < tracks.size(); ++i) {
        const Track& t = tracks[i];
        const double own = channelTolerance(t, base, worldScales);
        tol[i] = own;
        if (reach && t.node >= 0 && std::size_t(t.node) < reach->distance.size() && t.path != TargetPath::Weights) {
            const double r = reach->distance[std::size_t(t.node)], share = vertex / double(reach->depth);
            double fromVertex = own;
            if (t.rotation) fromVertex = r > 0 ? share / r * 180.0 / M_PI : own;
            else if (t.path == TargetPath::Scale) fromVertex = r > 0 ? share / r : own;
            else if (t.path == TargetPath::Translation) fromVertex = share / worldScaleOf(t, worldScales);
            tol[i] = floor ? std::max(own, fromVertex) : fromVertex;
        }
        if (t.rotation && quantization > 0) tol[i] = std::max(0.0, tol[i] - quantization);
    }
    return tol;
}

// A vertex tolerance as the distance the per-node tolerances are made from: with a relative one, of the
// smallest measured mesh (skins and moved meshes without a skin, those of zero size left out; 1 when
// there is none). Each one's own limit is the fraction of its own diagonal (compactTracks).
double vertexDistance(const ReduceOptions& r, const Skins* skins, const std::vector<MovedMesh>& meshes) {
    double smallest = 1e300;
    if (skins)
        for (const SkinnedMesh& m : skins->meshes)
            if (m.diagonal > 0.0) smallest = std::min(smallest, m.diagonal);
    for (const MovedMesh& m : meshes)
        if (m.diagonal > 0.0) smallest = std::min(smallest, m.diagonal);
    return r.vertexRelative ? *r.vertexTolerance * (smallest < 1e300 ? smallest : 1.0) : *r.vertexTolerance;
}

// How far the vertices of each skin, and of each mesh without a skin that the animation moves, stray
// when `reduced` plays instead of `unreduced`, both played as the report plays them (pose_player.hpp).
PoseDeviation vertexDeviation(const std::vector<Track>& unreduced, const std::vector<Track>& reduced,
                              const CompactScene& scene, int threads) {
    std::vector<const Track*> a, b;
    for (const Track& t : unreduced) a.push_back(&t);
    for (const Track& t : reduced)
        if (!t.dropped) b.push_back(&t);
    // A trial that kept every channel as it was plays as the unreduced output: both sides are then the same
    // tracks, which measurePoseDeviation knows deviate by nothing without playing them.
    auto same = [](const Track& x, const Track& y) {
        return !y.dropped && x.interpolation == y.interpolation && x.storage == y.storage && x.times == y.times &&
               x.values == y.values;
    };
    if (reduced.size() == unreduced.size() && std::equal(unreduced.begin(), unreduced.end(), reduced.begin(), same))
        b = a;
    RetimePlan identity;
    identity.sourceStart = -1e300, identity.sourceEnd = 1e300;
    static const Skins noSkins;
    return measurePoseDeviation(*scene.rig, scene.skins ? *scene.skins : noSkins,
                                std::vector<double>(scene.rig->nodes.size(), 1.0), a, b, identity, threads, {},
                                scene.rigidMeshes);
}

bool filtered(const Track& t, const ReduceOptions& r) {
    return r.compression == Compression::Meshopt && meshoptFilterApplies(t) && !(t.rotation && r.quantizeBits);
}

// Compressed and reducing, the share of a channel's tolerance the reduction of its keys is searched
// with first; the filter's rounding then gets what the reduction did not use, as measured (the rounding
// moves each key on its own, and an interpolated value by no more than its keys, so the two add up to at
// most the tolerance).
constexpr double kReductionShare = 0.5;

// The values a reader of the compressed file decodes: reducing, at the fewest bits within `budget`;
// otherwise at gltfpack's precision.
void decodeAsStored(Track& t, const ReduceOptions& r, double budget) {
    if (!filtered(t, r)) return;
    if (r.enabled) applyMeshoptFilterWithin(t, budget);
    else applyMeshoptFilter(t);
}

// The default vertex bound with rotations quantized: per skin, how far quantizing the unreduced output
// alone moves the vertices, which the bound then comes on top of (the error is the tolerance plus the
// quantization's). Only when the quantization fits the rotation tolerance, as 16 bits fit the default 0.01
// degrees: on a deep chain their rounding alone can pass 1e-4 of the diagonal, while 8 bits, which fit no
// default, must fit the bound itself. A given vertex tolerance is a bound on everything; nothing is added.
// Per skin and per mesh without a skin, in vertexDeviation's order.
struct QuantizationFloor {
    std::vector<double> skins, meshes;
};
QuantizationFloor quantizationFloor(const std::vector<Track>& unreduced, const ReduceOptions& r,
                                    const CompactScene& scene, double quantization, bool byVertex, int threads) {
    if (!byVertex || r.vertexTolerance || !r.quantizeBits || quantization > r.tolerances.rotationDegrees) return {};
    std::vector<Track> quantized = unreduced;
    parallelFor(quantized.size(), threads, [&](std::size_t i) { quantizeRotations(quantized[i], r.quantizeBits); });
    QuantizationFloor floor;
    const PoseDeviation d = vertexDeviation(unreduced, quantized, scene, threads);
    for (const SkinDeviation& s : d.skins) floor.skins.push_back(s.max);
    for (const MeshDeviation& m : d.meshes) floor.meshes.push_back(m.max);
    return floor;
}

}  // namespace

// The diagonal of the scene's bounding box at rest: mesh POSITION bounds placed by their nodes' rest world
// matrices (node origins when there are no meshes; quantized positions as the values they stand for).
// The default translation tolerance scales with it.
double sceneDiagonal(const Document& doc, const Rig& rig) {
    std::vector<glm::dmat4> world(rig.nodes.size(), glm::dmat4(1.0));
    for (int i : rig.order) {
        const RestNode& n = rig.nodes[std::size_t(i)];
        const glm::dmat4 local = n.matrix ? *n.matrix : composeTRS(n.translation, n.rotation, n.scale);
        world[std::size_t(i)] = n.parent >= 0 ? world[std::size_t(n.parent)] * local : local;
    }
    glm::dvec3 lo(1e300), hi(-1e300);
    auto add = [&](const glm::dvec3& p) { lo = glm::min(lo, p), hi = glm::max(hi, p); };
    for (std::size_t i = 0; i < rig.nodes.size(); ++i) {
        add(glm::dvec3(world[i][3]));
        for (const glm::dvec3& c : positionCorners(doc, rig.nodes[i].mesh))
            add(glm::dvec3(world[i] * glm::dvec4(c, 1.0)));
    }
    return lo.x <= hi.x ? glm::length(hi - lo) : 0.0;
}

// The rest value a node's channel of this kind holds when it is not animated.
std::vector<float> restValue(const RestNode& n, const Track& t) {
    switch (t.path) {
        case TargetPath::Translation: return {float(n.translation.x), float(n.translation.y), float(n.translation.z)};
        case TargetPath::Scale: return {float(n.scale.x), float(n.scale.y), float(n.scale.z)};
        case TargetPath::Rotation: {
            float q[4];
            toXYZW(n.rotation, q);
            return {q, q + 4};
        }
        case TargetPath::Weights: {
            std::vector<float> w;
            for (double x : n.weights) w.push_back(float(x));
            return w;
        }
        default: return {};
    }
}

double channelTolerance(const Track& t, const Tolerances& tolerances, const std::vector<double>& worldScales) {
    const double own = tolerances.of(t);
    if (metricOf(t).tolerance != ToleranceKind::Translation) return own;
    const double scale = worldScaleOf(t, worldScales);
    return scale > 0 ? own / scale : own;
}

namespace {

// One compaction of the clip at given tolerances: its tracks, what became of each channel, and its bytes
// (compressed: what the writer stores, JSON included; else the binary layout's estimate).
struct Trial {
    std::vector<Track> tracks;
    std::vector<ChannelCompaction> channels;
    std::size_t bytes = 0;
    double ratio = 0.0;  // with a vertex bound: the largest deviation of a skin or mesh over its limit
    double scale = 0.0;  // of the tolerances it was made at
    std::vector<CompactResult::Skin> skins;
    std::vector<CompactResult::Mesh> meshes;
    bool valid = false;
};

}  // namespace

CompactResult compactTracks(const std::vector<Track>& unreduced, std::vector<Track>& tracks, const ReduceOptions& r,
                            const CompactScene& scene, int threads) {
    CompactResult result;
    tracks.resize(unreduced.size());
    const double quantization = r.quantizeBits ? quantizationBound(r.quantizeBits) : 0.0;
    Tolerances base = r.tolerances;
    if (!r.given.translation) base.translation = std::max(1e-6, 1e-5 * scene.diagonal);
    // The vertices bound the reduction when asked to, and by default when no tolerance was given: those of
    // the skins, and of the meshes without a skin that the animation moves.
    result.vertexGiven = r.enabled && r.vertexTolerance.has_value();
    const bool vertexBound = r.enabled && (r.vertexTolerance || !r.given.any());
    std::vector<glm::dmat4> restWorld;
    std::vector<MovedMesh> meshes;
    if (vertexBound && scene.rigidMeshes) {
        restWorld = restWorldMatrices(*scene.rig);
        meshes = movedMeshes(unreduced, scene, restWorld);
    }
    const bool byVertex = vertexBound && ((scene.skins && !scene.skins->meshes.empty()) || !meshes.empty());
    std::optional<Reach> reach;
    ReduceOptions bound = r;
    if (byVertex && !r.vertexTolerance) bound.vertexTolerance = kDefaultVertexTolerance, bound.vertexRelative = true;
    double vertex = 0.0;
    if (byVertex) {
        reach = reachOf(*scene.rig, scene.skins, meshes, animatedNodes(unreduced, scene.rig->nodes.size()), restWorld);
        vertex = vertexDistance(bound, scene.skins, meshes);
    }
    const QuantizationFloor quantizationCost = quantizationFloor(unreduced, r, scene, quantization, byVertex, threads);
    const std::vector<double> tol = tolerancesFor(unreduced, base, scene.worldScales, reach ? &*reach : nullptr, vertex,
                                                  !r.vertexTolerance, r.enabled ? quantization : 0.0);
    const bool compressed = r.compression == Compression::Meshopt;
    if (r.enabled && compressed && !scene.compressedBytes)
        throw std::logic_error("compactTracks: CompactScene::compressedBytes is required to reduce compressed");
    auto bytesOf = [&](const std::vector<Track>& ts) {
        return compressed ? scene.compressedBytes(ts) : layoutBytes(ts, r.quantizeBits);
    };
    // Quantized, then (with `budget`, per channel) rounded to what the compressed file decodes.
    auto asStored = [&](std::vector<Track>& ts, const std::vector<double>* budget) {
        if (r.quantizeBits)
            parallelFor(ts.size(), threads, [&](std::size_t i) {
                if (!ts[i].dropped) quantizeRotations(ts[i], r.quantizeBits);
            });
        // (not reducing: at gltfpack's precision, whatever the budget)
        if (compressed && (budget || !r.enabled))
            parallelFor(ts.size(), threads,
                        [&](std::size_t i) { decodeAsStored(ts[i], r, budget ? (*budget)[i] : 0.0); });
    };
    // The keys reduced at `keyTol` per channel, constants collapsed, grids shared; hemispheres aligned.
    auto reduced = [&](const std::vector<double>& keyTol) {
        Trial t;
        t.channels.assign(unreduced.size(), ChannelCompaction{});
        t.tracks.resize(unreduced.size());
        parallelFor(unreduced.size(), threads, [&](std::size_t i) {
            Track x = reduceTrack(unreduced[i], keyTol[i]);
            alignHemispheres(x);
            t.tracks[i] = std::move(x);
        });
        collapseConstants(t.tracks, keyTol, *scene.rig, r.dropRestChannels, t.channels);
        shareTimeGrids(t.tracks, r.quantizeBits);
        for (Track& x : t.tracks) alignHemispheres(x);
        return t;
    };
    // The clip's unreduced layout (one grid, its constant channels collapsed alike): reduction must never
    // make the output bigger, and compressed, keys spaced evenly on one grid can cost less than fewer keys
    // on grids of their own.
    auto plainLayout = [&](const std::vector<double>& keyTol) {
        Trial t;
        t.tracks = unreduced;
        t.channels.assign(unreduced.size(), ChannelCompaction{});
        collapseConstants(t.tracks, keyTol, *scene.rig, r.dropRestChannels, t.channels);
        for (Track& x : t.tracks) alignHemispheres(x);
        return t;
    };
    // Of a reduced trial and the plain layout, both stored (filtered at `budget`), the smaller.
    // Uncompressed, the layout's bytes do not depend on the values: only the smaller one is quantized.
    auto smaller = [&](Trial a, Trial p, const std::vector<double>* budget) {
        if (compressed) asStored(a.tracks, budget), asStored(p.tracks, budget);
        a.bytes = bytesOf(a.tracks);
        p.bytes = bytesOf(p.tracks);
        Trial out = p.bytes <= a.bytes ? std::move(p) : std::move(a);
        if (!compressed) asStored(out.tracks, budget);
        out.valid = true;
        return out;
    };
    // Each skin's and mesh's limit: the bound's distance (relative: of its own diagonal, as the report's
    // relative figures are; a mesh of no size gets the smallest one's), plus what quantizing alone moved
    // it (the default bound with 16 bits).
    auto limitOf = [&](double diagonal, const std::vector<double>& floor, std::size_t k) {
        return (bound.vertexRelative && diagonal > 0.0 ? *bound.vertexTolerance * diagonal : vertex) +
               (k < floor.size() ? floor[k] : 0.0);
    };
    auto raise = [](double& ratio, double value, double limit) {
        ratio = std::max(ratio, limit > 0.0 ? value / limit : value > 0.0 ? 1e300 : 0.0);
    };
    auto measure = [&](Trial& t) {
        const PoseDeviation d = vertexDeviation(unreduced, t.tracks, scene, threads);
        t.skins.clear();
        t.meshes.clear();
        t.ratio = 0.0;
        for (std::size_t k = 0; k < d.skins.size(); ++k) {
            const double limit = limitOf(d.skins[k].diagonal, quantizationCost.skins, k);
            t.skins.push_back({d.skins[k], limit});
            raise(t.ratio, d.skins[k].max, limit);
        }
        for (std::size_t k = 0; k < d.meshes.size(); ++k) {
            const double limit = limitOf(d.meshes[k].diagonal, quantizationCost.meshes, k);
            t.meshes.push_back({d.meshes[k], limit});
            raise(t.ratio, d.meshes[k].max, limit);
        }
    };
    auto scaled = [&](double s) {
        std::vector<double> x(tol.size());
        for (std::size_t i = 0; i < tol.size(); ++i) x[i] = s * tol[i];
        return x;
    };
    auto finish = [&](Trial&& t) {
        tracks = std::move(t.tracks);
        result.channels = std::move(t.channels);
        result.skins = std::move(t.skins);
        result.meshes = std::move(t.meshes);
    };

    if (!r.enabled) {  // quantized or compressed only: every key kept
        std::vector<Track> ts = unreduced;
        asStored(ts, nullptr);
        tracks = std::move(ts);
        result.channels.assign(unreduced.size(), ChannelCompaction{});
        return result;
    }

    if (!byVertex) {
        // Per channel: the keys reduced within its tolerance (compressed: within its reduction share), and
        // the filter given what the reduction left, measured against the unreduced channel.
        std::vector<double> keyTol(tol.size());
        for (std::size_t i = 0; i < tol.size(); ++i)
            keyTol[i] = filtered(unreduced[i], r) ? kReductionShare * tol[i] : tol[i];
        Trial a = reduced(keyTol), p = plainLayout(keyTol);
        auto leftOver = [&](const Trial& t) {
            std::vector<double> budget(tol.size(), 0.0);
            parallelFor(tol.size(), threads, [&](std::size_t i) {
                const Track& x = t.tracks[i];
                if (x.dropped || !filtered(x, r)) return;
                const double used = x.keyCount() ? measureDeviation(unreduced[i], x, TimeMap{}).max : 0.0;
                budget[i] = std::max(0.0, tol[i] - used);
            });
            return budget;
        };
        if (!compressed) {
            finish(smaller(std::move(a), std::move(p), nullptr));
            return result;
        }
        const std::vector<double> budgetA = leftOver(a), budgetP = leftOver(p);
        asStored(a.tracks, &budgetA);
        asStored(p.tracks, &budgetP);
        a.bytes = bytesOf(a.tracks), p.bytes = bytesOf(p.tracks);
        finish(p.bytes <= a.bytes ? std::move(p) : std::move(a));
        return result;
    }

    // With a vertex bound: the tolerances searched upward, measured as the player plays the result
    // (quantization and filters included), until the skins' deviation reaches at least kAimed of the bound
    // or a larger tolerance saves nothing more, never past it; the smallest trial within the bound is kept.
    // Compressed, the keys are searched first within kReductionShare of the bound, then the filters within
    // all of it, on the keys found: they get what the reduction did not use.
    constexpr double kAimed = 0.8;
    // The default bound (no tolerance given) is not searched upward: the first trial within it stands
    // (halved until one is, five tries), so that a default `--reduce` costs about one compaction.
    const bool growing = r.vertexTolerance.has_value();
    constexpr std::size_t kRefinedChannels = 48;  // tried one by one after the search (compressed)
    const int maxTrials = growing ? 10 : 5;
    // `evaluate(s)` -> a measured trial; returns the best within `target`, and whether more tolerance no
    // longer saved bytes (the floor).
    auto search = [&](auto&& evaluate, double target, double start, bool& atFloor) {
        Trial best;
        double good = 0.0, bad = 0.0, s = start;
        std::size_t lastGoodBytes = 0;
        double lastGoodRatio = 0.0;
        int stalls = 0;
        atFloor = false;
        for (int n = 0; n < maxTrials; ++n) {
            Trial t = evaluate(s);
            t.scale = s;
            const bool within = t.ratio <= target;
            if (within) {
                stalls = good > 0.0 && t.bytes >= lastGoodBytes ? stalls + 1 : 0;
                good = s, lastGoodBytes = t.bytes, lastGoodRatio = t.ratio;
                const bool aimed = t.ratio >= kAimed * target;
                if (!best.valid || t.bytes < best.bytes || (t.bytes == best.bytes && t.ratio < best.ratio))
                    best = std::move(t);
                if (aimed || !growing) break;
                if (bad == 0.0 && stalls >= 2) {
                    atFloor = true;
                    break;
                }
            } else {
                bad = s;
            }
            // growing: about where the deviation, roughly proportional to the tolerances, would reach the aim
            if (bad == 0.0) s = good * std::clamp(0.9 * target / std::max(1e-12, lastGoodRatio), 1.5, 8.0);
            else if (good == 0.0) s = bad / 2.0;
            else s = std::sqrt(good * bad);
            if (bad > 0.0 && good > 0.0 && bad / good < 1.05) break;
        }
        return best;
    };
    bool atFloor = false;
    Trial chosen;
    // The keys at `keyScale` with the filters at `filterScale` (none: floats), or the plain layout where
    // that is smaller; measured.
    auto trial = [&](double keyScale, const double* filterScale) {
        const std::vector<double> keyTol = scaled(keyScale);
        std::vector<double> budget;
        if (filterScale) budget = scaled(*filterScale);
        Trial t = smaller(reduced(keyTol), plainLayout(keyTol), filterScale ? &budget : nullptr);
        measure(t);
        return t;
    };
    if (!compressed) {
        chosen = search([&](double s) { return trial(s, nullptr); }, 1.0, 1.0, atFloor);
    } else {
        // The keys alone (filters off), within the reduction's share of the bound.
        bool keysAtFloor = false;
        Trial keys = search(
            [&](double s) {
                Trial t = reduced(scaled(s));
                t.valid = true;
                asStored(t.tracks, nullptr);
                t.bytes = bytesOf(t.tracks);
                measure(t);
                return t;
            },
            kReductionShare, 1.0, keysAtFloor);
        const double keyScale = keys.valid ? keys.scale : 0.0;
        // The filters on those keys (or on the plain layout where that is smaller): all of the bound.
        const Trial keysFound = reduced(scaled(keyScale)), plain = plainLayout(scaled(keyScale));
        bool filtersAtFloor = false;
        chosen = search(
            [&](double s) {
                const std::vector<double> budget = scaled(s);
                Trial t = smaller(keysFound, plain, &budget);
                measure(t);
                return t;
            },
            1.0, 1.0, filtersAtFloor);
        // Then channel by channel (the largest first): a filter given twice its budget, kept where the
        // output gets smaller and stays within the bound (the deviation peaks on a few channels; the
        // others can round coarser).
        if (growing && chosen.valid) {
            std::vector<double> factor(tol.size(), 1.0);
            std::vector<std::size_t> order;
            for (std::size_t i = 0; i < tol.size(); ++i)
                if (!chosen.tracks[i].dropped && chosen.tracks[i].keyCount() > 1 && filtered(unreduced[i], r))
                    order.push_back(i);
            std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
                return chosen.tracks[a].values.size() > chosen.tracks[b].values.size();
            });
            if (order.size() > kRefinedChannels) order.resize(kRefinedChannels);
            const double filterScale = chosen.scale;
            for (std::size_t i : order) {
                factor[i] = 2.0;
                std::vector<double> budget(tol.size());
                for (std::size_t c = 0; c < tol.size(); ++c) budget[c] = filterScale * factor[c] * tol[c];
                Trial t = smaller(keysFound, plain, &budget);
                measure(t);
                if (t.ratio <= 1.0 && t.bytes < chosen.bytes) t.scale = filterScale, chosen = std::move(t);
                else factor[i] = 1.0;
            }
        }
        // Where the filters could not use what was left (their finest saving reached), the keys get it.
        if (chosen.valid && filtersAtFloor && chosen.ratio < kAimed && !keysAtFloor) {
            const double filterScale = chosen.scale;
            bool more = false;
            Trial again = search([&](double s) { return trial(s, &filterScale); }, 1.0, std::max(keyScale, 1e-3), more);
            if (again.valid && again.bytes < chosen.bytes) chosen = std::move(again), keysAtFloor = more;
        }
        atFloor = filtersAtFloor && keysAtFloor;
    }
    if (!chosen.valid) chosen = trial(0.0, nullptr);  // nothing within the bound: the finest, as it measured
    for (CompactResult::Skin& k : chosen.skins) k.atFloor = atFloor;
    for (CompactResult::Mesh& k : chosen.meshes) k.atFloor = atFloor;
    finish(std::move(chosen));
    return result;
}

}  // namespace retime
