#pragma once
// Pictures of rotation curves: SVG panels (Euler angles unwrapped, or quaternion components, against time,
// with key markers), optionally an output's curves over its source's with a strip of the angle between
// them; and a self-contained HTML page of panels and the `inspect` facts, for CI artifacts.
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "retime/document.hpp"
#include "retime/inspect.hpp"
#include "retime/impl/resample.hpp"
#include "retime/table.hpp"

namespace retime {

struct PlotOptions {
    TableFormat as{Representation::Euler, EulerOrder::XYZ, true};  // euler:ORDER (degrees) or quat
    std::optional<std::string> animation;                          // name or index; empty = all
    std::vector<std::string> nodes;                                // names or indices; empty = all
    // A selection of more panels is refused (Error(Usage)) before any is drawn. The CLI's `plot` passes
    // its --max-panels (200 by default); a library caller that sets nothing draws what it asks for.
    std::size_t maxPanels = std::numeric_limits<std::size_t>::max();
};

// What a selection would draw, read from the channel list (nothing decoded): the rotation channels of the
// selected animations on the selected nodes, one panel each. `found` says what the selected animations
// hold ("animation 0 'morph' has 1 channel (weights)"), for the message that refuses an empty selection.
// Throws Error(Usage) for an animation or node that does not exist, and for more than maxPanels panels.
struct PlotSelection {
    std::size_t panels = 0;
    std::string found;
};
PlotSelection selectPlot(const Document& doc, const PlotOptions& options);

// One panel per selected rotation channel of `doc`, drawn as the report page draws its panels (one
// renderer: a legend, value and time ticks at 1, 2 or 5 times a power of ten); with `compare`, that file's
// matching channels are drawn over them (dashed) and a strip below shows the angle between the two, its
// largest value marked (measured as deviation.hpp measures, the strip's curve by the same metric, so it
// peaks at its label). `timing` maps the source's time to the compared file's, as a resample with those
// options did (identity when absent). Throws Error(Usage) for an animation or node that does not exist or
// a selection over maxPanels (as selectPlot); InputError when `compare` lacks a channel the source has.
// Each panel's size is bounded whatever the number of keys: a curve keeps, per pixel column, its lowest
// and highest point (the strip also its measured maximum, where the marker sits), and key marks are at
// most one per pixel column (the panel says so when the keys are denser).
std::vector<std::string> plotPanels(const Document& doc, const Document* compare, const RetimeOptions* timing,
                                    const PlotOptions& options);

// The panels as one SVG document (stacked).
std::string plotSvg(const std::vector<std::string>& panels);

// One self-contained HTML page: a section per file with its facts (tables) and panels. Each panel sits in
// an element of class "plot"; the body carries data-plots with their number.
struct PageSection {
    std::string title;
    DocumentFacts facts;
    std::vector<std::string> panels;
};
std::string plotHtml(const std::string& title, const std::vector<PageSection>& sections);

}  // namespace retime
