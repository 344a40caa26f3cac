#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "retime/retime.hpp"
#include "retime/format.hpp"
#include "retime/manifest.hpp"
#include "retime/report_page.hpp"
#include "retime/gltf_read.hpp"

#include "commands.hpp"

namespace cli {

namespace fs = std::filesystem;
using retime::ExitCode;

namespace {
// Standard output through a buffer of our own, which keeps the errno of a failed write.
retime::FdStreamBuf& stdoutBuffer() {
    static retime::FdStreamBuf* b = new retime::FdStreamBuf(STDOUT_FILENO);
    return *b;
}
}  // namespace

void captureStdout() { std::cout.rdbuf(&stdoutBuffer()); }

int finishStdout(int code) {
    std::cout.flush();
    const int e = stdoutBuffer().error() ? stdoutBuffer().error() : std::cout ? 0 : EIO;
    if (!e) return code;
    printError("<stdout>", std::string("write failed: ") + std::strerror(e));
    return code ? code : int(ExitCode::OutputFailed);
}

void addCommonOptions(CLI::App& cmd, CommonOptions& o) {
    cmd.add_option("inputs", o.inputs, "glTF files (.gltf/.glb) or directories (searched recursively)")->required();
    cmd.add_option("-o,--output", o.output, "output file; with several inputs or a directory, an output directory");
    cmd.add_flag("--in-place", o.inPlace, "rewrite each input file (atomically) instead of writing -o");
    o.jobsOption = cmd.add_option("-j,--jobs", o.jobs,
                                  "files processed in parallel, or threads for one file (default: one per core)");
    cmd.add_flag("--keep-going", o.keepGoing, "a failing file does not stop the others");
    cmd.add_flag("-q,--quiet", o.quiet, "print nothing but errors");
    cmd.add_option("--format", o.format, "output format in directory mode (default: as the input)")
        ->check(CLI::IsMember({"gltf", "glb"}));
    cmd.add_option("--report", o.report, "write a JSON report to FILE, or to stdout with '-'");
    cmd.add_option(
        "--shard", o.shard,
        "only part I of N (0-based) of the sorted input list: --shard 0/4 .. 3/4; 'auto' takes it from the scheduler "
        "(Slurm arrays, GitLab, CircleCI, Buildkite, Kubernetes Indexed Jobs with RETIME_SHARD_COUNT)");
    cmd.add_option("--manifest", o.manifest, "write one JSON line per file: input, SHA-256, options, outputs, status");
    cmd.add_flag("--skip-unchanged", o.skipUnchanged,
                 "with --manifest: skip files whose input, options and outputs are as recorded");
    cmd.add_flag("--reduce", o.reduce,
                 "drop keys while the curve stays within the tolerances below (on the frame grid with --fps)");
    cmd.add_option("--rotation-tolerance", o.rotationTolerance,
                   "reduction tolerance for rotations, degrees (default 0.01)");
    cmd.add_option("--translation-tolerance", o.translationTolerance,
                   "for translations, scene units (default 1e-5 of the scene's bounding-box diagonal, at least 1e-6)");
    cmd.add_option("--scale-tolerance", o.scaleTolerance, "for scale, a ratio (default 1e-5)");
    cmd.add_option("--weights-tolerance", o.weightsTolerance, "for morph weights, absolute (default 1e-4)");
    cmd.add_option("--vertex-tolerance", o.vertexTolerance,
                   "bound reduction by skinned-vertex motion instead: VALUE units or VALUE% of the skin");
    cmd.add_flag("--drop-rest-channels", o.dropRest, "remove constant channels that hold their node's rest value");
    cmd.add_option("--quantize-rotations", o.quantize, "store rotations as normalized 16- or 8-bit integers")
        ->check(CLI::IsMember({16, 8}));
    cmd.add_option(
           "--compress", o.compress,
           "meshopt: write the new animation data with EXT_meshopt_compression (QUATERNION and EXPONENTIAL filters; "
           "the figures measure the decoded values); none (default): plain accessors")
        ->check(CLI::IsMember({"none", "meshopt"}));
    cmd.add_flag("--no-measure", o.noMeasure, "skip the deviation figures (faster; the report then has none)");
    cmd.add_flag("--repair", o.repair,
                 "replace non-finite keys and zero-length rotations by their neighbours instead of refusing the file");
    cmd.add_option("--repair-times", o.repairTimes,
                   "give channels whose key times are not finite (DirectX .x without a frame rate) the times "
                   "k / FPS, k = 0..keys-1")
        ->type_name("FPS");
    cmd.add_option("--max-keys", o.maxKeys,
                   "refuse a job whose output would hold more keys than this (default 50000000)");
    cmd.add_option("--max-memory", o.maxMemory,
                   "refuse a file whose run would need more memory than this, estimated before any work (bytes, "
                   "or with K, M, G; default: 4G or half the physical memory, whichever is smaller)");
    cmd.add_option("--max-work", o.maxWork,
                   "refuse a file whose measuring would take more steps (vertices and morph targets played, "
                   "times the times they are played at) than this (default 2e10)");
    cmd.add_option(
        "--report-html", o.reportHtml,
        "write an HTML page of the run to FILE: the verdict, what changed, the worst channels, a panel per channel "
        "(written when a gate fails too)");
    cmd.add_option("--report-as", o.reportAs,
                   "rotation panels of --report-html: euler:ORDER (default euler:XYZ) or angle (to the source)");
    cmd.add_flag("--preview", o.reportPreview,
                 "with --report-html: a 3D player per file (source and output side by side)");
    cmd.add_option("--max-panels", o.maxPanels,
                   "with --report-html: draw at most N channel panels (default 200); the page lists the others");
    cmd.add_flag("--embed-resources", o.embedResources,
                 "a .gltf output holds its buffer and images as data: URIs instead of files beside it");
    addBoundaryOptions(cmd, o.boundary);
    addStrictOption(cmd, o.boundary);
}

namespace {

std::string clock(double seconds) {
    char b[32];
    int s = int(seconds + 0.5);
    std::snprintf(b, sizeof b, "%02d:%02d", s / 60, s % 60);
    return b;
}

// A one-line bar redrawn in place; only used when stderr is a terminal.
struct ProgressBar {
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    void draw(const retime::Progress& p) {
        double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const int width = 24;
        int filled = p.total ? int(width * p.done / p.total) : width;
        std::string bar(std::size_t(filled), '#');
        bar.resize(width, '.');
        std::string eta = p.done ? clock(elapsed / double(p.done) * double(p.total - p.done)) : "--:--";
        // The file's name is the one text on the bar that is not the tool's own: cut at a character's start,
        // then escaped, so that the cut never splits a character or an escape.
        std::string name = fs::path(p.current).filename().string();
        if (name.size() > 30) {
            std::size_t cut = 27;
            while (cut > 0 && (static_cast<unsigned char>(name[cut]) & 0xC0) == 0x80) --cut;
            name = name.substr(0, cut) + "...";
        }
        name = retime::escapeForTerminal(name);
        std::fprintf(stderr, "\r\033[K[%s] %zu/%zu %s %s ETA %s", bar.c_str(), p.done, p.total, name.c_str(),
                     clock(elapsed).c_str(), eta.c_str());
        std::fflush(stderr);
    }
    void finish() { std::fprintf(stderr, "\r\033[K"); }
};

}  // namespace

namespace {

double nonNegative(const std::optional<double>& v, const char* flag) {
    if (!(*v >= 0) || !std::isfinite(*v))
        throw retime::Error(ExitCode::Usage, "", std::string(flag) + " must be a non-negative number");
    return *v;
}

// The options every file command shares, into the job: compact output, measuring, limits, the boundary.
void applyCommonOptions(const CommonOptions& c, retime::JobOptions& job) {
    if (c.jobsOption && c.jobsOption->count() && c.jobs < 1)
        throw retime::Error(ExitCode::Usage, "", "-j must be 1 or more");
    job.repair = c.repair;
    if (!c.repairTimes.empty()) job.repairTimes = retime::parseRateOption(c.repairTimes, "repairTimes");
    retime::ReduceOptions& r = job.reduce;
    struct Given {
        const std::optional<double>* value;
        const char* flag;
        double* into;
        bool* given;
    };
    const Given tolerances[] = {
        {&c.rotationTolerance, "--rotation-tolerance", &r.tolerances.rotationDegrees, &r.given.rotation},
        {&c.translationTolerance, "--translation-tolerance", &r.tolerances.translation, &r.given.translation},
        {&c.scaleTolerance, "--scale-tolerance", &r.tolerances.scale, &r.given.scale},
        {&c.weightsTolerance, "--weights-tolerance", &r.tolerances.weights, &r.given.weights}};
    for (const Given& g : tolerances)
        if (*g.value) *g.into = nonNegative(*g.value, g.flag), *g.given = true, r.enabled = true;
    if (!c.vertexTolerance.empty()) {
        const retime::VertexDistance bound = retime::parseVertexTolerance(c.vertexTolerance);
        r.vertexTolerance = bound.value, r.vertexRelative = bound.relative;
        r.enabled = true;
    }
    if (c.reduce || c.dropRest) r.enabled = true;
    r.dropRestChannels = c.dropRest;
    r.quantizeBits = c.quantize;
    r.compression = c.compress == "meshopt" ? retime::Compression::Meshopt : retime::Compression::None;
    if (c.noMeasure) {
        if (job.maxErrorDegrees || job.maxVertexError)
            throw retime::Error(ExitCode::Usage, "",
                                "--no-measure leaves --max-error and --max-vertex-error nothing to check");
        job.measure = false;
    }
    job.maxKeys = c.maxKeys;
    if (!c.maxMemory.empty()) job.maxMemory = retime::parseByteCount(c.maxMemory, "maxMemory");
    if (!(c.maxWork > 0)) throw retime::Error(ExitCode::Usage, "", "--max-work must be a positive number");
    job.maxWork = c.maxWork;
    job.read = boundaryFrom(c.boundary);
    job.write.embedResources = c.embedResources;
    // the page's panels count in the memory budget
    if (!c.reportHtml.empty()) job.pagePanels = c.maxPanels.value_or(retime::ReportPageOptions::kDefaultMaxPanels);
}

bool fromStdin(const CommonOptions& c) { return c.inputs.size() == 1 && c.inputs[0] == "-"; }

// Options that make no sense together, or would be silently ignored, are refused; then the files.
std::vector<retime::BatchItem> planFiles(const CommonOptions& c, retime::JobOptions& job,
                                         const std::optional<retime::Shard>& shard) {
    std::vector<fs::path> inputs(c.inputs.begin(), c.inputs.end());
    std::optional<fs::path> output;
    if (!c.output.empty()) output = fs::path(c.output);
    std::optional<retime::FileFormat> format;
    if (c.format == "glb") format = retime::FileFormat::Glb;
    if (c.format == "gltf") format = retime::FileFormat::Gltf;
    if (!c.report.empty() && c.report != "-" && !c.inPlace)
        for (const fs::path& in : inputs)
            if (retime::samePath(in, c.report))
                throw retime::Error(ExitCode::Usage, c.report, "the report would overwrite an input");
    const bool toStdout = c.output == "-";
    bool directoryOutput = inputs.size() > 1;
    for (const fs::path& in : inputs) {
        std::error_code ec;
        directoryOutput = directoryOutput || fs::is_directory(in, ec);
    }
    if (output && !toStdout) {
        std::error_code ec;
        const bool trailingSlash = c.output.back() == '/';
        if (trailingSlash || fs::is_directory(*output, ec)) directoryOutput = true;
        if (inputs.size() > 1 && retime::formatOf(*output) && !fs::is_directory(*output, ec))
            throw retime::Error(
                ExitCode::Usage, c.output,
                "with several inputs -o names a folder, not a " + output->extension().string() + " file");
        if (trailingSlash) output = fs::path(c.output) / "";
    }
    if (toStdout && c.report == "-")
        throw retime::Error(ExitCode::Usage, "", "-o - and --report - cannot both use standard output");
    if (toStdout) job.write.format = c.format == "gltf" ? retime::FileFormat::Gltf : retime::FileFormat::Glb;
    if (!c.format.empty() && !directoryOutput && !c.inPlace && !toStdout)
        throw retime::Error(ExitCode::Usage, "",
                            "--format chooses the format of files written into a folder; for one file, give -o the "
                            "extension (.gltf or .glb)");
    if ((c.reportPreview || !c.reportAs.empty()) && c.reportHtml.empty())
        throw retime::Error(ExitCode::Usage, "",
                            std::string(c.reportPreview ? "--preview" : "--report-as") +
                                " shapes the --report-html page; give --report-html FILE");
    if (c.maxPanels && c.reportHtml.empty())
        throw retime::Error(ExitCode::Usage, "", "--max-panels caps the --report-html page; give --report-html FILE");
    if (c.maxPanels && *c.maxPanels == 0) throw retime::Error(ExitCode::Usage, "", "--max-panels must be at least 1");
    if (!c.reportAs.empty() && c.reportAs != "angle") {
        auto f = retime::parseRepresentation(c.reportAs);
        if (!f || f->representation != retime::Representation::Euler)
            throw retime::Error(ExitCode::Usage, "", "--report-as '" + c.reportAs + "' is not euler:ORDER or angle");
    }
    std::vector<retime::BatchItem> items = retime::planBatch(inputs, output, c.inPlace, format);
    if (shard) {
        if (toStdout || fromStdin(c))
            throw retime::Error(ExitCode::Usage, "", "--shard splits a list of files, not a stream");
        items = retime::shardOf(items, shard->index, shard->count);
    }
    if (c.skipUnchanged && c.manifest.empty())
        throw retime::Error(ExitCode::Usage, "", "--skip-unchanged needs --manifest FILE (the previous run's record)");
    if (!c.manifest.empty() && (toStdout || fromStdin(c)))
        throw retime::Error(ExitCode::Usage, "", "--manifest records files, not standard input or output");
    return items;
}

// The manifest's view of each file (manifest.hpp): with --skip-unchanged, the files whose input, options and
// outputs are all as last recorded, which are left alone. Without --manifest nothing is hashed.
retime::ManifestPlan viewOfManifest(const CommonOptions& c, const std::string& command, const retime::JobOptions& job,
                                    const std::vector<retime::BatchItem>& items) {
    if (c.manifest.empty()) {
        retime::ManifestPlan none;
        none.unchanged.assign(items.size(), false);
        return none;
    }
    const retime::Json options = {
        {"tool", std::string("gltf-retime ") + RETIME_VERSION}, {"command", command}, {"options", retime::jobKey(job)}};
    return retime::planManifest(items, job, options,
                                c.skipUnchanged ? std::optional<fs::path>(c.manifest) : std::nullopt);
}

// The batch, less the unchanged files, with a progress bar on a terminal; results in input order.
std::vector<retime::ItemResult> runItems(const CommonOptions& c, const retime::JobOptions& job,
                                         const std::vector<retime::BatchItem>& items,
                                         const std::vector<bool>& unchanged) {
    std::vector<retime::BatchItem> work;
    for (std::size_t i = 0; i < items.size(); ++i)
        if (!unchanged[i]) work.push_back(items[i]);
    const bool bar = !c.quiet && work.size() > 1 && ::isatty(STDERR_FILENO);
    ProgressBar progress;
    retime::BatchOptions batch;
    batch.jobs = c.jobs;
    batch.keepGoing = c.keepGoing;
    batch.keepOutputOnGate = !c.reportHtml.empty();  // the report page shows what a gate kept from being written
    if (bar) batch.onProgress = [&](const retime::Progress& p) { progress.draw(p); };
    std::vector<retime::ItemResult> done = retime::runBatch(work, job, batch);
    if (bar) progress.finish();
    std::vector<retime::ItemResult> results(items.size());
    for (std::size_t i = 0, w = 0; i < items.size(); ++i)
        if (!unchanged[i]) results[i] = std::move(done[w++]);
    return results;
}

// Per file: its entry of the JSON report and of the manifest, its error or summary on stderr.
struct Outcome {
    int exitCode = 0;
    std::vector<retime::Json> files;
    std::vector<retime::ManifestEntry> entries;
};

Outcome collect(const CommonOptions& c, const retime::JobOptions& job, const std::vector<retime::BatchItem>& items,
                const std::vector<retime::ItemResult>& results, const retime::ManifestPlan& m) {
    Outcome out;
    std::size_t failed = 0, written = 0, skipped = 0, same = 0;
    for (std::size_t i = 0; i < results.size(); ++i) {
        const retime::ItemResult& r = results[i];
        // The file's full report only goes to --report: without one it is not built (for a file of a few
        // hundred channels that costs milliseconds).
        retime::Json f = r.report && !c.report.empty() ? retime::fileReportJson(*r.report) : retime::Json::object();
        if (!r.report) f["input"] = items[i].input.string(), f["output"] = items[i].output.string();
        if (m.unchanged[i]) f["status"] = "unchanged", ++same;
        if (r.skipped) f["status"] = "skipped", ++skipped;
        if (!c.manifest.empty()) out.entries.push_back(retime::manifestEntry(m, i, items[i], r, job.read));
        if (r.error) {
            ++failed;
            if (r.error->code != ExitCode::ErrorGate) f["status"] = "failed";
            f["error"] = inFlags(r.error->what());
            const int code = fail(*r.error);
            if (!out.exitCode) out.exitCode = code;
        } else if (r.report) {
            ++written;
            if (!c.quiet)
                for (const std::string& w : r.report->warnings) printWarning(items[i].input.string(), w);
            if (!c.quiet) std::cerr << retime::summary(*r.report);
        }
        out.files.push_back(std::move(f));
    }
    if (!c.quiet && (items.size() > 1 || same))
        std::fprintf(
            stderr, "%zu of %zu files written, %zu failed%s%s\n", written, items.size(), failed,
            same ? (", " + std::to_string(same) + " unchanged since the manifest").c_str() : "",
            skipped
                ? (", " + std::to_string(skipped) + " skipped after the first failure (--keep-going goes on)").c_str()
                : "");
    return out;
}

// Writes one of the run's own records (page, manifest, report); a failure is exit 5 unless the run
// already failed otherwise.
template <class F>
void writeRecord(const std::string& path, const char* what, int& exitCode, F&& write) {
    try {
        write();
    } catch (const std::exception& e) {
        printError(path, std::string("cannot write the ") + what + ": " + e.what());
        if (!exitCode) exitCode = int(ExitCode::OutputFailed);
    }
}

// The page is written whenever a file got as far as being measured, a gate failure included.
void writeReportPage(const CommonOptions& c, const std::string& command, const retime::JobOptions& job,
                     const std::vector<retime::BatchItem>& items, const std::vector<retime::ItemResult>& results,
                     int& exitCode) {
    std::vector<retime::ReportPageFile> pageFiles;
    bool measured = false;
    for (std::size_t i = 0; i < results.size(); ++i) {
        const retime::ItemResult& r = results[i];
        pageFiles.push_back({items[i].input, items[i].output, r.report ? &*r.report : nullptr,
                             r.error ? r.error->what() : "", r.error && r.error->code == ExitCode::ErrorGate});
        measured = measured || r.report;
    }
    if (!measured) return;
    writeRecord(c.reportHtml, "HTML report", exitCode, [&] {
        retime::ReportPageOptions po;
        po.title = "gltf-retime " + command;
        po.optionName = flagOf;
        po.job = &job;
        po.preview = c.reportPreview;
        if (c.maxPanels) po.maxPanels = *c.maxPanels;
        if (c.reportAs == "angle") po.rotationAngle = true;
        else if (!c.reportAs.empty())
            po.rotations = *retime::parseRepresentation(c.reportAs);  // checked before the run
        const std::string page = retime::reportPage(pageFiles, po);
        retime::writeFileAtomically(c.reportHtml, page.data(), page.size());
    });
}

}  // namespace

int runFiles(const std::string& command, const CommonOptions& c, retime::JobOptions job) {
    applyCommonOptions(c, job);
    std::optional<retime::Shard> shard;
    if (!c.shard.empty()) shard = c.shard == "auto" ? retime::shardFromEnvironment() : retime::parseShard(c.shard);
    const std::vector<retime::BatchItem> items = planFiles(c, job, shard);
    const retime::ManifestPlan manifest = viewOfManifest(c, command, job, items);
    const std::vector<retime::ItemResult> results = runItems(c, job, items, manifest.unchanged);
    Outcome out = collect(c, job, items, results, manifest);
    if (!c.reportHtml.empty()) writeReportPage(c, command, job, items, results, out.exitCode);
    if (!c.manifest.empty())
        writeRecord(c.manifest, "manifest", out.exitCode, [&] { retime::writeManifest(c.manifest, out.entries); });
    if (!c.report.empty()) {
        retime::Json options = retime::jobKey(job);
        if (shard && shard->source.empty()) options["shard"] = c.shard;
        if (shard && !shard->source.empty())
            options["shard"] = std::to_string(shard->index) + "/" + std::to_string(shard->count),
            options["shardFrom"] = shard->source;
        const std::string text =
            retime::dumpJson(retime::runReportJson({RETIME_VERSION, command, options}, out.files), 2) + "\n";
        if (c.report == "-") std::cout << text;
        else
            writeRecord(c.report, "report", out.exitCode,
                        [&] { retime::writeFileAtomically(c.report, text.data(), text.size()); });
    }
    return out.exitCode;
}

}  // namespace cli
