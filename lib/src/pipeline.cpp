#include "retime/pipeline.hpp"

#include <algorithm>
#include <charconv>
#include <set>
#include <stdexcept>

#include "retime/encode.hpp"
#include "retime/error.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/hemisphere.hpp"

namespace retime {

namespace fs = std::filesystem;

const char* ChannelReport::unit() const {
    if (path == TargetPath::Rotation || (path == TargetPath::Pointer && pointer.ends_with("/rotation"))) return "degrees";
    if (path == TargetPath::Scale) return "ratio";
    if (path == TargetPath::Weights) return "absolute";
    return "units";
}

bool samePath(const fs::path& a, const fs::path& b) {
    std::error_code ec;
    if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
    return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

namespace {

std::set<std::size_t> selectAnimations(const std::vector<Clip>& clips, const std::vector<std::string>& wanted,
                                       const std::string& file) {
    std::set<std::size_t> chosen;
    if (wanted.empty()) {
        for (std::size_t i = 0; i < clips.size(); ++i) chosen.insert(i);
        return chosen;
    }
    for (const std::string& w : wanted) {
        auto byName = std::find_if(clips.begin(), clips.end(), [&](const Clip& c) { return c.name == w; });
        if (byName != clips.end()) {
            chosen.insert(std::size_t(byName - clips.begin()));
            continue;
        }
        std::size_t index = 0;
        auto [p, ec] = std::from_chars(w.data(), w.data() + w.size(), index);
        if (ec == std::errc() && p == w.data() + w.size() && index < clips.size()) {
            chosen.insert(index);
            continue;
        }
        throw Error(ExitCode::Usage, file,
                    "no animation named or numbered '" + w + "' (the file has " + std::to_string(clips.size()) + ")");
    }
    return chosen;
}

std::string nodeName(const Document& doc, int node) {
    if (node < 0 || !doc.json.contains("nodes") || std::size_t(node) >= doc.json["nodes"].size()) return "";
    return doc.json["nodes"][std::size_t(node)].value("name", std::string());
}

}  // namespace

FileReport processFile(const fs::path& input, const fs::path& output, const JobOptions& o) {
    FileReport report;
    report.input = input.string();
    report.output = output.string();
    if (!o.inPlace && samePath(input, output))
        throw Error(ExitCode::Usage, output.string(), "output is the input file; pass --in-place to overwrite it");
    if (!formatOf(output)) throw Error(ExitCode::Usage, output.string(), "output must end in .gltf or .glb");

    Asset asset = readAsset(input);
    std::set<std::size_t> chosen = selectAnimations(asset.clips, o.animations, input.string());

    std::vector<Clip> outClips;
    double worst = 0.0;
    for (std::size_t ai = 0; ai < asset.clips.size(); ++ai) {
        Clip& clip = asset.clips[ai];
        AnimationReport ar;
        ar.index = int(ai);
        ar.name = clip.name;
        ar.selected = chosen.count(ai) > 0;
        if (!ar.selected) {
            report.animations.push_back(std::move(ar));
            continue;
        }
        RetimePlan plan;
        if (o.retime) {
            try {
                plan = planRetime(clip, o.timing);
            } catch (const std::invalid_argument& e) {
                throw Error(ExitCode::Usage, input.string(),
                            "animation " + std::to_string(ai) + (clip.name.empty() ? "" : " '" + clip.name + "'") + ": " + e.what());
            }
        }
        Clip out;
        out.name = clip.name;
        out.sourceIndex = clip.sourceIndex;
        for (std::size_t ci = 0; ci < clip.tracks.size(); ++ci) {
            Track& src = clip.tracks[ci];
            Track t = o.retime ? retimeTrack(src, plan) : src;
            ChannelReport cr;
            cr.channel = int(ci);
            cr.node = src.node;
            cr.nodeName = nodeName(asset.document, src.node);
            cr.path = src.path;
            cr.pointer = src.pointer;
            cr.interpolationIn = src.interpolation;
            cr.interpolationOut = t.interpolation;
            cr.keysIn = src.keyCount();
            cr.keysOut = t.keyCount();
            cr.startIn = src.startTime(), cr.endIn = src.endTime();
            cr.startOut = t.startTime(), cr.endOut = t.endTime();
            cr.flipsFixed = alignHemispheres(t);
            if (o.measure) {
                cr.deviation = measureDeviation(src, t, plan.map);
                if (src.rotation) {
                    worst = std::max(worst, cr.deviation->max);
                    cr.exceedsMaxError = o.maxErrorDegrees && cr.deviation->max > *o.maxErrorDegrees;
                    report.maxErrorExceeded |= cr.exceedsMaxError;
                }
            }
            src.values = {};  // keep peak memory near one copy of the animation data
            src.times = {};
            ar.channels.push_back(std::move(cr));
            out.tracks.push_back(std::move(t));
        }
        report.animations.push_back(std::move(ar));
        outClips.push_back(std::move(out));
    }
    if (report.maxErrorExceeded) {
        throw GateError("rotation deviation " + std::to_string(worst) + " degrees exceeds --max-error " +
                            std::to_string(*o.maxErrorDegrees),
                        std::move(report));
    }
    asset.clips.clear();
    encodeAnimations(asset.document, outClips);
    outClips.clear();
    writeDocument(asset.document, output);
    report.written = true;
    return report;
}

}  // namespace retime
