#include "retime/impl/pose.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <regex>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtx/matrix_decompose.hpp>

#include "retime/error.hpp"
#include "read/json_check.hpp"
#include "read/refs.hpp"
#include "core/kernels.hpp"
#include "measure/pose_player.hpp"
#include "core/slerp_inline.hpp"

namespace retime {

namespace {

glm::dvec3 vec3(const Json& a, glm::dvec3 dflt) {
    if (!a.is_array() || a.size() != 3) return dflt;
    return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()};
}

}  // namespace

// a * b for matrices with bottom row (0, 0, 0, 1), as every TRS node's is: the product's 3x4 part,
// without the multiplications by the known zeros (the pose players' hot path), b's column c (rows 0-2)
// given by column(c, out). Rows x and y go together in the two lanes of a vector: the same operations in
// the same order as one at a time, half the instructions. `m` is not `a`.
template <class Column>
static inline void affineColumns(const glm::dmat4& a, Column&& column, glm::dmat4& m) {
    typedef double Pair __attribute__((vector_size(16)));
    const Pair a0{a[0][0], a[0][1]}, a1{a[1][0], a[1][1]}, a2{a[2][0], a[2][1]};
    for (int c = 0; c < 4; ++c) {
        double b[3];
        column(c, b);
        Pair xy = a0 * b[0] + a1 * b[1] + a2 * b[2];
        double z = a[0][2] * b[0] + a[1][2] * b[1] + a[2][2] * b[2];
        if (c == 3) xy += Pair{a[3][0], a[3][1]}, z += a[3][2];
        m[c] = glm::dvec4(xy[0], xy[1], z, c == 3 ? 1.0 : 0.0);
    }
}

static inline void affineProduct(const glm::dmat4& a, const glm::dmat4& b, glm::dmat4& m) {
    affineColumns(
        a, [&](int c, double* v) { v[0] = b[c][0], v[1] = b[c][1], v[2] = b[c][2]; }, m);
}

// affineProduct(a, composeInline(t, r, s), m) without forming the local matrix: its columns are made as
// the product takes them.
static inline void composeUnder(const glm::dmat4& a, const glm::dvec3& t, const Quat& r, const glm::dvec3& s,
                                glm::dmat4& m, bool asStored = false) {
    const glm::dmat3 rotation = asStored ? slerp_inline::rotationMatrixAsStored(r) : slerp_inline::rotationMatrix(r);
    affineColumns(
        a,
        [&](int c, double* v) {
            for (int k = 0; k < 3; ++k) v[k] = c < 3 ? rotation[c][k] * s[c] : t[k];
        },
        m);
}

static inline glm::dmat4 composeInline(const glm::dvec3& t, const Quat& r, const glm::dvec3& s, bool asStored = false) {
    glm::dmat4 m(asStored ? slerp_inline::rotationMatrixAsStored(r) : slerp_inline::rotationMatrix(r));
    for (int c = 0; c < 3; ++c) m[c] *= s[c];
    m[3] = glm::dvec4(t, 1.0);
    return m;
}

glm::dmat4 composeTRS(const glm::dvec3& t, const Quat& r, const glm::dvec3& s) { return composeInline(t, r, s); }

std::vector<glm::dmat4> restWorldMatrices(const Rig& rig) {
    std::vector<glm::dmat4> world(rig.nodes.size(), glm::dmat4(1.0));
    for (int i : rig.order) {
        const RestNode& n = rig.nodes[std::size_t(i)];
        const glm::dmat4 local = n.matrix ? *n.matrix : composeTRS(n.translation, n.rotation, n.scale);
        world[std::size_t(i)] = n.parent >= 0 ? world[std::size_t(n.parent)] * local : local;
    }
    return world;
}

Rig rigOf(const Document& doc) { return rigOf(doc, false); }

