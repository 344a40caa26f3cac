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
    // The output directory the batch writes into (-o), when `output` lies in it: every folder of the
    // output is entered beneath it without following a symlink, so one planted mid-run is refused.
    std::filesystem::path root;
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

// A shard: part `index` of `count`, and where it came from ("GitLab (CI_NODE_INDEX=2, CI_NODE_TOTAL=4)";
// empty when given as I/N).
struct Shard {
    std::size_t index = 0, count = 1;
    std::string source;
};

// "I/N" with 0 <= I < N. Throws Error(Usage) for anything else.
Shard parseShard(const std::string& text);

// The shard a scheduler handed this process, from its variables (`variable` returns a variable's value,
// nothing when it is unset; an empty value counts as unset): Slurm job arrays (SLURM_ARRAY_TASK_ID,
// SLURM_ARRAY_TASK_MIN, SLURM_ARRAY_TASK_MAX, SLURM_ARRAY_TASK_COUNT and SLURM_ARRAY_TASK_STEP, which must
// describe a range of task IDs), GitLab parallel jobs (CI_NODE_INDEX, 1-based, and CI_NODE_TOTAL), CircleCI
// (CIRCLE_NODE_INDEX, CIRCLE_NODE_TOTAL), Buildkite (BUILDKITE_PARALLEL_JOB, BUILDKITE_PARALLEL_JOB_COUNT)
// and Kubernetes Indexed Jobs (JOB_COMPLETION_INDEX, with the count in RETIME_SHARD_COUNT since Kubernetes
// sets none). Throws Error(Usage) when none is set, when one is set only in part or out of range, or when
// two schedulers' variables name different shards.
Shard shardFromEnvironment(const std::function<std::optional<std::string>(const char*)>& variable);
// The same over this process's environment (getenv).
Shard shardFromEnvironment();

struct ItemResult {
    std::optional<FileReport> report;  // also set when the max-error gate stopped the write
    std::optional<Error> error;
    bool skipped = false;  // not attempted: an earlier failure stopped the batch
};

struct Progress {
    std::size_t done = 0, total = 0;
    std::string current;  // the file just started or finished
};

// How runBatch runs the files, besides the job each one gets.
struct BatchOptions {
    int jobs = 0;            // files in parallel; < 1: one per core (threads left over work inside each file)
    bool keepGoing = false;  // a failure does not stop the files not yet started
    // When a gate stops a file's write, hand its output curves back in FileReport::gateOutput, so that a
    // report page can show what would have been written (they are dropped otherwise).
    bool keepOutputOnGate = false;
    std::function<void(const Progress&)> onProgress;  // runs under a lock, from worker threads
};

// Each item through processFile with `job`. No output of one item may overwrite a file another one reads
// or writes (the batch's claims, gltf_write.hpp).
std::vector<ItemResult> runBatch(const std::vector<BatchItem>& items, const JobOptions& job,
                                 const BatchOptions& batch = {});

}  // namespace retime
