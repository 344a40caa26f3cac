#include "retime/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace retime {

static Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

namespace {

// Key counts, flips and the worst deviation per unit, over an animation or a whole file.
struct Totals {
    std::size_t channels = 0, keysIn = 0, keysOut = 0;
    int flips = 0;
    std::map<std::string, double> worst;

    void add(const ChannelReport& c) {
        ++channels, keysIn += c.keysIn, keysOut += c.keysOut, flips += c.flipsFixed;
        if (c.deviation) worst[c.unit()] = std::max(worst[c.unit()], c.deviation->max);
    }
    void add(const Totals& t) {
        channels += t.channels, keysIn += t.keysIn, keysOut += t.keysOut, flips += t.flips;
        for (auto& [unit, v] : t.worst) worst[unit] = std::max(worst[unit], v);
    }
    Json json() const {
        Json j = {{"channels", channels}, {"keysIn", keysIn}, {"keysOut", keysOut}, {"hemisphereFlipsFixed", flips}};
        if (!worst.empty()) {
            Json dev = Json::object();
            for (auto& [unit, v] : worst) dev[unit] = v;
            j["maxDeviation"] = std::move(dev);
        }
        return j;
    }
};

Json channelJson(const ChannelReport& c) {
    Json jc = Json::object();
    jc["channel"] = c.channel;
    jc["node"] = c.node >= 0 ? Json(c.node) : Json(nullptr);
    jc["nodeName"] = c.nodeName;
    jc["path"] = toString(c.path);
    if (!c.pointer.empty()) jc["pointer"] = c.pointer;
    jc["interpolation"] = {{"in", toString(c.interpolationIn)}, {"out", toString(c.interpolationOut)}};
    jc["keys"] = {{"in", c.keysIn}, {"out", c.keysOut}};
    jc["start"] = {{"in", number(c.startIn)}, {"out", number(c.startOut)}};
    jc["end"] = {{"in", number(c.endIn)}, {"out", number(c.endOut)}};
    jc["hemisphereFlipsFixed"] = c.flipsFixed;
    if (c.repairs.any())
        jc["repairs"] = {{"duplicateTimes", c.repairs.duplicateTimes}, {"invalidValues", c.repairs.invalidValues},
                         {"normalizedRotations", c.repairs.normalizedRotations}};
    if (c.deviation)
        jc["maxDeviation"] = {{"value", number(c.deviation->max)}, {"unit", c.unit()}, {"atTime", number(c.deviation->atTime)}};
    if (c.exceedsMaxError) jc["exceedsMaxError"] = true;
    return jc;
}

}  // namespace

Json fileReportJson(const FileReport& r) {
    Json f = Json::object();
    f["input"] = r.input;
    f["output"] = r.output;
    f["status"] = r.written ? "written" : r.maxErrorExceeded ? "max-error-exceeded" : "not-written";
    Json anims = Json::array();
    Totals fileTotals;
    for (const AnimationReport& a : r.animations) {
        Json ja = {{"index", a.index}, {"name", a.name}, {"selected", a.selected}};
        Json channels = Json::array();
        Totals totals;
        for (const ChannelReport& c : a.channels) {
            channels.push_back(channelJson(c));
            totals.add(c);
        }
        ja["channels"] = std::move(channels);
        ja["totals"] = totals.json();
        fileTotals.add(totals);
        anims.push_back(std::move(ja));
    }
    f["animations"] = std::move(anims);
    f["totals"] = fileTotals.json();
    return f;
}

Json runReportJson(const RunInfo& info, const std::vector<Json>& files) {
    Json j = Json::object();
    j["tool"] = "gltf-retime";
    j["version"] = info.version;
    j["command"] = info.command;
    j["options"] = info.options;
    j["files"] = files;
    return j;
}

std::string summary(const FileReport& r) {
    Totals t;
    std::size_t selected = 0;
    for (const AnimationReport& a : r.animations) {
        selected += a.selected;
        for (const ChannelReport& c : a.channels) t.add(c);
    }
    char line[512];
    std::snprintf(line, sizeof line, "%s: %zu of %zu animations, %zu channels, %zu -> %zu keys, %d hemisphere flips fixed",
                  r.input.c_str(), selected, r.animations.size(), t.channels, t.keysIn, t.keysOut, t.flips);
    std::string s = line;
    if (auto it = t.worst.find("degrees"); it != t.worst.end()) {
        std::snprintf(line, sizeof line, ", max rotation deviation %.3g deg", it->second);
        s += line;
    }
    s += r.written ? "\n  wrote " + r.output + "\n" : "\n  nothing written\n";
    return s;
}

}  // namespace retime