Rig rigOf(const Document& doc, bool tolerateBrokenHierarchy) {
    Rig rig;
    const Json& j = doc.json;
    const std::size_t n = arraySize(j, "nodes");
    rig.nodes.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Json& node = required(j, "nodes")[i];
        RestNode& r = rig.nodes[i];
        r.name = node.value("name", std::string());
        r.mesh = node.value("mesh", -1);
        r.skin = node.value("skin", -1);
        if (node.contains("matrix")) {
            glm::dmat4 m;
            for (int k = 0; k < 16; ++k) m[k / 4][k % 4] = required(node, "matrix")[std::size_t(k)].get<double>();
            r.matrix = m;
            // Channels may not target such a node, but a file that does still plays: from its parts.
            glm::dvec3 skew;
            glm::dvec4 perspective;
            glm::dquat q;
            if (glm::decompose(m, r.scale, q, r.translation, skew, perspective)) r.rotation = q, r.storedRotation = q;
        } else {
            r.translation = vec3(node.value("translation", Json()), glm::dvec3(0.0));
            r.scale = vec3(node.value("scale", Json()), glm::dvec3(1.0));
            if (node.contains("rotation")) {
                const Json& q = required(node, "rotation");
                r.storedRotation =
                    fromXYZW(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(), q[3].get<double>());
                r.rotation = glm::normalize(*r.storedRotation);
            }
        }
        const Json* w = node.contains("weights") ? &required(node, "weights") : nullptr;
        if (!w && r.mesh >= 0 && required(j, "meshes")[std::size_t(r.mesh)].contains("weights"))
            w = &required(required(j, "meshes")[std::size_t(r.mesh)], "weights");
        if (w)
            for (const Json& v : *w) r.weights.push_back(v.get<double>());
    }
    // Which animations move each node property (RestNode::animatedBy), each animation counted once; of a
    // property several animations have channels on, whether one of those leaves the rest value (samplers
    // read only for those: a file of one animation reads none here).
    struct Moved {
        std::size_t node, path;
        const Json* sampler;
    };
    std::vector<Moved> shared;
    if (auto anims = j.find("animations"); anims != j.end() && anims->is_array())
        for (const Json& a : *anims) {
            auto channels = a.find("channels");
            if (!a.is_object() || channels == a.end() || !channels->is_array()) continue;
            auto samplers = a.find("samplers");
            std::vector<std::array<bool, 4>> moves(n, {false, false, false, false});
            for (const Json& c : *channels) {
                auto target = c.is_object() ? c.find("target") : c.end();
                if (!c.is_object() || target == c.end() || !target->is_object()) continue;
                Track t;
                t.node = target->value("node", -1);
                const std::string path = target->value("path", std::string());
                t.path = path == "translation" ? TargetPath::Translation
                         : path == "rotation"  ? TargetPath::Rotation
                         : path == "scale"     ? TargetPath::Scale
                         : path == "weights"   ? TargetPath::Weights
                                               : TargetPath::Pointer;
                if (t.path == TargetPath::Pointer) {
                    auto ext = target->find("extensions");
                    if (ext == target->end() || !ext->is_object()) continue;
                    auto ptr = ext->find("KHR_animation_pointer");
                    if (ptr == ext->end() || !ptr->is_object()) continue;
                    t.pointer = ptr->value("pointer", std::string());
                }
                const std::optional<NodeTarget> moved = nodeTarget(t);
                if (!moved || moved->node < 0 || std::size_t(moved->node) >= n) continue;
                moves[std::size_t(moved->node)][std::size_t(moved->path)] = true;
                const std::size_t s = c.value("sampler", std::size_t(-1));
                const bool has = samplers != a.end() && samplers->is_array() && s < samplers->size();
                shared.push_back({std::size_t(moved->node), std::size_t(moved->path), has ? &(*samplers)[s] : nullptr});
            }
            for (std::size_t i = 0; i < n; ++i)
                for (std::size_t p = 0; p < 4; ++p) rig.nodes[i].animatedBy[p] += moves[i][p];
        }
    // Whether a sampler holds the node's rest value at every key (LINEAR or STEP; float32 rounding of it).
    auto holdsRest = [&](const Moved& m) {
        if (!m.sampler || !m.sampler->is_object() || m.sampler->value("interpolation", std::string()) == "CUBICSPLINE")
            return false;
        const RestNode& r = rig.nodes[m.node];
        std::vector<double> rest;
        if (m.path == std::size_t(TargetPath::Translation)) rest = {r.translation.x, r.translation.y, r.translation.z};
        else if (m.path == std::size_t(TargetPath::Scale)) rest = {r.scale.x, r.scale.y, r.scale.z};
        else if (m.path == std::size_t(TargetPath::Rotation))
            rest = {r.rotation.x, r.rotation.y, r.rotation.z, r.rotation.w};
        else rest = r.weights;
        std::vector<float> values;
        try {
            values = readAccessor(doc, m.sampler->value("output", -1));
        } catch (const std::exception&) {
            return false;  // (a broken accessor: the decoder names it where it matters)
        }
        if (rest.empty() || values.size() % rest.size()) return false;
        for (std::size_t k = 0; k < values.size(); k += rest.size()) {
            bool same = true, opposite = m.path == std::size_t(TargetPath::Rotation);  // q and -q are one rotation
            for (std::size_t c = 0; c < rest.size(); ++c) {
                const double slack = 1e-6 * std::max(1.0, std::abs(rest[c]));
                same = same && std::abs(values[k + c] - rest[c]) <= slack;
                opposite = opposite && std::abs(values[k + c] + rest[c]) <= slack;
            }
            if (!same && !opposite) return false;
        }
        return true;
    };
    std::vector<std::array<bool, 4>> leavesRest(n, {false, false, false, false});
    for (const Moved& m : shared)
        if (rig.nodes[m.node].animatedBy[m.path] > 1 && !leavesRest[m.node][m.path] && !holdsRest(m))
            leavesRest[m.node][m.path] = true;
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t p = 0; p < 4; ++p)
            if (rig.nodes[i].animatedBy[p] > 1 && !leavesRest[i][p]) rig.nodes[i].animatedBy[p] = 0;
    // The one check of the hierarchy (read/refs.hpp), which loading has made already: a rig is only
    // built over a broken one when asked to, as a player builds it (each node under its first parent, the
    // lowest-numbered node of a cycle made a root).
    if (!tolerateBrokenHierarchy)
        if (const auto problem = nodeHierarchyProblem(j)) throw InputError(problem->message + ", which glTF forbids");
    const std::vector<int> parents = firstParents(j);
    for (std::size_t i = 0; i < n; ++i) rig.nodes[i].parent = parents[i];
    // Parents first: walk down from the roots.
    std::vector<std::vector<int>> children(n);
    for (std::size_t i = 0; i < n; ++i)
        if (rig.nodes[i].parent >= 0) children[std::size_t(rig.nodes[i].parent)].push_back(int(i));
    for (std::size_t i = 0; i < n; ++i)
        if (rig.nodes[i].parent < 0) rig.order.push_back(int(i));
    for (std::size_t at = 0; at < rig.order.size(); ++at)
        for (int c : children[std::size_t(rig.order[at])]) rig.order.push_back(c);
    return rig;
}

