#pragma once
// One file through the whole pipeline: read -> decode -> retime/resample -> align -> measure -> encode ->
// write. The CLI's subcommands are option mapping around this.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "retime/boundary.hpp"
#include "retime/impl/compact.hpp"
#include "retime/impl/decode.hpp"
#include "retime/impl/deviation.hpp"
#include "retime/gltf_write.hpp"
#include "retime/impl/metric.hpp"
#include "retime/impl/reduce.hpp"
#include "retime/impl/resample.hpp"
#include "retime/impl/track.hpp"

namespace retime {

struct JobOptions {
    bool retime = false;  // false: convert (keys kept as they are, hemispheres aligned)
    RetimeOptions timing;
    std::vector<std::string> animations;    // names or indices; empty = all
    bool measure = true;                    // compute deviations (the report and the gates need them)
    std::optional<double> maxErrorDegrees;  // fail the file when a rotation strays further
    // Fail the file when a skin's vertex (or a prop's shell point) moves further: in scene units, or with
    // `maxVertexRelative` as a fraction of the skin's rest diagonal (of a prop's shell diameter).
    std::optional<double> maxVertexError;
    bool maxVertexRelative = false;
    // Fail the file when a morph weight channel strays further (absolute, the largest component difference).
    std::optional<double> maxWeightError;
    bool inPlace = false;  // allow output == input
    ReadBoundary read;     // where resources may be read from (boundary.hpp)
    // How the output is written (gltf_write.hpp): `format` for the output "-", `embedResources`, `keepLayout`.
    // processFile sets `replacesSource` itself (from inPlace) and `claims` (runBatch's other files).
    WriteOptions write;
    ReduceOptions reduce;
    bool repair = false;  // replace invalid keys instead of refusing the file (decode.hpp)
    int threads = 1;      // inside the file (channels, measuring); results do not depend on it
    // Channels whose key times are not finite retimed k / this rate (DecodeOptions::rebuildTimes).
    std::optional<FrameRate> repairTimes;
    // Refuse (Usage) a job whose output would hold more keys than this, estimated before any work.
    std::uint64_t maxKeys = kDefaultMaxKeys;
    static constexpr std::uint64_t kDefaultMaxKeys = 50'000'000;
    // Refuse (Usage) a job whose memory, estimated from the file before any work (decoded and output
    // keys, measured meshes), is over this many bytes; 0: defaultMaxMemory().
    std::uint64_t maxMemory = 0;
    // Refuse (Usage) a job whose measuring would take more steps than this: vertices (and morph targets)
    // evaluated, times the times they are played at.
    double maxWork = kDefaultMaxWork;
    static constexpr double kDefaultMaxWork = 2e10;
    // The report page drawn after the run (ReportPageOptions::maxPanels, the CLI's --report-html): at most
    // this many channel panels; 0 when no page is made. Its panels and rows count in the memory budget.
    std::size_t pagePanels = 0;
};

// The memory a job may use by default: the smaller of 4 GiB and half of the machine's physical memory.
std::uint64_t defaultMaxMemory();

struct ChannelReport {
    int channel = 0;
    int node = -1;
    std::string nodeName;
    TargetPath path = TargetPath::Translation;
    std::string pointer;
    Interpolation interpolationIn = Interpolation::Linear, interpolationOut = Interpolation::Linear;
    std::size_t keysIn = 0, keysOut = 0;
    std::size_t keysUnreduced = 0;  // after resampling, before reduction (= keysOut without --reduce)
    bool constant = false, dropped = false;
    std::optional<Deviation> reductionDeviation;  // output against the unreduced output (with --reduce)
    double startIn = 0, endIn = 0, startOut = 0, endOut = 0;
    int flipsFixed = 0;
    Repairs repairs;
    std::optional<Deviation> deviation;
    bool exceedsMaxError = false;
    bool exceedsMaxWeightError = false;  // a morph weights channel past maxWeightError
    bool exceedsTolerance = false;       // its reductionDeviation is past a tolerance given (ReduceOptions::given)
    // A translation's node's largest parent scale over the clip: deviations are measured in the
    // channel's local units, and at most this times that in the scene's.
    double worldScale = 1.0;
    ChannelMetric metric() const;  // what its deviation means (metric.hpp)
    const char* unit() const { return metric().unit; }
};

struct AnimationReport {
    int index = 0;
    std::string name;
    bool selected = false;
    std::vector<ChannelReport> channels;
    std::optional<PoseDeviation> pose;           // skins and props, when measured
    std::vector<bool> skinExceeds, nodeExceeds;  // against maxVertexError, per pose entry
    std::vector<bool> meshExceeds;               // against maxVertexError, per mesh of the pose
    // With a vertex bound on compaction: each skin's compacted pose against the unreduced one, and its
    // limit; `vertexToleranceExceeded` when a given bound was not met.
    std::vector<CompactResult::Skin> compaction;
    std::vector<CompactResult::Mesh> compactionMeshes;  // the same per mesh without a skin that it moves
    bool vertexToleranceExceeded = false;
};

// The worst figures and the sizes of a file's run, so that a caller need not walk the channels.
struct FileTotals {
    double maxRotationDegrees = 0.0;               // over every rotation channel measured
    std::optional<double> maxVertexDeviation;      // scene units, over every skin measured
    std::optional<double> maxNodeDisplacement;     // scene units, over every prop measured (its shell points)
    std::optional<double> maxWeightDeviation;      // over every morph-weight channel measured
    std::optional<double> maxMeshVertexDeviation;  // scene units, over every mesh without a skin measured
    // scene units, over every mesh (skinned or not) with morph targets whose weights the animation plays
    std::optional<double> maxMorphedVertexDeviation;
    std::size_t keysIn = 0, keysOut = 0;  // of the selected animations' channels
    std::size_t animationBytesIn = 0, animationBytesOut = 0;
};

struct FileReport {
    std::string input, output;
    std::vector<std::filesystem::path> writtenFiles;  // every file written: the output, its buffer, copied images
    std::vector<AnimationReport> animations;
    bool written = false;
    std::size_t animationBytesIn = 0, animationBytesOut = 0;  // accessors the replaced samplers read / the new ones
    bool maxErrorExceeded = false;                            // a rotation channel passed maxErrorDegrees
    bool maxVertexErrorExceeded = false;                      // a skin or prop passed maxVertexError
    bool maxWeightErrorExceeded = false;                      // a morph weights channel passed maxWeightError
    bool toleranceExceeded = false;                           // compacted output past a tolerance given (ReduceOptions)
    // With `repair`, what was repaired outside the animations (skin weights, inverse binds, node matrices:
    // transform/repair_document.hpp); the channels' own repairs are in their reports.
    Repairs documentRepairs;
    // The selected animations as they would have been written, when a gate stopped the write and
    // BatchOptions::keepOutputOnGate asked for them (encodeAnimations takes them as they are).
    std::shared_ptr<const std::vector<Clip>> gateOutput;
    // What the output kept as it was that a person should know, one line each (WriteOptions::warnings):
    // an image whose file is missing, kept as its URI.
    std::vector<std::string> warnings;
    FileTotals totals() const;
};

// Throws retime::Error: BadInput for the input, Usage for options that do not fit this file (unknown
// animation, trim outside a clip), OutputFailed for the output; GateError when a deviation passes
// maxErrorDegrees, maxVertexError or maxWeightError (the report is attached: nothing is written), its message naming
// the worst channel or skin and how many exceed.
FileReport processFile(const std::filesystem::path& input, const std::filesystem::path& output,
                       const JobOptions& options);

// The same on a document already read (readDocument, from a path or from bytes), in memory: its selected
// animations are replaced as processFile would write them, and nothing is written (writeDocument or
// writeGlb does that). The report's `input` is the document's source ("<memory>" for bytes), its
// `output` empty and `written` false. Throws as processFile does, GateError included (the document is then
// left as it was read). Options about files (inPlace, write) do not apply.
FileReport run(Document& doc, const JobOptions& options);

// A gate failed (ExitCode::ErrorGate): the report says what was measured, and nothing was written.
struct GateError : Error {
    GateError(const std::string& msg, FileReport r) : Error(ExitCode::ErrorGate, r.input, msg), report(std::move(r)) {}
    FileReport report;
};

}  // namespace retime
