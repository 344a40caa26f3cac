#include "retime/plot.hpp"

#include "report/html_escape.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <regex>

#include "retime/decode.hpp"
#include "retime/deviation.hpp"
#include "retime/error.hpp"
#include "retime/evaluate.hpp"
#include "retime/format.hpp"
#include "read/json_check.hpp"
#include "core/lookup.hpp"
#include "report/plot_curves.hpp"

namespace retime {

namespace {

const char* kColours[] = {"#d62728", "#2ca02c", "#1f77b4", "#9467bd"};

std::string esc(const std::string& s) { return escapeHtml(s); }

std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", v);
    return b;
}

Quat valueAt(Cursor& c, double s) {
    double v[4];
    c.evaluate(s, v);
    return glm::normalize(fromXYZW(v[0], v[1], v[2], v[3]));
}

std::vector<std::string> names(const TableFormat& f) {
    if (f.representation == Representation::Euler) {
        const std::string axes = toString(f.order);
        return {axes.substr(0, 1), axes.substr(1, 1), axes.substr(2, 1)};
    }
    return {"qx", "qy", "qz", "qw"};
}

// Panel geometry, shared by the drawing and by the decimation that must match its pixel columns.
constexpr double kWidth = 900, kLeft = 70, kRight = 20, kTop = 30, kHeight = 170, kStripGap = 30, kStripHeight = 60;
constexpr int kColumns = int(kWidth - kLeft - kRight);
// Evenly spaced samples between keys: sparse keys still get smooth curves (slerped components and Euler
// angles bend between keys); dense keys bring their own samples.
constexpr int kGridSamples = 600;

struct Marker {
    double t;
    std::vector<double> values;
};

// What one panel draws, already reduced to its pixels.
struct Drawing {
    double t0 = 0, t1 = 1;
    std::vector<ColumnCurve> source, output;  // per component; output only when comparing
    std::optional<ColumnCurve> difference;    // the angle between them, degrees
    std::vector<Marker> markers;
    std::size_t keys = 0;  // of the drawn file's channel
    bool thinned = false;  // markers for some of those keys only
};

// Where a panel's parts sit and how times and values map to them: the value range padded by 5% so no
// curve runs along the frame.
struct Frame {
    double t0 = 0, t1 = 1, lo = 0, hi = 1;
    bool strip = false;
    double stripTop = kTop + kHeight + kStripGap, height = kTop + kHeight + 30;

