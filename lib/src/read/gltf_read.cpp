// The one translation unit that compiles tinygltf. Compiled here rather than linked from Debian's
// libtinygltf.so because that build decodes images (re-encoding them on save) and lacks Draco: here it
// is built with Draco decoding and without stb_image, and an image callback that keeps nothing, so image
// bytes are never decoded. tinygltf only checks and loads; the writer patches our own copy of the JSON.
// Everything else first: tiny_gltf.h includes nlohmann/json.hpp (and what it pulls in) under
// `#pragma GCC visibility push(hidden)`, which would otherwise give those declarations hidden visibility.
#include "retime/gltf_read.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <memory>
#include <mutex>
#include <set>
#include <span>
#include <sstream>

#include "retime/impl/decode.hpp"
#include "retime/error.hpp"
#include "read/draco.hpp"
#include "read/glb.hpp"
#include "boundary/output_files.hpp"
#include "boundary/page_buffer.hpp"
#include "read/json_check.hpp"
#include "read/meshopt.hpp"
#include "read/refs.hpp"
#include "boundary/resources.hpp"
#include "core/trace.hpp"
#include "boundary/uri.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_ENABLE_DRACO
#include <tiny_gltf.h>

namespace retime {
namespace {

namespace fs = std::filesystem;

std::uint32_t le32(const std::uint8_t* p) {
    return std::uint32_t(p[0]) | p[1] << 8 | p[2] << 16 | std::uint32_t(p[3]) << 24;
}

// The file's bytes: mapped, or for standard input read into memory. Pages of the mapping arrive as they
// are touched (the JSON, meshes, images); the bulk of animation data is read with pread (Bytes::copy),
// so it is never mapped in and never counts towards the process's memory. A file truncated while it is
// mapped raises SIGBUS when a vanished page is touched; the handler installTempFileCleanup() installs
// turns that into the one-line error and exit 4 (input changed while being read), naming the file.
struct FileBytes {
    PageBuffer bytes;  // standard input
    void* mapped = nullptr;
    std::size_t mappedSize = 0;
    int fd = -1;  // of the mapped file, for pread
    int watch = -1;
    const std::uint8_t* data = nullptr;
    std::size_t size = 0;
    FileBytes() = default;
    FileBytes(const FileBytes&) = delete;
    FileBytes& operator=(const FileBytes&) = delete;
    ~FileBytes() {
        if (mapped) ::munmap(mapped, mappedSize);
        if (fd >= 0) ::close(fd);
        unwatchInput(watch);
    }
};

// Bytes held in memory, copied once into pages of their own (the document borrows its buffers from them).
std::shared_ptr<const FileBytes> memoryBytes(std::span<const std::byte> bytes) {
    auto file = std::make_shared<FileBytes>();
    if (!bytes.empty()) {
        file->bytes = PageBuffer(bytes.size());
        std::memcpy(file->bytes.data(), bytes.data(), bytes.size());
        file->data = file->bytes.data();
        file->size = bytes.size();
    }
    return file;
}

// Standard input ("-"), read to its end.
std::shared_ptr<const FileBytes> readStdin() {
    std::vector<std::uint8_t> bytes;
    std::uint8_t chunk[1 << 16];
    for (;;) {
        const ssize_t n = ::read(STDIN_FILENO, chunk, sizeof chunk);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw InputError(std::string("cannot read standard input: ") + std::strerror(errno));
        if (n == 0) break;
        bytes.insert(bytes.end(), chunk, chunk + n);
    }
    return memoryBytes(std::as_bytes(std::span<const std::uint8_t>(bytes)));
}

// An opened file, mapped. The mapping is private and read-only; `watch` names it for the SIGBUS handler.
std::shared_ptr<const FileBytes> mapFile(OpenedFile opened, const fs::path& name) {
    auto file = std::make_shared<FileBytes>();
    const std::size_t size = std::size_t(opened.size());
    if (opened.size() > SIZE_MAX) throw InputError("is too large to map");
    file->fd = opened.release();
    if (size > 0) {
        void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, file->fd, 0);
        if (p == MAP_FAILED) throw InputError(std::string("cannot read: ") + std::strerror(errno));
        file->mapped = p, file->mappedSize = size;
        file->watch = watchInput(name);
        ::madvise(p, size, MADV_SEQUENTIAL);
        struct stat after;
        if (::fstat(file->fd, &after) != 0 || std::size_t(after.st_size) != size)
            throw InputError("input changed while being read (" + std::to_string(size) + " bytes when opened, " +
                             std::to_string(after.st_size) + " now)");
        file->data = static_cast<const std::uint8_t*>(p);
        file->size = size;
    }
    return file;
}

std::shared_ptr<const FileBytes> readFileBytes(const fs::path& path) {
    if (path == "-") return readStdin();
    OpenedFile opened;
    try {
        opened = openRegularFile(path);
    } catch (const InputError& e) {
        if (std::string(e.what()) == "is a directory") throw InputError("is a directory, not a glTF file");
        throw;
    }
    return mapFile(std::move(opened), path);
}

struct GlbChunks {
    const std::uint8_t* json = nullptr;
    std::size_t jsonSize = 0;
    const std::uint8_t* bin = nullptr;
    std::size_t binSize = 0;
};

// The GLB container: every error names the byte offset in the file where the problem lies (the 12-byte
// header, then each chunk's 8-byte header: length at +0, type at +4, data from +8).
GlbChunks splitGlb(const FileBytes& f) {
    const std::uint8_t* b = f.data;
    auto at = [](std::uint64_t offset) { return "byte offset " + std::to_string(offset); };
    auto hex = [](std::uint32_t v) {
        char text[16];
        std::snprintf(text, sizeof text, "0x%08x", v);
        return std::string(text);
    };
    if (f.size < 20)
        throw InputError("truncated GLB: the file ends at " + at(f.size) +
                         ", inside the 20 bytes of the GLB header and the JSON chunk's header");
    std::uint32_t version = le32(&b[4]), length = le32(&b[8]);
    if (version != 2)
        throw InputError("unsupported GLB version " + std::to_string(version) + " at " + at(4) + " (need 2)");
    if (length > f.size)
        throw InputError("truncated GLB: the header says " + std::to_string(length) + " bytes (at " + at(8) +
                         "), the file ends at " + at(f.size));
    if (length < 20)
        throw InputError("corrupt GLB: the header says " + std::to_string(length) + " bytes (at " + at(8) +
                         "), fewer than the 20 of the headers");
    // Bytes after the length the header gives are not part of the GLB (the validator only warns): ignored.
    GlbChunks c;
    std::uint64_t jsonLen = le32(&b[12]);
    if (le32(&b[16]) != kJsonChunk)
        throw InputError("corrupt GLB: the first chunk is not JSON (its type at " + at(16) + " is " +
                         hex(le32(&b[16])) + ", not JSON's " + hex(kJsonChunk) + ")");
    if (20 + jsonLen > length)
        throw InputError("truncated GLB: the JSON chunk's " + std::to_string(jsonLen) + " bytes (length at " + at(12) +
                         ") would end at " + at(20 + jsonLen) + ", past the GLB's end at " + at(length));
    c.json = &b[20];
    c.jsonSize = jsonLen;
    std::uint64_t next = 20 + jsonLen;
    if (next % 4)
        throw InputError("corrupt GLB: the JSON chunk's length " + std::to_string(jsonLen) + " (at " + at(12) +
                         ") is not a multiple of 4");
    if (next < length) {
        if (next + 8 > length)
            throw InputError("truncated GLB: the chunk header at " + at(next) + " is cut off by the GLB's end at " +
                             at(length));
        std::uint64_t binLen = le32(&b[next]);
        if (next + 8 + binLen > length)
            throw InputError("truncated GLB: the chunk at " + at(next) + " says " + std::to_string(binLen) +
                             " bytes, which would end at " + at(next + 8 + binLen) + ", past the GLB's end at " +
                             at(length));
        if (le32(&b[next + 4]) == kBinChunk) c.bin = &b[next + 8], c.binSize = binLen;
    }
    return c;
}

void checkTopLevel(const Json& j) {
    if (!j.is_object()) throw InputError("not a glTF file: the JSON is not an object");
    auto asset = j.find("asset");
    if (asset == j.end() || !asset->is_object() || !asset->contains("version") ||
        !required(*asset, "version").is_string())
        throw InputError("not a glTF file: no asset.version");
    std::string version = required(*asset, "version");
    if (version.rfind("2.", 0) != 0) throw InputError("unsupported glTF version " + version + " (need 2.x)");
}

// Every buffer's bytes: the GLB BIN chunk and external files borrowed from the read file, data: URIs
// decoded. A buffer without bytes to read (a GLB placeholder without uri, a remote URI) is recorded as
// unavailable, which is only an error once a bufferView in it is read. Missing files and short
// buffers are reported here in plain words; with `problems` (inspect) listed there instead, each such
// buffer left without bytes.
void loadBuffers(Document& doc, const std::shared_ptr<const FileBytes>& file, const GlbChunks* glb,
                 std::vector<Problem>* problems) {
    const Json& j = doc.json;
    auto it = j.find("buffers");
    if (it == j.end()) return;
    for (std::size_t i = 0; i < it->size(); ++i) {
        const std::size_t loaded = doc.buffers.size();
        auto load = [&] {
            const Json& b = (*it)[i];
            std::string where = "buffers[" + std::to_string(i) + "]";
            const std::uint64_t len = required(b, "byteLength").get<std::uint64_t>();
            doc.bufferUnavailable.emplace_back();
            if (!b.contains("uri")) {
                if (!glb || i != 0) {
                    doc.buffers.emplace_back();
                    doc.bufferUnavailable.back() = where + " has no uri" + (glb ? " (a GLB placeholder)" : "");
                    return;
                }
                if (glb->binSize < len)
                    throw InputError("GLB BIN chunk (" + std::to_string(glb->binSize) + " bytes) is shorter than " +
                                     where + ".byteLength " + std::to_string(len));
                doc.buffers.emplace_back(file, glb->bin, std::size_t(len), file->fd,
                                         std::uint64_t(glb->bin - file->data));
                return;
            }
            std::string uri = required(b, "uri");
            if (isDataUri(uri)) {
                // Bounded like a buffer file, before decoding: base64 decodes to 3 bytes per 4 characters,
                // percent-encoding to at most one byte per character.
                const std::size_t comma = uri.find(',');
                const std::uint64_t payload = comma == std::string::npos ? 0 : uri.size() - comma - 1;
                const bool base64 =
                    comma != std::string::npos && comma >= 7 && uri.compare(comma - 7, 7, ";base64") == 0;
                const std::uint64_t decoded = base64 ? payload / 4 * 3 : payload;
                if (decoded > doc.roots->maxBytes())
                    throw InputError(where + " data: URI decodes to about " + std::to_string(decoded) +
                                     " bytes, more than the " + std::to_string(doc.roots->maxBytes()) +
                                     " bytes a resource may have (`read.maxResourceBytes`)");
                std::vector<std::uint8_t> bytes;
                if (!decodeDataUri(uri, &bytes)) throw InputError(where + " has a malformed data: URI");
                if (bytes.size() < len)
                    throw InputError(where + " data: URI holds " + std::to_string(bytes.size()) +
                                     " bytes, fewer than its byteLength " + std::to_string(len));
                bytes.resize(std::size_t(len));
                doc.buffers.emplace_back(std::move(bytes));
                return;
            }
            if (isRemoteUri(uri)) {
                doc.buffers.emplace_back();
                doc.bufferUnavailable.back() =
                    where + " is remote ('" + literalText(uri) + "'); gltf-retime reads local files only";
                return;
            }
            OpenedFile opened = doc.roots->open(uri, where);
            const fs::path resolved = opened.path();
            std::shared_ptr<const FileBytes> external = mapFile(std::move(opened), resolved);
            if (external->size < len)
                throw InputError("buffer file '" + literalText(uri) + "' is shorter than " + where + ".byteLength (" +
                                 std::to_string(external->size) + " < " + std::to_string(len) + ")");
            doc.buffers.emplace_back(external, external->data, std::size_t(len), external->fd, 0);
        };
        try {
            load();
        } catch (const InputError& e) {
            // inspect: the buffer has no bytes, for the reason given, and what reads it says so
            if (!problems) throw;
            doc.buffers.resize(loaded), doc.bufferUnavailable.resize(loaded);
            doc.buffers.emplace_back(), doc.bufferUnavailable.emplace_back(e.what());
            problems->push_back({"error", "BUFFER_UNREADABLE", "/buffers/" + std::to_string(i), e.what(), ""});
        }
    }
}

bool keepNoImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
    return true;
}

