#include "retime/pipeline.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <stdexcept>

#include "retime/compact.hpp"
#include "retime/decode.hpp"
#include "retime/encode.hpp"
#include "retime/error.hpp"
#include "retime/format.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/hemisphere.hpp"
#include "retime/quantize.hpp"
#include "parallel.hpp"
#include "pose_player.hpp"
#include "trace.hpp"
#include "uri.hpp"

namespace retime {

namespace fs = std::filesystem;

ChannelMetric ChannelReport::metric() const { return metricOf(path, pointer, path == TargetPath::Rotation); }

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
    } catch (const Error& e) {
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
            if (a < end && b > start && a < b) kept += (kept.empty() ? " " : ", ") + (name.empty() ? std::to_string(ai) : name);
            else missed += (missed.empty() ? "" : ", ") + label + " (" + formatNumber(start) + " to " + formatNumber(end) + " s)";
        }
        if (!missed.empty())
            throw Error(ExitCode::Usage, input.string(),
                        "`timing.trim` " + (o.timing.trimStart ? formatNumber(*o.timing.trimStart) : std::string()) + ":" + (o.timing.trimEnd ? formatNumber(*o.timing.trimEnd) : std::string()) +
                            " leaves nothing of animation " + missed +
                            (kept.empty() ? "" : "; to retime only the others, select them in `animations`:" + kept));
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
                    std::string("the output would hold about ") + estimate + " keys, more than `maxKeys` " +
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
                    if (!wc || !(c.deviation->max * c.metric().degreesPerUnit <= wc->deviation->max * wc->metric().degreesPerUnit)) wa = &a, wc = &c;
                }
        out = "rotation deviation " + formatNumber(wc->deviation->max * wc->metric().degreesPerUnit) + " degrees exceeds `maxErrorDegrees` " +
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
                            " % of the skin's size) exceeds `maxVertexError` " + formatNumber(o.maxVertexRelative ? 100.0 * *o.maxVertexError : *o.maxVertexError) +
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
                            " from the origin of " + nodeLabel(d.node, d.name) + " exceeds `maxVertexError` " +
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
    const ChannelMetric m = metricOf(source);
    cr.exceedsMaxError = m.angle() && o.maxErrorDegrees && !(cr.deviation->max * m.degreesPerUnit <= *o.maxErrorDegrees);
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
        throw Error(ExitCode::Usage, output.string(), "output is the input file; `inPlace` allows overwriting it");
    if (!toStdout && !formatOf(output)) throw Error(ExitCode::Usage, output.string(), "output must end in .gltf or .glb");

    Document doc = readDocument(input, o.read);
    if (!o.inPlace && !toStdout) {
        // The input itself was checked above; a .gltf's .bin or copied images must not land on a file
        // the input reads either.
        const std::vector<fs::path> inputs = referencedFiles(doc);
        for (const fs::path& out : outputFiles(doc, output))
            for (const fs::path& in : inputs)
                if (samePath(in, out))
                    throw Error(ExitCode::Usage, out.string(), "writing it would overwrite a file of the input; `inPlace` allows that");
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
                if (o.reduce.enabled && o.reduce.vertexTolerance && !skins) skins = decodeSkins(doc);
                unreduced = std::move(out.tracks);
                const CompactScene scene{&*rig, skins ? &*skins : nullptr, o.reduce.translationGiven ? 0.0 : sceneDiagonal(doc, *rig)};
                const std::vector<ChannelCompaction> done = compactTracks(unreduced, out.tracks, o.reduce, scene, o.threads);
                for (std::size_t ci = 0; ci < nch; ++ci) ar.channels[ci].constant = done[ci].constant, ar.channels[ci].dropped = done[ci].dropped;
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
    } catch (const Error& e) {
        if (!e.path.empty()) throw;
        throw Error(e.code, input.string(), e.what());  // a stage's error, about this file
    }
    report.animationBytesIn = animationBytes(doc, chosen);
    if (report.maxErrorExceeded || report.maxVertexErrorExceeded) {
        std::string message = gateMessage(report, o);
        if (o.keepOutputOnGate) report.gateOutput = std::make_shared<const std::vector<Clip>>(std::move(outClips));
        throw GateError(std::move(message), std::move(report));
    }
    report.animationBytesOut = encodeAnimations(doc, outClips);
    timer.lap("encode");
    outClips.clear();
    report.writtenFiles = writeDocument(doc, output, write);
    timer.lap("write");
    report.written = true;
    return report;
}

}  // namespace retime
