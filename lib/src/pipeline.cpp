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
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/hemisphere.hpp"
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
        throw Error(ExitCode::Usage, file,
                    "no animation named or numbered '" + w + "' (the file has " + std::to_string(names.size()) + ")");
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
    report.input = input.string();
    report.output = output.string();
    if (!o.inPlace && samePath(input, output))
        throw Error(ExitCode::Usage, output.string(), "output is the input file; pass --in-place to overwrite it");
    if (!formatOf(output)) throw Error(ExitCode::Usage, output.string(), "output must end in .gltf or .glb");

    Document doc = readDocument(input);
    if (!o.inPlace) {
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
    std::vector<std::string> names;
    for (std::size_t ai = 0; ai < animationCount(doc); ++ai) names.push_back(animationName(doc, ai));
    std::set<std::size_t> chosen = selectAnimations(names, o.animations, input.string());

    StageTimer timer;
    std::vector<Clip> outClips;
    double worst = 0.0;
    const DecodeOptions decodeOptions{o.repair};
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
            RetimePlan plan = o.retime ? planFor(doc, ai, o.timing, input) : RetimePlan{};
            Clip out;
            out.name = names[ai];
            out.sourceIndex = int(ai);
            // One source track in memory at a time: decode, retime, align, measure, drop.
            for (std::size_t ci = 0; ci < channelCount(doc, ai); ++ci) {
                Repairs repairs;
                Track src = decodeChannel(doc, ai, ci, decodeOptions, &repairs);
                Track t = o.retime ? retimeTrack(src, plan) : src;
                ChannelReport cr = describe(doc, src, t, int(ci));
                cr.repairs = repairs;
                cr.flipsFixed = alignHemispheres(t);
                if (o.measure) {
                    cr.deviation = measureDeviation(src, t, plan.map);
                    if (src.rotation) {
                        worst = std::max(worst, cr.deviation->max);
                        cr.exceedsMaxError = o.maxErrorDegrees && cr.deviation->max > *o.maxErrorDegrees;
                        report.maxErrorExceeded |= cr.exceedsMaxError;
                    }
                }
                ar.channels.push_back(std::move(cr));
                out.tracks.push_back(std::move(t));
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
    if (report.maxErrorExceeded) {
        throw GateError("rotation deviation " + std::to_string(worst) + " degrees exceeds --max-error " +
                            std::to_string(*o.maxErrorDegrees),
                        std::move(report));
    }
    timer.lap("retime");
    encodeAnimations(doc, outClips);
    timer.lap("encode");
    outClips.clear();
    writeDocument(doc, output, write);
    timer.lap("write");
    report.written = true;
    return report;
}

}  // namespace retime
