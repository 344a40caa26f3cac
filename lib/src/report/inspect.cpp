#include "retime/inspect.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <tuple>

#include "retime/impl/decode.hpp"
#include "retime/error.hpp"
#include "retime/format.hpp"
#include "retime/impl/hemisphere.hpp"
#include "retime/impl/pose.hpp"
#include "read/json_check.hpp"
#include "read/refs.hpp"
#include "core/pointer_targets.hpp"
#include "core/lookup.hpp"
#include "transform/repair_document.hpp"

namespace retime {

namespace {

// Frame rates a key grid is commonly on, coarsest first (NTSC ones as exact ratios).
const std::vector<FrameRate>& commonRates() {
    static const std::vector<FrameRate> rates = {
        {1, 1},  {2, 1},        {4, 1},  {5, 1},   {6, 1},         {8, 1},   {10, 1},  {12, 1}, {15, 1},       {16, 1},
        {20, 1}, {24000, 1001}, {24, 1}, {25, 1},  {30000, 1001},  {30, 1},  {48, 1},  {50, 1}, {60000, 1001}, {60, 1},
        {72, 1}, {90, 1},       {96, 1}, {100, 1}, {120000, 1001}, {120, 1}, {144, 1}, {240, 1}};
    return rates;
}

// A key counts as on the grid within 1e-4 of a frame period: exporters write k / fps through float
// arithmetic of their own (CesiumMan's 24 fps keys are off by a few 1e-6 s), and beyond that, within what
// float32 rounding of the time itself allows (a two-minute clip's keys at 240 fps).
constexpr double kGridTolerance = 1e-4;

bool onGrid(float t, double fps) {
    const double f = double(t) * fps;
    const double ulp = double(std::nextafter(std::abs(t), INFINITY)) - double(std::abs(t));
    return std::abs(f - std::round(f)) <= kGridTolerance + fps * 2.0 * ulp;
}

std::string describePath(const Track& t) { return t.pointer.empty() ? toString(t.path) : t.pointer; }

std::string label(int index, const std::string& name, const char* kind) {
    return entryLabel(kind, std::size_t(index), name);
}

}  // namespace

RateEstimate estimateRate(const std::vector<float>& times) {
    std::vector<float> ends;
    if (!times.empty()) ends = {times.front(), times.back()};
    return estimateRate(times, ends);
}

RateEstimate estimateRate(const std::vector<float>& times, const std::vector<float>& ends) {
    RateEstimate e;
    if (times.size() >= 2) {
        std::vector<double> steps;
        for (std::size_t k = 1; k < times.size(); ++k) steps.push_back(double(times[k]) - double(times[k - 1]));
        std::nth_element(steps.begin(), steps.begin() + std::ptrdiff_t(steps.size() / 2), steps.end());
        e.medianStep = steps[steps.size() / 2];
    }
    if (times.size() < 2) return e;
    std::vector<float> sortedEnds = ends;
    std::sort(sortedEnds.begin(), sortedEnds.end());
    auto isEnd = [&](float t) { return std::binary_search(sortedEnds.begin(), sortedEnds.end(), t); };
    for (const FrameRate& r : commonRates()) {
        const double fps = r.fps();
        std::size_t off = 0, offEnds = 0, onInterior = 0;
        bool firstOff = false, lastOff = false, fits = true;
        for (std::size_t k = 0; k < times.size() && fits; ++k) {
            if (onGrid(times[k], fps)) {
                onInterior += !isEnd(times[k]);
                continue;
            }
            ++off;
            if (!isEnd(times[k])) fits = false;
            ++offEnds;
            firstOff = firstOff || k == 0;
            lastOff = lastOff || k + 1 == times.size();
        }
        if (!fits) continue;
        // Ends off the grid (each channel's exact first and last time, as resampled output has them) are
        // told apart from a finer grid by the keys between them: at least three of those on this grid
        // (with fewer, any coarse rate would do).
        if (off && onInterior < 3) continue;
        e.rate = r;
        e.endsOffGrid = offEnds;
        e.firstKeyOffGrid = firstOff;
        e.lastKeyOffGrid = lastOff;
        break;
    }
    return e;
}

std::string describeRate(const RateEstimate& r) {
    if (!r.rate) return r.medianStep > 0 ? "irregular (median step " + formatNumber(r.medianStep, 4) + " s)" : "-";
    std::string s = r.rate->toString();
    if (r.endsOffGrid == 0) return s;
    s += " fps, ";
    if (r.endsOffGrid == 1 && r.lastKeyOffGrid) return s + "last key at the clip's end";
    if (r.endsOffGrid == 1 && r.firstKeyOffGrid) return s + "first key at the clip's start";
    if (r.endsOffGrid == 2 && r.firstKeyOffGrid && r.lastKeyOffGrid)
        return s + "first and last keys at the clip's ends";
    return s + std::to_string(r.endsOffGrid) + " channel ends off the grid";
}

namespace {

// A rotation channel's keys in the chosen Euler order and their speed: the gimbal count and the peak
// turn rate, which say where a table or a plot of this channel in Euler angles will be hard to read.
void measureRotationKeys(const Track& t, const InspectOptions& options, ChannelFacts& c) {
    for (std::size_t k = 0; k < t.keyCount(); ++k) {
        const Quat q = glm::normalize(fromXYZW(t.value(k)));
        const double middle = toEuler(q, options.euler).angles[1] * 180.0 / M_PI;
        if (std::abs(std::abs(middle) - 90.0) <= options.gimbalThresholdDegrees) ++c.gimbal;
        if (k == 0) continue;
        const double dt = double(t.times[k]) - double(t.times[k - 1]);
        if (dt > 0)
            c.peakDegreesPerSecond =
                std::max(c.peakDegreesPerSecond, angleBetween(fromXYZW(t.value(k - 1)), q) * 180.0 / M_PI / dt);
    }
}

// Whether the channel's sampler reads an accessor whose view has a byteStride, which the spec forbids
// for animation data but which readers accept (so it is a warning, not an error).
bool readsStridedView(const Document& doc, std::size_t ai, const Track& t) {
    const Json& j = doc.json;
    const SamplerAccessors sa = samplerAccessors(doc, int(ai), t.sourceSampler);
    for (int acc : {sa.input, sa.output}) {
        const Json& accessor = required(j, "accessors")[std::size_t(acc)];
        if (accessor.contains("bufferView") &&
            required(j, "bufferViews")[required(accessor, "bufferView").get<std::size_t>()].contains("byteStride"))
            return true;
    }
    return false;
}

// A rotation that turns further than kJumpDegrees between two keys closer than kJumpSeconds is a jump
// (two clips joined end to end, a cut): a frame grid coarser than the keys spreads it over a whole frame
// interval, where the source snaps. 45 degrees in 0.05 s is 900 degrees per second, faster than any limb
// turns in a take, and 0.05 s is shorter than one frame at 20 fps and longer than one at 24 (two keys
// 1/24 s apart count). STEP channels hold their keys and are not spread.
constexpr double kJumpDegrees = 45.0, kJumpSeconds = 0.05;

struct Jump {
    std::size_t channel = 0;
    std::string node;
    double time = 0, seconds = 0, degrees = 0;  // at the later key, the keys' interval, the turn
};

// The first jump of a channel's keys (its channel and node left for the channel to fill in) and how many
// they have.
std::size_t findJumps(const Track& t, std::optional<Jump>& first) {
    if (!t.rotation || t.components != 4 || t.interpolation == Interpolation::Step) return 0;
    std::size_t n = 0;
    for (std::size_t k = 1; k < t.keyCount(); ++k) {
        const double dt = double(t.times[k]) - double(t.times[k - 1]);
        if (!(dt < kJumpSeconds)) continue;
        const double degrees = angleBetween(fromXYZW(t.value(k - 1)), fromXYZW(t.value(k))) * 180.0 / M_PI;
        if (!(degrees > kJumpDegrees)) continue;
        if (!n++) first = Jump{0, "", double(t.times[k]), dt, degrees};
    }
    return n;
}

// What a channel's decoded keys say: the same for every channel that plays the same keys, so that it is
// worked out once for a sampler many channels share. Only the channel's own node differs between them.
struct KeysFacts {
    ChannelFacts facts;  // but its channel, node and node name
    float first = 0, last = 0;
    bool cubicRotation = false, unknownTarget = false;
    std::string pointer;
    std::size_t jumps = 0;
    std::optional<Jump> firstJump;
};

KeysFacts keysFacts(const Document& doc, std::size_t ai, const Track& t, const Repairs& repairs,
                    const InspectOptions& options) {
    KeysFacts k;
    ChannelFacts& c = k.facts;
    c.path = describePath(t);
    c.interpolation = t.interpolation;
    c.keys = t.keyCount();
    c.start = t.startTime(), c.end = t.endTime();
    c.rate = estimateRate(t.times);
    c.nonUnit = repairs.normalizedRotations;
    c.flips = countHemisphereFlips(t);
    c.constant = true;
    for (std::size_t key = 1; key < t.keyCount() && c.constant; ++key)
        c.constant = std::equal(t.value(key), t.value(key) + t.components, t.value(0));
    if (t.rotation && t.components == 4) measureRotationKeys(t, options, c);
    c.strided = readsStridedView(doc, ai, t);
    if (!t.times.empty()) k.first = t.times.front(), k.last = t.times.back();
    k.cubicRotation = t.rotation && t.components == 4 && t.interpolation == Interpolation::CubicSpline;
    k.unknownTarget = t.path == TargetPath::Pointer && !matchPointer(t.pointer);
    k.pointer = t.pointer;
    k.jumps = findJumps(t, k.firstJump);
    return k;
}

// The facts of channel `ci` animating `node` that plays keys `k`.
ChannelFacts channelFacts(const KeysFacts& k, std::size_t ci, int node, const Rig& rig) {
    ChannelFacts c = k.facts;
    c.channel = int(ci);
    c.node = node;
    if (node >= 0 && std::size_t(node) < rig.nodes.size()) c.nodeName = rig.nodes[std::size_t(node)].name;
    return c;
}

// What an animation's channels add up to: its own row's figures, and what its warnings count and list.
struct Tally {
    std::set<Interpolation> interpolations;
    std::vector<float> allTimes, channelEnds;
    std::vector<std::string> unknownTargets;
    std::set<int> nodes;
    std::size_t nonUnit = 0, flips = 0, flipChannels = 0, strided = 0, cubicRotations = 0, gimbal = 0;
    std::set<std::pair<double, double>> ranges;
    std::string gimbalNodes;
    std::vector<Jump> jumps;  // the first of each channel that has one
    std::size_t jumpCount = 0;

