#pragma once
// Loading: the only stage besides gltf_write that knows files. tinygltf reads and checks the asset (with
// Draco decoding compiled in, images left undecoded); the Document keeps the source JSON and buffer bytes.
#include <filesystem>
#include <vector>

#include "retime/document.hpp"
#include "retime/track.hpp"

namespace retime {

struct Asset {
    Document document;
    std::vector<Clip> clips;  // every animation, decoded
};

// Throws retime::Error (ExitCode::BadInput, naming the file) for anything it cannot load faithfully:
// missing or unreadable file, not glTF, JSON syntax error, truncated or corrupt GLB, missing buffer file,
// out-of-bounds accessor or bufferView, sampler count mismatch, EXT_meshopt_compression.
Asset readAsset(const std::filesystem::path& path);

}  // namespace retime
