#include "retime/plot.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "retime/decode.hpp"
#include "retime/deviation.hpp"
#include "retime/error.hpp"
#include "retime/evaluate.hpp"
#include "retime/format.hpp"

namespace retime {

namespace {

constexpr double kDeg = 180.0 / M_PI;
const char* kColours[] = {"#d62728", "#2ca02c", "#1f77b4", "#9467bd"};

std::string esc(const std::string& s) {
    std::string o;
    for (char c : s) {
        switch (c) {
            case '&': o += "&amp;"; break;
            case '<': o += "&lt;"; break;
            case '>': o += "&gt;"; break;
            case '"': o += "&quot;"; break;
            case '\'': o += "&#39;"; break;
            default: o += c;
        }
    }
    return o;
}

std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", v);
    return b;
}

double wrapNear(double a, double ref) { return a + 2 * M_PI * std::round((ref - a) / (2 * M_PI)); }

// A rotation's components as the plot shows them; Euler triples continuous with `previous` (when given).
std::vector<double> components(const Quat& qIn, const TableFormat& f, const std::vector<double>* previous) {
    Quat q = qIn;
    if (f.representation != Representation::Euler) {
        if (previous && previous->size() == 4 && q.x * (*previous)[0] + q.y * (*previous)[1] + q.z * (*previous)[2] + q.w * (*previous)[3] < 0) q = -q;
        return {q.x, q.y, q.z, q.w};
    }
    const Euler e = toEuler(q, f.order);
    std::array<double, 3> a = e.angles;
    if (previous && previous->size() == 3) {
        std::array<double, 3> p{(*previous)[0] / kDeg, (*previous)[1] / kDeg, (*previous)[2] / kDeg};
        std::array<double, 3> b = {a[0] + M_PI, M_PI - a[1], a[2] + M_PI};
        double da = 0, db = 0;
        for (int i = 0; i < 3; ++i) {
            a[std::size_t(i)] = wrapNear(a[std::size_t(i)], p[std::size_t(i)]);
            b[std::size_t(i)] = wrapNear(b[std::size_t(i)], p[std::size_t(i)]);
            da += std::abs(a[std::size_t(i)] - p[std::size_t(i)]), db += std::abs(b[std::size_t(i)] - p[std::size_t(i)]);
        }
        if (db < da) a = b;
    }
    return {a[0] * kDeg, a[1] * kDeg, a[2] * kDeg};
}

Quat valueAt(const Track& t, double s) {
    double v[4];
    evaluate(t, s, v);
    return glm::normalize(fromXYZW(v[0], v[1], v[2], v[3]));
}

struct Series {
    std::vector<double> times;
    std::vector<std::vector<double>> values;  // per sample, the components
};

std::vector<std::string> names(const TableFormat& f) {
    if (f.representation == Representation::Euler) {
        const std::string axes = toString(f.order);
        return {axes.substr(0, 1), axes.substr(1, 1), axes.substr(2, 1)};
    }
    return {"qx", "qy", "qz", "qw"};
}

std::string panel(const std::string& title, const TableFormat& f, const Series& src, const std::vector<double>& keyTimes,
                  const std::vector<std::vector<double>>& keyValues, const Series* out, const Series* diff, const Deviation* worst) {
    const double W = 900, left = 70, right = 20, top = 30, H = 170, stripTop = top + H + 30, stripH = 60;
    const double height = diff ? stripTop + stripH + 30 : top + H + 30;
    double t0 = src.times.empty() ? 0 : src.times.front(), t1 = src.times.empty() ? 1 : src.times.back();
    if (!(t1 > t0)) t1 = t0 + 1;
    double lo = 1e300, hi = -1e300;
    auto range = [&](const Series& s) {
        for (const auto& v : s.values)
            for (double x : v) lo = std::min(lo, x), hi = std::max(hi, x);
    };
    range(src);
    if (out) range(*out);
    if (!(hi > lo)) lo -= 1, hi += 1;
    const double pad = 0.05 * (hi - lo);
    lo -= pad, hi += pad;
    auto X = [&](double t) { return left + (t - t0) / (t1 - t0) * (W - left - right); };
    auto Y = [&](double v) { return top + (hi - v) / (hi - lo) * H; };
    std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"panel\" width=\"" + num(W) + "\" height=\"" + num(height) +
                    "\" viewBox=\"0 0 " + num(W) + " " + num(height) + "\" font-family=\"sans-serif\" font-size=\"11\">\n";
    s += "<rect x=\"0\" y=\"0\" width=\"" + num(W) + "\" height=\"" + num(height) + "\" fill=\"white\"/>\n";
    s += "<text x=\"" + num(left) + "\" y=\"18\" font-size=\"13\" font-weight=\"bold\">" + esc(title) + "</text>\n";
    // axes, grid and ticks
    s += "<rect x=\"" + num(left) + "\" y=\"" + num(top) + "\" width=\"" + num(W - left - right) + "\" height=\"" + num(H) +
         "\" fill=\"none\" stroke=\"#888\"/>\n";
    for (int i = 0; i <= 4; ++i) {
        const double v = lo + (hi - lo) * i / 4.0, y = Y(v);
        s += "<line x1=\"" + num(left) + "\" y1=\"" + num(y) + "\" x2=\"" + num(W - right) + "\" y2=\"" + num(y) + "\" stroke=\"#eee\"/>\n";
        s += "<text x=\"" + num(left - 6) + "\" y=\"" + num(y + 4) + "\" text-anchor=\"end\">" + esc(formatNumber(v, 4)) + "</text>\n";
    }
    for (int i = 0; i <= 5; ++i) {
        const double t = t0 + (t1 - t0) * i / 5.0;
        s += "<text x=\"" + num(X(t)) + "\" y=\"" + num(top + H + 14) + "\" text-anchor=\"middle\">" + esc(formatNumber(t, 4)) + " s</text>\n";
    }
    const std::vector<std::string> n = names(f);
    auto polyline = [&](const Series& ser, std::size_t c, const char* extra) {
        std::string pts;
        for (std::size_t k = 0; k < ser.times.size(); ++k) pts += num(X(ser.times[k])) + "," + num(Y(ser.values[k][c])) + " ";
        return "<polyline class=\"curve\" fill=\"none\" stroke=\"" + std::string(kColours[c % 4]) + "\" stroke-width=\"1.5\" " + extra +
               " points=\"" + pts + "\"/>\n";
    };
    for (std::size_t c = 0; c < n.size(); ++c) {
        s += polyline(src, c, "");
        if (out) s += polyline(*out, c, "stroke-dasharray=\"5,3\" opacity=\"0.9\"");
        for (std::size_t k = 0; k < keyTimes.size() && keyTimes.size() <= 400; ++k)
            s += "<circle class=\"key\" cx=\"" + num(X(keyTimes[k])) + "\" cy=\"" + num(Y(keyValues[k][c])) + "\" r=\"2\" fill=\"" + kColours[c % 4] + "\"/>\n";
        s += "<text x=\"" + num(W - right - 40 * double(n.size() - c)) + "\" y=\"18\" fill=\"" + kColours[c % 4] + "\">" + esc(n[c]) + "</text>\n";
    }
    s += "<text x=\"12\" y=\"" + num(top + H / 2) + "\" transform=\"rotate(-90 12 " + num(top + H / 2) + ")\" text-anchor=\"middle\">" +
         (f.representation == Representation::Euler ? "degrees" : "component") + "</text>\n";
    if (diff && worst) {
        double dmax = std::max(worst->max, 1e-9);
        for (const auto& v : diff->values) dmax = std::max(dmax, v[0]);
        auto YD = [&](double v) { return stripTop + stripH - v / dmax * stripH; };
        s += "<rect x=\"" + num(left) + "\" y=\"" + num(stripTop) + "\" width=\"" + num(W - left - right) + "\" height=\"" + num(stripH) +
             "\" fill=\"#fafafa\" stroke=\"#888\"/>\n";
        std::string pts;
        for (std::size_t k = 0; k < diff->times.size(); ++k) pts += num(X(diff->times[k])) + "," + num(YD(diff->values[k][0])) + " ";
        s += "<polyline class=\"difference\" fill=\"none\" stroke=\"#444\" stroke-width=\"1.2\" points=\"" + pts + "\"/>\n";
        s += "<circle class=\"worst\" cx=\"" + num(X(worst->atTime)) + "\" cy=\"" + num(YD(worst->max)) + "\" r=\"4\" fill=\"#d62728\"/>\n";
        s += "<text x=\"" + num(left) + "\" y=\"" + num(stripTop - 6) + "\">angle between output and source, max " +
             esc(formatNumber(worst->max, 4)) + " deg at " + esc(formatNumber(worst->atTime, 4)) + " s</text>\n";
        s += "<text x=\"" + num(left - 6) + "\" y=\"" + num(stripTop + 4) + "\" text-anchor=\"end\">" + esc(formatNumber(dmax, 3)) + "</text>\n";
    }
    s += "</svg>\n";
    return s;
}

int resolve(const std::string& label, const std::vector<std::string>& names) {
    for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == label) return int(i);
    std::size_t index = 0;
    auto [p, ec] = std::from_chars(label.data(), label.data() + label.size(), index);
    return ec == std::errc() && p == label.data() + label.size() && index < names.size() ? int(index) : -1;
}

}  // namespace

