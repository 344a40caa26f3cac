#include "report/panel.hpp"

#include "report/html_escape.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "retime/impl/evaluate.hpp"
#include "retime/format.hpp"
#include "retime/impl/metric.hpp"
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

std::string tickLabel(double v, const Ticks& t) {
    // long runs of zeros ("0.000010") crowd the axis: such steps are written with an exponent
    if (t.decimals > 4 || std::abs(t.hi) >= 1e5) return std::abs(v) < t.step * 1e-6 ? "0" : formatNumber(v, 2);
    char b[48];
    std::snprintf(b, sizeof b, "%.*f", t.decimals, std::abs(v) < t.step * 1e-6 ? 0.0 : v);
    return b;
}

// --- geometry and curves -----------------------------------------------------------------------------------

constexpr double kW = kPanelWidth, kLeft = 66, kRight = 18, kTop = 44, kH = 150, kStripGap = 12, kStripH = 56,
                 kAxis = 18;
constexpr int kColumns = int(kW - kLeft - kRight);
const char* kColours[] = {"#d62728", "#2ca02c", "#1f77b4", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

struct Pixel {
    double x, y;
    bool keep;  // drawn exactly where it is (an extreme, the strip's figure)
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

// --- what a channel draws ------------------------------------------------------------------------------

bool isRotation(const Track& t) { return t.rotation && t.components == 4; }

std::vector<std::string> componentNames(const Track& t, const PanelStyle& o) {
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

const char* valueAxis(const Track& t, const PanelStyle& o) {
    if (isRotation(t))
        return o.rotationAngle                                       ? "degrees to source"
               : o.rotations.representation == Representation::Euler ? "degrees"
                                                                     : "component";
    if (t.path == TargetPath::Scale) return "scale";
    if (t.path == TargetPath::Weights) return "weight";
    if (t.path == TargetPath::Pointer) return "value";  // a colour, a factor, an angle...: its own unit
    return "units";
}

// How far the output's value is from the source's at one time, as the metric module measures the
// channel's kind (what measureDeviation reports): rotations on their unit quaternions, whose chord the
// metric turns into degrees.
struct DeviationAt {
    ChannelMetric metric;
    std::size_t n;
    double operator()(const double* s, const double* o) const {
        if (metric.metric != Metric::Chord) return difference(metric, n, s, o);
        double a[4], b[4];
        const double la = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2] + s[3] * s[3]),
                     lb = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2] + o[3] * o[3]);
        for (int c = 0; c < 4; ++c) a[c] = s[c] / la, b[c] = o[c] / lb;
        return difference(metric, 4, a, b);
    }
};

struct Drawn {
    std::vector<ColumnCurve> source, output;
    std::optional<ColumnCurve> strip;
    std::vector<std::pair<double, std::vector<double>>> outputKeys;  // (time, drawn values), one per column
    std::vector<double> sourceKeys;                                  // times on the panel's timeline
    std::size_t keys = 0;  // of the file whose keys are marked as dots (the output), or the source's
    double t0 = 0, t1 = 1;
};

Drawn sample(const PanelChannel& ch, const PanelStyle& o) {
    const Track& s = *ch.source;
    const Track* out = ch.output;
    Drawn d;
    const double lo = out ? out->startTime() : ch.map.toOutput(s.startTime()),
                 hi = out ? out->endTime() : ch.map.toOutput(s.endTime());
    d.t0 = std::min(lo, hi), d.t1 = std::max(lo, hi) > d.t0 ? std::max(lo, hi) : d.t0 + 1;
    d.keys = out ? out->keyCount() : s.keyCount();
    const bool angleOnly = isRotation(s) && o.rotationAngle;
    const DeviationAt deviationAt{metricOf(s), std::size_t(s.components)};
    const std::size_t nc = componentNames(s, o).size();
    for (std::size_t c = 0; c < nc; ++c) {
        if (!angleOnly) d.source.emplace_back(d.t0, d.t1, kColumns);
        if (out) d.output.emplace_back(d.t0, d.t1, kColumns);
    }
    if (out && !angleOnly) d.strip.emplace(d.t0, d.t1, kColumns);
    const double sLo = std::min(s.startTime(), s.endTime()), sHi = std::max(s.startTime(), s.endTime());

    // Times: one per pixel column, every key of either curve, and the measured worst time.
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
            oDrawn = {out ? deviationAt(sv.data(), ov.data()) : 0.0};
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
            else d.strip->add(x, deviationAt(sv.data(), ov.data()));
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
    std::string unit;  // of the deviation (the metric's)
    double plotBottom = kTop + kH, stripTop = kTop + kH + kStripGap, axisY = 0, height = 0;

    double X(double t) const { return kLeft + (t - d.t0) / (d.t1 - d.t0) * (kW - kLeft - kRight); }
    double Y(double v) const { return kTop + (yt.hi - v) / (yt.hi - yt.lo) * kH; }
};