std::string firstLine(const std::string& s) {
    std::size_t start = s.find_first_not_of("\n ");
    if (start == std::string::npos) return "unknown error";
    return s.substr(start, s.find('\n', start) - start);
}

// tinygltf checks the structure of everything that is not animation and decodes Draco (so a corrupt
// compressed mesh is caught). It gets that part only: a GLB in memory whose JSON has no animations and
// has stand-ins for the accessors and bufferViews only animations use, and whose BIN holds just
// the bufferViews something else uses. Its cost then follows the non-animation data, not the file size,
// and tinygltf 2.7's refusal of channels without target.node (KHR_animation_pointer) never comes up.
// tinygltf 2.7 trusts the Draco extension: a missing attribute id is a null dereference, an attribute
// of more than four components overruns a four-value stack array, and an index accessor of another
// component size copies past its three-index array. So checkWithTinygltf has each compressed mesh decoded
// once first and checked against what the primitive's accessors say (checkDracoPrimitives, read/draco.cpp).

void checkWithTinygltf(const Document& doc) {
    checkDracoPrimitives(doc);
    Json j = doc.json;
    std::set<std::size_t> all;
    for (std::size_t a = 0; j.contains("animations") && a < j["animations"].size(); ++a) all.insert(a);
    AnimationOnly only = animationOnly(j, all);
    j.erase("animations");
    static const std::uint8_t zeros[64] = {};
    BinLayout bin;
    bin.place(zeros, sizeof zeros);  // what the stand-in bufferViews cover: one element of any accessor type
    const Json standInView = Json{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", sizeof zeros}};
    if (!j.contains("bufferViews")) j["bufferViews"] = Json::array();
    // Views without data (in a buffer without uri, or a remote one) are only an error where the tool reads
    // them; tinygltf gets stand-ins for them and for the accessors and Draco primitives that read them.
    std::vector<bool> unreadable(j["bufferViews"].size(), false);
    for (std::size_t v = 0; v < j["bufferViews"].size(); ++v) {
        Json& bv = j["bufferViews"][v];
        if (only.views[v] || !viewReadable(doc, v)) {
            unreadable[v] = !only.views[v];
            bv = standInView;
            continue;
        }
        bv.erase("extensions");  // EXT_/KHR_meshopt_compression: the bytes placed below are the decoded ones
        const std::size_t b = bv["buffer"].get<std::size_t>(), off = bv.value("byteOffset", std::size_t(0));
        bv["buffer"] = 0;
        bv["byteOffset"] = bin.place(doc.buffers[b].data() + off, bv["byteLength"].get<std::size_t>());
    }
    // tinygltf only needs the accessors meshes, skins and instancing read; the others (animation data,
    // unused ones, which may even carry a type the spec does not know) become stand-ins. Accessors
    // without a bufferView are all zeros in glTF, which tinygltf 2.7 refuses for mesh attributes: those
    // outside Draco primitives get a stand-in view.
    std::vector<bool> used(j.contains("accessors") ? j["accessors"].size() : 0, false), draco(used.size(), false);
    forEachNonAnimationAccessorRef(j, [&](const Json& ref) { used[ref.get<std::size_t>()] = true; });
    std::vector<bool> lost(used.size(), false);  // read from a view without data
    forEachIn(j, "accessors", [&, a = std::size_t(0)](const Json& acc) mutable {
        forEachViewOfAccessor(acc, [&](const Json& v) { lost[a] = lost[a] || unreadable[v.get<std::size_t>()]; });
        ++a;
    });
    forEachIn(j, "meshes", [&](Json& mesh) {
        forEachIn(mesh, "primitives", [&](Json& prim) {
            Json* ext = member(prim, "extensions");
            const Json* dracoExt = ext ? member(*ext, "KHR_draco_mesh_compression") : nullptr;
            if (!dracoExt) return;
            const bool readable = !unreadable[required(*dracoExt, "bufferView").get<std::size_t>()];
            forEachValue(member(prim, "attributes"),
                         [&](const Json& ref) { (readable ? draco : lost)[ref.get<std::size_t>()] = true; });
            if (const Json* i = member(prim, "indices")) (readable ? draco : lost)[i->get<std::size_t>()] = true;
            if (!readable) ext->erase("KHR_draco_mesh_compression");
        });
    });
    const std::size_t standInIndex = j["bufferViews"].size();
    j["bufferViews"].push_back(standInView);
    for (std::size_t a = 0; a < used.size(); ++a) {
        Json& acc = j["accessors"][a];
        if (lost[a])
            acc = Json{{"componentType", 5126}, {"count", 1}, {"type", acc["type"]}, {"bufferView", standInIndex}};
        else if (!used[a]) acc = Json{{"componentType", 5126}, {"count", 1}, {"type", "SCALAR"}};
        else if (!acc.contains("bufferView") && !draco[a]) acc["bufferView"] = standInIndex, acc.erase("byteOffset");
    }
    j["buffers"] = Json::array({Json{{"byteLength", align4(bin.size)}}});
    // Images by URI are not loaded (TINYGLTF_NO_EXTERNAL_IMAGE); embedded ones reach keepNoImage.
    std::ostringstream glbStream;
    try {
        writeGlb(glbStream, j.dump(), bin);
    } catch (const std::length_error& e) {
        throw InputError(std::string("the non-animation part is too large to check: ") + e.what());
    }
    const std::string glb = glbStream.str();

    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(keepNoImage, nullptr);
    loader.SetStoreOriginalJSONForExtrasAndExtensions(false);
    tinygltf::Model model;
    std::string err, warn;
    if (!loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(glb.data()),
                                     unsigned(glb.size()), doc.baseDir.string()))
        throw InputError(firstLine(err));
}

