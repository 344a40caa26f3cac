#pragma once
// Internal: the one SVG panel of a channel, drawn alike for `plot` (plot.cpp) and the report page
// (report_page.cpp): the source's components (solid) against time, the output's over them (dashed), the
// keys of both, a legend, value and time axes on 1, 2 or 5 times a power of ten, and under them the strip
// of the output's deviation from the source. The strip is what the metric module (metric.hpp) measures
// for the channel's kind, so its curve peaks at the figure its label prints (the `deviation` given).
#include <string>
#include <vector>

#include "retime/impl/deviation.hpp"
#include "retime/table.hpp"
#include "retime/impl/rate.hpp"
#include "retime/impl/track.hpp"

namespace retime {

// How rotation channels are drawn: Euler angles in this order (unwrapped, degrees) or quaternion
// components; with `rotationAngle`, the angle between output and source alone.
struct PanelStyle {
    TableFormat rotations{Representation::Euler, EulerOrder::XYZ, true};
    bool rotationAngle = false;
};

struct PanelChannel {
    std::string title;
    const Track* source = nullptr;
    const Track* output = nullptr;  // null: the source alone (no output, or it was dropped)
    TimeMap map;                    // output time -> source time
    // The measured figure of the pair (the report's, or measureDeviation's): the strip's marker and label,
    // and its curve pinned to it at its time, so the drawn peak is the figure.
    const Deviation* deviation = nullptr;
};

// Panel geometry (viewBox units): every panel is kPanelWidth wide; its height depends on whether it has a
// strip (panelHeight).
constexpr double kPanelWidth = 1000;
double panelHeight(bool strip);

// One panel as an <svg class="panel"> element (width, height and viewBox set; a newline after its opening
// tag). Each curve is first reduced to the panel's pixel columns (per column its lowest and highest point,
// the strip's figure kept where it is), then to the points a path needs within a tenth of a panel unit,
// so a panel's size is bounded whatever the number of keys; key marks are at most one per pixel column.
std::string panelSvg(const PanelChannel& channel, const PanelStyle& style);

// Axis ticks at 1, 2 or 5 times a power of ten, about `want` of them, covering [lo, hi]: the axis runs
// from the lowest to the highest tick.
struct Ticks {
    double lo = 0, hi = 1, step = 1;
    int decimals = 0;
    std::vector<double> at;
};
Ticks niceTicks(double lo, double hi, int want);

// A deviation unit as a panel writes it after a number ("deg", "abs", ...; "units" for scene units).
std::string unitShort(const std::string& unit);

}  // namespace retime
