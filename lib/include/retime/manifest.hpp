#pragma once
// What a run did to each file, for build systems and caches: one JSON line per file (input and its
// SHA-256, options, outputs and theirs, status), and the check that lets a later run skip a file whose
// input, options and outputs are all as recorded.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "retime/document.hpp"

namespace retime {

std::string sha256Hex(const void* data, std::size_t size);
// Of a file's bytes; nothing when it cannot be read.
std::optional<std::string> sha256File(const std::filesystem::path& path);

// The files a glTF reads besides itself (external buffers and images), found from its JSON alone.
std::vector<std::filesystem::path> filesReadBy(const std::filesystem::path& gltf);

struct ManifestEntry {
    std::string input;
    std::string inputSha256;  // of the input and every file it reads, in order
    Json options;             // the tool's version and the options that shape the output
    std::vector<std::pair<std::string, std::string>> outputs;  // path, SHA-256: the file and what it reads
    std::string status;       // written, failed, max-error-exceeded, skipped, unchanged
};

// The input's combined hash (input, then the files it reads); nothing when something cannot be read.
std::optional<std::string> inputHash(const std::filesystem::path& input);
// Every file written for an output (the file, its buffer, copied images) with its SHA-256.
std::vector<std::pair<std::string, std::string>> outputHashes(const std::filesystem::path& output);

Json toJson(const ManifestEntry& e);
// By input path. A missing file is an empty manifest; a malformed line is skipped.
std::map<std::string, ManifestEntry> readManifest(const std::filesystem::path& path);
// One JSON line per entry, written atomically.
void writeManifest(const std::filesystem::path& path, const std::vector<ManifestEntry>& entries);

// True when `previous` recorded this input hash and these options, and every output it recorded still
// has its recorded hash: the file can be skipped.
bool unchanged(const ManifestEntry& previous, const std::string& inputSha256, const Json& options);

}  // namespace retime
