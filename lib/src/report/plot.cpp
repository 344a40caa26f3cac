#include "retime/plot.hpp"

#include "report/html_escape.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <regex>

#include "retime/impl/decode.hpp"
#include "retime/impl/deviation.hpp"
#include "retime/error.hpp"
#include "retime/impl/evaluate.hpp"
#include "retime/format.hpp"
#include "read/json_check.hpp"
#include "core/lookup.hpp"
#include "report/panel.hpp"

namespace retime {

namespace {

std::string esc(const std::string& s) { return escapeHtml(s); }

std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", v);
    return b;
}

// A channel's target as decodeChannel reads it, from the JSON alone: the node of a rotation (a plain
// rotation with a node, or a KHR_animation_pointer to /nodes/N/rotation), else -1 and the kind in `kind`.
int rotationNode(const Json& channel, std::string* kind) {
    const Json& target = required(channel, "target");
    const std::string path = required(target, "path").get<std::string>();
    if (path == "rotation") {
        *kind = "rotation";
        return target.contains("node") ? int(required(target, "node").get<std::uint64_t>()) : -1;
    }
    if (path == "translation" || path == "scale" || path == "weights") return *kind = path, -1;
    // an extension's own path: its name is the file's text, not ours to put in a one-line message
    *kind = path == "pointer" ? "pointer" : "other";
    if (path != "pointer") return -1;
    auto ext = target.find("extensions");
    if (ext == target.end() || !ext->contains("KHR_animation_pointer")) return -1;
    const std::string pointer = required(required(*ext, "KHR_animation_pointer"), "pointer").get<std::string>();
    static const std::regex nodeRotation("^/nodes/([0-9]{1,9})/rotation$");
    std::smatch m;
    if (!std::regex_match(pointer, m, nodeRotation)) return -1;
    *kind = "rotation";
    return std::stoi(m[1]);
}

struct Chosen {
    std::size_t animation, channel;
};

struct Names {
    std::vector<std::string> animations, nodes;
    explicit Names(const Document& doc) {
        for (std::size_t a = 0; a < animationCount(doc); ++a) animations.push_back(animationName(doc, a));
        if (doc.json.contains("nodes"))
            for (const Json& n : required(doc.json, "nodes")) nodes.push_back(n.value("name", std::string()));
    }
    std::string animation(std::size_t a) const { return entryLabel("animation", a, animations[a]); }
    std::string node(int i) const {
        const bool named = i >= 0 && std::size_t(i) < nodes.size() && !nodes[std::size_t(i)].empty();
        return i < 0 ? "node " + std::to_string(i)
                     : entryLabel("node", std::size_t(i), named ? nodes[std::size_t(i)] : "");
    }
};

PlotSelection select(const Document& doc, const PlotOptions& o, const Names& names, std::vector<Chosen>* chosen) {
    std::vector<std::size_t> anims;
    if (o.animation) {
        anims.push_back(lookupEntry("animation", *o.animation, names.animations));
    } else {
        for (std::size_t a = 0; a < names.animations.size(); ++a) anims.push_back(a);
    }
    std::vector<int> nodes;
    for (const std::string& n : o.nodes) nodes.push_back(int(lookupEntry("node", n, names.nodes)));
    PlotSelection sel;
    // Shown for the first few animations only: the message stays one readable line for any file.
    constexpr std::size_t kDescribed = 4;
    for (std::size_t index = 0; index < anims.size(); ++index) {
        const std::size_t a = anims[index];
        const Json& channels = required(required(doc.json, "animations")[a], "channels");
        std::vector<std::pair<std::string, std::size_t>> kinds;  // in order of first appearance
        std::size_t rotations = 0;
        for (std::size_t c = 0; c < channels.size(); ++c) {
            std::string kind;
            const int node = rotationNode(channels[c], &kind);
            auto k = std::find_if(kinds.begin(), kinds.end(), [&](const auto& e) { return e.first == kind; });
            if (k == kinds.end()) kinds.push_back({kind, 1});
            else ++k->second;
            if (node < 0) continue;
            ++rotations;
            if (!nodes.empty() && std::find(nodes.begin(), nodes.end(), node) == nodes.end()) continue;
            ++sel.panels;
            if (chosen) chosen->push_back({a, c});
        }
        if (index == kDescribed) sel.found += ", and " + std::to_string(anims.size() - kDescribed) + " more animations";
        if (index >= kDescribed) continue;
        std::string line = names.animation(a) + " has " + std::to_string(channels.size()) +
                           (channels.size() == 1 ? " channel" : " channels");
        if (kinds.size() == 1)
            line += channels.size() == 1 ? " (" + kinds[0].first + ")" : " (all " + kinds[0].first + ")";
        else if (!kinds.empty()) {
            std::string list;
            for (const auto& [kind, count] : kinds)
                list += (list.empty() ? "" : ", ") + std::to_string(count) + " " + kind;
            line += " (" + list + ")";
        }
        if (!nodes.empty() && rotations) {
            std::string on;
            for (int n : nodes) on += (on.empty() ? "" : ", ") + names.node(n);
            line += ", none of them on " + on;
        }
        sel.found += (sel.found.empty() ? "" : ", ") + line;
    }
    if (anims.empty()) sel.found = "the file has no animations";
    if (sel.panels > o.maxPanels)
        throw Error(ExitCode::Usage, "",
                    "the selection has " + std::to_string(sel.panels) + " panels, more than `maxPanels` " +
                        std::to_string(o.maxPanels) + "; narrow it with `animation`/`nodes` or raise `maxPanels`");
    return sel;
}

}  // namespace

PlotSelection selectPlot(const Document& doc, const PlotOptions& options) {
    return select(doc, options, Names(doc), nullptr);
}