std::optional<NodeTarget> nodeTarget(const Track& t) {
    if (t.path != TargetPath::Pointer) {
        if (t.node < 0) return std::nullopt;
        return NodeTarget{t.node, t.path};
    }
    static const std::regex pointer("^/nodes/([0-9]{1,9})/(translation|rotation|scale|weights)$");
    std::smatch m;
    if (!std::regex_match(t.pointer, m, pointer)) return std::nullopt;
    const std::string p = m[2];
    TargetPath path = p == "translation" ? TargetPath::Translation
                      : p == "rotation"  ? TargetPath::Rotation
                      : p == "scale"     ? TargetPath::Scale
                                         : TargetPath::Weights;
    return NodeTarget{std::stoi(m[1]), path};
}

PosePlayer::PosePlayer(const Rig& rig, const std::vector<const Track*>& tracks, const TimeMap& map, double lo,
                       double hi, const std::vector<StoredChannel>& stored, RotationPlayback rotations)
    : rig_(rig), map_(map), lo_(lo), hi_(hi), restAsStored_(rotations == RotationPlayback::Player) {
    const std::size_t n = rig.nodes.size();
    local_.resize(n), world_.resize(n);
    for (const RestNode& r : rig.nodes) weights_.push_back(r.weights);  // what plays without weight channels
    animated_.assign(n, false);
    weighted_.assign(n, false);
    // A node matrix glTF calls TRS-decomposable has bottom row (0, 0, 0, 1); a file that breaks that still
    // plays, by full products.
    for (const RestNode& r : rig.nodes)
        if (r.matrix && ((*r.matrix)[0][3] != 0.0 || (*r.matrix)[1][3] != 0.0 || (*r.matrix)[2][3] != 0.0 ||
                         (*r.matrix)[3][3] != 1.0))
            affine_ = false;
    auto add = [&](const Track& t, std::size_t keys, const StoredChannel* from) {
        auto target = nodeTarget(t);
        if (!target || target->node < 0 || std::size_t(target->node) >= n || keys == 0) return;
        if ((target->path == TargetPath::Translation || target->path == TargetPath::Scale) && t.components != 3) return;
        if (target->path == TargetPath::Rotation && t.components != 4) return;
        std::unique_ptr<Window> window;
        if (from) {
            window = std::make_unique<Window>(Window{from, t, 0});
            window->keys.times.clear(), window->keys.values.clear();
        }
        const Track& played = window ? window->keys : t;
        const bool rotation = target->path == TargetPath::Rotation;
        const bool player = rotation && rotations == RotationPlayback::Player;
        // (a window's keys live as long as the channel: the Window is held by pointer)
        const Track* storedKeys = player ? (window ? &window->keys : &t) : nullptr;
        channels_.push_back(
            {Cursor(played), *target, t.components, width_, std::move(window), storedKeys, player, &played});
        width_ += std::size_t(t.components);
        animated_[std::size_t(target->node)] = true;
        if (target->path == TargetPath::Weights) weighted_[std::size_t(target->node)] = true;
    };
    for (const Track* t : tracks) add(*t, t->keyCount(), nullptr);
    for (const StoredChannel& s : stored) add(*s.description, s.times->size(), &s);
    groupByTimes();
    // Which channel moves each node's T, R and S: of two on one property, the later one, as when each
    // wrote its value in turn.
    std::vector<std::array<int, 3>> trs(n, {-1, -1, -1});
    for (std::size_t c = 0; c < channels_.size(); ++c) {
        const NodeTarget& t = channels_[c].target;
        const int slot = t.path == TargetPath::Translation ? 0
                         : t.path == TargetPath::Rotation  ? 1
                         : t.path == TargetPath::Scale     ? 2
                                                           : -1;
        if (slot >= 0) trs[std::size_t(t.node)][std::size_t(slot)] = int(c);
        else hasOthers_ = true;
    }
    for (int i : rig.order) {
        const std::size_t k = std::size_t(i);
        // (a rotation no channel sets: the rest one, as stored where the player's model plays)
        const bool asStored = trs[k][1] >= 0 ? channels_[std::size_t(trs[k][1])].asStored != nullptr : restAsStored_;
        std::array<std::size_t, 3> at{0, 0, 0};
        for (std::size_t p = 0; p < 3; ++p)
            if (trs[k][p] >= 0) at[p] = channels_[std::size_t(trs[k][p])].offset;
        steps_.push_back({k, rig.nodes[k].parent, animated_[k], trs[k], at, asStored});
    }
    // What nothing animates stays at rest: composed once.
    for (std::size_t k = 0; k < n; ++k) {
        const RestNode& r = rig.nodes[k];
        if (!animated_[k])
            local_[k] = r.matrix ? *r.matrix
                                 : composeInline(r.translation,
                                                 restAsStored_ ? r.storedRotation.value_or(r.rotation) : r.rotation,
                                                 r.scale, restAsStored_);
    }
}

