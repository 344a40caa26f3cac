#pragma once
// Subcommands: each registers its options on the app and returns the function that runs it.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "retime/batch.hpp"
#include "retime/report.hpp"
#include "retime/retime.hpp"
#include "boundary_options.hpp"

namespace cli {

using Runner = std::function<int()>;

// Options every file-processing subcommand shares: inputs, output, batch and reporting.
struct CommonOptions {
    std::vector<std::string> inputs;
    std::string output;
    bool inPlace = false;
    int jobs = 0;
    CLI::Option* jobsOption = nullptr;  // to tell "-j 0" from no -j
    bool keepGoing = false;
    bool quiet = false;
    std::string format;
    std::string report;
    bool repair = false;
    std::string repairTimes;  // --repair-times FPS
    bool noMeasure = false;
    std::string shard, manifest;
    bool skipUnchanged = false;
    // compact output
    bool reduce = false, dropRest = false;
    std::optional<double> rotationTolerance, translationTolerance, scaleTolerance, weightsTolerance;
    std::string vertexTolerance;
    int quantize = 0;
    std::string compress = "none";  // none | meshopt
    std::string reportHtml;         // the page of the run (report_page.hpp)
    std::string reportAs;           // its rotation panels: euler:ORDER or angle
    bool reportPreview = false;
    std::optional<std::size_t> maxPanels;  // the page's cap on panels (default ReportPageOptions's)
    std::uint64_t maxKeys = retime::JobOptions::kDefaultMaxKeys;
    std::string maxMemory;  // bytes, with K/M/G; empty: retime::defaultMaxMemory()
    double maxWork = retime::JobOptions::kDefaultMaxWork;
    BoundaryOptions boundary;
    bool embedResources = false;
};

void addCommonOptions(CLI::App& cmd, CommonOptions& o);

// Plans the batch, runs it, prints errors/summary/progress, writes the report; returns the exit code.
int runFiles(const std::string& command, const CommonOptions& common, retime::JobOptions job);

Runner addConvert(CLI::App& app);
Runner addResample(CLI::App& app);
Runner addInspect(CLI::App& app);
Runner addTracks(CLI::App& app);
Runner addPlot(CLI::App& app);
Runner addPreview(CLI::App& app);

retime::EulerOrder parseEulerOrder(const std::string& name);  // Usage error for anything else

// "gltf-retime: error: PATH: message" (PATH left out when empty), option names in flags (inFlags).
void printError(const std::string& path, const std::string& message);
// "gltf-retime: warning: PATH: message", escaped and with flags as printError writes them.
void printWarning(const std::string& path, const std::string& message);
// A library message with its `optionName`s as the flags that set them.
std::string inFlags(const std::string& message);
std::string flagOf(const std::string& field);  // "maxErrorDegrees" -> "--max-error"
// Prints the error; returns its exit code. The one place an error becomes an exit code.
int fail(const retime::Error& e);

// Flushes standard output: a write that failed (a full disk, a closed pipe) is an error naming it,
// exit 5 unless the run already failed otherwise. Returns the exit code.
// captureStdout() first, at start-up.
void captureStdout();
int finishStdout(int code);

}  // namespace cli
