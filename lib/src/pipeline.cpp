#include "retime/pipeline.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <stdexcept>

#include "retime/decode.hpp"
#include "retime/encode.hpp"
#include "retime/error.hpp"
#include "retime/format.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/hemisphere.hpp"
#include "retime/quantize.hpp"
#include "parallel.hpp"
#include "pointer_targets.hpp"
#include "trace.hpp"
#include "uri.hpp"

namespace retime {

namespace fs = std::filesystem;

const char* ChannelReport::unit() const {
    if (path == TargetPath::Rotation || path == TargetPath::Pointer) return path == TargetPath::Pointer ? pointerDeviationUnit(pointer) : "degrees";
    if (path == TargetPath::Scale) return "ratio";
    if (path == TargetPath::Weights) return "absolute";
    return "units";
}

namespace {

std::set<std::size_t> selectAnimations(const std::vector<std::string>& names, const std::vector<std::string>& wanted,
                                       const std::string& file) {
    std::set<std::size_t> chosen;
    if (wanted.empty()) {
        for (std::size_t i = 0; i < names.size(); ++i) chosen.insert(i);
        return chosen;
    }
    for (const std::string& w : wanted) {
        auto byName = std::find(names.begin(), names.end(), w);
        if (byName != names.end()) {
            chosen.insert(std::size_t(byName - names.begin()));
            continue;
        }
        std::size_t index = 0;
        auto [p, ec] = std::from_chars(w.data(), w.data() + w.size(), index);
        if (ec == std::errc() && p == w.data() + w.size() && index < names.size()) {
            chosen.insert(index);
            continue;
        }
        // Name the animations there are, and the one meant when only the case differs.
        std::string list, folded;
        auto lower = [](std::string x) {
            for (char& c : x) c = char(std::tolower(static_cast<unsigned char>(c)));
            return x;
        };
        for (std::size_t i = 0; i < names.size(); ++i) {
            list += (i ? ", " : "") + std::to_string(i) + (names[i].empty() ? "" : " '" + names[i] + "'");
            if (folded.empty() && lower(names[i]) == lower(w)) folded = names[i];
        }
        throw Error(ExitCode::Usage, file,
                    "no animation named or numbered '" + w + "'" + (folded.empty() ? "" : "; did you mean '" + folded + "'?") +
                        " (the file has " + (names.empty() ? std::string("none") : list) + ")");
    }
    return chosen;
}

std::string nodeName(const Document& doc, int node) {
    if (node < 0 || !doc.json.contains("nodes") || std::size_t(node) >= doc.json["nodes"].size()) return "";
    return doc.json["nodes"][std::size_t(node)].value("name", std::string());
}

// The plan for one animation: its range over every channel, then the options applied to it.
RetimePlan planFor(const Document& doc, std::size_t ai, const RetimeOptions& timing, const fs::path& input) {
    double start = 0.0, end = 0.0;
    for (std::size_t ci = 0; ci < channelCount(doc, ai); ++ci) {
        auto [s, e] = channelTimeRange(doc, ai, ci);
        start = ci ? std::min(start, s) : s;
        end = ci ? std::max(end, e) : e;
    }
    try {
        return planRetime(start, end, timing);
    } catch (const std::invalid_argument& e) {
        std::string name = animationName(doc, ai);
        throw Error(ExitCode::Usage, input.string(),
                    "animation " + std::to_string(ai) + (name.empty() ? "" : " '" + name + "'") + ": " + e.what());
    }
}

// The output's size, estimated from the plan before any work: a request that would write absurdly many
// keys (huge times, rates or durations) is refused with the estimate instead of running until killed.
void checkOutputSize(const Document& doc, const std::set<std::size_t>& chosen, const JobOptions& o, const fs::path& input) {
    if (o.retime && (o.timing.trimStart || o.timing.trimEnd)) {
        // A trim that leaves nothing of some clips: name them all, and the way out.
        std::string missed, kept;
        for (std::size_t ai : chosen) {
            double start = 0, end = 0;
            for (std::size_t ci = 0; ci < channelCount(doc, ai); ++ci) {
                auto [s, e] = channelTimeRange(doc, ai, ci);
                start = ci ? std::min(start, s) : s, end = ci ? std::max(end, e) : e;
            }
            const double a = o.timing.trimStart.value_or(start), b = o.timing.trimEnd.value_or(end);
            const std::string name = animationName(doc, ai);
            const std::string label = std::to_string(ai) + (name.empty() ? "" : " '" + name + "'");
            if (a < end && b > start && a < b) kept += " --animation " + (name.empty() ? std::to_string(ai) : name);
            else missed += (missed.empty() ? "" : ", ") + label + " (" + formatNumber(start) + " to " + formatNumber(end) + " s)";
        }
        if (!missed.empty())
            throw Error(ExitCode::Usage, input.string(),
                        "--trim " + (o.timing.trimStart ? formatNumber(*o.timing.trimStart) : std::string()) + ":" + (o.timing.trimEnd ? formatNumber(*o.timing.trimEnd) : std::string()) +
                            " leaves nothing of animation " + missed +
                            (kept.empty() ? "" : "; to retime only the others, name them:" + kept));
    }
    double total = 0.0;
    for (std::size_t ai : chosen) {
        RetimePlan plan = o.retime ? planFor(doc, ai, o.timing, input) : RetimePlan{};
        for (std::size_t ci = 0; ci < channelCount(doc, ai); ++ci) {
            auto [s, e] = channelTimeRange(doc, ai, ci);
            if (!o.retime) plan.sourceStart = s, plan.sourceEnd = e;
            double keys = estimateOutputKeys(s, e, channelKeyCount(doc, ai, ci), plan);
            if (!std::isfinite(keys)) {
                std::string name = animationName(doc, ai);
                throw Error(ExitCode::Usage, input.string(),
                            "animation " + std::to_string(ai) + (name.empty() ? "" : " '" + name + "'") +
                                ": the output times would not fit in float32 (at most 3.4e38 seconds)");
            }
            total += keys;
        }
    }
    if (total > double(o.maxKeys)) {
        char estimate[64];
        std::snprintf(estimate, sizeof estimate, "%.3g", total);
        throw Error(ExitCode::Usage, input.string(),
                    std::string("the output would hold about ") + estimate + " keys, more than --max-keys " +
                        std::to_string(o.maxKeys) + " (raise it if that is really wanted)");
    }
}

bool exceeds(double value, double reference, const JobOptions& o) {
    const double limit = o.maxVertexRelative ? *o.maxVertexError * reference : *o.maxVertexError;
    return !(value <= limit);
}

void checkVertexGate(AnimationReport& ar, const JobOptions& o) {
    ar.skinExceeds.assign(ar.pose->skins.size(), false);
    ar.nodeExceeds.assign(ar.pose->nodes.size(), false);
    if (!o.maxVertexError) return;
    for (std::size_t i = 0; i < ar.pose->skins.size(); ++i)
        ar.skinExceeds[i] = exceeds(ar.pose->skins[i].max, ar.pose->skins[i].diagonal, o);
    for (std::size_t i = 0; i < ar.pose->nodes.size(); ++i)
        ar.nodeExceeds[i] = exceeds(ar.pose->nodes[i].shell, 2.0 * ar.pose->nodes[i].shellDistance, o);
}

std::string animationLabel(const AnimationReport& a) {
    return "animation " + std::to_string(a.index) + (a.name.empty() ? "" : " '" + a.name + "'");
}

std::string nodeLabel(int node, const std::string& name) {
    return "node " + std::to_string(node) + (name.empty() ? "" : " '" + name + "'");
}

// One line naming the worst offender of each gate and how many exceed.
std::string gateMessage(const FileReport& r, const JobOptions& o) {
    std::string out;
    if (r.maxErrorExceeded) {
        const AnimationReport* wa = nullptr;
        const ChannelReport* wc = nullptr;
        std::size_t count = 0;
        for (const AnimationReport& a : r.animations)
            for (const ChannelReport& c : a.channels)
                if (c.exceedsMaxError) {
                    ++count;
                    if (!wc || !(c.deviation->max <= wc->deviation->max)) wa = &a, wc = &c;
                }
        out = "rotation deviation " + formatNumber(wc->deviation->max) + " degrees exceeds --max-error " +
              formatNumber(*o.maxErrorDegrees) + ": " + animationLabel(*wa) + ", " + nodeLabel(wc->node, wc->nodeName) + " " +
              (wc->pointer.empty() ? toString(wc->path) : wc->pointer) + " at " + formatNumber(wc->deviation->atTime) + " s" +
              (count > 1 ? " (" + std::to_string(count) + " channels exceed)" : "");
    }
    if (r.maxVertexErrorExceeded) {
        std::string worst;
        double worstValue = -1;
        std::size_t count = 0;
        for (const AnimationReport& a : r.animations) {
            if (!a.pose) continue;
            for (std::size_t i = 0; i < a.pose->skins.size(); ++i) {
                if (!a.skinExceeds[i]) continue;
                ++count;
                const SkinDeviation& d = a.pose->skins[i];
                if (d.max > worstValue)
                    worstValue = d.max,
                    worst = "vertex deviation " + formatNumber(d.max) + " units (" + formatNumber(100.0 * d.relative()) +
                            " % of the skin's size) exceeds --max-vertex-error " + formatNumber(o.maxVertexRelative ? 100.0 * *o.maxVertexError : *o.maxVertexError) +
                            (o.maxVertexRelative ? "%" : "") + ": " + animationLabel(a) + ", skin " + std::to_string(d.skin) +
                            (d.name.empty() ? "" : " '" + d.name + "'") + ", vertex " + std::to_string(d.vertex) + " (joint " +
                            std::to_string(d.joint) + ") at " + formatNumber(d.atTime) + " s";
            }
            for (std::size_t i = 0; i < a.pose->nodes.size(); ++i) {
                if (!a.nodeExceeds[i]) continue;
                ++count;
                const NodeDeviation& d = a.pose->nodes[i];
                if (d.shell > worstValue)
                    worstValue = d.shell,
                    worst = "displacement " + formatNumber(d.shell) + " units at " + formatNumber(d.shellDistance) +
                            " from the origin of " + nodeLabel(d.node, d.name) + " exceeds --max-vertex-error " +
                            formatNumber(o.maxVertexRelative ? 100.0 * *o.maxVertexError : *o.maxVertexError) +
                            (o.maxVertexRelative ? "%" : "") + ": " + animationLabel(a) + " at " + formatNumber(d.atTime) + " s";
            }
        }
        out += (out.empty() ? "" : "; ") + worst + (count > 1 ? " (" + std::to_string(count) + " skins or nodes exceed)" : "");
    }
    return out;
}

ChannelReport describe(const Document& doc, const Track& src, const Track& out, int channel) {
    ChannelReport cr;
    cr.channel = channel;
    cr.node = src.node;
    cr.nodeName = nodeName(doc, src.node);
    cr.path = src.path;
    cr.pointer = src.pointer;
    cr.interpolationIn = src.interpolation;
    cr.interpolationOut = out.interpolation;
    cr.keysIn = src.keyCount();
    cr.keysOut = out.keyCount();
    cr.keysUnreduced = out.keyCount();
    cr.startIn = src.startTime(), cr.endIn = src.endTime();
    cr.startOut = out.startTime(), cr.endOut = out.endTime();
    return cr;
}

// The channel's deviation from its source, and whether it passes --max-error.
void measureChannel(ChannelReport& cr, const Track& source, const Track& output, const RetimePlan& plan, const JobOptions& o) {
    cr.deviation = measureDeviation(source, output, plan.map);
    cr.exceedsMaxError = source.rotation && o.maxErrorDegrees && !(cr.deviation->max <= *o.maxErrorDegrees);
}

// The sources the pose pass plays. A channel that decoding left as stored is read again from the file a
// window of keys at a time, its times those the decoder keeps once per sampler input; the others stay
// decoded. Holding every decoded source through the pass would hold as much memory as the file has
// animation data.
class PoseSources {
public:
    explicit PoseSources(std::size_t channels) : tracks_(channels), values_(channels), times_(channels) {}
    // From the channel pass, on any thread. `streamable`: nothing needs the decoded keys later.
    void keep(const Document& doc, std::size_t ai, std::size_t ci, Track&& source, bool streamable, TimesCache& cache) {
        if (streamable)
            if (std::optional<StoredValues> v = storedValues(doc, ai, ci, source))
                if ((times_[ci] = cache.find(std::size_t(samplerAccessors(doc, int(ai), source.sourceSampler).input)))) {
                    values_[ci] = v;
                    source.times = std::vector<float>(), source.values = std::vector<float>();  // freed, not just emptied
                }
        tracks_[ci] = std::move(source);
    }
    const Track& decoded(std::size_t ci) const { return tracks_[ci]; }
    std::vector<const Track*> held() const {
        std::vector<const Track*> out;
        for (std::size_t ci = 0; ci < tracks_.size(); ++ci)
            if (!values_[ci]) out.push_back(&tracks_[ci]);
        return out;
    }
    std::vector<StoredChannel> stored() const {
        std::vector<StoredChannel> out;
        for (std::size_t ci = 0; ci < tracks_.size(); ++ci)
            if (values_[ci]) out.push_back({&tracks_[ci], times_[ci], *values_[ci]});
        return out;
    }

private:
    std::vector<Track> tracks_;  // decoded, or what a stored channel animates (no keys)
    std::vector<std::optional<StoredValues>> values_;
    std::vector<std::shared_ptr<const std::vector<float>>> times_;
};

// --- compact output ---------------------------------------------------------------------------------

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

// Constant channels become one key, or are dropped when they hold their node's rest value and
// `dropRest`, except where that would change the clip's range: a channel that alone reaches the clip's
// first or last time keeps its ends. An animation keeps at least one channel.
void collapseConstants(std::vector<Track>& tracks, const std::vector<double>& tolerance, const Rig& rig, bool dropRest,
                       std::vector<ChannelReport>& reports) {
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

// The tolerance of each track: the options' by kind, or from the vertex tolerance per node (a rotation
// of a node whose vertices reach r moves them by up to r * angle; the budget is split over the joints
// that can add up along a chain). Rotations leave room for quantization.
std::vector<double> tolerancesFor(const std::vector<Track>& tracks, const Tolerances& base, const Reach* reach, double vertex,
                                  double quantization) {
    std::vector<double> tol(tracks.size());
    for (std::size_t i = 0; i < tracks.size(); ++i) {
        const Track& t = tracks[i];
        tol[i] = base.of(t);
        if (reach && t.node >= 0 && std::size_t(t.node) < reach->distance.size() && t.path != TargetPath::Weights) {
            const double r = reach->distance[std::size_t(t.node)], share = vertex / double(reach->depth);
            if (t.rotation) tol[i] = r > 0 ? share / r * 180.0 / M_PI : base.of(t);
            else if (t.path == TargetPath::Scale) tol[i] = r > 0 ? share / r : base.of(t);
            else if (t.path == TargetPath::Translation) tol[i] = share;
        }
        if (t.rotation && quantization > 0) tol[i] = std::max(0.0, tol[i] - quantization);
    }
    return tol;
}

// Reduction of one animation's tracks (in `tracks`, from `unreduced`). With a vertex tolerance, the
// reduced pose is played against the unreduced one and the tolerances halved until every skin is
// within it (five tries; the report says what it measured).
void compact(const Document& doc, const Rig& rig, std::optional<Skins>& skins, const std::vector<Track>& unreduced,
             std::vector<Track>& tracks, std::vector<ChannelReport>& reports, const JobOptions& o) {
    const ReduceOptions& r = o.reduce;
    const double quantization = r.quantizeBits ? quantizationBound(r.quantizeBits) : 0.0;
    Tolerances base = r.tolerances;
    if (!r.translationGiven) base.translation = std::max(1e-6, 1e-5 * sceneDiagonal(doc, rig));
    if (r.enabled && r.quantizeBits && quantization > base.rotationDegrees)
        throw Error(ExitCode::Usage, "", "--quantize-rotations " + std::to_string(r.quantizeBits) + " alone can move a rotation by " +
                                             formatNumber(quantization, 3) + " degrees, more than --rotation-tolerance " +
                                             formatNumber(base.rotationDegrees) + "; raise the tolerance or use 16 bits");
    std::optional<Reach> reach;
    double vertex = 0.0;
    if (r.enabled && r.vertexTolerance) {
        if (!skins) skins = decodeSkins(doc);
        reach = reachOf(rig, *skins);
        double smallest = 1e300;
        for (const SkinnedMesh& m : skins->meshes) smallest = std::min(smallest, m.diagonal);
        vertex = r.vertexRelative ? *r.vertexTolerance * (smallest < 1e300 ? smallest : 1.0) : *r.vertexTolerance;
    }
    std::vector<double> tol = tolerancesFor(unreduced, base, reach ? &*reach : nullptr, vertex, quantization);
    for (int round = 0;; ++round) {
        parallelFor(tracks.size(), o.threads, [&](std::size_t i) {
            Track t = r.enabled ? reduceTrack(unreduced[i], tol[i]) : unreduced[i];
            alignHemispheres(t);
            tracks[i] = std::move(t);
        });
        if (!reach || round == 4) break;
        std::vector<const Track*> a, b;
        for (const Track& t : unreduced) a.push_back(&t);
        for (const Track& t : tracks) b.push_back(&t);
        RetimePlan identity;
        identity.sourceStart = -1e300, identity.sourceEnd = 1e300;
        const PoseDeviation d = measurePoseDeviation(rig, *skins, std::vector<double>(rig.nodes.size(), 1.0), a, b, identity, o.threads);
        bool within = true;
        for (const SkinDeviation& s : d.skins) within = within && s.max <= (r.vertexRelative ? *r.vertexTolerance * s.diagonal : vertex);
        if (within) break;
        for (double& x : tol) x *= 0.5;
    }
    if (r.enabled) {
        collapseConstants(tracks, tol, rig, r.dropRestChannels, reports);
        shareGridIfCheaper(tracks);
        for (Track& t : tracks) alignHemispheres(t);
    }
    if (r.quantizeBits)
        parallelFor(tracks.size(), o.threads, [&](std::size_t i) {
            if (!tracks[i].dropped) quantizeRotations(tracks[i], r.quantizeBits);
        });
}

// Bytes of the accessors the selected animations' samplers read now (before they are replaced).
std::size_t animationBytes(const Document& doc, const std::set<std::size_t>& chosen) {
    std::set<std::size_t> accessors;
    for (std::size_t ai : chosen) {
        const Json& anim = doc.json["animations"][ai];
        for (const Json& s : anim["samplers"]) accessors.insert(s["input"].get<std::size_t>()), accessors.insert(s["output"].get<std::size_t>());
    }
    std::size_t bytes = 0;
    for (std::size_t a : accessors) {
        const Json& acc = doc.json["accessors"][a];
        const int ct = acc["componentType"].get<int>();
        const std::size_t size = ct == 5126 || ct == 5125 ? 4 : ct == 5122 || ct == 5123 ? 2 : 1;
        const std::string type = acc["type"].get<std::string>();
        const std::size_t comps = type == "SCALAR" ? 1 : type == "VEC2" ? 2 : type == "VEC3" ? 3 : type == "VEC4" ? 4 : 16;
        bytes += acc["count"].get<std::size_t>() * size * comps;
    }
    return bytes;
}

}  // namespace

FileReport processFile(const fs::path& input, const fs::path& output, const JobOptions& o) {
    FileReport report;
    report.input = input == "-" ? "<stdin>" : input.string();
    report.output = output == "-" ? "<stdout>" : output.string();
    const bool toStdout = output == "-";
    if (!toStdout && input != "-" && !o.inPlace && samePath(input, output))
        throw Error(ExitCode::Usage, output.string(), "output is the input file; pass --in-place to overwrite it");
    if (!toStdout && !formatOf(output)) throw Error(ExitCode::Usage, output.string(), "output must end in .gltf or .glb");

    Document doc = readDocument(input, o.read);
    if (!o.inPlace && !toStdout) {
        // The input itself was checked above; a .gltf's .bin or copied images must not land on a file
        // the input reads either.
        const std::vector<fs::path> inputs = referencedFiles(doc);
        for (const fs::path& out : outputFiles(doc, output))
            for (const fs::path& in : inputs)
                if (samePath(in, out))
                    throw Error(ExitCode::Usage, out.string(), "writing it would overwrite a file of the input; pass --in-place to allow that");
    }
    WriteOptions write;
    write.replacesSource = o.inPlace && samePath(input, output);
    write.format = o.outputFormat;
    write.embedResources = o.embedResources;
    write.claims = o.claims;
    std::vector<std::string> names;
    for (std::size_t ai = 0; ai < animationCount(doc); ++ai) names.push_back(animationName(doc, ai));
    std::set<std::size_t> chosen = selectAnimations(names, o.animations, input.string());

    StageTimer timer;
    std::vector<Clip> outClips;
    const DecodeOptions decodeOptions{o.repair};
    // What whole-pose measuring needs, built on first use (Draco meshes are decoded only then).
    std::optional<Rig> rig;
    std::optional<Skins> skins;
    std::vector<double> shells;
    try {
        checkOutputSize(doc, chosen, o, input);
        for (std::size_t ai = 0; ai < names.size(); ++ai) {
            AnimationReport ar;
            ar.index = int(ai);
            ar.name = names[ai];
            ar.selected = chosen.count(ai) > 0;
            if (!ar.selected) {
                report.animations.push_back(std::move(ar));
                continue;
            }
            // Convert plays the source as it is: the identity plan over the clip's range.
            RetimePlan plan = planFor(doc, ai, o.retime ? o.timing : RetimeOptions{}, input);
            Clip out;
            out.name = names[ai];
            out.sourceIndex = int(ai);
            // Channels are independent: decoded, retimed, aligned and measured in parallel, each into its
            // own slot, so nothing depends on the thread count.
            const std::size_t nch = channelCount(doc, ai);
            PoseSources sources(o.measure ? nch : 0);
            TimesCache times;
            out.tracks.resize(nch);
            ar.channels.resize(nch);
            const bool compacting = o.reduce.enabled || o.reduce.quantizeBits;
            parallelFor(nch, o.threads, [&](std::size_t ci) {
                Repairs repairs;
                Track src = decodeChannel(doc, ai, ci, decodeOptions, &repairs, &times);
                Track t = o.retime ? retimeTrack(src, plan) : src;
                ChannelReport cr = describe(doc, src, t, int(ci));
                cr.repairs = repairs;
                cr.flipsFixed = alignHemispheres(t);
                // Without compacting, this is the output: measured while both curves are still in cache.
                if (o.measure && !compacting) measureChannel(cr, src, t, plan, o);
                ar.channels[ci] = std::move(cr);
                out.tracks[ci] = std::move(t);
                if (o.measure) sources.keep(doc, ai, ci, std::move(src), !compacting && !repairs.any(), times);
            });
            // Compact output: reduce, collapse constants, share a grid, quantize. The unreduced tracks stay
            // to measure what reduction itself cost.
            std::vector<Track> unreduced;
            if (compacting) {
                if (!rig) rig = rigOf(doc);
                unreduced = out.tracks;
                compact(doc, *rig, skins, unreduced, out.tracks, ar.channels, o);
            }
            if (o.measure && compacting)
                parallelFor(nch, o.threads, [&](std::size_t ci) {
                    ChannelReport& cr = ar.channels[ci];
                    const Track& t = out.tracks[ci];
                    if (t.dropped) {
                        // the rest value plays instead: measured as a one-key channel holding it
                        Track held = unreduced[ci];
                        held.times = {held.times.front()};
                        held.values = restValue(rig->nodes[std::size_t(held.node)], held);
                        measureChannel(cr, sources.decoded(ci), held, plan, o);
                    } else {
                        measureChannel(cr, sources.decoded(ci), t, plan, o);
                        cr.reductionDeviation = measureDeviation(unreduced[ci], t, TimeMap{});
                    }
                });
            for (std::size_t ci = 0; ci < nch; ++ci) ar.channels[ci].keysOut = out.tracks[ci].dropped ? 0 : out.tracks[ci].keyCount();
            for (const ChannelReport& cr : ar.channels) report.maxErrorExceeded |= cr.exceedsMaxError;
            timer.lap("channels");
            if (o.measure) {
                if (!rig) rig = rigOf(doc);
                if (!skins) skins = decodeSkins(doc);
                if (shells.empty())
                    for (const RestNode& n : rig->nodes) shells.push_back(std::max(1.0, meshRadius(doc, n.mesh)));
                std::vector<const Track*> t;
                for (const Track& x : out.tracks)
                    if (!x.dropped) t.push_back(&x);
                ar.pose = measurePoseDeviation(*rig, *skins, shells, sources.held(), t, plan, o.threads, sources.stored());
                checkVertexGate(ar, o);
                timer.lap("pose");
                report.maxVertexErrorExceeded |= std::find(ar.skinExceeds.begin(), ar.skinExceeds.end(), true) != ar.skinExceeds.end() ||
                                                 std::find(ar.nodeExceeds.begin(), ar.nodeExceeds.end(), true) != ar.nodeExceeds.end();
            }
            report.animations.push_back(std::move(ar));
            outClips.push_back(std::move(out));
        }
    } catch (const InputError& e) {
        throw Error(ExitCode::BadInput, input.string(), e.what());
    } catch (const Json::exception& e) {
        throw Error(ExitCode::BadInput, input.string(), std::string("malformed glTF: ") + e.what());
    } catch (const std::invalid_argument& e) {
        throw Error(ExitCode::Usage, input.string(), e.what());
    }
    if (report.maxErrorExceeded || report.maxVertexErrorExceeded) {
        std::string message = gateMessage(report, o);
        throw GateError(std::move(message), std::move(report));
    }
    report.animationBytesIn = animationBytes(doc, chosen);
    report.animationBytesOut = encodeAnimations(doc, outClips);
    timer.lap("encode");
    outClips.clear();
    report.writtenFiles = writeDocument(doc, output, write);
    timer.lap("write");
    report.written = true;
    return report;
}

}  // namespace retime
