#include "retime/report_page.hpp"

#include "report/html_escape.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "retime/decode.hpp"
#include "retime/encode.hpp"
#include "retime/evaluate.hpp"
#include "retime/format.hpp"
#include "retime/gltf_read.hpp"
#include "retime/inspect.hpp"
#include "retime/preview.hpp"
#include "report/plot_curves.hpp"

namespace retime {

namespace {

std::string esc(const std::string& s) { return escapeHtml(s); }

std::string fmt(double v, int digits = 4) { return formatNumber(std::abs(v) < 1e-300 ? 0.0 : v, digits); }

// A coordinate in tenths of a panel unit, as the shortest decimal ("12.3", "-.5", "7").
std::string tenths(long n) {
    std::string s = n < 0 ? "-" : "";
    const long a = std::labs(n);
    if (a / 10) s += std::to_string(a / 10);
    if (a % 10) s += "." + std::to_string(a % 10);
    else if (!(a / 10)) s += "0";
    return s;
}
std::string at1(double v) { return tenths(std::lround(v * 10)); }

// --- axes ------------------------------------------------------------------------------------------------

// Ticks at 1, 2 or 5 times a power of ten, about `want` of them, covering [lo, hi]; the axis range becomes
// the outer ticks.
struct Ticks {
    double lo = 0, hi = 1, step = 1;
    int decimals = 0;
    std::vector<double> at;
};
Ticks niceTicks(double lo, double hi, int want) {
    if (!(hi > lo)) {
        const double pad = std::max(std::abs(lo) * 0.05, 1e-6);
        lo -= pad, hi += pad;
    }
    const double raw = (hi - lo) / want, magnitude = std::pow(10.0, std::floor(std::log10(raw))), f = raw / magnitude;
    const double step = (f <= 1 ? 1 : f <= 2 ? 2 : f <= 5 ? 5 : 10) * magnitude;
    Ticks t;
    t.step = step;
    t.lo = std::floor(lo / step + 1e-9) * step;
    t.hi = std::ceil(hi / step - 1e-9) * step;
    if (!(t.hi > t.lo)) t.hi = t.lo + step;
    t.decimals = std::max(0, -int(std::floor(std::log10(step) + 1e-9)));
    for (long k = std::lround(t.lo / step); double(k) * step <= t.hi + step * 1e-6; ++k)
        t.at.push_back(double(k) * step);
    return t;
}
std::string tickLabel(double v, const Ticks& t) {
    // long runs of zeros ("0.000010") crowd the axis: such steps are written with an exponent
    if (t.decimals > 4 || std::abs(t.hi) >= 1e5) return std::abs(v) < t.step * 1e-6 ? "0" : formatNumber(v, 2);
    char b[48];
    std::snprintf(b, sizeof b, "%.*f", t.decimals, std::abs(v) < t.step * 1e-6 ? 0.0 : v);
    return b;
}

// --- curves ----------------------------------------------------------------------------------------------

// Panel geometry (viewBox units; the SVG is scaled to the page's width).
constexpr double kW = 1000, kLeft = 66, kRight = 18, kTop = 44, kH = 150, kStripGap = 12, kStripH = 56, kAxis = 18;
constexpr int kColumns = int(kW - kLeft - kRight);
const char* kColours[] = {"#d62728", "#2ca02c", "#1f77b4", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

struct Pixel {
    double x, y;
    bool keep;  // drawn exactly where it is (an extreme, the strip's reported maximum)
};

// The points of a polyline that differ from the straight line between their neighbours by more than
// `tolerance` (Douglas-Peucker between kept points, iterative).
std::vector<Pixel> simplify(const std::vector<Pixel>& p, double tolerance) {
    if (p.size() < 3) return p;
    std::vector<bool> keep(p.size(), false);
    keep.front() = keep.back() = true;
    for (std::size_t i = 0; i < p.size(); ++i) keep[i] = keep[i] || p[i].keep;
    std::vector<std::pair<std::size_t, std::size_t>> pending;
    for (std::size_t a = 0, b = 1; b < p.size(); ++b)
        if (keep[b]) pending.push_back({a, b}), a = b;
    while (!pending.empty()) {
        const auto [a, b] = pending.back();
        pending.pop_back();
        if (b <= a + 1) continue;
        const double dx = p[b].x - p[a].x, dy = p[b].y - p[a].y, len = std::hypot(dx, dy);
        double worst = -1;
        std::size_t at = a;
        for (std::size_t i = a + 1; i < b; ++i) {
            const double d = len > 0 ? std::abs(dy * (p[i].x - p[a].x) - dx * (p[i].y - p[a].y)) / len
                                     : std::hypot(p[i].x - p[a].x, p[i].y - p[a].y);
            if (d > worst) worst = d, at = i;
        }
        if (worst > tolerance) keep[at] = true, pending.push_back({a, at}), pending.push_back({at, b});
    }
    std::vector<Pixel> out;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (keep[i]) out.push_back(p[i]);
    return out;
}

// A path through the points: absolute move, then relative lines in tenths of a unit (the shortest text).
std::string pathData(const std::vector<Pixel>& pts) {
    std::string d;
    long px = 0, py = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const long x = std::lround(pts[i].x * 10), y = std::lround(pts[i].y * 10);
        if (i == 0) d += "M" + tenths(x) + " " + tenths(y) + "l";
        else if (x != px || y != py) {
            const std::string dx = tenths(x - px), dy = tenths(y - py);
            if (d.back() != 'l' && dx[0] != '-') d += ' ';
            d += dx;
            if (dy[0] != '-') d += ' ';
            d += dy;
        }
        px = x, py = y;
    }
    if (!d.empty() && d.back() == 'l') d += "0 0";
    return d;
}

// One curve as drawn: pixel columns, then simplified; its lowest and highest points kept exactly.
template <class MapY>
std::string curvePath(ColumnCurve& curve, double t0, double t1, MapY&& y) {
    const std::vector<Point>& pts = curve.points();
    std::vector<Pixel> px;
    px.reserve(pts.size());
    std::size_t lo = 0, hi = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        if (pts[i].v < pts[lo].v) lo = i;
        if (pts[i].v > pts[hi].v) hi = i;
        const bool pinned = curve.hasPinned() && pts[i].t == curve.pinned().t && pts[i].v == curve.pinned().v;
        px.push_back({kLeft + (pts[i].t - t0) / (t1 - t0) * (kW - kLeft - kRight), y(pts[i].v), pinned});
    }
    if (!px.empty()) px[lo].keep = px[hi].keep = true;
    return pathData(simplify(px, 0.1));
}

// --- one channel's panel ---------------------------------------------------------------------------------

struct Channel {
    std::string id, title, unit;  // unit of the deviation (ChannelReport::unit)
    const Track* source = nullptr;
    const Track* output = nullptr;         // null: not in the output (dropped, or the output is unknown)
    TimeMap map;                           // output time -> source time
    const Deviation* deviation = nullptr;  // the report's
    std::string note;                      // "dropped: ..."
};

bool isRotation(const Track& t) { return t.rotation && t.components == 4; }

std::vector<std::string> componentNames(const Track& t, const ReportPageOptions& o) {
    if (isRotation(t)) {
        if (o.rotationAngle) return {"angle"};
        if (o.rotations.representation == Representation::Euler) {
            const std::string axes = toString(o.rotations.order);
            return {axes.substr(0, 1), axes.substr(1, 1), axes.substr(2, 1)};
        }
        return {"qx", "qy", "qz", "qw"};
    }
    if (t.path == TargetPath::Weights) {
        std::vector<std::string> n;
        for (int i = 0; i < t.components; ++i) n.push_back("w" + std::to_string(i));
        return n;
    }
    if (t.components == 3) return {"x", "y", "z"};
    std::vector<std::string> n;
    for (int i = 0; i < t.components; ++i) n.push_back("c" + std::to_string(i));
    return n;
}

const char* valueAxis(const Track& t, const ReportPageOptions& o) {
    if (isRotation(t))
        return o.rotationAngle                                       ? "degrees to source"
               : o.rotations.representation == Representation::Euler ? "degrees"
                                                                     : "component";
    if (t.path == TargetPath::Scale) return "scale";
    if (t.path == TargetPath::Weights) return "weight";
    return "units";
}

const char* unitShort(const std::string& unit) {
    return unit == "degrees" ? "deg" : unit == "ratio" ? "ratio" : unit == "absolute" ? "abs" : "units";
}

// The distance between two values as deviation.hpp measures it for the track's kind.
double distance(const Track& t, const double* s, const double* o) {
    const int n = t.components;
    if (isRotation(t)) {
        const Quat a = glm::normalize(fromXYZW(s[0], s[1], s[2], s[3])),
                   b = glm::normalize(fromXYZW(o[0], o[1], o[2], o[3]));
        return angleBetween(a, b) * kDeg;
    }
    double w = 0;
    if (t.path == TargetPath::Scale) {
        for (int c = 0; c < n; ++c)
            w = std::max(w, std::abs(s[c]) > 1e-12 ? std::abs(o[c] / s[c] - 1.0) : std::abs(o[c] - s[c]));
        return w;
    }
    if (t.path == TargetPath::Weights) {
        for (int c = 0; c < n; ++c) w = std::max(w, std::abs(o[c] - s[c]));
        return w;
    }
    for (int c = 0; c < n; ++c) w += (o[c] - s[c]) * (o[c] - s[c]);
    return std::sqrt(w);
}

struct Drawn {
    std::vector<ColumnCurve> source, output;
    std::optional<ColumnCurve> strip;
    std::vector<std::pair<double, std::vector<double>>> outputKeys;  // (time, drawn values), one per column
    std::vector<double> sourceKeys;                                  // times on the panel's timeline
    double t0 = 0, t1 = 1;
};

Drawn sample(const Channel& ch, const ReportPageOptions& o) {
    const Track& s = *ch.source;
    const Track* out = ch.output;
    Drawn d;
    const double lo = out ? out->startTime() : ch.map.toOutput(s.startTime()),
                 hi = out ? out->endTime() : ch.map.toOutput(s.endTime());
    d.t0 = std::min(lo, hi), d.t1 = std::max(lo, hi) > d.t0 ? std::max(lo, hi) : d.t0 + 1;
    const bool angleOnly = isRotation(s) && o.rotationAngle;
    const std::size_t nc = componentNames(s, o).size();
    for (std::size_t c = 0; c < nc; ++c) {
        if (!angleOnly) d.source.emplace_back(d.t0, d.t1, kColumns);
        if (out) d.output.emplace_back(d.t0, d.t1, kColumns);
    }
    if (out && !angleOnly) d.strip.emplace(d.t0, d.t1, kColumns);
    const double sLo = std::min(s.startTime(), s.endTime()), sHi = std::max(s.startTime(), s.endTime());

    // Times: one per pixel column, every key of either curve, and the reported worst time.
    std::vector<double> times;
    times.reserve(std::size_t(kColumns) + 1 + s.keyCount() + (out ? out->keyCount() : 0) + 1);
    for (int i = 0; i <= kColumns; ++i) times.push_back(d.t0 + (d.t1 - d.t0) * i / kColumns);
    for (float t : s.times) {
        const double x = ch.map.toOutput(t);
        if (x >= d.t0 && x <= d.t1) times.push_back(x), d.sourceKeys.push_back(x);
    }
    if (out)
        for (float t : out->times) times.push_back(t);
    const bool pinWorst = ch.deviation && out && std::isfinite(ch.deviation->atTime);
    const double worstAt = pinWorst ? std::clamp(ch.deviation->atTime, d.t0, d.t1) : 0;
    if (pinWorst) times.push_back(worstAt);
    std::sort(times.begin(), times.end());
    times.erase(std::unique(times.begin(), times.end()), times.end());

    Cursor sc(s), oc(out ? *out : s);
    std::vector<double> sv(std::size_t(s.components)), ov(std::size_t(s.components));
    std::vector<double> sDrawn, oDrawn;
    std::size_t nextKey = 0;
    int lastKeyColumn = -1;
    for (double x : times) {
        const double sx = std::clamp(ch.map.toSource(x), sLo, sHi);
        sc.evaluate(sx, sv.data());
        if (out) oc.evaluate(x, ov.data());
        if (isRotation(s) && !angleOnly) {
            const Quat qs = glm::normalize(fromXYZW(sv[0], sv[1], sv[2], sv[3]));
            sDrawn = components(qs, o.rotations, sDrawn.empty() ? nullptr : &sDrawn);
            // the output's angles continuous with the source's at the same time, so the curves overlap
            if (out) oDrawn = components(glm::normalize(fromXYZW(ov[0], ov[1], ov[2], ov[3])), o.rotations, &sDrawn);
        } else if (angleOnly) {
            oDrawn = {out ? distance(s, sv.data(), ov.data()) : 0.0};
        } else {
            sDrawn = sv, oDrawn = ov;
        }
        for (std::size_t c = 0; c < d.source.size(); ++c) d.source[c].add(x, sDrawn[c]);
        const bool atWorst = pinWorst && x == worstAt;
        for (std::size_t c = 0; c < d.output.size(); ++c) {
            if (angleOnly && atWorst) d.output[c].pin(x, ch.deviation->max);
            else d.output[c].add(x, oDrawn[c]);
        }
        if (d.strip) {
            if (atWorst) d.strip->pin(x, ch.deviation->max);
            else d.strip->add(x, distance(s, sv.data(), ov.data()));
        }
        if (out) {
            while (nextKey < out->keyCount() && double(out->times[nextKey]) < x) ++nextKey;
            if (nextKey < out->keyCount() && double(out->times[nextKey]) == x) {
                const int column = pixelColumn(x, d.t0, d.t1, kColumns);
                if (column != lastKeyColumn) d.outputKeys.push_back({x, oDrawn}), lastKeyColumn = column;
            }
        }
    }
    return d;
}

// A panel's layout once its curves are sampled: the value and time axes, and where each area sits.
struct Frame {
    Drawn d;
    Ticks yt, xt;
    bool strip = false, angleOnly = false;
    double plotBottom = kTop + kH, stripTop = kTop + kH + kStripGap, axisY = 0, height = 0;