std::vector<std::string> plotPanels(const Document& doc, const Document* compare, const RetimeOptions* timing, const PlotOptions& o) {
    std::vector<std::string> panels;
    std::vector<std::string> animNames, nodeNames;
    for (std::size_t a = 0; a < animationCount(doc); ++a) animNames.push_back(animationName(doc, a));
    if (doc.json.contains("nodes"))
        for (const Json& n : doc.json["nodes"]) nodeNames.push_back(n.value("name", std::string()));
    std::vector<std::size_t> anims;
    if (o.animation) {
        const int a = resolve(*o.animation, animNames);
        if (a < 0) throw Error(ExitCode::Usage, "", "no animation '" + *o.animation + "'");
        anims.push_back(std::size_t(a));
    } else {
        for (std::size_t a = 0; a < animNames.size(); ++a) anims.push_back(a);
    }
    std::vector<int> nodes;
    for (const std::string& n : o.nodes) {
        const int i = resolve(n, nodeNames);
        if (i < 0) throw Error(ExitCode::Usage, "", "no node '" + n + "'");
        nodes.push_back(i);
    }
    for (std::size_t a : anims) {
        std::vector<Track> src;
        for (std::size_t c = 0; c < channelCount(doc, a); ++c) src.push_back(decodeChannel(doc, a, c));
        Clip clip;
        clip.tracks = src;
        const TimeMap map = timing ? planRetime(clip, *timing).map : TimeMap{};
        for (std::size_t c = 0; c < src.size(); ++c) {
            const Track& t = src[c];
            if (!(t.rotation && t.components == 4) || t.node < 0) continue;
            if (!nodes.empty() && std::find(nodes.begin(), nodes.end(), t.node) == nodes.end()) continue;
            std::optional<Track> other;
            if (compare) {
                if (a >= animationCount(*compare) || c >= channelCount(*compare, a))
                    throw InputError("the compared file has no channel " + std::to_string(c) + " in animation " + std::to_string(a));
                other = decodeChannel(*compare, a, c);
                if (other->node != t.node || !other->rotation)
                    throw InputError("channel " + std::to_string(c) + " of animation " + std::to_string(a) + " targets another node in the compared file");
            }
            // On the output's timeline when comparing (source times mapped), else the source's.
            const double lo = other ? other->startTime() : t.startTime(), hi = other ? other->endTime() : t.endTime();
            const double slo = other ? map.toSource(lo) : lo, shi = other ? map.toSource(hi) : hi;
            const int samples = hi > lo ? 600 : 1;
            Series s, out, diff;
            for (int i = 0; i < samples; ++i) {
                const double x = samples > 1 ? lo + (hi - lo) * i / (samples - 1) : lo;
                const double sx = other ? std::clamp(map.toSource(x), std::min(slo, shi), std::max(slo, shi)) : x;
                const Quat qs = valueAt(t, sx);
                s.times.push_back(x);
                s.values.push_back(components(qs, o.as, s.values.empty() ? nullptr : &s.values.back()));
                if (other) {
                    const Quat qo = valueAt(*other, x);
                    out.times.push_back(x);
                    // the output's angles continuous with the source's at the same time, so the curves overlap
                    out.values.push_back(components(qo, o.as, &s.values.back()));
                    diff.times.push_back(x);
                    diff.values.push_back({angleBetween(qs, qo) * kDeg});
                }
            }
            // key markers: the drawn file's own keys (the output's when comparing)
            const Track& keyed = other ? *other : t;
            std::vector<double> keyTimes;
            std::vector<std::vector<double>> keyValues;
            for (std::size_t k = 0; k < keyed.keyCount(); ++k) {
                const double x = keyed.times[k];
                keyTimes.push_back(x);
                // nearest curve sample as the continuity reference
                const std::size_t near = samples > 1 ? std::size_t(std::lround((x - lo) / (hi - lo) * (samples - 1))) : 0;
                keyValues.push_back(components(valueAt(keyed, x), o.as, &(other ? out : s).values[std::min<std::size_t>(near, std::size_t(samples - 1))]));
            }
            std::string title = "animation " + std::to_string(a) + (animNames[a].empty() ? "" : " '" + animNames[a] + "'") + " - node " +
                                std::to_string(t.node) + (nodeNames[std::size_t(t.node)].empty() ? "" : " '" + nodeNames[std::size_t(t.node)] + "'") +
                                " rotation (" + toString(o.as) + ")";
            Deviation worst;
            if (other) worst = measureDeviation(t, *other, map);
            panels.push_back(panel(title, o.as, s, keyTimes, keyValues, other ? &out : nullptr, other ? &diff : nullptr, other ? &worst : nullptr));
        }
    }
    return panels;
}