    // Each key time once is enough: they are sorted and made unique for the clip's rate.
    void addTimes(const Track& t) { allTimes.insert(allTimes.end(), t.times.begin(), t.times.end()); }

    void add(const KeysFacts& k, const ChannelFacts& c, std::size_t ci) {
        if (k.cubicRotation) ++cubicRotations;
        if (k.unknownTarget) unknownTargets.push_back(k.pointer.empty() ? "channel " + std::to_string(ci) : k.pointer);
        interpolations.insert(c.interpolation);
        if (c.keys) channelEnds.push_back(k.first), channelEnds.push_back(k.last);
        ranges.insert({c.start, c.end});
        nonUnit += c.nonUnit, flips += std::size_t(c.flips), flipChannels += c.flips > 0, strided += c.strided,
            gimbal += c.gimbal;
        jumpCount += k.jumps;
        if (k.firstJump) {
            Jump jump = *k.firstJump;
            jump.channel = ci, jump.node = c.nodeName.empty() ? "node " + std::to_string(c.node) : c.nodeName;
            jumps.push_back(std::move(jump));
        }
        // the list is for a one-line warning: a few nodes say where to look
        if (c.gimbal && gimbalNodes.size() < 80)
            gimbalNodes +=
                (gimbalNodes.empty() ? "" : ", ") + (c.nodeName.empty() ? std::to_string(c.node) : c.nodeName);
    }
};

// Where an inspection's findings go: each warning is also a problem of severity "warning".
struct Findings {
    DocumentFacts& facts;
    void warn(const char* code, const std::string& pointer, const std::string& message, const std::string& fix = "") {
        facts.warnings.push_back(message);
        facts.problems.push_back({"warning", code, pointer, message, fix});
    }
    void error(const char* code, const std::string& pointer, const std::string& message, const std::string& fix) {
        facts.problems.push_back({"error", code, pointer, message, fix});
    }
};

// The warnings an animation's tally calls for, each one line naming the animation.
void warnAbout(const AnimationFacts& a, const Tally& t, const InspectOptions& options, Findings& found) {
    const std::string who = label(a.index, a.name, "animation");
    const std::string at = "/animations/" + std::to_string(a.index);
    if (t.nonUnit)
        found.warn("ACCESSOR_ANIMATION_SAMPLER_OUTPUT_NON_NORMALIZED_QUATERNION", at,
                   who + ": " + std::to_string(t.nonUnit) + " rotation keys are not of unit length as stored");
    if (t.flips)
        found.warn("ROTATION_HEMISPHERE_FLIPS", at,
                   who + ": " + std::to_string(t.flips) + " consecutive rotation keys in opposite hemispheres (in " +
                       std::to_string(t.flipChannels) + " channels)");
    if (t.ranges.size() > 1) {
        std::string list;
        for (auto [s, e] : t.ranges) {
            if (list.size() > 100) {
                list += ", ...";
                break;
            }
            list += (list.empty() ? "" : ", ") + formatNumber(s) + " to " + formatNumber(e) + " s";
        }
        found.warn("CHANNEL_RANGES_DIFFER", at, who + ": its channels cover different ranges (" + list + ")");
    }
    if (a.channels && a.start != 0.0)
        found.warn("ANIMATION_START_NOT_ZERO", at, who + " starts at " + formatNumber(a.start) + " s, not 0");
    if (t.strided)
        found.warn("ANIMATION_SAMPLER_ACCESSOR_WITH_BYTESTRIDE", at,
                   who + ": " + std::to_string(t.strided) +
                       " channels read accessors with a byteStride (the spec forbids it for animation data)");
    if (t.cubicRotations)
        found.warn("CUBICSPLINE_ROTATIONS", at,
                   who + ": " + std::to_string(t.cubicRotations) +
                       " CUBICSPLINE rotation channels (their signs cannot be aligned; --fps makes them LINEAR)",
                   "timing.rate");
    if (!t.unknownTargets.empty()) {
        std::string list;
        for (std::size_t i = 0; i < t.unknownTargets.size() && i < 5; ++i)
            list += (i ? ", " : "") + t.unknownTargets[i];
        if (t.unknownTargets.size() > 5) list += ", ...";
        found.warn("UNKNOWN_ANIMATION_TARGETS", at,
                   who + ": " + std::to_string(t.unknownTargets.size()) +
                       " channels animate properties that are not animatable glTF properties gltf-retime knows (" +
                       list + "); convert keeps them as stored, resample retimes their values one by one");
    }
    if (!t.jumps.empty()) {
        std::string list;
        for (std::size_t i = 0; i < t.jumps.size() && i < 3; ++i) {
            const Jump& j = t.jumps[i];
            list += std::string(i ? "; " : "") + j.node + " turns " + formatNumber(j.degrees, 3) + " degrees in " +
                    formatNumber(j.seconds, 3) + " s at " + formatNumber(j.time) + " s";
        }
        if (t.jumps.size() > 3) list += "; ...";
        found.warn("ROTATION_JUMP", at + "/channels/" + std::to_string(t.jumps[0].channel),
                   who + ": " + std::to_string(t.jumpCount) + " rotation jumps of more than " +
                       formatNumber(kJumpDegrees) + " degrees between keys less than " + formatNumber(kJumpSeconds) +
                       " s apart (" + list + "); resampling spreads each over a frame interval");
    }
    if (t.gimbal)
        found.warn("ROTATION_GIMBAL_LOCK", at,
                   who + ": " + std::to_string(t.gimbal) + " rotation keys within " +
                       formatNumber(options.gimbalThresholdDegrees) + " degrees of gimbal lock in " +
                       toString(options.euler) + " (" + t.gimbalNodes + ")");
}

// What breaks glTF's rule for an animation's key times (finite, never negative), once for the clip.
void clipTimeProblems(const AnimationFacts& a, const ClipTimes& times, Findings& found) {
    const std::string who = label(a.index, a.name, "animation"), at = "/animations/" + std::to_string(a.index);
    if (times.start < 0)
        found.error("ACCESSOR_ANIMATION_INPUT_NEGATIVE", at,
                    who + " starts at " + formatNumber(times.start) +
                        " s; glTF key times are never negative (`repair` moves the clip to start at 0)",
                    "repair");
    if (times.nonFiniteChannels.empty()) return;
    std::string list;
    for (std::size_t i = 0; i < times.nonFiniteChannels.size() && i < 10; ++i)
        list += (i ? ", " : "") + std::to_string(times.nonFiniteChannels[i]);
    if (times.nonFiniteChannels.size() > 10) list += ", ...";
    const std::string what = who + ": " + std::to_string(times.nonFiniteChannels.size()) + " of its " +
                             std::to_string(times.channels) + " channels have key times that are not finite (" +
                             std::to_string(times.nonFiniteKeys) + " keys; channels " + list + ")";
    const std::string rebuild = "`repairTimes` FPS rebuilds their times as k / FPS for a rate you know";
    if (times.nothingLeft())
        found.error("ACCESSOR_INVALID_FLOAT", at,
                    what + "; " + rebuild + ", or select the other clips with `animations`", "repairTimes");
    else found.error("ACCESSOR_INVALID_FLOAT", at, what + "; `repair` drops those channels, " + rebuild, "repair");
}

// A channel as stored, key times before 0 kept; one that breaks another rule is a problem, and its facts
// are what `repair` makes of it (none when that cannot). `asStored` says whether it decoded as stored.
std::optional<Track> inspectedChannel(const Document& doc, std::size_t ai, std::size_t ci, Repairs& repairs,
                                      Findings& found, bool& asStored) {
    DecodeOptions stored;
    stored.keepNegativeTimes = true;
    asStored = true;
    try {
        return decodeChannel(doc, ai, ci, stored, &repairs);
    } catch (const InputError& e) {
        asStored = false;
        DecodeOptions repaired = stored;
        repaired.repair = true, repaired.timeShift = 0.0;
        std::optional<Track> t;
        try {
            t = decodeChannel(doc, ai, ci, repaired, &repairs);
        } catch (const InputError&) {}
        if (t && t->dropped) t.reset();
        found.error("ANIMATION_CHANNEL_INVALID",
                    "/animations/" + std::to_string(ai) + "/channels/" + std::to_string(ci), e.what(),
                    t ? "repair" : "");
        return t;
    }
}

// The keys a channel plays, as the JSON names them: its sampler's input and output accessors and
// interpolation, and its target's path. Two channels that name the same decode to the same keys, so
// those of a sampler many channels share are decoded once. Nothing for a channel whose decoding depends on
// more (a pointer, which can name the node it rotates) or that is not plainly well-formed: it is decoded
// on its own, and decoding names what is wrong with it.
using KeysName = std::tuple<std::uint64_t, std::uint64_t, std::string, std::string>;

std::optional<KeysName> keysNamed(const Json& animation, const Json& channel, std::size_t nodeCount) {
    const Json* samplers = member(animation, "samplers");
    const Json* sampler = member(channel, "sampler");
    const Json* target = member(channel, "target");
    if (!samplers || !samplers->is_array() || !sampler || !sampler->is_number_unsigned() || !target ||
        sampler->get<std::uint64_t>() >= samplers->size())
        return std::nullopt;
    const Json* path = member(*target, "path");
    const Json* node = member(*target, "node");
    if (!path || !path->is_string() || !node || !node->is_number_unsigned() || node->get<std::uint64_t>() >= nodeCount)
        return std::nullopt;
    const std::string p = path->get<std::string>();
    if (p != "translation" && p != "rotation" && p != "scale" && p != "weights") return std::nullopt;
    const Json& s = (*samplers)[sampler->get<std::size_t>()];
    const Json* input = member(s, "input");
    const Json* output = member(s, "output");
    const Json* interpolation = member(s, "interpolation");
    if (!input || !input->is_number_unsigned() || !output || !output->is_number_unsigned() ||
        (interpolation && !interpolation->is_string()))
        return std::nullopt;
    return KeysName{input->get<std::uint64_t>(), output->get<std::uint64_t>(),
                    interpolation ? interpolation->get<std::string>() : "LINEAR", p};
}

// One animation's facts and warnings; `nodes` gets the nodes it animates, for the skins' rows.
AnimationFacts animationFacts(const Document& doc, std::size_t ai, const Rig& rig, const InspectOptions& options,
                              Findings& found, std::set<int>& nodes) {
    AnimationFacts a;
    a.index = int(ai);
    a.name = animationName(doc, ai);
    a.channels = channelCount(doc, ai);
    a.samplers = required(required(doc.json, "animations")[ai], "samplers").size();
    ClipTimes times;
    try {
        times = clipTimes(doc, ai);
    } catch (const InputError&) {
        // (an unreadable time accessor is the problem of its channel, found below)
    }
    clipTimeProblems(a, times, found);
    const Json& animation = required(doc.json, "animations")[ai];
    const Json& channels = required(animation, "channels");
    const std::size_t nodeCount = arraySize(doc.json, "nodes");
    // what the keys of channels decoded as stored say, by what names them (each channel's own node aside)
    std::map<KeysName, KeysFacts> played;
    std::set<std::uint64_t> talliedInputs;  // input accessors whose times the tally has
    Tally tally;
    bool first = true;
    for (std::size_t ci = 0; ci < a.channels; ++ci) {
        if (times.isNonFinite(ci)) continue;  // the clip's problem says so
        const std::optional<KeysName> name = keysNamed(animation, channels[ci], nodeCount);
        const KeysFacts* keys = nullptr;
        int node = -1;
        if (name)
            if (auto it = played.find(*name); it != played.end())
                keys = &it->second, node = int(required(required(channels[ci], "target"), "node").get<std::uint64_t>());
        std::optional<KeysFacts> decodedKeys;
        if (!keys) {
            Repairs repairs;
            bool asStored = false;
            const std::optional<Track> decoded = inspectedChannel(doc, ai, ci, repairs, found, asStored);
            if (!decoded) continue;
            // an input's times are the same decoded as stored whatever output they pair with
            const bool tallied = name && asStored && !talliedInputs.insert(std::get<0>(*name)).second;
            if (!tallied) tally.addTimes(*decoded);
            node = decoded->node;
            decodedKeys = keysFacts(doc, ai, *decoded, repairs, options);
            keys = &*decodedKeys;
            if (name && asStored) keys = &played.emplace(*name, std::move(*decodedKeys)).first->second;
        }
        ChannelFacts c = channelFacts(*keys, ci, node, rig);
        if (node >= 0 && std::size_t(node) < rig.nodes.size()) nodes.insert(node);
        tally.add(*keys, c, ci);
        a.keys += c.keys;
        a.start = first ? c.start : std::min(a.start, c.start);
        a.end = first ? c.end : std::max(a.end, c.end);
        first = false;
        a.channelFacts.push_back(std::move(c));
    }
    for (Interpolation i : {Interpolation::Step, Interpolation::Linear, Interpolation::CubicSpline})
        if (tally.interpolations.count(i)) a.interpolations.push_back(i);
    std::sort(tally.allTimes.begin(), tally.allTimes.end());
    tally.allTimes.erase(std::unique(tally.allTimes.begin(), tally.allTimes.end()), tally.allTimes.end());
    a.rate = estimateRate(tally.allTimes, tally.channelEnds);
    warnAbout(a, tally, options, found);
    return a;
}

// A skin's row: its joints, its root (the skeleton, else the one joint whose parent is not a joint), and
// the animations that move it.
SkinFacts skinFacts(const Json& js, std::size_t index, const Rig& rig,
                    const std::vector<std::set<int>>& animatedNodes) {
    SkinFacts f;
    f.index = int(index);
    f.name = js.value("name", std::string());
    std::set<int> joints;
    for (const Json& n : required(js, "joints")) joints.insert(n.get<int>());
    f.joints = joints.size();
    if (js.contains("skeleton")) f.root = required(js, "skeleton").get<int>();
    else
        for (int n : joints)
            if (rig.nodes[std::size_t(n)].parent < 0 || !joints.count(rig.nodes[std::size_t(n)].parent)) {
                f.root = f.root < 0 ? n : (f.root == n ? n : -2);
            }
    if (f.root == -2) f.root = -1;  // several: no single root
    for (std::size_t ai = 0; ai < animatedNodes.size(); ++ai)
        for (int n : animatedNodes[ai])
            if (joints.count(n)) {
                f.animations.push_back(int(ai));
                break;
            }
    return f;
}

}  // namespace

DocumentFacts inspectDocument(const Document& doc, const InspectOptions& options,
                              const std::vector<Problem>& loadProblems) {
    DocumentFacts facts;
    facts.problems = loadProblems;
    Findings found{facts};
    const Rig rig = rigOf(doc, true);  // a broken hierarchy is one of loadProblems
    std::vector<std::set<int>> animatedNodes(animationCount(doc));
    for (std::size_t ai = 0; ai < animationCount(doc); ++ai)
        facts.animations.push_back(animationFacts(doc, ai, rig, options, found, animatedNodes[ai]));
    if (doc.json.contains("skins"))
        for (std::size_t s = 0; s < required(doc.json, "skins").size(); ++s)
            facts.skins.push_back(skinFacts(required(doc.json, "skins")[s], s, rig, animatedNodes));
    // what `repair` mends outside the animations (transform/repair_document.hpp)
    for (const DocumentProblem& p : documentProblems(doc))
        found.warn(p.code.c_str(), p.pointer, p.message, p.repairable ? "repair" : "");
    return facts;
}

}  // namespace retime

