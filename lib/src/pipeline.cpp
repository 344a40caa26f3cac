#include "retime/pipeline.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "retime/decode.hpp"
#include "retime/encode.hpp"
#include "retime/error.hpp"
#include "retime/format.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/hemisphere.hpp"
#include "parallel.hpp"
#include "trace.hpp"
#include "uri.hpp"

namespace retime {

namespace fs = std::filesystem;

const char* ChannelReport::unit() const {
    if (path == TargetPath::Rotation || (path == TargetPath::Pointer && pointer.ends_with("/rotation"))) return "degrees";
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
    cr.startIn = src.startTime(), cr.endIn = src.endTime();
    cr.startOut = out.startTime(), cr.endOut = out.endTime();
    return cr;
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

    Document doc = readDocument(input);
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
            std::vector<Track> sources(nch);
            out.tracks.resize(nch);
            ar.channels.resize(nch);
            parallelFor(nch, o.threads, [&](std::size_t ci) {
                Repairs repairs;
                Track src = decodeChannel(doc, ai, ci, decodeOptions, &repairs);
                Track t = o.retime ? retimeTrack(src, plan) : src;
                ChannelReport cr = describe(doc, src, t, int(ci));
                cr.repairs = repairs;
                cr.flipsFixed = alignHemispheres(t);
                if (o.measure) {
                    cr.deviation = measureDeviation(src, t, plan.map);
                    cr.exceedsMaxError = src.rotation && o.maxErrorDegrees && !(cr.deviation->max <= *o.maxErrorDegrees);
                }
                ar.channels[ci] = std::move(cr);
                out.tracks[ci] = std::move(t);
                if (o.measure) sources[ci] = std::move(src);
            });
            for (const ChannelReport& cr : ar.channels) report.maxErrorExceeded |= cr.exceedsMaxError;
            timer.lap("channels");
            if (o.measure) {
                if (!rig) {
                    rig = rigOf(doc);
                    skins = decodeSkins(doc);
                    for (const RestNode& n : rig->nodes) shells.push_back(std::max(1.0, meshRadius(doc, n.mesh)));
                }
                std::vector<const Track*> s, t;
                for (const Track& x : sources) s.push_back(&x);
                for (const Track& x : out.tracks) t.push_back(&x);
                ar.pose = measurePoseDeviation(*rig, *skins, shells, s, t, plan, o.threads);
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
    encodeAnimations(doc, outClips);
    timer.lap("encode");
    outClips.clear();
    writeDocument(doc, output, write);
    timer.lap("write");
    report.written = true;
    return report;
}

}  // namespace retime