Frame frameOf(const PanelChannel& ch, const PanelStyle& o) {
    Frame f;
    f.d = sample(ch, o);
    const Track& s = *ch.source;
    f.strip = f.d.strip.has_value();
    f.angleOnly = isRotation(s) && o.rotationAngle;
    f.unit = metricOf(s).unit;
    f.axisY = f.strip ? f.stripTop + kStripH : f.plotBottom;
    f.height = panelHeight(f.strip);
    double lo = 1e300, hi = -1e300;
    for (const ColumnCurve& c : f.d.source) lo = std::min(lo, c.lo()), hi = std::max(hi, c.hi());
    for (const ColumnCurve& c : f.d.output) lo = std::min(lo, c.lo()), hi = std::max(hi, c.hi());
    if (lo > hi) lo = 0, hi = 1;
    // an angle to the source is never negative: its axis starts at 0
    if (f.angleOnly) lo = 0;
    f.yt = niceTicks(lo, hi, 4), f.xt = niceTicks(f.d.t0, f.d.t1, 8);
    return f;
}

// --- the panel's parts -----------------------------------------------------------------------------------

// The legend: line styles, then the components' colours; on the title's line, a note when the keys are
// denser than the pixel columns that mark them.
void legendSvg(std::string& g, const PanelChannel& ch, const Frame& f, const std::vector<std::string>& names) {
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
    if (f.d.keys > std::size_t(kColumns))
        g += "<text class=\"thinned\" x=\"" + at1(kW - kRight) + "\" y=\"15\" text-anchor=\"end\" fill=\"#666\">" +
             std::to_string(f.d.keys) + " keys, a mark per pixel column</text>";
}

// The grid, the value ticks and the time ticks below the lowest area.
void axesSvg(std::string& g, const Track& s, const Frame& f, const PanelStyle& o) {
    const Drawn& d = f.d;
    g += "<g stroke=\"#e6e6e6\">";
    for (double v : f.yt.at) g += "<path d=\"M" + at1(kLeft) + " " + at1(f.Y(v)) + "H" + at1(kW - kRight) + "\"/>";
    for (double t : f.xt.at)
        if (t >= d.t0 - 1e-12 && t <= d.t1 + 1e-12)
            g += "<path d=\"M" + at1(f.X(t)) + " " + at1(kTop) + "V" + at1(f.axisY) + "\"/>";
    g += "</g><rect x=\"" + at1(kLeft) + "\" y=\"" + at1(kTop) + "\" width=\"" + at1(kW - kLeft - kRight) +
         "\" height=\"" + at1(kH) + "\" fill=\"none\" stroke=\"#888\"/><g class=\"value-ticks\" text-anchor=\"end\">";
    for (double v : f.yt.at)
        g += "<text x=\"" + at1(kLeft - 5) + "\" y=\"" + at1(f.Y(v) + 4) + "\">" + tickLabel(v, f.yt) + "</text>";
    g += "</g><text x=\"12\" y=\"" + at1(kTop + kH / 2) + "\" transform=\"rotate(-90 12 " + at1(kTop + kH / 2) +
         ")\" text-anchor=\"middle\">" + valueAxis(s, o) + "</text><g class=\"time-ticks\">";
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
    g += "</g>";
    if (f.xt.at.empty() || f.xt.at.back() + 1e-12 < d.t1 || f.X(f.xt.at.back()) + 40 <= kW - kRight)
        g += "<text x=\"" + at1(kW - 2) + "\" y=\"" + at1(f.axisY + 13) +
             "\" text-anchor=\"end\" fill=\"#666\">s</text>";
}

