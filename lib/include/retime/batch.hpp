#pragma once
// Many files: expanding inputs (directories recurse into *.gltf / *.glb), choosing each output, and
// running processFile on a pool of threads. Results come back in input order whatever the job count.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "retime/error.hpp"
#include "retime/gltf_write.hpp"
#include "retime/pipeline.hpp"

namespace retime {

struct BatchItem {
    std::filesystem::path input, output;
};

// One input file: `output` is the output file (required unless inPlace), or an existing directory to
// write it into. Several inputs or a directory:
// `output` is a directory, each file lands at its path relative to the directory it was found under
// (a file named directly lands at the top), with its own extension unless `format` says otherwise.
// Throws Error(Usage) for contradictory or missing options, Error(BadInput) for inputs that do not exist.
std::vector<BatchItem> planBatch(const std::vector<std::filesystem::path>& inputs,
                                 const std::optional<std::filesystem::path>& output, bool inPlace,
                                 std::optional<FileFormat> format);

// Part `index` of `count` of the items: every count-th one in the order of their input paths, so that
// the parts of a list are disjoint, cover it, and do not depend on the order the inputs were named in.
std::vector<BatchItem> shardOf(const std::vector<BatchItem>& items, std::size_t index, std::size_t count);

struct ItemResult {
    std::optional<FileReport> report;  // also set when the max-error gate stopped the write
    std::optional<Error> error;
    bool skipped = false;              // not attempted: an earlier failure stopped the batch
};

struct Progress {
    std::size_t done = 0, total = 0;
    std::string current;  // the file just started or finished
};

// jobs < 1 means one per core. Without keepGoing, a failure stops files not yet started.
// `onProgress` runs under a lock, from worker threads.
std::vector<ItemResult> runBatch(const std::vector<BatchItem>& items, const JobOptions& options, int jobs,
                                 bool keepGoing, const std::function<void(const Progress&)>& onProgress = {});

}  // namespace retime