    double X(double t) const { return kLeft + (t - t0) / (t1 - t0) * (kWidth - kLeft - kRight); }
    double Y(double v) const { return kTop + (hi - v) / (hi - lo) * kHeight; }
};

Frame frameOf(const Drawing& d, const Deviation* worst) {
    Frame f;
    f.t0 = d.t0, f.t1 = d.t1;
    f.strip = d.difference && worst;
    if (f.strip) f.height = f.stripTop + kStripHeight + 30;
    double lo = 1e300, hi = -1e300;
    for (const ColumnCurve& c : d.source) lo = std::min(lo, c.lo()), hi = std::max(hi, c.hi());
    for (const ColumnCurve& c : d.output) lo = std::min(lo, c.lo()), hi = std::max(hi, c.hi());
    if (!(hi > lo)) lo -= 1, hi += 1;
    const double pad = 0.05 * (hi - lo);
    f.lo = lo - pad, f.hi = hi + pad;
    return f;
}

// A curve as the polyline of its pixel-column points, its values placed by `y`.
template <class Place>
std::string polyline(const Frame& fr, ColumnCurve& curve, const char* cls, const std::string& stroke, const char* extra,
                     Place&& y) {
    std::string pts;
    for (const Point& p : curve.points()) pts += num(fr.X(p.t)) + "," + num(y(p.v)) + " ";
    return "<polyline class=\"" + std::string(cls) + "\" fill=\"none\" stroke=\"" + stroke + "\" " + extra +
           " points=\"" + pts + "\"/>\n";
}

// The frame, five value ticks with their grid lines, and six time ticks.
void axesSvg(std::string& s, const Frame& fr) {
    s += "<rect x=\"" + num(kLeft) + "\" y=\"" + num(kTop) + "\" width=\"" + num(kWidth - kLeft - kRight) +
         "\" height=\"" + num(kHeight) + "\" fill=\"none\" stroke=\"#888\"/>\n";
    for (int i = 0; i <= 4; ++i) {
        const double v = fr.lo + (fr.hi - fr.lo) * i / 4.0, y = fr.Y(v);
        s += "<line x1=\"" + num(kLeft) + "\" y1=\"" + num(y) + "\" x2=\"" + num(kWidth - kRight) + "\" y2=\"" +
             num(y) + "\" stroke=\"#eee\"/>\n";
        s += "<text x=\"" + num(kLeft - 6) + "\" y=\"" + num(y + 4) + "\" text-anchor=\"end\">" +
             esc(formatNumber(v, 4)) + "</text>\n";
    }
    for (int i = 0; i <= 5; ++i) {
        const double t = fr.t0 + (fr.t1 - fr.t0) * i / 5.0;
        s += "<text x=\"" + num(fr.X(t)) + "\" y=\"" + num(kTop + kHeight + 14) + "\" text-anchor=\"middle\">" +
             esc(formatNumber(t, 4)) + " s</text>\n";
    }
}

// Per component: the source's curve, the output's (dashed) when comparing, the key markers and the
// component's name in its colour; then the note on thinned markers and the value axis's name.
void curvesSvg(std::string& s, const Frame& fr, const TableFormat& f, Drawing& d) {
    const std::vector<std::string> n = names(f);
    auto Y = [&](double v) { return fr.Y(v); };
    for (std::size_t c = 0; c < n.size(); ++c) {
        s += polyline(fr, d.source[c], "curve", kColours[c % 4], "stroke-width=\"1.5\"", Y);
        if (!d.output.empty())
            s += polyline(fr, d.output[c], "curve", kColours[c % 4],
                          "stroke-width=\"1.5\" stroke-dasharray=\"5,3\" opacity=\"0.9\"", Y);
        for (const Marker& m : d.markers)
            s += "<circle class=\"key\" cx=\"" + num(fr.X(m.t)) + "\" cy=\"" + num(fr.Y(m.values[c])) +
                 "\" r=\"2\" fill=\"" + kColours[c % 4] + "\"/>\n";
        s += "<text x=\"" + num(kWidth - kRight - 40 * double(n.size() - c)) + "\" y=\"18\" fill=\"" + kColours[c % 4] +
             "\">" + esc(n[c]) + "</text>\n";
    }
    if (d.thinned)
        s += "<text class=\"thinned\" x=\"" + num(kWidth - kRight) + "\" y=\"" + num(kTop + kHeight + 26) +
             "\" text-anchor=\"end\" fill=\"#666\">" + std::to_string(d.keys) +
             " keys, a marker per pixel column</text>\n";
    s += "<text x=\"12\" y=\"" + num(kTop + kHeight / 2) + "\" transform=\"rotate(-90 12 " + num(kTop + kHeight / 2) +
         ")\" text-anchor=\"middle\">" + (f.representation == Representation::Euler ? "degrees" : "component") +
         "</text>\n";
}

// The strip under the curves: the angle between output and source over time, scaled to its largest
// value (at least the reported worst, which is marked).
void stripSvg(std::string& s, const Frame& fr, Drawing& d, const Deviation& worst) {
    const double dmax = std::max({worst.max, 1e-9, d.difference->hi()});
    auto YD = [&](double v) { return fr.stripTop + kStripHeight - v / dmax * kStripHeight; };
    s += "<rect x=\"" + num(kLeft) + "\" y=\"" + num(fr.stripTop) + "\" width=\"" + num(kWidth - kLeft - kRight) +
         "\" height=\"" + num(kStripHeight) + "\" fill=\"#fafafa\" stroke=\"#888\"/>\n";
    s += polyline(fr, *d.difference, "difference", "#444", "stroke-width=\"1.2\"", YD);
    s += "<circle class=\"worst\" cx=\"" + num(fr.X(worst.atTime)) + "\" cy=\"" + num(YD(worst.max)) +
         "\" r=\"4\" fill=\"#d62728\"/>\n";
    s += "<text x=\"" + num(kLeft) + "\" y=\"" + num(fr.stripTop - 6) + "\">angle between output and source, max " +
         esc(formatNumber(worst.max, 4)) + " deg at " + esc(formatNumber(worst.atTime, 4)) + " s</text>\n";
    s += "<text x=\"" + num(kLeft - 6) + "\" y=\"" + num(fr.stripTop + 4) + "\" text-anchor=\"end\">" +
         esc(formatNumber(dmax, 3)) + "</text>\n";
}

std::string panel(const std::string& title, const TableFormat& f, Drawing& d, const Deviation* worst) {
    const Frame fr = frameOf(d, worst);
    std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"panel\" width=\"" + num(kWidth) +
                    "\" height=\"" + num(fr.height) + "\" viewBox=\"0 0 " + num(kWidth) + " " + num(fr.height) +
                    "\" font-family=\"sans-serif\" font-size=\"11\">\n";
    s += "<rect x=\"0\" y=\"0\" width=\"" + num(kWidth) + "\" height=\"" + num(fr.height) + "\" fill=\"white\"/>\n";
    s += "<text x=\"" + num(kLeft) + "\" y=\"18\" font-size=\"13\" font-weight=\"bold\">" + esc(title) + "</text>\n";
    axesSvg(s, fr);
    curvesSvg(s, fr, f, d);
    if (fr.strip) stripSvg(s, fr, d, *worst);
    s += "</svg>\n";
    // Kept until the document is assembled, so a panel holds its size, not its string's doubling growth.
    s.shrink_to_fit();
    return s;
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

// Samples one channel across its panel, on the output's timeline when comparing (source times mapped),
// else the source's: evenly spaced times merged with every key time of both curves, so no key's value
// falls between samples, each reduced to the panel's pixel columns as it is made.
Drawing sample(const Track& t, const Track* other, const TimeMap& map, const TableFormat& as, const Deviation* worst) {
    const double lo = other ? other->startTime() : t.startTime(), hi = other ? other->endTime() : t.endTime();
    const double slo = other ? map.toSource(lo) : lo, shi = other ? map.toSource(hi) : hi;
    Drawing d;
    d.t0 = lo, d.t1 = hi > lo ? hi : lo + 1;
    const std::size_t nc = as.representation == Representation::Euler ? 3 : 4;
    for (std::size_t c = 0; c < nc; ++c) {
        d.source.emplace_back(d.t0, d.t1, kColumns);
        if (other) d.output.emplace_back(d.t0, d.t1, kColumns);
    }
    if (other) d.difference.emplace(d.t0, d.t1, kColumns);
    const Track& keyed = other ? *other : t;
    d.keys = keyed.keyCount();
    d.thinned = d.keys > std::size_t(kColumns);
    const int samples = hi > lo ? kGridSamples : 1;

    // The merged times: the grid, the drawn file's keys, the source's keys when comparing, the worst time.
    std::size_t grid = 0, key = 0, sourceKey = 0;
    bool worstDone = !worst;
    const double worstAt = worst ? std::clamp(worst->atTime, lo, hi) : 0;
    auto gridTime = [&](std::size_t i) { return samples > 1 ? lo + (hi - lo) * double(i) / (samples - 1) : lo; };
    auto sourceKeyTime = [&](std::size_t k) { return map.toOutput(t.times[k]); };
    // source keys before the compared range are not drawn
    if (other)
        while (sourceKey < t.keyCount() && sourceKeyTime(sourceKey) < lo) ++sourceKey;

    Cursor sourceCursor(t), otherCursor(other ? *other : t);
    std::vector<double> sv, ov;
    int lastMarkerColumn = -1;
    for (;;) {
        double x = std::numeric_limits<double>::infinity();
        if (grid < std::size_t(samples)) x = std::min(x, gridTime(grid));
        if (key < keyed.keyCount()) x = std::min(x, double(keyed.times[key]));
        if (other && sourceKey < t.keyCount() && sourceKeyTime(sourceKey) <= hi)
            x = std::min(x, sourceKeyTime(sourceKey));
        if (!worstDone) x = std::min(x, worstAt);
        if (x == std::numeric_limits<double>::infinity()) break;
        bool atKey = false, atWorst = false;
        while (grid < std::size_t(samples) && gridTime(grid) == x) ++grid;
        while (key < keyed.keyCount() && double(keyed.times[key]) == x) ++key, atKey = true;
        while (other && sourceKey < t.keyCount() && sourceKeyTime(sourceKey) == x) ++sourceKey;
        if (!worstDone && worstAt == x) worstDone = atWorst = true;

        const double sx = other ? std::clamp(map.toSource(x), std::min(slo, shi), std::max(slo, shi)) : x;
        const Quat qs = valueAt(sourceCursor, sx);
        sv = components(qs, as, sv.empty() ? nullptr : &sv);
        for (std::size_t c = 0; c < nc; ++c) d.source[c].add(x, sv[c]);
        if (other) {
            const Quat qo = valueAt(otherCursor, x);
            // the output's angles continuous with the source's at the same time, so the curves overlap
            ov = components(qo, as, &sv);
            for (std::size_t c = 0; c < nc; ++c) d.output[c].add(x, ov[c]);
            if (atWorst) d.difference->pin(x, worst->max);
            else d.difference->add(x, angleBetween(qs, qo) * kDeg);
        }
        if (atKey) {
            const int column = pixelColumn(x, d.t0, d.t1, kColumns);
            if (!d.thinned || column != lastMarkerColumn)
                d.markers.push_back({x, other ? ov : sv}), lastMarkerColumn = column;
        }
    }
    return d;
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
        Drawing d = sample(t, other ? &*other : nullptr, used, o.as, other ? &worst : nullptr);
        const std::string title =
            names.animation(a) + " - " + names.node(t.node) + " rotation (" + toString(o.as) + ")";
        panels.push_back(panel(title, o.as, d, other ? &worst : nullptr));
    }
    return panels;
}

std::string plotSvg(const std::vector<std::string>& panels) {
    const double width = 900;
    // each panel's height from its own header
    std::vector<double> heights;
    double total = 0;
    std::size_t size = 0;
    for (const std::string& p : panels) {
        const auto h = p.find("height=\"");
        heights.push_back(h == std::string::npos ? 230 : std::atof(p.c_str() + h + 8));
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
        ".plot{margin:12px 0}</style></head>\n<body data-plots=\"" +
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