    double X(double t) const { return kLeft + (t - d.t0) / (d.t1 - d.t0) * (kW - kLeft - kRight); }
    double Y(double v) const { return kTop + (yt.hi - v) / (yt.hi - yt.lo) * kH; }
};

Frame frameOf(const Channel& ch, const ReportPageOptions& o) {
    Frame f;
    f.d = sample(ch, o);
    const Track& s = *ch.source;
    f.strip = f.d.strip.has_value();
    f.angleOnly = isRotation(s) && o.rotationAngle;
    f.axisY = f.strip ? f.stripTop + kStripH : f.plotBottom;
    f.height = f.axisY + kAxis + 8;
    double lo = 1e300, hi = -1e300;
    for (const ColumnCurve& c : f.d.source) lo = std::min(lo, c.lo()), hi = std::max(hi, c.hi());
    for (const ColumnCurve& c : f.d.output) lo = std::min(lo, c.lo()), hi = std::max(hi, c.hi());
    if (lo > hi) lo = 0, hi = 1;
    // an angle to the source is never negative: its axis starts at 0
    if (f.angleOnly) lo = 0;
    f.yt = niceTicks(lo, hi, 4), f.xt = niceTicks(f.d.t0, f.d.t1, 8);
    return f;
}

// The legend: line styles, then the components' colours.
void legendSvg(std::string& g, const Channel& ch, const Frame& f, const std::vector<std::string>& names) {
    double lx = kLeft;
    const double ly = 32;
    auto legend = [&](const std::string& mark, const std::string& label) {
        g += mark + "<text x=\"" + at1(lx + 24) + "\" y=\"" + at1(ly + 4) + "\">" + esc(label) + "</text>";
        lx += 30 + 6.2 * double(label.size()) + 14;
    };
    if (!f.angleOnly)
        legend("<path d=\"M" + at1(lx) + " " + at1(ly) + "h20\" stroke=\"#333\" stroke-width=\"1.6\"/>",
               "source (solid)");
    if (ch.output) {
        legend("<path d=\"M" + at1(lx) + " " + at1(ly) +
                   "h20\" stroke=\"#333\" stroke-width=\"1.6\" stroke-dasharray=\"5 3\"/>",
               f.angleOnly ? "angle between output and source (dashed)" : "output (dashed)");
        legend("<path d=\"M" + at1(lx + 10) + " " + at1(ly) +
                   "h0\" stroke=\"#333\" stroke-width=\"4\" stroke-linecap=\"round\"/>",
               "output keys");
    }
    legend("<path d=\"M" + at1(lx + 10) + " " + at1(ly - 5) + "v10\" stroke=\"#777\"/>", "source keys");
    if (!f.angleOnly)
        for (std::size_t c = 0; c < names.size(); ++c) {
            g += "<text x=\"" + at1(lx) + "\" y=\"" + at1(ly + 4) + "\" fill=\"" + kColours[c % 8] +
                 "\" font-weight=\"bold\">" + esc(names[c]) + "</text>";
            lx += 8 + 7 * double(names[c].size());
        }
}

// The grid, the value ticks and the time ticks below the lowest area.
void axesSvg(std::string& g, const Track& s, const Frame& f, const ReportPageOptions& o) {
    const Drawn& d = f.d;
    g += "<g stroke=\"#e6e6e6\">";
    for (double v : f.yt.at) g += "<path d=\"M" + at1(kLeft) + " " + at1(f.Y(v)) + "H" + at1(kW - kRight) + "\"/>";
    for (double t : f.xt.at)
        if (t >= d.t0 - 1e-12 && t <= d.t1 + 1e-12)
            g += "<path d=\"M" + at1(f.X(t)) + " " + at1(kTop) + "V" + at1(f.axisY) + "\"/>";
    g += "</g><rect x=\"" + at1(kLeft) + "\" y=\"" + at1(kTop) + "\" width=\"" + at1(kW - kLeft - kRight) +
         "\" height=\"" + at1(kH) + "\" fill=\"none\" stroke=\"#888\"/><g text-anchor=\"end\">";
    for (double v : f.yt.at)
        g += "<text x=\"" + at1(kLeft - 5) + "\" y=\"" + at1(f.Y(v) + 4) + "\">" + tickLabel(v, f.yt) + "</text>";
    g += "</g><text x=\"12\" y=\"" + at1(kTop + kH / 2) + "\" transform=\"rotate(-90 12 " + at1(kTop + kH / 2) +
         ")\" text-anchor=\"middle\">" + valueAxis(s, o) + "</text>";
    // a label that would pass the right edge ends there instead
    for (double t : f.xt.at) {
        if (t < d.t0 - 1e-12 || t > d.t1 + 1e-12) continue;
        const std::string label = tickLabel(t, f.xt) + (t == f.xt.at.back() || f.X(t) + 40 > kW - kRight ? " s" : "");
        const double half = 3.1 * double(label.size());
        const char* anchor = f.X(t) + half > kW - 2 ? "end" : f.X(t) - half < kLeft - 30 ? "start" : "middle";
        const double x = std::string(anchor) == "end" ? kW - 2 : f.X(t);
        g += "<text x=\"" + at1(x) + "\" y=\"" + at1(f.axisY + 13) + "\" text-anchor=\"" + anchor + "\">" + label +
             "</text>";
    }
    if (f.xt.at.empty() || f.xt.at.back() + 1e-12 < d.t1 || f.X(f.xt.at.back()) + 40 <= kW - kRight)
        g += "<text x=\"" + at1(kW - 2) + "\" y=\"" + at1(f.axisY + 13) +
             "\" text-anchor=\"end\" fill=\"#666\">s</text>";
}

// Source key ticks along the bottom of the plot, the curves, and the output's key markers.
void curvesSvg(std::string& g, const Channel& ch, Frame& f, const std::vector<std::string>& names) {
    Drawn& d = f.d;
    auto Y = [&](double v) { return f.Y(v); };
    if (!d.sourceKeys.empty()) {
        std::vector<Pixel> ticks;
        int last = -1;
        for (double t : d.sourceKeys) {
            const int c = pixelColumn(t, d.t0, d.t1, kColumns);
            if (c != last) ticks.push_back({f.X(t), f.plotBottom, false}), last = c;
        }
        std::string p;
        for (const Pixel& k : ticks) p += "M" + at1(k.x) + " " + at1(k.y) + "v-5";
        g += "<path class=\"source-keys\" d=\"" + p + "\" stroke=\"#777\"/>";
    }
    for (std::size_t c = 0; c < names.size(); ++c) {
        const std::string colour = f.angleOnly ? "#444" : kColours[c % 8];
        if (c < d.source.size())
            g += "<path class=\"curve source\" d=\"" + curvePath(d.source[c], d.t0, d.t1, Y) +
                 "\" fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"1.5\"/>";
        if (c < d.output.size())
            g += "<path class=\"curve output\" d=\"" + curvePath(d.output[c], d.t0, d.t1, Y) +
                 "\" fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"1.5\" stroke-dasharray=\"5 3\"/>";
        if (!d.outputKeys.empty()) {
            std::string p;
            for (const auto& [t, v] : d.outputKeys) p += "M" + at1(f.X(t)) + " " + at1(f.Y(v[c])) + "h0";
            g += "<path class=\"keys\" d=\"" + p + "\" stroke=\"" + colour +
                 "\" stroke-width=\"3.5\" stroke-linecap=\"round\"/>";
        }
    }
    if (f.angleOnly && ch.deviation && ch.output) {
        g += "<circle class=\"worst\" cx=\"" + at1(f.X(std::clamp(ch.deviation->atTime, d.t0, d.t1))) + "\" cy=\"" +
             at1(f.Y(ch.deviation->max)) + "\" r=\"4\" fill=\"none\" stroke=\"#d62728\" stroke-width=\"2\"/>";
    }
}

// The strip under the curves: the deviation from the source over time, its reported maximum marked.
void stripSvg(std::string& g, const Channel& ch, Frame& f) {
    Drawn& d = f.d;
    const double stripTop = f.stripTop;
    const double reported = ch.deviation ? ch.deviation->max : 0;
    const Ticks st = niceTicks(0, std::max({reported, d.strip->hi(), 1e-12}), 2);
    auto YS = [&](double v) { return stripTop + kStripH - v / st.hi * kStripH; };
    g += "<rect x=\"" + at1(kLeft) + "\" y=\"" + at1(stripTop) + "\" width=\"" + at1(kW - kLeft - kRight) +
         "\" height=\"" + at1(kStripH) + "\" fill=\"#fafafa\" stroke=\"#888\"/>";
    g += "<g stroke=\"#e6e6e6\">";
    for (double v : st.at)
        if (v > 0 && v < st.hi) g += "<path d=\"M" + at1(kLeft) + " " + at1(YS(v)) + "H" + at1(kW - kRight) + "\"/>";
    g += "</g><path class=\"zero\" d=\"M" + at1(kLeft) + " " + at1(YS(0)) + "H" + at1(kW - kRight) +
         "\" stroke=\"#555\" stroke-width=\"1.2\"/>";
    g += "<g text-anchor=\"end\">";
    for (double v : st.at)
        g += "<text x=\"" + at1(kLeft - 5) + "\" y=\"" + at1(YS(v) + 4) + "\">" + tickLabel(v, st) + "</text>";
    g += "</g><text x=\"12\" y=\"" + at1(stripTop + kStripH / 2) + "\" transform=\"rotate(-90 12 " +
         at1(stripTop + kStripH / 2) + ")\" text-anchor=\"middle\">" + unitShort(ch.unit) + "</text>";
    g += "<path class=\"difference\" d=\"" + curvePath(*d.strip, d.t0, d.t1, YS) +
         "\" fill=\"none\" stroke=\"#444\" stroke-width=\"1.2\"/>";
    std::string label = "deviation from the source (" + ch.unit + ")";
    if (ch.deviation) {
        const double x = f.X(std::clamp(ch.deviation->atTime, d.t0, d.t1));
        g +=
            "<circle class=\"worst\" cx=\"" + at1(x) + "\" cy=\"" + at1(YS(reported)) + "\" r=\"4\" fill=\"#d62728\"/>";
        label += ", max " + fmt(reported) + " " + unitShort(ch.unit) + " at " + fmt(ch.deviation->atTime) + " s";
    }
    g += "<text class=\"strip-label\" x=\"" + at1(kLeft + 6) + "\" y=\"" + at1(stripTop + 12) + "\" fill=\"#333\">" +
         esc(label) + "</text>";
}

std::string panelSvg(const Channel& ch, const ReportPageOptions& o) {
    Frame f = frameOf(ch, o);
    const std::vector<std::string> names = componentNames(*ch.source, o);
    std::string g;
    g.reserve(16384);
    g += "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"panel\" viewBox=\"0 0 " + at1(kW) + " " + at1(f.height) +
         "\" font-family=\"sans-serif\" font-size=\"11\" role=\"img\" aria-label=\"" + esc(ch.title) + "\">";
    g += "<text x=\"" + at1(kLeft) + "\" y=\"15\" font-size=\"13\" font-weight=\"bold\">" + esc(ch.title) + "</text>";
    legendSvg(g, ch, f, names);
    axesSvg(g, *ch.source, f, o);
    curvesSvg(g, ch, f, names);
    if (f.strip) stripSvg(g, ch, f);
    g += "</svg>";
    return g;
}

// --- the page --------------------------------------------------------------------------------------------

struct Ranked {
    std::size_t file;
    const AnimationReport* animation;
    const ChannelReport* channel;
    std::string id;
};

std::string animationLabel(const AnimationReport& a) {
    return "animation " + std::to_string(a.index) + (a.name.empty() ? "" : " '" + a.name + "'");
}
std::string channelLabel(const ChannelReport& c) {
    const std::string node = c.node < 0 ? "" : c.nodeName.empty() ? "node " + std::to_string(c.node) : c.nodeName;
    return (node.empty() ? "" : node + " ") + (c.pointer.empty() ? toString(c.path) : c.pointer);
}
std::string panelId(std::size_t file, int animation, int channel) {
    return "f" + std::to_string(file) + "-a" + std::to_string(animation) + "-c" + std::to_string(channel);
}

struct Totals {
    std::size_t animations = 0, selected = 0, channels = 0, keysIn = 0, keysOut = 0, flips = 0;
    Repairs repairs;
    const ChannelReport* worstRotation = nullptr;
    const AnimationReport* worstRotationAnimation = nullptr;
    const SkinDeviation* worstSkin = nullptr;
};
Totals totalsOf(const FileReport& r) {
    Totals t;
    t.animations = r.animations.size();
    t.repairs += r.documentRepairs;
    for (const AnimationReport& a : r.animations) {
        t.selected += a.selected;
        for (const ChannelReport& c : a.channels) {
            ++t.channels, t.keysIn += c.keysIn, t.keysOut += c.keysOut, t.flips += std::size_t(c.flipsFixed);
            t.repairs += c.repairs;
            if (c.deviation && std::string(c.unit()) == "degrees" &&
                (!t.worstRotation || c.deviation->max > t.worstRotation->deviation->max))
                t.worstRotation = &c, t.worstRotationAnimation = &a;
        }
        if (a.pose)
            for (const SkinDeviation& s : a.pose->skins)
                if (!t.worstSkin || s.max > t.worstSkin->max) t.worstSkin = &s;
    }
    return t;
}

std::string repairsText(const Repairs& r) { return r.any() ? esc(describeRepairs(r)) : "none"; }

// The document the output would be: the written file, or the source with the curves a gate stopped.
std::optional<Document> outputDocument(const ReportPageFile& f, const ReadBoundary& read, std::size_t* bytesOut) {
    if (!f.report) return std::nullopt;
    if (f.report->written) return readDocument(f.output, read);
    if (!f.report->gateOutput) return std::nullopt;
    Document doc = readDocument(f.input, read);
    *bytesOut = encodeAnimations(doc, *f.report->gateOutput);
    // As a reader would see it: the encoder writes some counts as signed numbers, which the decoder's
    // checks (made for parsed files, where they are unsigned) refuse.
    doc.json = Json::parse(doc.json.dump());
    return doc;
}

TimeMap timeMapFor(const Document& src, std::size_t a, const ReportPageOptions& o) {
    if (!o.job || !o.job->retime || channelCount(src, a) == 0) return {};
    // the clip's range over all its channels, as the resample saw it
    const auto [start, end] = clipTimes(src, a, o.job->repairTimes).range(o.job->repair);
    return planRetime(start, end, o.job->timing).map;
}

const char* kScript =
    "<script>(function(){"
    // a link to a panel opens its <details>
    "function open(){var h=decodeURIComponent(location.hash.slice(1));var e=h&&document.getElementById(h);"
    "if(e&&e.tagName==='DETAILS'){e.open=true;e.scrollIntoView();}}window.addEventListener('hashchange',open);open();"
    // sortable tables: click a header; numbers sort by data-v
    "document.querySelectorAll('table.sortable th').forEach(function(th,i){th.addEventListener('click',function(){"
    "var "
    "tb=th.closest('table').tBodies[0],rows=Array.prototype.slice.call(tb.rows),d=th.dataset.dir==='desc'?1:-1;th."
    "dataset.dir=d<0?'desc':'asc';"
    "rows.sort(function(a,b){var x=a.cells[i],y=b.cells[i],p=parseFloat(x.dataset.v),q=parseFloat(y.dataset.v);"
    "if(!isNaN(p)&&!isNaN(q))return d*(p-q);return d*x.textContent.localeCompare(y.textContent);});"
    "rows.forEach(function(r){tb.appendChild(r);});});});})();</script>\n";

const char* kStyle =
    "body{font-family:sans-serif;margin:16px "
    "24px;color:#222;max-width:none}h1{font-size:22px}h2{font-size:18px;margin-top:28px}"
    "h3{font-size:15px}table{border-collapse:collapse;margin:6px 0 14px}td,th{border:1px solid #ccc;padding:3px "
    "8px;text-align:left}"
    "th{background:#f2f2f2}table.sortable th{cursor:pointer}td.n{text-align:right;font-variant-numeric:tabular-nums}"
    ".verdict{padding:10px 14px;border-radius:6px;margin:8px 0 16px}.verdict h2{margin:0 0 "
    "4px}.pass{background:#e8f5e9;border:1px solid #7cb342}"
    ".fail{background:#fdecea;border:1px solid #e53935}.nogate{background:#f3f3f3;border:1px solid "
    "#aaa}.status-fail{color:#b71c1c;font-weight:bold}"
    ".status-pass{color:#2e7d32;font-weight:bold}.warning{color:#9a5b00}details.channel{margin:4px "
    "0}details.channel>summary{cursor:pointer;padding:2px 0}"
    "svg.panel{width:100%;height:auto;display:block}.plot{margin:4px 0 10px}";

// --- the page's parts, in page order ----------------------------------------------------------------------

// What the page says about the run before any file: per file its totals, the run's worst rotation
// channels (the ten that open their panels), and how many files failed or were measured.
struct Run {
    std::vector<Totals> totals;
    std::vector<Ranked> ranked;
    std::size_t failed = 0, gateFailed = 0, measured = 0;
};

Run summarize(const std::vector<ReportPageFile>& files) {
    Run run;
    run.totals.resize(files.size());
    for (std::size_t i = 0; i < files.size(); ++i) {
        run.failed += !files[i].error.empty();
        run.gateFailed += files[i].gateFailed;
        if (!files[i].report) continue;
        ++run.measured;
        run.totals[i] = totalsOf(*files[i].report);
        for (const AnimationReport& a : files[i].report->animations)
            for (const ChannelReport& c : a.channels)
                if (c.deviation && std::string(c.unit()) == "degrees")
                    run.ranked.push_back({i, &a, &c, panelId(i, a.index, c.channel)});
    }
    // stable: among equal deviations, the order of the files and their channels
    std::stable_sort(run.ranked.begin(), run.ranked.end(), [](const Ranked& a, const Ranked& b) {
        return a.channel->deviation->max > b.channel->deviation->max;
    });
    if (run.ranked.size() > 10) run.ranked.resize(10);
    return run;
}

// The verdict, from the gates' own messages: failed (and which files), passed the gates, or no gate set.
std::string verdictSection(const std::vector<ReportPageFile>& files, const Run& run, const ReportPageOptions& o) {
    const JobOptions* job = o.job;
    const bool gates = job && (job->maxErrorDegrees || job->maxVertexError);
    std::string gateText;
    if (job && job->maxErrorDegrees)
        gateText += o.optionName("maxErrorDegrees") + " " + fmt(*job->maxErrorDegrees) + " degrees";
    if (job && job->maxVertexError)
        gateText += (gateText.empty() ? "" : ", ") + o.optionName("maxVertexError") + " " +
                    (job->maxVertexRelative ? fmt(100.0 * *job->maxVertexError) + " % of the skin"
                                            : fmt(*job->maxVertexError) + " units");
    if (run.failed) {
        std::string verdict =
            "<section id=\"verdict\" class=\"verdict fail\"><h2>Failed</h2><p>" + std::to_string(run.failed) + " of " +
            std::to_string(files.size()) + (files.size() == 1 ? " file" : " files") + " failed" +
            (run.gateFailed ? " (" + std::to_string(run.gateFailed) + " stopped by a gate: " + esc(gateText) + ")"
                            : "") +
            ":</p><ul>";
        for (std::size_t i = 0; i < files.size(); ++i)
            if (!files[i].error.empty())
                verdict += "<li><a href=\"#file-" + std::to_string(i) + "\">" + esc(files[i].input.string()) +
                           "</a>: " + esc(withOptionNames(files[i].error, o.optionName)) + "</li>";
        return verdict + "</ul></section>\n";
    }
    if (gates)
        return "<section id=\"verdict\" class=\"verdict pass\"><h2>Passed</h2><p>Every file is within " +
               esc(gateText) + ".</p></section>\n";
    return "<section id=\"verdict\" class=\"verdict nogate\"><h2>Written, no gate set</h2><p>No " +
           esc(o.optionName("maxErrorDegrees")) + " or " + esc(o.optionName("maxVertexError")) +
           " was given; the largest deviations are below.</p></section>\n";
}

// Every file, sortable: data-v holds the number a column sorts by (-1 where there is none).
std::string filesTable(const std::vector<ReportPageFile>& files, const Run& run) {
    std::string body =
        "<h2 id=\"files\">Files</h2>\n<table class=\"sortable files\"><thead><tr><th>file</th><th>status</th><th>max "
        "rotation deviation (deg)</th>"
        "<th>max vertex deviation (units)</th><th>(% of the skin)</th><th>keys in</th><th>keys "
        "out</th></tr></thead><tbody>\n";
    for (std::size_t i = 0; i < files.size(); ++i) {
        const ReportPageFile& f = files[i];
        const Totals& t = run.totals[i];
        const bool ok = f.error.empty();
        const std::string rot = t.worstRotation ? fmt(t.worstRotation->deviation->max) : "";
        body += "<tr><td><a href=\"#file-" + std::to_string(i) + "\">" + esc(f.input.string()) +
                "</a></td><td class=\"" +
                (ok ? "status-pass\" data-v=\"0\">" + std::string(f.report && f.report->written ? "written" : "ok")
                    : "status-fail\" data-v=\"1\">" + std::string(f.gateFailed ? "failed (gate)" : "failed")) +
                "</td><td class=\"n\" data-v=\"" + (t.worstRotation ? fmt(t.worstRotation->deviation->max, 9) : "-1") +
                "\">" + rot + "</td>";
        body += "<td class=\"n\" data-v=\"" + (t.worstSkin ? fmt(t.worstSkin->max, 9) : "-1") + "\">" +
                (t.worstSkin ? fmt(t.worstSkin->max) : "") + "</td><td class=\"n\" data-v=\"" +
                (t.worstSkin ? fmt(100 * t.worstSkin->relative(), 9) : "-1") + "\">" +
                (t.worstSkin ? fmt(100 * t.worstSkin->relative()) : "") + "</td>";
        body += "<td class=\"n\" data-v=\"" + std::to_string(t.keysIn) + "\">" +
                (f.report ? std::to_string(t.keysIn) : "") + "</td><td class=\"n\" data-v=\"" +
                std::to_string(t.keysOut) + "\">" + (f.report ? std::to_string(t.keysOut) : "") + "</td></tr>\n";
    }
    return body + "</tbody></table>\n";
}

// The worst rotation channels of the run, each linking to its panel.
std::string worstTable(const std::vector<ReportPageFile>& files, const Run& run, const ReportPageOptions& o) {
    std::string body = "<h2 id=\"worst\">Worst channels</h2>\n";
    if (run.ranked.empty()) return body + "<p>No rotation channel was measured.</p>\n";
    body += "<p>Rotation channels by their largest angle to the source (what " + esc(o.optionName("maxErrorDegrees")) +
            " gates). Each links to its panel.</p>\n"
            "<table class=\"worst\"><thead><tr><th>#</th><th>channel</th><th>max deviation</th><th>at (output "
            "time)</th><th>file</th></tr></thead><tbody>\n";
    for (std::size_t k = 0; k < run.ranked.size(); ++k) {
        const Ranked& r = run.ranked[k];
        body += "<tr><td class=\"n\">" + std::to_string(k + 1) + "</td><td><a class=\"channel-link\" href=\"#" + r.id +
                "\">" + esc(animationLabel(*r.animation) + ", " + channelLabel(*r.channel)) +
                "</a></td><td class=\"n\">" + fmt(r.channel->deviation->max) + " deg" +
                (r.channel->exceedsMaxError ? " (over " + esc(o.optionName("maxErrorDegrees")) + ")" : "") +
                "</td><td class=\"n\">" + fmt(r.channel->deviation->atTime) + " s</td><td>" +
                esc(files[r.file].input.string()) + "</td></tr>\n";
    }
    return body + "</tbody></table>\n";
}

// A file's facts: status, counts, sizes, and its worst deviation of each kind, each in its own unit.
std::string factsTable(const FileReport& r, const Totals& t, std::size_t bytesOut, const ReportPageFile& f) {
    std::string body = "<table class=\"facts\"><tbody>";
    auto row = [&](const std::string& k, const std::string& v) {
        body += "<tr><th>" + k + "</th><td>" + v + "</td></tr>";
    };
    row("status", r.written ? "written" : f.gateFailed ? "not written: stopped by a gate" : "not written");
    row("animations", std::to_string(t.selected) + " of " + std::to_string(t.animations) + " retimed");
    row("channels", std::to_string(t.channels));
    row("keys", std::to_string(t.keysIn) + " &rarr; " + std::to_string(t.keysOut));
    if (r.animationBytesIn || bytesOut)
        row("animation data", formatBytes(double(r.animationBytesIn)) + " &rarr; " + formatBytes(double(bytesOut)) +
                                  (r.written ? "" : " (as it would be written)"));
    if (t.worstRotation)
        row("max rotation deviation",
            fmt(t.worstRotation->deviation->max) + " deg (" +
                esc(animationLabel(*t.worstRotationAnimation) + ", " + channelLabel(*t.worstRotation)) + ", at " +
                fmt(t.worstRotation->deviation->atTime) + " s)");
    for (const char* unit : {"units", "ratio", "absolute"}) {
        const ChannelReport* w = nullptr;
        const AnimationReport* wa = nullptr;
        for (const AnimationReport& a : r.animations)
            for (const ChannelReport& c : a.channels)
                if (c.deviation && std::string(c.unit()) == unit && (!w || c.deviation->max > w->deviation->max))
                    w = &c, wa = &a;
        if (w)
            row(std::string("max ") +
                    (std::string(unit) == "units"   ? "translation"
                     : std::string(unit) == "ratio" ? "scale"
                                                    : "weights") +
                    " deviation",
                fmt(w->deviation->max) + " " + unit + " (" + esc(animationLabel(*wa) + ", " + channelLabel(*w)) + ")");
    }
    row("hemisphere flips fixed", std::to_string(t.flips));
    row("repairs", repairsText(t.repairs));
    return body + "</tbody></table>\n";
}

// Per skin, its largest vertex deviation over the file's animations (and whether any went over the gate).
std::string skinsTable(const FileReport& r, const ReportPageOptions& o) {
    struct SkinRow {
        const SkinDeviation* d;
        const AnimationReport* a;
        bool exceeds;
    };
    std::vector<SkinRow> skins;
    for (const AnimationReport& a : r.animations) {
        if (!a.pose) continue;
        for (std::size_t k = 0; k < a.pose->skins.size(); ++k) {
            const SkinDeviation& s = a.pose->skins[k];
            const bool exceeds = k < a.skinExceeds.size() && a.skinExceeds[k];
            auto it = std::find_if(skins.begin(), skins.end(), [&](const SkinRow& x) { return x.d->skin == s.skin; });
            if (it == skins.end()) skins.push_back({&s, &a, exceeds});
            else if (s.max > it->d->max) *it = {&s, &a, exceeds || it->exceeds};
            else it->exceeds = it->exceeds || exceeds;
        }
    }
    if (skins.empty()) return "";
    std::string body =
        "<table class=\"skins\"><thead><tr><th>skin</th><th>max vertex deviation</th><th>% of the "
        "skin</th><th>at</th><th>animation</th>"
        "<th>vertex</th><th>joint</th></tr></thead><tbody>";
    for (const SkinRow& s : skins)
        body += "<tr><td>" + std::to_string(s.d->skin) + (s.d->name.empty() ? "" : " '" + esc(s.d->name) + "'") +
                "</td><td class=\"n\">" + fmt(s.d->max) + " units" +
                (s.exceeds ? " (over " + esc(o.optionName("maxVertexError")) + ")" : "") + "</td><td class=\"n\">" +
                fmt(100 * s.d->relative()) + " % of " + fmt(s.d->diagonal) + "</td><td class=\"n\">" +
                fmt(s.d->atTime) + " s</td><td>" + esc(animationLabel(*s.a)) + "</td><td class=\"n\">" +
                std::to_string(s.d->vertex) + "</td><td>" +
                (s.d->joint >= 0 ? "node " + std::to_string(s.d->joint) : "") + "</td></tr>";
    return body + "</tbody></table>\n";
}

// The 3D player: source and output side by side, opened at the animation of the worst skin.
std::string previewDetails(const Document& src, const Document* out, const ReportPageFile& f, const Totals& t,
                           bool only, const ReportPageOptions& o) {
    const FileReport& r = *f.report;
    PreviewData pd;
    pd.files.push_back(previewFile(src, "source: " + f.input.filename().string()));
    if (out)
        pd.files.push_back(
            previewFile(*out, (r.written ? "output: " : "output (not written): ") + f.output.filename().string()));
    for (std::size_t a = 0; a < animationCount(src); ++a) pd.maps.push_back(timeMapFor(src, a, o));
    for (const AnimationReport& a : r.animations)
        if (a.pose)
            for (const SkinDeviation& s : a.pose->skins)
                pd.skins.push_back({a.index, s.skin, s.name, s.max, s.diagonal, s.atTime});
    if (t.worstSkin)
        for (const AnimationReport& a : r.animations)
            if (a.pose)
                for (const SkinDeviation& s : a.pose->skins)
                    if (&s == t.worstSkin) pd.animation = a.index;
    return std::string("<details class=\"preview\"") + (only ? " open" : "") + "><summary>3D preview</summary>" +
           playerElement(pd) + "</details>\n";
}

// One channel's collapsible panel; open when it is among the run's worst or over the gate.
std::string channelDetails(Channel& ch, const ChannelReport& c, const std::vector<std::string>& openIds,
                           const ReportPageOptions& o) {
    const bool open = std::find(openIds.begin(), openIds.end(), ch.id) != openIds.end() || c.exceedsMaxError;
    std::string summary = esc(channelLabel(c)) + " <small>(" + toString(c.interpolationIn) + ", " +
                          std::to_string(c.keysIn) + " &rarr; " + std::to_string(c.keysOut) + " keys";
    if (c.deviation)
        summary +=
            ", max " + fmt(c.deviation->max) + " " + unitShort(ch.unit) + " at " + fmt(c.deviation->atTime) + " s";
    if (c.exceedsMaxError) summary += ", over " + esc(o.optionName("maxErrorDegrees"));
    summary += ")</small>";
    std::string body = "<details class=\"channel\" id=\"" + ch.id + "\"" + (open ? " open" : "") + "><summary>" +
                       summary + "</summary>";
    if (!ch.note.empty()) body += "<p>" + esc(ch.note) + "</p>";
    return body + "<div class=\"plot\">" + panelSvg(ch, o) + "</div></details>\n";
}

// A panel per channel of each selected animation. Dropped channels are not in the output, so the
// output's channel index is the report's less the dropped ones before it.
std::string animationPanels(const Document& src, const Document* out, const FileReport& r, std::size_t file,
                            const std::vector<std::string>& openIds, const ReportPageOptions& o,
                            std::size_t& panelCount) {
    std::string body;
    for (const AnimationReport& a : r.animations) {
        if (!a.selected) continue;
        const std::size_t ai = std::size_t(a.index);
        DecodeOptions decodeOptions{o.job && o.job->repair,
                                    clipTimes(src, ai, o.job ? o.job->repairTimes : std::nullopt).shift()};
        decodeOptions.rebuildTimes = o.job ? o.job->repairTimes : std::nullopt;
        body += "<h3>" + esc(animationLabel(a)) + "</h3>\n";
        const TimeMap map = timeMapFor(src, ai, o);
        std::size_t dropped = 0;
        for (const ChannelReport& c : a.channels) {
            const std::size_t ci = std::size_t(c.channel);
            if (c.repairs.droppedChannels) {  // `repair` left it out: its key times are not finite
                ++dropped;
                continue;
            }
            const Track s = decodeChannel(src, ai, ci, decodeOptions);
            std::optional<Track> ot;
            Channel ch;
            if (out && !c.dropped) {
                const std::size_t oc = ci - dropped;
                if (ai < animationCount(*out) && oc < channelCount(*out, ai)) ot = decodeChannel(*out, ai, oc);
            }
            if (c.dropped) ++dropped, ch.note = "dropped from the output: it holds its node's rest value";
            ch.id = panelId(file, a.index, c.channel);
            ch.title = animationLabel(a) + " - channel " + std::to_string(c.channel) + ": " + channelLabel(c);
            ch.unit = c.unit();
            ch.source = &s;
            ch.output = ot ? &*ot : nullptr;
            ch.map = map;
            ch.deviation = c.deviation ? &*c.deviation : nullptr;
            body += channelDetails(ch, c, openIds, o);
            ++panelCount;
        }
    }
    return body;
}

// A file's section: its error, facts, skins, the notes from inspecting it, the player and the panels.
std::string fileSection(const std::vector<ReportPageFile>& files, std::size_t i, const Run& run,
                        const std::vector<std::string>& openIds, const ReportPageOptions& o, std::size_t& panelCount,
                        bool& anyPlayer) {
    const ReadBoundary read = o.job ? o.job->read : ReadBoundary{};
    const ReportPageFile& f = files[i];
    std::string body = "<section class=\"file\" id=\"file-" + std::to_string(i) + "\"><h2>" + esc(f.input.string()) +
                       " &rarr; " + esc(f.output.string()) + "</h2>\n";
    if (!f.error.empty()) body += "<p class=\"status-fail\">" + esc(withOptionNames(f.error, o.optionName)) + "</p>\n";
    if (!f.report) return body + "<p>Nothing was measured for this file.</p></section>\n";
    const FileReport& r = *f.report;
    const Totals& t = run.totals[i];
    const Document src = readDocument(f.input, read);
    std::size_t bytesOut = r.animationBytesOut;
    std::optional<Document> out = outputDocument(f, read, &bytesOut);
    body += factsTable(r, t, bytesOut, f);
    body += skinsTable(r, o);
    const DocumentFacts facts = inspectDocument(src);
    if (!facts.warnings.empty()) {
        body += "<details class=\"inspect\"><summary>" + std::to_string(facts.warnings.size()) +
                " notes from inspecting the source</summary>";
        for (const std::string& w : facts.warnings) body += "<p class=\"warning\">" + esc(w) + "</p>";
        body += "</details>\n";
    }
    if (!out) body += "<p>The output's curves were not kept: the panels show the source alone.</p>\n";
    if (o.preview) {
        body += previewDetails(src, out ? &*out : nullptr, f, t, files.size() == 1, o);
        anyPlayer = true;
    }
    body += animationPanels(src, out ? &*out : nullptr, r, i, openIds, o, panelCount);
    return body + "</section>\n";
}

}  // namespace

std::string reportPage(const std::vector<ReportPageFile>& files, const ReportPageOptions& o) {
    const Run run = summarize(files);
    std::vector<std::string> openIds;
    for (const Ranked& r : run.ranked) openIds.push_back(r.id);
    std::string body = verdictSection(files, run, o) + filesTable(files, run) + worstTable(files, run, o);
    // the body first: the page's <body> tag carries the number of panels, known once they are drawn
    std::size_t panelCount = 0;
    bool anyPlayer = false;
    for (std::size_t i = 0; i < files.size(); ++i)
        body += fileSection(files, i, run, openIds, o, panelCount, anyPlayer);
    std::string h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + esc(o.title) +
                    "</title>\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<style>" +
                    kStyle + (o.preview ? playerStyle() : std::string()) + "</style></head>\n";
    h += "<body data-plots=\"" + std::to_string(panelCount) + "\" data-files=\"" + std::to_string(files.size()) +
         "\" data-measured=\"" + std::to_string(run.measured) + "\">\n<h1>" + esc(o.title) + "</h1>\n";
    h += body;
    h += kScript;
    if (anyPlayer) {
        h += "<script>";
        h.append(playerScript());
        h += "</script>\n";
    }
    return h + "</body></html>\n";
}

}  // namespace retime