// The JSON of a GLB or .gltf, and where a GLB's chunks lie.
Document parseDocument(const fs::path& path, const FileBytes& file, const ReadBoundary& boundary, GlbChunks* chunks,
                       bool* glb) {
    Document doc;
    doc.roots = std::make_shared<const ReadRoots>(path == "-" ? fs::path(".") : path.parent_path(), boundary);
    doc.baseDir = doc.roots->base();
    doc.source = path;
    *glb = file.size >= 4 && le32(file.data) == kGlbMagic;
    if (*glb) {
        *chunks = splitGlb(file);
        doc.json = parseJson(chunks->json, chunks->jsonSize, std::size_t(chunks->json - file.data));
    } else {
        std::size_t i = 0;
        const std::uint8_t* bytes = file.data;
        if (file.size >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF) i = 3;
        while (i < file.size && std::isspace(bytes[i])) ++i;
        if (i == file.size)
            throw InputError("not a glTF file (neither GLB nor JSON): " +
                             std::string(file.size ? "nothing but white space" : "the file is empty"));
        if (bytes[i] != '{')
            throw InputError("not a glTF file (neither GLB nor JSON): byte offset " + std::to_string(i) +
                             " is neither white space nor the '{' a glTF's JSON starts with");
        doc.json = parseJson(bytes, file.size);
    }
    return doc;
}