// The window's keys bracket every track time in [s0, s1] (and include the first or last key where
// those lie beyond the ends), so the cursor finds the interval, values and clamping of the whole
// track: a player holding the window evaluates exactly as one holding every key. `ahead` more keys
// are read past s1 for the times to come.
void PosePlayer::cover(Channel& c, double s0, double s1, std::size_t ahead) {
    Window& w = *c.window;
    const std::vector<float>& times = *w.stored->times;
    const std::size_t n = times.size();
    const std::size_t held = w.keys.keyCount();
    // Held already: the window starts at or before s0's key and ends after s1 (or at the last key).
    if (held && (w.first == 0 || double(times[w.first]) <= s0) &&
        (w.first + held == n || s1 < double(times[w.first + held - 1])))
        return;
    auto interval = [&](double s) {  // the last key at or before s, or key 0
        const auto it =
            std::upper_bound(times.begin(), times.end(), s, [](double v, float key) { return v < double(key); });
        return it == times.begin() ? std::size_t(0) : std::size_t(it - times.begin()) - 1;
    };
    const std::size_t first = interval(s0), last = std::min(n - 1, interval(s1) + 1);
    // Two keys behind as well: a refinement searches on both sides of a time.
    const std::size_t from = first >= 2 ? first - 2 : 0, to = std::min(n, std::max(last + 1, first + ahead));
    w.keys.times.assign(times.begin() + std::ptrdiff_t(from), times.begin() + std::ptrdiff_t(to));
    w.keys.values.resize((to - from) * w.stored->values.floatsPerKey);
    w.stored->values.read(from, to - from, w.keys.values.data());
    w.first = from;
    c.cursor = Cursor(w.keys);
    w.intervals = playsIntervals(c);
}

