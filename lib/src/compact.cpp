#include "retime/compact.hpp"

#include <algorithm>
#include <cmath>

#include "retime/deviation.hpp"
#include "retime/error.hpp"
#include "retime/evaluate.hpp"
#include "retime/format.hpp"
#include "retime/hemisphere.hpp"
#include "retime/metric.hpp"
#include "retime/quantize.hpp"
#include "meshopt_encode.hpp"
#include "parallel.hpp"

namespace retime {

namespace {

// How far from each node the vertices it moves reach (bind pose), and how many animated joints stand
// between a vertex and the root at most: what turns a vertex tolerance into per-node tolerances.
struct Reach {
    std::vector<double> distance;
    int depth = 1;
};

Reach reachOf(const Rig& rig, const Skins& skins) {
    Reach r;
    r.distance.assign(rig.nodes.size(), 0.0);
    for (const SkinnedMesh& m : skins.meshes) {
        const Skin& s = skins.skins[std::size_t(m.skin)];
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

// Constant channels become one key, or are dropped when they hold their node's rest value and
// `dropRest`, except where that would change the clip's range: a channel that alone reaches the clip's
// first or last time keeps its ends. An animation keeps at least one channel.
void collapseConstants(std::vector<Track>& tracks, const std::vector<double>& tolerance, const Rig& rig, bool dropRest,
                       std::vector<ChannelCompaction>& reports) {
    double start = 1e300, end = -1e300;
    for (const Track& t : tracks)
        if (t.keyCount()) start = std::min(start, t.startTime()), end = std::max(end, t.endTime());
    std::vector<bool> constant(tracks.size(), false);
    for (std::size_t i = 0; i < tracks.size(); ++i) constant[i] = tracks[i].keyCount() > 1 && isConstant(tracks[i], tolerance[i]);
    auto reachedByOthers = [&](std::size_t self, bool atStart) {
        for (std::size_t i = 0; i < tracks.size(); ++i) {
            if (i == self || tracks[i].dropped || tracks[i].keyCount() == 0) continue;  // collapsed ones as they are now
            if (atStart ? tracks[i].startTime() == start : tracks[i].endTime() == end) return true;
        }
        return false;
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
        if (dropRest && !spansStart && !spansEnd && kept > 1 && node >= 0 && std::size_t(node) < rig.nodes.size() &&
            t.path != TargetPath::Pointer) {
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

// Per animation, one time grid for every channel when that takes fewer bytes than each channel's own
// (equal grids are stored once either way). Inserting keys on a LINEAR or STEP curve does not change it.
void shareGridIfCheaper(std::vector<Track>& tracks) {
    std::vector<std::size_t> members;
    for (std::size_t i = 0; i < tracks.size(); ++i)
        if (!tracks[i].dropped && tracks[i].keyCount() > 1 && tracks[i].interpolation != Interpolation::CubicSpline) members.push_back(i);
    if (members.size() < 2) return;
    std::vector<const std::vector<float>*> grids;
    std::size_t own = 0;
    std::vector<float> all;
    for (std::size_t i : members) {
        const Track& t = tracks[i];
        bool seen = false;
        for (const auto* g : grids) seen = seen || *g == t.times;
        if (!seen) grids.push_back(&t.times), own += t.keyCount() * 4;
        own += t.values.size() * 4;
        all.insert(all.end(), t.times.begin(), t.times.end());
    }
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    std::size_t shared = all.size() * 4;
    for (std::size_t i : members) shared += all.size() * std::size_t(tracks[i].components) * 4;
    if (shared >= own) return;
    for (std::size_t i : members) {
        Track& t = tracks[i];
        Track g = t;
        g.times = all;
        g.values.resize(all.size() * std::size_t(t.components));
        Cursor cursor(t);
        std::vector<double> v(std::size_t(t.components));
        for (std::size_t k = 0; k < all.size(); ++k) {
            cursor.evaluate(all[k], v.data());
            for (int c = 0; c < t.components; ++c) g.values[k * std::size_t(t.components) + std::size_t(c)] = float(v[std::size_t(c)]);
        }
        t = std::move(g);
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
std::vector<double> tolerancesFor(const std::vector<Track>& tracks, const Tolerances& base, const std::vector<double>& worldScales,
                                  const Reach* reach, double vertex, bool floor, double quantization) {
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

// A vertex tolerance as the distance it allows: with a relative one, of the smallest skin.
double vertexDistance(const ReduceOptions& r, const Skins& skins) {
    double smallest = 1e300;
    for (const SkinnedMesh& m : skins.meshes) smallest = std::min(smallest, m.diagonal);
    return r.vertexRelative ? *r.vertexTolerance * (smallest < 1e300 ? smallest : 1.0) : *r.vertexTolerance;
}

// How far each skin's vertices stray when `reduced` plays instead of `unreduced`.
PoseDeviation vertexDeviation(const std::vector<Track>& unreduced, const std::vector<Track>& reduced, const CompactScene& scene, int threads) {
    std::vector<const Track*> a, b;
    for (const Track& t : unreduced) a.push_back(&t);
    for (const Track& t : reduced)
        if (!t.dropped) b.push_back(&t);
    RetimePlan identity;
    identity.sourceStart = -1e300, identity.sourceEnd = 1e300;
    return measurePoseDeviation(*scene.rig, *scene.skins, std::vector<double>(scene.rig->nodes.size(), 1.0), a, b, identity, threads);
}

// Compressed and reducing, the share of a channel's tolerance its filter's rounding may use (what it
// moves a key, meshopt_encode.hpp); the reduction gets the rest. The rounding moves each key on its own,
// and an interpolated value by no more than its keys, so the two add up to at most the tolerance.
constexpr double kFilterShare = 0.5;

bool filtered(const Track& t, const ReduceOptions& r) {
    return r.compression == Compression::Meshopt && meshoptFilterApplies(t) && !(t.rotation && r.quantizeBits);
}

double reductionTolerance(const Track& t, const ReduceOptions& r, double tolerance) {
    return r.enabled && filtered(t, r) ? (1.0 - kFilterShare) * tolerance : tolerance;
}

// The values a reader of the compressed file decodes: reducing, at the fewest bits within the filter's
// share of the channel's tolerance; otherwise at gltfpack's precision.
void decodeAsStored(Track& t, const ReduceOptions& r, double tolerance) {
    if (!filtered(t, r)) return;
    if (r.enabled) applyMeshoptFilterWithin(t, kFilterShare * tolerance);
    else applyMeshoptFilter(t);
}

}  // namespace

// The diagonal of the scene's bounding box at rest: mesh POSITION bounds placed by their nodes' rest world
// matrices (node origins when there are no meshes). The default translation tolerance scales with it.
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
        const int mesh = rig.nodes[i].mesh;
        if (mesh < 0) continue;
        for (const Json& prim : doc.json["meshes"][std::size_t(mesh)]["primitives"]) {
            if (!prim["attributes"].contains("POSITION")) continue;
            const Json& a = doc.json["accessors"][prim["attributes"]["POSITION"].get<std::size_t>()];
            if (!a.contains("min") || !a.contains("max") || a["min"].size() < 3 || a["max"].size() < 3) continue;
            for (int corner = 0; corner < 8; ++corner) {
                glm::dvec4 c(0, 0, 0, 1);
                for (int k = 0; k < 3; ++k) c[k] = (corner >> k & 1 ? a["max"] : a["min"])[std::size_t(k)].get<double>();
                add(glm::dvec3(world[i] * c));
            }
        }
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

CompactResult compactTracks(const std::vector<Track>& unreduced, std::vector<Track>& tracks, const ReduceOptions& r,
                            const CompactScene& scene, int threads) {
    CompactResult result;
    tracks.resize(unreduced.size());
    const double quantization = r.quantizeBits ? quantizationBound(r.quantizeBits) : 0.0;
    Tolerances base = r.tolerances;
    if (!r.given.translation) base.translation = std::max(1e-6, 1e-5 * scene.diagonal);
    // The vertices bound the reduction when asked to, and by default when no tolerance was given.
    result.vertexGiven = r.enabled && r.vertexTolerance.has_value();
    const bool byVertex = r.enabled && scene.skins && !scene.skins->meshes.empty() && (r.vertexTolerance || !r.given.any());
    std::optional<Reach> reach;
    ReduceOptions bound = r;
    if (byVertex && !r.vertexTolerance) bound.vertexTolerance = kDefaultVertexTolerance, bound.vertexRelative = true;
    double vertex = 0.0;
    if (byVertex) {
        reach = reachOf(*scene.rig, *scene.skins);
        vertex = vertexDistance(bound, *scene.skins);
    }
    std::vector<double> tol = tolerancesFor(unreduced, base, scene.worldScales, reach ? &*reach : nullptr, vertex, !r.vertexTolerance,
                                            r.enabled ? quantization : 0.0);
    // Reduce, collapse constants, share a grid, quantize, round to what the compressed file decodes;
    // with a vertex bound, the result is played against the unreduced pose (quantization and filters
    // included) and the tolerances halved until every skin is within it (five tries; what it measured is
    // returned).
    for (int round = 0;; ++round) {
        result.channels.assign(unreduced.size(), ChannelCompaction{});
        std::vector<double> keyTol(tol.size());
        for (std::size_t i = 0; i < tol.size(); ++i) keyTol[i] = reductionTolerance(unreduced[i], r, tol[i]);
        parallelFor(tracks.size(), threads, [&](std::size_t i) {
            Track t = r.enabled ? reduceTrack(unreduced[i], keyTol[i]) : unreduced[i];
            alignHemispheres(t);
            tracks[i] = std::move(t);
        });
        if (r.enabled) {
            collapseConstants(tracks, keyTol, *scene.rig, r.dropRestChannels, result.channels);
            shareGridIfCheaper(tracks);
            for (Track& t : tracks) alignHemispheres(t);
        }
        if (r.quantizeBits)
            parallelFor(tracks.size(), threads, [&](std::size_t i) {
                if (!tracks[i].dropped) quantizeRotations(tracks[i], r.quantizeBits);
            });
        if (r.compression != Compression::None)
            parallelFor(tracks.size(), threads, [&](std::size_t i) { decodeAsStored(tracks[i], r, tol[i]); });
        if (!byVertex) break;
        const PoseDeviation d = vertexDeviation(unreduced, tracks, scene, threads);
        result.skins.clear();
        bool within = true;
        for (const SkinDeviation& s : d.skins) {
            const double limit = bound.vertexRelative ? *bound.vertexTolerance * s.diagonal : vertex;
            result.skins.push_back({s, limit});
            within = within && s.max <= limit;
        }
        if (within || round == 4) break;
        for (double& x : tol) x *= 0.5;
    }
    return result;
}

}  // namespace retime
