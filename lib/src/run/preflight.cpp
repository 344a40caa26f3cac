#include "run/preflight.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "retime/impl/decode.hpp"
#include "retime/error.hpp"
#include "retime/format.hpp"
#include "retime/gltf_read.hpp"
#include "read/component_type.hpp"
#include "read/json_check.hpp"
#include "core/lookup.hpp"
#include "run/budget.hpp"

namespace retime {

namespace fs = std::filesystem;

std::set<std::size_t> selectAnimations(const std::vector<std::string>& names, const std::vector<std::string>& wanted,
                                       const std::string& file) {
    std::set<std::size_t> chosen;
    if (wanted.empty()) {
        for (std::size_t i = 0; i < names.size(); ++i) chosen.insert(i);
        return chosen;
    }
    for (const std::string& w : wanted) chosen.insert(lookupEntry("animation", w, names, file));
    return chosen;
}

std::vector<ClipTimes> checkClipTimes(const Document& doc, const std::set<std::size_t>& chosen, const JobOptions& o,
                                      const fs::path& input) {
    std::vector<ClipTimes> times(animationCount(doc));
    std::vector<std::string> names;
    for (std::size_t ai = 0; ai < animationCount(doc); ++ai) names.push_back(animationName(doc, ai));
    // what `animations` takes back: a name another clip shares would select neither
    const std::vector<std::string> labels = entryLabels(names);
    std::string broken, fine;
    std::size_t brokenCount = 0;
    for (std::size_t ai : chosen) {
        times[ai] = clipTimes(doc, ai, o.repairTimes);
        const ClipTimes& c = times[ai];
        if (o.repair && c.nothingLeft())
            throw Error(ExitCode::BadInput, input.string(),
                        "animation " + describeEntry(ai, names[ai]) +
                            ": the key times of every channel are not finite, so `repair` leaves nothing of it; " +
                            "`repairTimes` FPS rebuilds them as k / FPS, or " +
                            (o.retime ? "select the other clips with `animations`"
                                      : "resample can leave it out (select the other clips with `animations`)"));
        if (!c.broken()) {
            fine += (fine.empty() ? " " : ", ") + (labels[ai].empty() ? describeEntry(ai, names[ai]) : labels[ai]);
            continue;
        }
        std::string what;
        if (c.start < 0) what = " starts at " + formatNumber(c.start) + " s";
        if (!c.nonFiniteChannels.empty())
            what += std::string(what.empty() ? ": " : ", and ") + std::to_string(c.nonFiniteChannels.size()) +
                    " of its " + std::to_string(c.channels) + " channels have key times that are not finite (" +
                    std::to_string(c.nonFiniteKeys) + " keys)";
        broken += (broken.empty() ? "" : "; ") + std::string("animation ") + describeEntry(ai, names[ai]) + what;
        ++brokenCount;
    }
    if (brokenCount && !o.repair)
        throw Error(ExitCode::BadInput, input.string(),
                    broken +
                        "; glTF key times are finite and never negative. `repair` moves a clip that starts before 0 to "
                        "start at 0 and drops "
                        "channels whose times are not finite (`repairTimes` FPS rebuilds their times as k / FPS)" +
                        // (convert, which plays every clip as stored, selects none)
                        (fine.empty() || !o.retime ? std::string()
                                                   : ", or select only the other clips with `animations`:" + fine));
    return times;
}

RetimePlan planFor(const Document& doc, std::size_t ai, const RetimeOptions& timing, const fs::path& input, bool repair,
                   const std::optional<FrameRate>& repairTimes) {
    const auto [start, end] = clipTimes(doc, ai, repairTimes).range(repair);
    try {
        return planRetime(start, end, timing);
    } catch (const Error& e) {
        throw Error(ExitCode::Usage, input.string(),
                    "animation " + describeEntry(ai, animationName(doc, ai)) + ": " + e.what());
    }
}

// The output's size, estimated from the plan before any work: a request that would write absurdly many
// keys (huge times, rates or durations) is refused with the estimate instead of running until killed.
void checkOutputSize(const Document& doc, const std::set<std::size_t>& chosen, const JobOptions& o,
                     const fs::path& input) {
    if (o.retime && (o.timing.trimStart || o.timing.trimEnd)) {
        // A trim that leaves nothing of some clips: name them all, and the way out.
        std::string missed, kept;
        std::vector<std::string> names;
        for (std::size_t ai = 0; ai < animationCount(doc); ++ai) names.push_back(animationName(doc, ai));
        // what `animations` takes back: a name another clip shares would select neither
        const std::vector<std::string> labels = entryLabels(names);
        for (std::size_t ai : chosen) {
            const auto [start, end] = clipTimes(doc, ai, o.repairTimes).range(o.repair);
            const double a = o.timing.trimStart.value_or(start), b = o.timing.trimEnd.value_or(end);
            if (a < end && b > start && a < b)
                kept += (kept.empty() ? " " : ", ") + (labels[ai].empty() ? describeEntry(ai, names[ai]) : labels[ai]);
            else
                missed += (missed.empty() ? "" : ", ") + describeEntry(ai, names[ai]) + " (" + formatNumber(start) +
                          " to " + formatNumber(end) + " s)";
        }
        if (!missed.empty())
            throw Error(ExitCode::Usage, input.string(),
                        "`timing.trim` " + (o.timing.trimStart ? formatNumber(*o.timing.trimStart) : std::string()) +
                            ":" + (o.timing.trimEnd ? formatNumber(*o.timing.trimEnd) : std::string()) +
                            " leaves nothing of animation " + missed +
                            (kept.empty() ? "" : "; to retime only the others, select them in `animations`:" + kept));
    }
    double total = 0.0;
    for (std::size_t ai : chosen) {
        RetimePlan plan = o.retime ? planFor(doc, ai, o.timing, input, o.repair, o.repairTimes) : RetimePlan{};
        const ClipTimes times = clipTimes(doc, ai, o.repairTimes);
        DecodeOptions decode{o.repair, times.shift()};
        decode.rebuildTimes = o.repairTimes;
        for (std::size_t ci = 0; ci < channelCount(doc, ai); ++ci) {
            if (o.repair && times.isNonFinite(ci)) continue;  // dropped
            auto [s, e] = channelTimeRange(doc, ai, ci, decode);
            if (!o.retime) plan.sourceStart = s, plan.sourceEnd = e;
            double keys = estimateOutputKeys(s, e, channelKeyCount(doc, ai, ci), plan);
            if (!std::isfinite(keys)) {
                throw Error(ExitCode::Usage, input.string(),
                            "animation " + describeEntry(ai, animationName(doc, ai)) +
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
    checkBudget(doc, chosen, o, input);
}

void checkOutputPaths(const Document& doc, const fs::path& output, const JobOptions& o) {
    if (o.inPlace || output == "-") return;
    // The input itself was checked before it was read; a .gltf's .bin or copied images must not land on
    // a file the input reads either.
    const std::vector<fs::path> inputs = referencedFiles(doc);
    for (const fs::path& out : outputFiles(doc, output))
        for (const fs::path& in : inputs)
            if (samePath(in, out))
                throw Error(ExitCode::Usage, out.string(),
                            "writing it would overwrite a file of the input; `inPlace` allows that");
}

// Bytes of the accessors the selected animations' samplers read now (before they are replaced).
std::size_t animationBytes(const Document& doc, const std::set<std::size_t>& chosen) {
    std::set<std::size_t> accessors;
    for (std::size_t ai : chosen) {
        const Json& anim = required(doc.json, "animations")[ai];
        for (const Json& s : required(anim, "samplers"))
            accessors.insert(required(s, "input").get<std::size_t>()),
                accessors.insert(required(s, "output").get<std::size_t>());
    }
    std::size_t bytes = 0;
    for (std::size_t a : accessors) {
        const Json& acc = required(doc.json, "accessors")[a];
        const int ct = required(acc, "componentType").get<int>();
        const std::size_t size = std::size_t(componentSize(ct));
        const std::string type = required(acc, "type").get<std::string>();
        const std::size_t comps = type == "SCALAR" ? 1
                                  : type == "VEC2" ? 2
                                  : type == "VEC3" ? 3
                                  : type == "VEC4" ? 4
                                                   : 16;
        bytes += required(acc, "count").get<std::size_t>() * size * comps;
    }
    return bytes;
}

}  // namespace retime
