#include "preflight.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "retime/decode.hpp"
#include "retime/error.hpp"
#include "retime/format.hpp"
#include "retime/gltf_read.hpp"

namespace retime {

namespace fs = std::filesystem;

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

void checkOutputPaths(const Document& doc, const fs::path& output, const JobOptions& o) {
    if (o.inPlace || output == "-") return;
    // The input itself was checked before it was read; a .gltf's .bin or copied images must not land on
    // a file the input reads either.
    const std::vector<fs::path> inputs = referencedFiles(doc);
    for (const fs::path& out : outputFiles(doc, output))
        for (const fs::path& in : inputs)
            if (samePath(in, out))
                throw Error(ExitCode::Usage, out.string(), "writing it would overwrite a file of the input; `inPlace` allows that");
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

}  // namespace retime
