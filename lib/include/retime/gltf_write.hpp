#pragma once
// Writing: the format follows the output's extension. Buffers are laid out anew from the bufferViews
// (one buffer, no orphaned bytes, views 4-byte aligned, bytes unchanged). .glb puts everything in the BIN
// chunk and embeds external images as bufferViews; .gltf writes <name>.bin beside it and copies external
// images next to it when it lives elsewhere. Files appear only on success (temporary name, then rename).
#include <filesystem>
#include <optional>
#include <vector>

#include "retime/document.hpp"

namespace retime {

enum class FileFormat { Gltf, Glb };

// True when both name the same file (or would, for paths not created yet).
bool samePath(const std::filesystem::path& a, const std::filesystem::path& b);

// From the extension (.gltf / .glb, any case); nothing for anything else.
std::optional<FileFormat> formatOf(const std::filesystem::path& path);

struct WriteOptions {
    // Write the buffers as the document lays them out (buffer 0 as the GLB BIN chunk, data: URIs kept,
    // other URIs written as files) instead of packing them into one. For generators that need a
    // particular layout; the tool itself always packs.
    bool keepLayout = false;
    // The output replaces the source (an in-place rewrite): the source's own buffer files become part
    // of the old set and are removed once nothing in their folder refers to them. Otherwise a file the
    // source reads is never removed or changed.
    bool replacesSource = false;
    // For the path "-" (standard output), which has no extension: the format, GLB by default.
    std::optional<FileFormat> format;
};

// Every file writeDocument(doc, path) would create or replace besides its buffer file: the file itself
// and the images it would copy beside a .gltf written elsewhere. (A .gltf's buffer file is named after
// its content, "<name>.<16 hex digits>.bin", so it never replaces another file's bytes.)
std::vector<std::filesystem::path> outputFiles(const Document& doc, const std::filesystem::path& path);

// The path "-" writes to standard output, once the whole file is ready: a GLB, or a .gltf with its buffer
// and images embedded as data: URIs.
// Throws retime::Error (ExitCode::OutputFailed, naming the file), leaving no output behind. Guarantees:
// after a kill at any instant the destination holds the complete old set of files or the complete new
// one (a .gltf is renamed into place after its new buffer file, which has a fresh name; the buffer
// file it replaces is removed afterwards); writers of one folder commit one at a time (flock on the
// folder); temporaries are removed on failure, on SIGINT/SIGTERM/SIGHUP once installTempFileCleanup()
// ran, and otherwise by the next commit in that folder once their process is gone.
void writeDocument(const Document& doc, const std::filesystem::path& path, const WriteOptions& options = {});

// Any file, with the same temporary-then-rename guarantee (reports, manifests).
void writeFileAtomically(const std::filesystem::path& path, const void* data, std::size_t size);

// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove this process's temporaries, then die by
// the signal as before. For programs (the CLI); a library user with its own handlers may skip it.
void installTempFileCleanup();

}  // namespace retime