namespace retime {

namespace {

Json rateJson(const RateEstimate& r) {
    return {{"fps", r.rate ? Json(r.rate->toString()) : Json(nullptr)},
            {"medianStep", r.medianStep},
            {"endsOffGrid", r.endsOffGrid}};
}

}  // namespace

Json toJson(const DocumentFacts& f, bool channels) {
    Json anims = Json::array();
    for (const AnimationFacts& a : f.animations) {
        Json interp = Json::array();
        for (Interpolation i : a.interpolations) interp.push_back(toString(i));
        Json ja = {{"index", a.index},
                   {"name", a.name},
                   {"channels", a.channels},
                   {"samplers", a.samplers},
                   {"keys", a.keys},
                   {"start", a.start},
                   {"end", a.end},
                   {"duration", a.end - a.start},
                   {"interpolations", interp},
                   {"rate", rateJson(a.rate)}};
        if (channels) {
            Json rows = Json::array();
            for (const ChannelFacts& c : a.channelFacts)
                rows.push_back({{"channel", c.channel},
                                {"node", c.node >= 0 ? Json(c.node) : Json(nullptr)},
                                {"nodeName", c.nodeName},
                                {"path", c.path},
                                {"interpolation", toString(c.interpolation)},
                                {"keys", c.keys},
                                {"start", c.start},
                                {"end", c.end},
                                {"rate", rateJson(c.rate)},
                                {"hemisphereFlips", c.flips},
                                {"constant", c.constant},
                                {"peakDegreesPerSecond", c.peakDegreesPerSecond},
                                {"nonUnitKeys", c.nonUnit},
                                {"gimbalKeys", c.gimbal},
                                {"byteStride", c.strided}});
            ja["channelList"] = std::move(rows);
        }
        anims.push_back(std::move(ja));
    }
    Json skins = Json::array();
    for (const SkinFacts& s : f.skins)
        skins.push_back({{"index", s.index},
                         {"name", s.name},
                         {"joints", s.joints},
                         {"root", s.root >= 0 ? Json(s.root) : Json(nullptr)},
                         {"animations", s.animations}});
    Json problems = Json::array();
    for (const Problem& p : f.problems)
        problems.push_back({{"severity", p.severity},
                            {"code", p.code},
                            {"pointer", p.pointer},
                            {"message", p.message},
                            {"fix", p.fix.empty() ? Json(nullptr) : Json(p.fix)}});
    return {{"animations", anims}, {"skins", skins}, {"warnings", f.warnings}, {"problems", problems}};
}

}  // namespace retime