// Source key ticks along the bottom of the plot, the curves, and the output's key markers.
void curvesSvg(std::string& g, const PanelChannel& ch, Frame& f, const std::vector<std::string>& names) {
    Drawn& d = f.d;
    auto Y = [&](double v) { return f.Y(v); };
    if (!d.sourceKeys.empty()) {
        std::string p;
        int last = -1;
        for (double t : d.sourceKeys) {
            const int c = pixelColumn(t, d.t0, d.t1, kColumns);
            if (c != last) p += "M" + at1(f.X(t)) + " " + at1(f.plotBottom) + "v-5", last = c;
        }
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

// The strip under the curves: the deviation from the source over time, its measured maximum marked.
void stripSvg(std::string& g, const PanelChannel& ch, Frame& f) {
    Drawn& d = f.d;
    const double stripTop = f.stripTop;
    const double reported = ch.deviation ? ch.deviation->max : 0;
    const Ticks st = niceTicks(0, std::max({reported, d.strip->hi(), 1e-12}), 2);
    auto YS = [&](double v) { return stripTop + kStripH - v / st.hi * kStripH; };
    g += "<rect class=\"strip\" x=\"" + at1(kLeft) + "\" y=\"" + at1(stripTop) + "\" width=\"" +
         at1(kW - kLeft - kRight) + "\" height=\"" + at1(kStripH) + "\" fill=\"#fafafa\" stroke=\"#888\"/>";
    g += "<g stroke=\"#e6e6e6\">";
    for (double v : st.at)
        if (v > 0 && v < st.hi) g += "<path d=\"M" + at1(kLeft) + " " + at1(YS(v)) + "H" + at1(kW - kRight) + "\"/>";
    g += "</g><path class=\"zero\" d=\"M" + at1(kLeft) + " " + at1(YS(0)) + "H" + at1(kW - kRight) +
         "\" stroke=\"#555\" stroke-width=\"1.2\"/>";
    g += "<g class=\"strip-ticks\" text-anchor=\"end\">";
    for (double v : st.at)
        g += "<text x=\"" + at1(kLeft - 5) + "\" y=\"" + at1(YS(v) + 4) + "\">" + tickLabel(v, st) + "</text>";
    const std::string axisUnit = unitShort(f.unit).size() <= 8 ? unitShort(f.unit) : "deviation";
    g += "</g><text x=\"12\" y=\"" + at1(stripTop + kStripH / 2) + "\" transform=\"rotate(-90 12 " +
         at1(stripTop + kStripH / 2) + ")\" text-anchor=\"middle\">" + esc(axisUnit) + "</text>";
    g += "<path class=\"difference\" d=\"" + curvePath(*d.strip, d.t0, d.t1, YS) +
         "\" fill=\"none\" stroke=\"#444\" stroke-width=\"1.2\"/>";
    std::string label = "deviation from the source (" + f.unit + ")";
    if (ch.deviation) {
        const double x = f.X(std::clamp(ch.deviation->atTime, d.t0, d.t1));
        g +=
            "<circle class=\"worst\" cx=\"" + at1(x) + "\" cy=\"" + at1(YS(reported)) + "\" r=\"4\" fill=\"#d62728\"/>";
        label += ", max " + fmt(reported) + " " + unitShort(f.unit) + " at " + fmt(ch.deviation->atTime) + " s";
    }
    g += "<text class=\"strip-label\" x=\"" + at1(kLeft + 6) + "\" y=\"" + at1(stripTop + 12) + "\" fill=\"#333\">" +
         esc(label) + "</text>";
}

}  // namespace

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

std::string unitShort(const std::string& unit) {
    if (unit == "degrees") return "deg";
    if (unit == "absolute") return "abs";
    if (unit == "radians") return "rad";
    return unit;
}

double panelHeight(bool strip) { return (strip ? kTop + kH + kStripGap + kStripH : kTop + kH) + kAxis + 8; }

std::string panelSvg(const PanelChannel& ch, const PanelStyle& o) {
    Frame f = frameOf(ch, o);
    const std::vector<std::string> names = componentNames(*ch.source, o);
    std::string g;
    g.reserve(16384);
    g += "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"panel\" width=\"" + at1(kW) + "\" height=\"" +
         at1(f.height) + "\" viewBox=\"0 0 " + at1(kW) + " " + at1(f.height) +
         "\" font-family=\"sans-serif\" font-size=\"11\" role=\"img\" aria-label=\"" + esc(ch.title) + "\">\n";
    g += "<rect class=\"background\" width=\"" + at1(kW) + "\" height=\"" + at1(f.height) + "\" fill=\"#fff\"/>";
    g += "<text class=\"title\" x=\"" + at1(kLeft) + "\" y=\"15\" font-size=\"13\" font-weight=\"bold\">" +
         esc(ch.title) + "</text>";
    legendSvg(g, ch, f, names);
    axesSvg(g, *ch.source, f, o);
    curvesSvg(g, ch, f, names);
    if (f.strip) stripSvg(g, ch, f);
    g += "</svg>";
    // Kept until the document is assembled, so a panel holds its size, not its string's growth.
    g.shrink_to_fit();
    return g;
}

}  // namespace retime
