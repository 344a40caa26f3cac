#include "retime/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace retime {

static Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json fileReportJson(const FileReport& r) {
    Json f = Json::object();
    f["input"] = r.input;
    f["output"] = r.output;
    f["status"] = r.written ? "written" : r.maxErrorExceeded ? "max-error-exceeded" : "not-written";
    Json anims = Json::array();
    std::map<std::string, double> fileWorst;
    std::size_t fileKeysIn = 0, fileKeysOut = 0;
    int fileFlips = 0;
    for (const AnimationReport& a : r.animations) {
        Json ja = Json::object();
        ja["index"] = a.index;
        ja["name"] = a.name;
        ja["selected"] = a.selected;
        Json channels = Json::array();
        std::map<std::string, double> worst;
        std::size_t keysIn = 0, keysOut = 0;
        int flips = 0;
        for (const ChannelReport& c : a.channels) {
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
            if (c.deviation) {
                jc["maxDeviation"] = {{"value", number(c.deviation->max)}, {"unit", c.unit()}, {"atTime", number(c.deviation->atTime)}};
                double& w = worst[c.unit()];
                w = std::max(w, c.deviation->max);
                double& fw = fileWorst[c.unit()];
                fw = std::max(fw, c.deviation->max);
            }
            if (c.exceedsMaxError) jc["exceedsMaxError"] = true;
            keysIn += c.keysIn, keysOut += c.keysOut, flips += c.flipsFixed;
            channels.push_back(std::move(jc));
        }
        ja["channels"] = std::move(channels);
        Json totals = {{"channels", a.channels.size()}, {"keysIn", keysIn}, {"keysOut", keysOut}, {"hemisphereFlipsFixed", flips}};
        Json dev = Json::object();
        for (auto& [unit, v] : worst) dev[unit] = v;
        if (!dev.empty()) totals["maxDeviation"] = std::move(dev);
        ja["totals"] = std::move(totals);
        fileKeysIn += keysIn, fileKeysOut += keysOut, fileFlips += flips;
        anims.push_back(std::move(ja));
    }
    f["animations"] = std::move(anims);
    Json totals = {{"keysIn", fileKeysIn}, {"keysOut", fileKeysOut}, {"hemisphereFlipsFixed", fileFlips}};
    Json dev = Json::object();
    for (auto& [unit, v] : fileWorst) dev[unit] = v;
    if (!dev.empty()) totals["maxDeviation"] = std::move(dev);
    f["totals"] = std::move(totals);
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
    std::size_t channels = 0, keysIn = 0, keysOut = 0, selected = 0;
    int flips = 0;
    double worstRot = -1.0;
    for (const AnimationReport& a : r.animations) {
        selected += a.selected;
        for (const ChannelReport& c : a.channels) {
            ++channels, keysIn += c.keysIn, keysOut += c.keysOut, flips += c.flipsFixed;
            if (c.deviation && std::string(c.unit()) == "degrees") worstRot = std::max(worstRot, c.deviation->max);
        }
    }
    char line[512];
    std::snprintf(line, sizeof line, "%s: %zu of %zu animations, %zu channels, %zu -> %zu keys, %d hemisphere flips fixed",
                  r.input.c_str(), selected, r.animations.size(), channels, keysIn, keysOut, flips);
    std::string s = line;
    if (worstRot >= 0) {
        std::snprintf(line, sizeof line, ", max rotation deviation %.3g deg", worstRot);
        s += line;
    }
    s += r.written ? "\n  wrote " + r.output + "\n" : "\n  nothing written\n";
    return s;
}

}  // namespace retime