std::vector<std::string> plotPanels(const Document& doc, const Document* compare, const RetimeOptions* timing,
                                    const PlotOptions& o) {
    const Names names(doc);
    std::vector<Chosen> chosen;
    select(doc, o, names, &chosen);
    std::vector<std::string> panels;
    panels.reserve(chosen.size());
    std::size_t mapped = std::size_t(-1);
    TimeMap map;
    for (const Chosen& ch : chosen) {
        const std::size_t a = ch.animation, c = ch.channel;
        if (timing && a != mapped) {
            // the clip's range over all its channels, as the resample that made the compared file saw it
            double start = 0, end = 0;
            for (std::size_t k = 0; k < channelCount(doc, a); ++k) {
                const auto [s, e] = channelTimeRange(doc, a, k);
                start = k ? std::min(start, s) : s, end = k ? std::max(end, e) : e;
            }
            map = planRetime(start, end, *timing).map;
            mapped = a;
        }
        const Track t = decodeChannel(doc, a, c);
        std::optional<Track> other;
        if (compare) {
            if (a >= animationCount(*compare) || c >= channelCount(*compare, a))
                throw InputError("the compared file has no channel " + std::to_string(c) + " in animation " +
                                 std::to_string(a));
            other = decodeChannel(*compare, a, c);
            if (other->node != t.node || !other->rotation)
                throw InputError("channel " + std::to_string(c) + " of animation " + std::to_string(a) +
                                 " targets another node in the compared file");
        }
        const TimeMap used = other ? map : TimeMap{};
        Deviation worst;
        if (other) worst = measureDeviation(t, *other, used);
        PanelChannel panel;
        panel.title = names.animation(a) + " - " + names.node(t.node) + " rotation (" + toString(o.as) + ")";
        panel.source = &t;
        panel.output = other ? &*other : nullptr;
        panel.map = used;
        panel.deviation = other ? &worst : nullptr;
        panels.push_back(panelSvg(panel, {o.as, false}));
    }
    return panels;
}

std::string plotSvg(const std::vector<std::string>& panels) {
    const double width = kPanelWidth;
    // each panel's height from its own header
    std::vector<double> heights;
    double total = 0;
    std::size_t size = 0;
    for (const std::string& p : panels) {
        const auto h = p.find("height=\"");
        heights.push_back(h == std::string::npos ? panelHeight(true) : std::atof(p.c_str() + h + 8));
        total += heights.back();
        size += p.size() + 64;
    }
    const std::string height = num(std::max(total, 1.0));
    std::string svg = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
                      num(width) + "\" height=\"" + height + "\" viewBox=\"0 0 " + num(width) + " " + height +
                      "\" font-family=\"sans-serif\" font-size=\"11\">\n";
    // Sized once: with thousands of panels, a growing string (or a body copied into the document) would
    // hold the picture two or three times over at the peak.
    svg.reserve(svg.size() + size + 16);
    double y = 0;
    for (std::size_t i = 0; i < panels.size(); ++i) {
        const std::string& p = panels[i];
        const std::size_t from = p.find('\n') + 1, to = p.rfind("</svg>");
        svg += "<g transform=\"translate(0," + num(y) + ")\">\n";
        svg.append(p, from, to - from);
        svg += "</g>\n";
        y += heights[i];
    }
    svg += "</svg>\n";
    return svg;
}

std::string plotHtml(const std::string& title, const std::vector<PageSection>& sections) {
    std::size_t count = 0;
    for (const PageSection& s : sections) count += s.panels.size();
    std::string h =
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + esc(title) +
        "</title>\n<style>body{font-family:sans-serif;margin:24px;color:#222}table{border-collapse:collapse;margin:8px "
        "0 16px}"
        "td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}th{background:#f2f2f2}.warning{color:#9a5b00}"
        ".plot{margin:12px 0}svg.panel{max-width:100%;height:auto}</style></head>\n<body data-plots=\"" +
        std::to_string(count) + "\">\n<h1>" + esc(title) + "</h1>\n";
    for (const PageSection& s : sections) {
        h += "<section class=\"file\"><h2>" + esc(s.title) +
             "</h2>\n<table class=\"animations\"><tr><th>#</th><th>name</th><th>channels</th>"
             "<th>keys</th><th>start</th><th>end</th><th>rate</th></tr>\n";
        for (const AnimationFacts& a : s.facts.animations)
            h += "<tr><td>" + std::to_string(a.index) + "</td><td>" + esc(a.name) + "</td><td>" +
                 std::to_string(a.channels) + "</td><td>" + std::to_string(a.keys) + "</td><td>" +
                 esc(formatNumber(a.start)) + "</td><td>" + esc(formatNumber(a.end)) + "</td><td>" +
                 esc(a.rate.rate ? a.rate.rate->toString() : "irregular") + "</td></tr>\n";
        h += "</table>\n";
        if (!s.facts.skins.empty()) {
            h += "<table class=\"skins\"><tr><th>#</th><th>skin</th><th>joints</th></tr>\n";
            for (const SkinFacts& k : s.facts.skins)
                h += "<tr><td>" + std::to_string(k.index) + "</td><td>" + esc(k.name) + "</td><td>" +
                     std::to_string(k.joints) + "</td></tr>\n";
            h += "</table>\n";
        }
        for (const std::string& w : s.facts.warnings) h += "<p class=\"warning\">" + esc(w) + "</p>\n";
        for (const std::string& p : s.panels) h += "<div class=\"plot\">\n" + p + "</div>\n";
        h += "</section>\n";
    }
    return h + "</body></html>\n";
}

}  // namespace retime
