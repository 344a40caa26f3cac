#pragma once
// Shared by the file-level and CLI suites: temp folders, running the executable, the Khronos validator,
// and the fidelity comparison between a source file and a rewritten one.
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "retime/document.hpp"
#include "retime/gltf_read.hpp"

namespace support {

namespace fs = std::filesystem;

fs::path samplesDir();
fs::path toolPath();
// A fresh empty folder under the build tree for one test.
fs::path freshDir(const std::string& name);
// A file's bytes as a string (empty when it cannot be read).
std::string slurp(const fs::path& path);

struct ToolRun {
    int exitCode = -1;
    std::string out, err;
};
// Runs gltf-retime with the given arguments (each shell-quoted) and extra environment ("NAME=value").
ToolRun runTool(const std::vector<std::string>& args, const std::vector<std::string>& env = {});
// The same, killed after `seconds` (exit code 124 then: the run hung), with standard output sent to
// `stdoutPath` when given (e.g. /dev/full).
ToolRun runToolWithin(int seconds, const std::vector<std::string>& args, const std::vector<std::string>& env = {},
                      const std::string& stdoutPath = "");
// The same, the command line prefixed by `prefix` (another program that then runs the tool, such as
// setpriv to run it as another user).
ToolRun runToolUnder(const std::string& prefix, const std::vector<std::string>& args);
// A runToolUnder prefix holding the tool to `bytes` of address space and `seconds`. An AddressSanitizer build
// reserves terabytes of shadow address space at start, so no such limit can hold it: there (scripts/sanitize.sh)
// only the time is limited, ten times longer, and the main build's run of the same tests holds the limits.
std::string addressSpaceLimit(std::uint64_t bytes, int seconds);
// The fault-injection shim (tests/fault/fault_shim.c) as an LD_PRELOAD environment entry.
std::string faultShim();
// The exit status of a process killed by SIGKILL, as runTool (through the shell) reports it.
constexpr int kKilledBySignal = 128 + 9;

// Runs the pinned Khronos glTF-Validator; true when no file has an error (codes in `allowed` excepted).
// `report` receives the validator's output.
bool validate(const std::vector<fs::path>& files, std::string* report, const std::vector<std::string>& allowed = {});

// The validator's error and warning codes (with counts) of each file: {file: {errors: {}, warnings: {}}}.
retime::Json validationCodes(const std::vector<fs::path>& files);

// Errors, and warnings about animation data (codes starting ANIMATION_ or ACCESSOR_ANIMATION_), that
// `output` has and `input` had not: what the tool must never add.
std::vector<std::string> newValidationIssues(const retime::Json& codes, const fs::path& input, const fs::path& output);

// Every sample file with the validator errors it is allowed (only strided.glb has one).
struct Sample {
    fs::path path;
    std::vector<std::string> allowedErrors;
};
std::vector<Sample> samples();
inline void PrintTo(const Sample& s, std::ostream* os) { *os << s.path.filename().string(); }

std::vector<std::uint8_t> readBytes(const fs::path& p);

// A GLB at `path` with one node and one LINEAR rotation channel of `keys` keys at 120 fps (a smooth swing
// about X), its values returned in `quats` when given: long enough for its accessors to span many pages.
void writeLongRotation(const fs::path& path, int keys, std::vector<float>* quats = nullptr);

// The buffer file a written .gltf refers to (its buffers[0].uri, resolved beside it).
fs::path bufferFileOf(const fs::path& gltf);

// Bytes of bufferView `v` of a loaded document.
std::vector<std::uint8_t> viewBytes(const retime::Document& doc, std::size_t v);

// Non-empty strings describe each violation of the fidelity rule between source and output:
// non-animation JSON, non-animation accessor bytes, image bytes, extension-referenced bufferViews,
// buffer layout (no orphaned bytes). Animation values are compared separately.
std::vector<std::string> fidelityViolations(const retime::Asset& source, const retime::Asset& output);

// Animation tracks equal: times exactly, values exactly (rotations up to the sign of each key).
std::vector<std::string> animationDifferences(const retime::Asset& source, const retime::Asset& output);

}  // namespace support