namespace {

// Whether two tracks have the same key times, bit for bit.
bool sameTimes(const Track& a, const Track& b) {
    return a.times.size() == b.times.size() &&
           std::memcmp(a.times.data(), b.times.data(), a.times.size() * sizeof(float)) == 0;
}

constexpr std::size_t kTimeGroupsCompared = 4;  // distinct key times a channel is compared with

}  // namespace

bool PosePlayer::playsIntervals(const Channel& c) const {
    if (!c.asStored) return c.cursor.playsIntervals();
    const Track& tr = *c.asStored;
    return c.player && tr.interpolation == Interpolation::Linear && tr.keyCount() >= 2 &&
           double(tr.times.front()) < double(tr.times.back());
}

// The channels held decoded, by their key times (a window's change as it moves: prepare groups those).
void PosePlayer::groupByTimes() {
    sameTimes_.assign(channels_.size(), -1);
    intervals_.resize(channels_.size());
    std::vector<std::size_t> firsts;
    for (std::size_t i = 0; i < channels_.size(); ++i) {
        const Channel& c = channels_[i];
        if (c.window || !playsIntervals(c)) continue;
        sameTimes_[i] = int(i);
        for (std::size_t g = firsts.size(); g-- > 0 && firsts.size() - g <= kTimeGroupsCompared;)
            if (sameTimes(*channels_[firsts[g]].played, *c.played)) {
                sameTimes_[i] = int(firsts[g]);
                break;
            }
        if (sameTimes_[i] == int(i)) firsts.push_back(i);
    }
}

void PosePlayer::evaluate(double tOut) {
    prepare(&tOut, 1);
    pose(0);
}

