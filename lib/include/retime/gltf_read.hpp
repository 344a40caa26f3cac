#pragma once
// Loading: the only stage besides gltf_write that knows files. The file is mapped, its JSON parsed into
// the Document with its buffers (borrowed from the mapping, not copied), every reference bounds-checked,
// and tinygltf (Draco decoding compiled in, images never decoded) checks the non-animation structure.
#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "retime/boundary.hpp"
#include "retime/document.hpp"
#include "retime/impl/track.hpp"

namespace retime {

struct Asset {
    Document document;
    std::vector<Clip> clips;  // every animation, decoded
};

// Something wrong with a file that can still be read, as `inspect` lists it.
struct Problem {
    std::string
        severity;         // "error": glTF forbids it (the other commands refuse it, or repair it with `fix`); "warning"
    std::string code;     // the glTF-Validator's code where it has one (NODE_LOOP), else one of gltf-retime's
    std::string pointer;  // JSON pointer to what it is about: "/nodes/3/children", "/animations/0"
    std::string message;  // one line, naming what and where
    std::string fix;      // the option that repairs it, as messages name options (`repair`); empty if none
};

// The document alone; animations are decoded later (decode.hpp), one channel at a time if need be.
// Resources (external buffers) are read only inside `boundary` (boundary.hpp). A node hierarchy glTF
// forbids (a cycle, a node with two parents) is refused here, for every command before it has written
// anything; with `problems` given it is listed there instead, and the document returned.
Document readDocument(const std::filesystem::path& path, const ReadBoundary& boundary = {},
                      std::vector<Problem>* problems = nullptr);
// The same from bytes in memory (a GLB, or a .gltf whose buffers are data: URIs), copied once. Relative
// URIs resolve as they do for standard input: from the current folder, inside the boundary's roots.
// Errors name the source "<memory>".
Document readDocument(std::span<const std::byte> bytes, const ReadBoundary& boundary = {});

// The JSON alone (no buffers read, nothing checked beyond its syntax): for planning a batch's files.
Document readDocumentJson(const std::filesystem::path& path, const ReadBoundary& boundary = {});

// The files a document names besides itself (external buffers and images, by URI; remote ones left
// out), resolved as the boundary resolves them; whether they may be read is the boundary's call.
std::vector<std::filesystem::path> referencedFiles(const Document& doc);

// Throws retime::Error (ExitCode::BadInput, naming the file) for anything it cannot load faithfully:
// missing or unreadable file, not glTF, JSON syntax error, truncated or corrupt GLB, missing buffer file,
// out-of-bounds accessor or bufferView, sampler count mismatch, EXT_meshopt_compression.
Asset readAsset(const std::filesystem::path& path, const ReadBoundary& boundary = {});

}  // namespace retime