// The hierarchy every command plays: one check, at load, before any command has written anything.
void checkNodeHierarchy(const Json& j, std::vector<Problem>* problems) {
    const std::optional<HierarchyProblem> p = nodeHierarchyProblem(j);
    if (!p) return;
    if (!problems)
        throw InputError(p->message +
                         ", which glTF forbids; the file's node hierarchy must be fixed where it was made (which link "
                         "to drop is not gltf-retime's to guess)");
    problems->push_back(
        {"error", p->code, p->pointer, p->message + ", which glTF forbids (every other command refuses the file)", ""});
}

Document loadDocument(const fs::path& path, const ReadBoundary& boundary, std::vector<Problem>* problems = nullptr,
                      std::shared_ptr<const FileBytes> file = nullptr) {
    StageTimer timer;
    if (!file) file = readFileBytes(path);
    timer.lap("read file");
    GlbChunks chunks;
    bool glb = false;
    Document doc = parseDocument(path, *file, boundary, &chunks, &glb);
    timer.lap("parse json");
    checkTopLevel(doc.json);
    if (problems) {
        // inspect: what parses is answered. A JSON whose shape is wrong gets no further (nothing after it
        // could trust its types), so its facts are empty; past the shape, each later check's failure is
        // listed and the load goes on, what it would have refused failing where a channel reads it.
        try {
            checkStructure(doc.json);
        } catch (const InputError& e) {
            const std::string message = e.what();  // "/animations/0/channels/1/target/node: expected an index, ..."
            problems->push_back({"error", "GLTF_STRUCTURE",
                                 message.starts_with("/") ? message.substr(0, message.find(": ")) : "", message, ""});
            doc.json = Json{{"asset", doc.json["asset"]}};
            return doc;
        }
        checkNodeHierarchy(doc.json, problems);
        loadBuffers(doc, file, glb ? &chunks : nullptr, problems);
        auto listed = [&](const char* code, auto&& check) {
            try {
                check();
            } catch (const InputError& e) {
                problems->push_back({"error", code, "", e.what(), ""});
            }
        };
        listed("MESHOPT_UNREADABLE", [&] { decodeMeshoptViews(doc); });
        listed("REFERENCE_INVALID", [&] { checkReferences(doc); });
        listed("GLTF_INVALID", [&] { checkWithTinygltf(doc); });
        return doc;
    }
    checkStructure(doc.json);
    checkNodeHierarchy(doc.json, nullptr);
    loadBuffers(doc, file, glb ? &chunks : nullptr, nullptr);
    decodeMeshoptViews(doc);
    checkReferences(doc);
    timer.lap("buffers");
    checkWithTinygltf(doc);
    timer.lap("tinygltf");
    return doc;
}