void PosePlayer::prepare(const double* times, std::size_t count) {
    count_ = count;
    block_.resize(width_ * count);
    // The tracks' times, the same for every channel.
    sourceTimes_.resize(count);
    double s0 = 1e300, s1 = -1e300;
    for (std::size_t j = 0; j < count; ++j) {
        const double s = std::clamp(map_.toSource(times[j]), lo_, hi_);
        sourceTimes_[j] = s;
        s0 = std::min(s0, s), s1 = std::max(s1, s);
    }
    // A sweep's block reads a few hundred keys at once, a single time (a refinement) a few.
    const std::size_t ahead = count > 1 ? kWindowKeys : 4;
    // Windows with the same key times (those of one sampler input, read over the same keys) play by
    // one KeyIntervals, as do the channels held decoded that groupByTimes found alike.
    struct WindowGroup {
        const std::vector<float>* times;
        std::size_t first, keys, channel;
    };
    std::array<WindowGroup, kTimeGroupsCompared> windowGroups;
    std::size_t windowGroupCount = 0;
    // One pass over the channels (a big rig's are far in memory): a group's first channel comes before the
    // others, so its intervals are found when they need them.
    nextKeys_.resize(channels_.size(), nullptr);
    // Each channel's first keys are asked for a few channels ahead (the bench's 4800-channel rig: the pose
    // pass's CPU time -12 %; a 300-channel one is in the cache already).
    constexpr std::size_t kFetchAhead = 4;  // channels
    constexpr int kLines = 2;               // cache lines of 16 floats
    for (std::size_t i = 0; i < channels_.size(); ++i) {
        if (i + kFetchAhead < channels_.size())
            if (const float* p = nextKeys_[i + kFetchAhead])
                for (int l = 0; l < kLines; ++l) __builtin_prefetch(p + 16 * l);
        Channel& c = channels_[i];
        if (c.window) {
            cover(c, s0, s1, ahead);
            sameTimes_[i] = -1;
            if (c.window->intervals) {
                const WindowGroup mine{c.window->stored->times.get(), c.window->first, c.window->keys.keyCount(), i};
                for (std::size_t g = 0; g < windowGroupCount && sameTimes_[i] < 0; ++g)
                    if (windowGroups[g].times == mine.times && windowGroups[g].first == mine.first &&
                        windowGroups[g].keys == mine.keys)
                        sameTimes_[i] = int(windowGroups[g].channel);
                if (sameTimes_[i] < 0) {
                    sameTimes_[i] = int(i);
                    windowGroups[windowGroupCount < kTimeGroupsCompared ? windowGroupCount++
                                                                        : kTimeGroupsCompared - 1] = mine;
                }
            }
        }
        double* out = block_.data() + c.offset * count;
        if (sameTimes_[i] >= 0) {
            if (sameTimes_[i] == int(i)) c.cursor.findIntervals(sourceTimes_.data(), count, intervals_[i]);
            const KeyIntervals& iv = intervals_[std::size_t(sameTimes_[i])];
            if (c.asStored) evaluateAsStored(c, iv, count, out);
            else c.cursor.evaluate(iv, count, out);
        } else if (c.asStored) {
            evaluateAsStored(c, count, out);
        } else {
            c.cursor.evaluate(sourceTimes_.data(), count, out);
        }
        const Track& played = *c.played;
        const std::size_t last =
            sameTimes_[i] >= 0 && count ? intervals_[std::size_t(sameTimes_[i])].key[count - 1] : c.cursor.key();
        nextKeys_[i] = last < played.keyCount() ? played.value(last) : nullptr;
    }
}

namespace {

// A rotation key as stored, to doubles.
void copyKey4(const Track& tr, std::size_t key, double* to) {
    const float* v = tr.value(key);
    for (int i = 0; i < 4; ++i) to[i] = v[i];
}

}  // namespace

void PosePlayer::evaluateAsStored(Channel& c, std::size_t count, double* out) {
    const Track& tr = *c.asStored;
    const std::size_t n = tr.keyCount();
    auto copy = [&](std::size_t key, double* to) { copyKey4(tr, key, to); };
    for (std::size_t j = 0; j < count; ++j, out += 4) {
        const double s = sourceTimes_[j];
        // three.js's interpolant: before the first key and from the last key on, the end key as stored;
        // otherwise the interval [t_k, t_k+1) holding s, interpolated even at u = 0 (where a lerp
        // normalizes the key). STEP holds its key as stored; CUBICSPLINE (GLTFLoader's interpolant) is
        // the Hermite segment, normalized.
        if (n < 2 || s < double(tr.times[0])) copy(0, out);
        else if (s >= double(tr.times[n - 1])) copy(n - 1, out);
        else {
            const std::size_t k = c.cursor.seek(s);
            const double t0 = tr.times[k], t1 = tr.times[k + 1], u = (s - t0) / (t1 - t0);
            if (tr.interpolation == Interpolation::Step) copy(k, out);
            else if (tr.interpolation == Interpolation::Linear)
                kernels::slerpFlat(tr.value(k), tr.value(k + 1), u, out);
            else {
                const kernels::CubicSegment seg = kernels::cubicSegment(tr, k);
                kernels::hermiteValue(4, u, t1 - t0, seg.v0, seg.b0, seg.a1, seg.v1, out);
                const double f = 1 / std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3]);
                for (int i = 0; i < 4; ++i) out[i] *= f;
            }
        }
    }
}

