#pragma once
// Writing: the format follows the output's extension. Buffers are laid out anew from the bufferViews
// (one buffer, no orphaned bytes, views 4-byte aligned, bytes unchanged). .glb puts everything in the BIN
// chunk and embeds external images as bufferViews; .gltf writes <name>.bin beside it and copies external
// images next to it when it lives elsewhere. Files appear only on success (temporary name, then rename).
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "retime/boundary.hpp"
#include "retime/document.hpp"

namespace retime {

enum class FileFormat { Gltf, Glb };

// From the extension (.gltf; .glb, .vrm and .vrma are GLB; any case); nothing for anything else.
std::optional<FileFormat> formatOf(const std::filesystem::path& path);

// What the other files of a batch read and write, so that no copied resource of one file lands on
// another's: paths absolute and lexically normal.
struct OutputClaims {
    std::set<std::filesystem::path> files;                                // every input and output of the batch
    std::set<std::pair<std::filesystem::path, std::string>> bufferStems;  // (folder, stem) of .gltf outputs
    // The folder the batch writes into (-o), or empty: every file of an output is created beneath it, its
    // folders entered one at a time without following a symlink (one planted there mid-run is refused).
    std::filesystem::path root;
};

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
    // A .gltf holds its buffer and images as data: URIs (one self-contained file) instead of files
    // beside it. (A .glb always embeds them.)
    bool embedResources = false;
    // The batch this output belongs to, if any.
    std::shared_ptr<const OutputClaims> claims;
    // Where the writer says what it kept as it was although a person should know (one line each, naming
    // the object and its URI): an image whose file is missing, kept as its URI (ReadBoundary::strict makes
    // that an error instead). Nothing is said when null.
    std::vector<std::string>* warnings = nullptr;
};

// Every file writeDocument(doc, path) would create or replace besides its buffer file: the file itself
// and the images it would copy beside a .gltf written elsewhere. (A .gltf's buffer file is named after
// its content, "<name>.<16 hex digits of its XXH3-64>.bin", so it never replaces another file's bytes.)
std::vector<std::filesystem::path> outputFiles(const Document& doc, const std::filesystem::path& path);

// The path "-" writes to standard output, once the whole file is ready: a GLB, or a .gltf with its buffer
// and images embedded as data: URIs. So does a path that exists and is no regular file (a FIFO, a
// character device, a symlink to one, /proc/self/fd/N): it is a stream, written and never replaced, as
// writeFileAtomically (boundary.hpp) treats such names; a directory, a socket or a block device is
// refused (ExitCode::OutputFailed).
// An external image whose file is missing (inside the read roots) is kept as its URI, as written, in a
// .glb too (the spec allows a GLB's image to have a uri), with a line in `warnings`; with a strict read
// boundary (ReadBoundary::strict) it is refused (ExitCode::BadInput) before anything is written.
// A buffer without uri and without data (a .gltf's, or a GLB's placeholder past the first) stays a
// buffer without uri: in a .glb never the first, which would name the BIN chunk (when nothing else has
// data, a 4-byte BIN chunk holds an unused first buffer).
// Images are read through the document's read boundary (boundary.hpp); one that would be copied outside
// the output's folder, or onto a name the run itself writes (the output, its buffer, a temporary, another
// file of the batch), is refused (ExitCode::BadInput) before anything is written.
// Returns the files written (none for standard output).
// Throws retime::Error (ExitCode::OutputFailed, naming the file), leaving no output behind. Guarantees:
// after a kill at any instant the destination holds the complete old set of files or the complete new
// one (a .gltf is renamed into place after its new buffer file, which has a fresh name; the buffer
// file it replaces is removed afterwards if the tool wrote it and nothing names it); files and folders
// are fsync'd before and after the renames; writers of one folder commit one at a time (flock on the
// folder); temporaries are removed on failure, on SIGINT/SIGTERM/SIGHUP once installTempFileCleanup()
// ran, and otherwise by the next commit in that folder once their process is gone.
std::vector<std::filesystem::path> writeDocument(const Document& doc, const std::filesystem::path& path,
                                                 const WriteOptions& options = {});

// The document as one self-contained GLB (buffers packed, external images embedded), in memory: what
// `writeDocument(doc, "-")` would send, for pages that embed a file. Throws as writeDocument does.
// `warnings`: as WriteOptions::warnings.
std::string glbBytes(const Document& doc, std::vector<std::string>* warnings = nullptr);
// The same as bytes: what an in-memory caller (run, pipeline.hpp) sends on.
std::vector<std::byte> writeGlb(const Document& doc);

}  // namespace retime
