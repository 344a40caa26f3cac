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
    // The .bin beside a .gltf, as a path relative to it; empty: "<output name>.bin". In-place rewrites
    // pass the input's own buffer file so that it is replaced rather than orphaned.
    std::string binPath;
};

// Every file writeDocument(doc, path) would create or replace: the file itself, a .gltf's .bin, and the
// images it would copy beside a .gltf written elsewhere.
std::vector<std::filesystem::path> outputFiles(const Document& doc, const std::filesystem::path& path);

// Throws retime::Error (ExitCode::OutputFailed, naming the file), leaving no output behind.
void writeDocument(const Document& doc, const std::filesystem::path& path, const WriteOptions& options = {});

}  // namespace retime