// evaluateAsStored by three.js's interval rules (a LINEAR rotation, playsIntervals) at the times whose
// intervals `iv` holds: the end keys as stored outside the keys, slerpFlat inside and on a key.
void PosePlayer::evaluateAsStored(Channel& c, const KeyIntervals& iv, std::size_t count, double* out) {
    const Track& tr = *c.asStored;
    const std::size_t n = tr.keyCount();
    auto copy = [&](std::size_t key, double* to) { copyKey4(tr, key, to); };
    for (std::size_t j = 0; j < count; ++j, out += 4) {
        if (iv.where[j] == KeyIntervals::Before) copy(0, out);
        else if (iv.where[j] == KeyIntervals::AtOrAfterLast) copy(n - 1, out);
        else kernels::slerpFlat(tr.value(iv.key[j]), tr.value(iv.key[j] + 1), iv.u[j], out);
    }
}

namespace {

// Channels of one clip mostly share their key times (a resampled clip has one grid): per distinct times
// array, which of its keys (or intervals) some channel marks, so that each time is made once rather than
// once per channel and then sorted out again.
struct MarksByTimes {
    struct Group {
        const std::vector<float>* times;
        std::vector<char> marked;
    };
    std::vector<Group> groups;
    std::vector<char>& of(const std::vector<float>& times) {
        for (Group& g : groups)
            if (g.times == &times || *g.times == times) return g.marked;
        groups.push_back({&times, std::vector<char>(times.size(), 0)});
        return groups.back().marked;
    }
};

void sortUnique(std::vector<double>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
}

}  // namespace

std::vector<double> PosePlayer::lerpPeakTimes(double lo, double hi) const {
    MarksByTimes intervals;  // marked[k]: interval [t_k, t_k+1) is lerped somewhere
    for (const Channel& c : channels_) {
        if (!c.player || c.window) continue;
        const Track& tr = *c.asStored;
        if (tr.keyCount() < 2 || tr.interpolation != Interpolation::Linear) continue;
        std::vector<char>& lerped = intervals.of(tr.times);
        for (std::size_t k = 0; k + 1 < tr.keyCount(); ++k) {
            if (lerped[k]) continue;
            const float* a = tr.value(k);
            const float* b = tr.value(k + 1);
            if (kernels::slerpFlatKeepsKeys(a, b)) continue;
            const double dot =
                std::abs(double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2] + double(a[3]) * b[3]);
            if (dot >= 1.0 - 2e-10) continue;  // theta below 2e-5
            lerped[k] = 1;
        }
    }
    std::vector<double> out;
    const double offset = 1.0 / std::sqrt(12.0);
    for (const MarksByTimes::Group& g : intervals.groups)
        for (std::size_t k = 0; k + 1 < g.times->size(); ++k) {
            if (!g.marked[k]) continue;
            const double t0 = (*g.times)[k], t1 = (*g.times)[k + 1];
            for (double u : {0.5 - offset, 0.5 + offset}) {
                const double t = t0 + u * (t1 - t0);
                if (t > lo && t < hi) out.push_back(t);
            }
        }
    sortUnique(out);
    return out;
}

std::vector<double> PosePlayer::oneSidedKeyTimes(double lo, double hi, double unitWithin) const {
    MarksByTimes keys;  // marked[k]: some channel plays key k one-sided
    for (const Channel& c : channels_) {
        // (windows: sources the decoder left as stored, which it does only for keys unit to float precision,
        // so that a side differs from the other by float rounding)
        if (!c.player || c.window) continue;
        const Track& tr = *c.asStored;
        const std::size_t n = tr.keyCount();
        if (n < 2 || tr.interpolation == Interpolation::Step) continue;
        const bool linear = tr.interpolation == Interpolation::Linear;
        std::vector<char>& oneSided = keys.of(tr.times);
        // Whether key k's value as stored is what normalizing gives (or near enough: unitWithin): then both
        // sides agree.
        auto unit = [&](std::size_t k) {
            double q[4];
            const float* v = tr.value(k);
            for (int i = 0; i < 4; ++i) q[i] = v[i];
            const double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
            if (std::abs(n2 - 1.0) <= unitWithin) return true;
            const double f = 1 / std::sqrt(n2);
            return q[0] * f == q[0] && q[1] * f == q[1] && q[2] * f == q[2] && q[3] * f == q[3];
        };
        // Per interval, whether it plays its end keys as stored; outside the keys a player holds them so.
        bool before = true;
        for (std::size_t k = 0; k < n; ++k) {
            const bool after = k + 1 == n ? true
                               : linear   ? kernels::slerpFlatKeepsKeys(tr.value(k), tr.value(k + 1))
                                          : false;
            if (before != after && !oneSided[k] && !unit(k)) oneSided[k] = 1;
            before = after;
        }
    }
    std::vector<double> out;
    for (const MarksByTimes::Group& g : keys.groups)
        for (std::size_t k = 0; k < g.times->size(); ++k) {
            const double t = (*g.times)[k];
            if (g.marked[k] && t > lo && t <= hi) out.push_back(t);
        }
    sortUnique(out);
    return out;
}

