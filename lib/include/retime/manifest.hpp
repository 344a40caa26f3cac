#pragma once
// What a run did to each file, for build systems and caches: one JSON line per file (input and its
// SHA-256, options, outputs and theirs, status), and the check that lets a later run skip a file whose
// input, options and outputs are all as recorded.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "retime/batch.hpp"
#include "retime/boundary.hpp"
#include "retime/document.hpp"
#include "retime/pipeline.hpp"

namespace retime {

std::string sha256Hex(const void* data, std::size_t size);  // SHA-256 from libcrypto
// Of a regular file's bytes; nothing when it cannot be read or is not a regular file.
std::optional<std::string> sha256File(const std::filesystem::path& path);

struct ManifestEntry {
    std::string input;
    std::string inputSha256;  // of the input and every file it reads, in order
    Json options;             // the tool's version and the options that shape the output
    std::vector<std::pair<std::string, std::string>> outputs;  // path, SHA-256: the file and what it reads
    std::string status;        // written, failed, max-error-exceeded, skipped, unchanged
    std::string outputSha256;  // the output hashed as inputSha256 hashes an input (so an in-place rerun is known)
};

// The input's combined hash (input, then the files it reads, through `boundary` as the run reads them);
// nothing when something cannot be read.
std::optional<std::string> inputHash(const std::filesystem::path& input, const ReadBoundary& boundary = {});
// Each file written (FileReport::writtenFiles) with its SHA-256.
std::vector<std::pair<std::string, std::string>> outputHashes(const std::vector<std::filesystem::path>& written);

Json toJson(const ManifestEntry& e);
// By input path. A missing file is an empty manifest; a malformed line is skipped.
std::map<std::string, ManifestEntry> readManifest(const std::filesystem::path& path);
// One JSON line per entry, written atomically.
void writeManifest(const std::filesystem::path& path, const std::vector<ManifestEntry>& entries);

// Everything in `job` that shapes what a file's run writes or reports, as JSON: the manifest's key
// for skipping unchanged files, and the report's record of the options. Every option of JobOptions
// passes through it (a build fails when one is added without being looked at here); the ones that
// cannot change a result (threads, the batch's claims) are left out on purpose.
Json jobKey(const JobOptions& job);

// True when `previous` recorded this input hash (or wrote a file with this hash in place) and these
// options, and every output it recorded still has its recorded hash: the file can be skipped.
bool unchanged(const ManifestEntry& previous, const std::string& inputSha256, const Json& options);

// A file's status as the manifest and the report give it: "written", or why not ("max-error-exceeded",
// "max-vertex-error-exceeded", "tolerance-exceeded", "not-written").
std::string fileStatus(const FileReport& report);

// The manifest's view of a batch before it runs: the options every entry records, each input's hash, and
// with the previous run's manifest the items whose input, options and outputs are all as it recorded
// (the same output path first among them), which the run leaves alone.
struct ManifestPlan {
    Json options;
    std::vector<std::string> inputHashes;  // "" for an input that cannot be read
    std::vector<bool> unchanged;
    std::map<std::string, ManifestEntry> previous;  // by input path
};

// `options`: what every entry records as its options (the tool, the command, jobKey(job)). `previous`:
// the manifest to skip unchanged files by; nothing is skipped without one. Inputs are hashed through
// job.read, as the run reads them.
ManifestPlan planManifest(const std::vector<BatchItem>& items, const JobOptions& job, const Json& options,
                          const std::optional<std::filesystem::path>& previous = std::nullopt);

// Item i's entry once the batch ran (`result` is runBatch's for it; ignored for an unchanged item): status
// "unchanged", "skipped", fileStatus of its report, else "failed"; outputs and their hashes as written
// (an unchanged item keeps the ones recorded).
ManifestEntry manifestEntry(const ManifestPlan& plan, std::size_t i, const BatchItem& item, const ItemResult& result,
                            const ReadBoundary& read = {});

}  // namespace retime
