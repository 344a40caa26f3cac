// The one panel renderer of `plot` and the report page (lib/src/report/panel.cpp): its deviation strip is
// the metric module's, so the drawn peak is the figure its label prints; its ticks are nice numbers; it
// has its legend.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>
#include <vector>

#include "retime/impl/deviation.hpp"
#include "retime/impl/metric.hpp"
#include "report/panel.hpp"

namespace {

using retime::Track;

// An SVG path of the form the renderer writes ("M x y l dx dy dx dy ..."; numbers in tenths, signs as
// separators) as absolute points.
std::vector<std::pair<double, double>> pathPoints(const std::string& d) {
    static const std::regex number("-?(?:[0-9]+\\.?[0-9]*|\\.[0-9]+)");
    std::vector<double> n;
    for (auto it = std::sregex_iterator(d.begin(), d.end(), number); it != std::sregex_iterator(); ++it)
        n.push_back(std::stod(it->str()));
    std::vector<std::pair<double, double>> p;
    if (n.size() < 2) return p;
    p.push_back({n[0], n[1]});
    for (std::size_t i = 2; i + 1 < n.size(); i += 2) p.push_back({p.back().first + n[i], p.back().second + n[i + 1]});
    return p;
}

std::string attributeOf(const std::string& svg, const std::string& element, const std::string& attribute) {
    std::smatch m;
    const std::regex tag("<" + element + "[^>]*>");
    if (!std::regex_search(svg, m, tag)) return "";
    const std::string t = m.str();
    std::smatch a;
    if (!std::regex_search(t, a, std::regex(" " + attribute + "=\"([^\"]*)\""))) return "";
    return a[1].str();
}

// The numbers of the <text> elements inside the first <g class="CLS" ...>.
std::vector<double> groupNumbers(const std::string& svg, const std::string& cls) {
    const std::size_t at = svg.find("<g class=\"" + cls + "\"");
    if (at == std::string::npos) return {};
    const std::string group = svg.substr(at, svg.find("</g>", at) - at);
    std::vector<double> v;
    static const std::regex text(">([-0-9.e+]+)( s)?</text>");
    for (auto it = std::sregex_iterator(group.begin(), group.end(), text); it != std::sregex_iterator(); ++it)
        v.push_back(std::stod((*it)[1].str()));
    return v;
}

bool niceStep(double step) {
    const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    return std::abs(mantissa - 1) < 1e-6 || std::abs(mantissa - 2) < 1e-6 || std::abs(mantissa - 5) < 1e-6;
}

// Equally spaced, 1, 2 or 5 times a power of ten apart.
void expectNiceTicks(const std::vector<double>& ticks, const std::string& what) {
    ASSERT_GE(ticks.size(), 3u) << what;
    const double step = ticks[1] - ticks[0];
    for (std::size_t i = 1; i < ticks.size(); ++i) EXPECT_NEAR(ticks[i] - ticks[i - 1], step, step * 1e-6) << what;
    EXPECT_TRUE(niceStep(step)) << what << ": step " << step;
}

// A material's base colour by KHR_animation_pointer: grey, and the output brighter in red, green and blue
// by `by` at t = 1 (the alpha unchanged).
Track colour(double by) {
    Track t;
    t.path = retime::TargetPath::Pointer;
    t.pointer = "/materials/0/pbrMetallicRoughness/baseColorFactor";
    t.components = 4;
    t.times = {0, 1, 2};
    const float g = 0.2f, b = float(0.2 + by);
    t.values = {g, g, g, 1, b, b, b, 1, g, g, g, 1};
    return t;
}

TEST(Panel, TheStripPeaksAtTheMetricsFigureAndItsLabel) {
    Track source = colour(0), output = colour(0.2333);
    const retime::ChannelMetric metric = retime::metricOf(source);
    ASSERT_EQ(metric.metric, retime::Metric::MaxAbs) << "a colour is compared component by component";
    const double expected = retime::difference(metric, 4, std::vector<double>{0.2, 0.2, 0.2, 1}.data(),
                                               std::vector<double>{0.4333, 0.4333, 0.4333, 1}.data());
    const retime::Deviation measured = retime::measureDeviation(source, output, {});
    ASSERT_NEAR(measured.max, expected, 1e-6);
    ASSERT_NEAR(measured.max, 0.2333, 1e-6);  // not the Euclidean 0.404 of the three components

    retime::PanelChannel ch;
    ch.title = "base colour";
    ch.source = &source;
    ch.output = &output;
    ch.deviation = &measured;
    const std::string svg = retime::panelSvg(ch, {});

    // The label states the metric's figure.
    std::smatch m;
    ASSERT_TRUE(std::regex_search(svg, m, std::regex("max ([0-9.e+-]+) linear RGBA at ([0-9.e+-]+) s"))) << svg;
    EXPECT_NEAR(std::stod(m[1]), measured.max, 5e-5);
    EXPECT_NEAR(std::stod(m[2]), 1.0, 1e-9);

    // The strip's curve, read back through its axis: peak value = the label's, at its time.
    const double top = std::stod(attributeOf(svg, "rect class=\"strip\"", "y")),
                 height = std::stod(attributeOf(svg, "rect class=\"strip\"", "height"));
    const std::vector<double> stripTicks = groupNumbers(svg, "strip-ticks");
    ASSERT_GE(stripTicks.size(), 2u);
    EXPECT_EQ(stripTicks.front(), 0.0);
    const double scale = stripTicks.back();  // the strip runs from 0 to its highest tick
    const std::vector<std::pair<double, double>> strip = pathPoints(attributeOf(svg, "path class=\"difference\"", "d"));
    ASSERT_GT(strip.size(), 2u);
    auto peak = strip.front();
    for (const auto& p : strip)
        if (p.second < peak.second) peak = p;  // the smallest y is the highest value
    const double peakValue = (top + height - peak.second) / height * scale;
    EXPECT_NEAR(peakValue, measured.max, 0.05 / height * scale + 1e-12)
        << "the strip's curve peaks at " << peakValue << ", its label says " << m[1];
    // ... where its marker sits
    EXPECT_NEAR(peak.first, std::stod(attributeOf(svg, "circle class=\"worst\"", "cx")), 1e-6);
    EXPECT_NEAR(peak.second, std::stod(attributeOf(svg, "circle class=\"worst\"", "cy")), 1e-6);
}

TEST(Panel, RotationStripIsTheAngleTheReportMeasures) {
    // One joint turning 90 degrees about Z over 1 s, the output 10 degrees short at t = 0.5.
    auto rotation = [](double shortBy) {
        Track t;
        t.node = 0;
        t.path = retime::TargetPath::Rotation;
        t.rotation = true;
        t.components = 4;
        t.times = {0, 0.5, 1};
        for (double deg : {0.0, 45.0 - shortBy, 90.0}) {
            const double h = deg * M_PI / 360.0;
            t.values.insert(t.values.end(), {0, 0, float(std::sin(h)), float(std::cos(h))});
        }
        return t;
    };
    Track source = rotation(0), output = rotation(10);
    const retime::Deviation measured = retime::measureDeviation(source, output, {});
    ASSERT_NEAR(measured.max, 10.0, 1e-3);
    retime::PanelChannel ch;
    ch.title = "joint rotation";
    ch.source = &source;
    ch.output = &output;
    ch.deviation = &measured;
    const std::string svg = retime::panelSvg(ch, {});
    std::smatch m;
    ASSERT_TRUE(std::regex_search(svg, m, std::regex("max ([0-9.e+-]+) deg at")));
    EXPECT_NEAR(std::stod(m[1]), measured.max, 1e-3);
    const double top = std::stod(attributeOf(svg, "rect class=\"strip\"", "y")),
                 height = std::stod(attributeOf(svg, "rect class=\"strip\"", "height"));
    const double scale = groupNumbers(svg, "strip-ticks").back();
    double highest = 1e300;
    for (const auto& p : pathPoints(attributeOf(svg, "path class=\"difference\"", "d")))
        highest = std::min(highest, p.second);
    EXPECT_NEAR((top + height - highest) / height * scale, measured.max, 0.05 / height * scale + 1e-9);

    // Euler angles on nice ticks, both axes; the legend names both curves and the components.
    expectNiceTicks(groupNumbers(svg, "value-ticks"), "value axis");
    expectNiceTicks(groupNumbers(svg, "time-ticks"), "time axis");
    for (const char* legend : {"source (solid)", "output (dashed)", "output keys", "source keys", ">X<", ">Z<"})
        EXPECT_NE(svg.find(legend), std::string::npos) << legend;
}

TEST(Panel, TicksAreOneTwoOrFiveTimesAPowerOfTen) {
    for (const auto& [lo, hi] : std::vector<std::pair<double, double>>{
             {0, 1}, {-3.7, 12.2}, {0.0012, 0.0047}, {-180, 180}, {5, 5}, {0, 2.3e-7}, {997, 1003.5}, {-1e6, 3e6}}) {
        const retime::Ticks t = retime::niceTicks(lo, hi, 4);
        EXPECT_TRUE(niceStep(t.step)) << lo << ".." << hi << ": step " << t.step;
        EXPECT_LE(t.lo, lo) << lo << ".." << hi;
        EXPECT_GE(t.hi, hi) << lo << ".." << hi;
        ASSERT_GE(t.at.size(), 2u);
        EXPECT_LE(t.at.size(), 12u) << lo << ".." << hi;
        for (double v : t.at) EXPECT_NEAR(std::remainder(v, t.step), 0.0, t.step * 1e-6) << v;
    }
}

}  // namespace