void PosePlayer::pose(std::size_t j) {
    const double* block = block_.data();
    if (hasOthers_) {
        for (std::size_t i = 0; i < rig_.nodes.size(); ++i) {
            const RestNode& r = rig_.nodes[i];
            if (weights_[i].size() != r.weights.size() || (!r.weights.empty() && weights_[i] != r.weights))
                weights_[i] = r.weights;
        }
        for (const Channel& c : channels_) {
            const TargetPath p = c.target.path;
            if (p == TargetPath::Translation || p == TargetPath::Rotation || p == TargetPath::Scale) continue;
            const double* v = block + c.offset * count_ + j * std::size_t(c.components);
            weights_[std::size_t(c.target.node)].assign(v, v + c.components);
        }
    }
    // Parents first, so each node's parent is posed when it is: local and world in one pass.
    glm::dmat4 composed;
    for (const Step& st : steps_) {
        const glm::dmat4* local = &local_[st.node];
        if (st.animated) {
            // The rest parts only where no channel sets them: a big rig's rest nodes are far in memory.
            glm::dvec3 t, s;
            Quat q;
            if (st.channel[0] >= 0) {
                const double* v = block + st.at[0] * count_ + j * 3;
                t = {v[0], v[1], v[2]};
            } else {
                t = rig_.nodes[st.node].translation;
            }
            if (st.channel[1] >= 0) {
                const double* v = block + st.at[1] * count_ + j * 4;
                q = fromXYZW(v[0], v[1], v[2], v[3]);
            } else {
                const RestNode& rest = rig_.nodes[st.node];
                q = restAsStored_ ? rest.storedRotation.value_or(rest.rotation) : rest.rotation;
            }
            if (st.channel[2] >= 0) {
                const double* v = block + st.at[2] * count_ + j * 3;
                s = {v[0], v[1], v[2]};
            } else {
                s = rig_.nodes[st.node].scale;
            }
            if (st.parent >= 0 && affine_) {  // the common case: a child TRS node
                composeUnder(world_[std::size_t(st.parent)], t, q, s, world_[st.node], st.rotationAsStored);
                continue;
            }
            composed = composeInline(t, q, s, st.rotationAsStored);
            local = &composed;
        }
        if (st.parent < 0) world_[st.node] = *local;
        else if (affine_) affineProduct(world_[std::size_t(st.parent)], *local, world_[st.node]);
        else world_[st.node] = world_[std::size_t(st.parent)] * *local;
    }
}

std::vector<double> largestParentScales(const Rig& rig, const std::vector<const Track*>& tracks) {
    const std::size_t n = rig.nodes.size();
    std::vector<double> own(n);
    for (std::size_t i = 0; i < n; ++i) {
        const glm::dvec3& s = rig.nodes[i].scale;
        own[i] = std::max({std::abs(s.x), std::abs(s.y), std::abs(s.z)});
    }
    for (const Track* t : tracks) {
        const auto target = nodeTarget(*t);
        if (!target || target->path != TargetPath::Scale || target->node < 0 || std::size_t(target->node) >= n ||
            t->components != 3)
            continue;
        double largest = 0.0;
        for (std::size_t k = 0; k < t->keyCount(); ++k)
            for (int c = 0; c < 3; ++c) largest = std::max(largest, double(std::abs(t->value(k)[c])));
        own[std::size_t(target->node)] = largest;  // the animated scale replaces the rest one
    }
    std::vector<double> world(n, 1.0);
    for (int i : rig.order) {
        const int parent = rig.nodes[std::size_t(i)].parent;
        if (parent >= 0) world[std::size_t(i)] = world[std::size_t(parent)] * own[std::size_t(parent)];
    }
    return world;
}

}  // namespace retime