std::string plotSvg(const std::vector<std::string>& panels) {
    double y = 0, width = 900;
    std::string body;
    for (const std::string& p : panels) {
        // each panel's height from its own header
        const auto h = p.find("height=\"");
        const double ph = h == std::string::npos ? 230 : std::atof(p.c_str() + h + 8);
        body += "<g transform=\"translate(0," + num(y) + ")\">\n" + p.substr(p.find('\n') + 1, p.rfind("</svg>") - p.find('\n') - 1) + "</g>\n";
        y += ph;
    }
    return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(width) + "\" height=\"" + num(std::max(y, 1.0)) +
           "\" viewBox=\"0 0 " + num(width) + " " + num(std::max(y, 1.0)) + "\" font-family=\"sans-serif\" font-size=\"11\">\n" + body + "</svg>\n";
}

std::string plotHtml(const std::string& title, const std::vector<PageSection>& sections) {
    std::size_t count = 0;
    for (const PageSection& s : sections) count += s.panels.size();
    std::string h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + esc(title) +
                    "</title>\n<style>body{font-family:sans-serif;margin:24px;color:#222}table{border-collapse:collapse;margin:8px 0 16px}"
                    "td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}th{background:#f2f2f2}.warning{color:#9a5b00}"
                    ".plot{margin:12px 0}</style></head>\n<body data-plots=\"" +
                    std::to_string(count) + "\">\n<h1>" + esc(title) + "</h1>\n";
    for (const PageSection& s : sections) {
        h += "<section class=\"file\"><h2>" + esc(s.title) + "</h2>\n<table class=\"animations\"><tr><th>#</th><th>name</th><th>channels</th>"
             "<th>keys</th><th>start</th><th>end</th><th>rate</th></tr>\n";
        for (const AnimationFacts& a : s.facts.animations)
            h += "<tr><td>" + std::to_string(a.index) + "</td><td>" + esc(a.name) + "</td><td>" + std::to_string(a.channels) + "</td><td>" +
                 std::to_string(a.keys) + "</td><td>" + esc(formatNumber(a.start)) + "</td><td>" + esc(formatNumber(a.end)) + "</td><td>" +
                 esc(a.rate.rate ? a.rate.rate->toString() : "irregular") + "</td></tr>\n";
        h += "</table>\n";
        if (!s.facts.skins.empty()) {
            h += "<table class=\"skins\"><tr><th>#</th><th>skin</th><th>joints</th></tr>\n";
            for (const SkinFacts& k : s.facts.skins)
                h += "<tr><td>" + std::to_string(k.index) + "</td><td>" + esc(k.name) + "</td><td>" + std::to_string(k.joints) + "</td></tr>\n";
            h += "</table>\n";
        }
        for (const std::string& w : s.facts.warnings) h += "<p class=\"warning\">" + esc(w) + "</p>\n";
        for (const std::string& p : s.panels) h += "<div class=\"plot\">\n" + p + "</div>\n";
        h += "</section>\n";
    }
    return h + "</body></html>\n";
}

}  // namespace retime