template <class F>
auto reportingFile(const fs::path& path, F&& f, const char* streamName = "<stdin>") {
    const std::string name = path == "-" ? streamName : path.string();
    try {
        return f();
    } catch (const InputError& e) {
        throw Error(ExitCode::BadInput, name, e.what());
    } catch (const Json::exception& e) {
        throw Error(ExitCode::BadInput, name, std::string("malformed glTF: ") + e.what());
    } catch (const std::bad_alloc&) {
        throw Error(ExitCode::BadInput, name, "out of memory while loading");
    }
}

}  // namespace

std::vector<fs::path> referencedFiles(const Document& doc) {
    std::vector<fs::path> files;
    for (const ResourceRef& r : uriResources(doc.json)) {
        if (isRemoteUri(r.uri)) continue;
        try {
            files.push_back(doc.roots->target(r.uri));
        } catch (const InputError&) {}
    }
    return files;
}

Document readDocument(const fs::path& path, const ReadBoundary& boundary, std::vector<Problem>* problems) {
    return reportingFile(path, [&] { return loadDocument(path, boundary, problems); });
}

Document readDocument(std::span<const std::byte> bytes, const ReadBoundary& boundary) {
    // Read as standard input is: "-" names the source, and relative URIs resolve from the current folder.
    return reportingFile(
        "-", [&] { return loadDocument("-", boundary, nullptr, memoryBytes(bytes)); }, "<memory>");
}

Document readDocumentJson(const fs::path& path, const ReadBoundary& boundary) {
    return reportingFile(path, [&] {
        std::shared_ptr<const FileBytes> file = readFileBytes(path);
        GlbChunks chunks;
        bool glb = false;
        return parseDocument(path, *file, boundary, &chunks, &glb);
    });
}

Asset readAsset(const fs::path& path, const ReadBoundary& boundary) {
    return reportingFile(path, [&] {
        Asset a;
        a.document = loadDocument(path, boundary);
        a.clips = decodeAnimations(a.document);
        return a;
    });
}

}  // namespace retime
