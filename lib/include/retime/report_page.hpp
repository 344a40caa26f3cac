#pragma once
// The HTML page of a resample or convert run (--report-html): first whether it is OK (the verdict, per
// file what changed and the largest deviations, the worst channels ranked), then a panel per channel of
// every kind (panel.hpp's, as `plot` draws them), output over source with the deviation strip below;
// optionally the 3D player (preview.hpp). The page holds at most ReportPageOptions::maxPanels panels, so
// its size and the work of drawing it are bounded whatever the number of channels. Every figure it prints
// is the FileReport's: the curves are drawn from the files, the numbers are not measured again.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "retime/pipeline.hpp"
#include "retime/table.hpp"

namespace retime {

struct ReportPageFile {
    std::filesystem::path input, output;
    // What was measured: set for a written file and for one a gate stopped (its gateOutput, when kept,
    // gives the curves that would have been written); null when the file failed before that.
    const FileReport* report = nullptr;
    std::string error;  // the file's one-line error, when it failed
    bool gateFailed = false;
};

struct ReportPageOptions {
    std::string title;
    // How the page names an option (a field of JobOptions, such as "maxErrorDegrees"); a command line
    // gives its flags. Messages' `field`s are shown the same way.
    std::function<std::string(const std::string&)> optionName = [](const std::string& field) { return field; };
    const JobOptions* job = nullptr;  // timing, gates, read boundary, repair: as the run had them
    // Rotation panels: Euler angles in this order (unwrapped), or with `rotationAngle` the angle between
    // output and source alone.
    TableFormat rotations{Representation::Euler, EulerOrder::XYZ, true};
    bool rotationAngle = false;
    bool preview = false;  // a player per file (source and output side by side)
    // At most this many channel panels (the CLI's --max-panels): those over a gate first, then the run's
    // worst, then the rest in page order; the others are listed in the page's "Panels" table with their
    // figures, and are not decoded. The page states its cap.
    std::size_t maxPanels = kDefaultMaxPanels;
    static constexpr std::size_t kDefaultMaxPanels = 200;
};

// The page as one self-contained HTML document. Panels are SVGs scaled to the window, each curve reduced
// to the pixel columns of its panel (per column its lowest and highest point, every curve's extremes and
// the strip's reported maximum drawn exactly) and then to the points a polyline needs within a tenth of
// a panel pixel. Throws Error / InputError when a file cannot be read again.
std::string reportPage(const std::vector<ReportPageFile>& files, const ReportPageOptions& options);

}  // namespace retime
