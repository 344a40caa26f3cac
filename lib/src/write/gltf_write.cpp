#include "retime/gltf_write.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>
#include <sstream>

#include "retime/error.hpp"
#include "retime/gltf_read.hpp"
#include "read/glb.hpp"
#include "read/json_check.hpp"
#include "read/meshopt.hpp"
#include "read/refs.hpp"
#include "boundary/output_files.hpp"
#include "boundary/resources.hpp"
#include "boundary/uri.hpp"

namespace retime {
namespace {

namespace fs = std::filesystem;

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string mimeFor(const fs::path& p) {
    std::string ext = lower(p.extension().string());
    if (ext == ".png") return "image/png";
    if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
    if (ext == ".webp") return "image/webp";
    if (ext == ".ktx2") return "image/ktx2";
    return "application/octet-stream";
}

void writeGlb(std::ostream& out, const Json& j, const BinLayout& bin) {
    try {
        writeGlb(out, j.dump(-1, ' ', false, Json::error_handler_t::replace), bin);
    } catch (const std::length_error& e) {
        throw OutputError(e.what());
    }
}

fs::path outputDir(const fs::path& path) { return path.parent_path().empty() ? fs::path(".") : path.parent_path(); }

fs::path absoluteNormal(const fs::path& p) {
    std::error_code ec;
    const fs::path a = fs::absolute(p, ec);
    return (ec ? p : a).lexically_normal();
}

bool sameDirectory(const Document& doc, const fs::path& outDir) {
    std::error_code ec;
    return fs::equivalent(doc.baseDir.empty() ? fs::path(".") : doc.baseDir, outDir, ec);
}

std::shared_ptr<const ReadRoots> rootsOf(const Document& doc) {
    return doc.roots ? doc.roots : std::make_shared<const ReadRoots>(doc.baseDir, ReadBoundary{});
}

// External image files of a document: the image, its URI, the file it names and the URI as a relative
// path (for a copy beside an output elsewhere); `problem` when the URI names no local file.
struct ImageFile {
    std::size_t index;
    std::string uri;
    fs::path source, relative;
    std::string problem;
    std::string where() const { return "images[" + std::to_string(index) + "]"; }
};
std::vector<ImageFile> externalImages(const Document& doc, const ReadRoots& roots) {
    std::vector<ImageFile> out;
    for (const ResourceRef& r : uriResources(doc.json)) {
        if (r.buffer || isRemoteUri(r.uri)) continue;
        ImageFile f{r.index, r.uri, {}, fs::path(decodeUri(r.uri)).lexically_normal(), {}};
        try {
            f.source = roots.target(r.uri);
        } catch (const InputError& e) {
            f.problem = e.what();
        }
        out.push_back(std::move(f));
    }
    return out;
}

// A resource read whole for embedding: mapped, not copied onto the heap.
struct Mapping {
    void* data = nullptr;
    std::size_t size = 0;
    int watch = -1;
    explicit Mapping(const OpenedFile& f) : size(std::size_t(f.size())) {
        if (size == 0) return;
        data = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, f.fd(), 0);
        if (data == MAP_FAILED)
            data = nullptr, throw InputError(f.path().string() + ": cannot read: " + std::strerror(errno));
        watch = watchInput(f.path());
    }
    Mapping(const Mapping&) = delete;
    Mapping& operator=(const Mapping&) = delete;
    ~Mapping() {
        if (data) ::munmap(data, size);
        unwatchInput(watch);
    }
    const std::uint8_t* bytes() const { return static_cast<const std::uint8_t*>(data); }
};

// The output buffer: ranges borrowed from the document, plus the images it maps for embedding.
struct Layout : BinLayout {
    std::vector<std::unique_ptr<Mapping>> mapped;
};

const Mapping& mapImage(Layout& layout, const ReadRoots& roots, const ImageFile& f) {
    if (!f.problem.empty()) throw InputError(f.where() + " uri " + f.problem);
    OpenedFile opened = roots.open(f.uri, f.where());
    layout.mapped.push_back(std::make_unique<Mapping>(opened));
    return *layout.mapped.back();
}

// Why `dst`, where a resource would be copied, may not be written: it is a file this run (or its batch)
// writes or reads, or has the name of the tool's own temporaries and buffer files. "" when it may.
std::string reservedBy(const fs::path& dst, const fs::path& output, const OutputClaims* claims) {
    const fs::path d = absoluteNormal(dst), out = absoluteNormal(output);
    const std::string name = d.filename().string();
    if (d == out || samePath(d, out)) return "the output itself";
    if (d.parent_path() == out.parent_path() && isToolBufferName(name, out.stem().string()))
        return "the output's own buffer file";
    if (isToolTemporaryName(name)) return "a name of the tool's temporary files";
    if (claims) {
        if (claims->files.count(d)) return "a file another input of this run reads or writes";
        for (const auto& [dir, stem] : claims->bufferStems)
            if (d.parent_path() == dir && isToolBufferName(name, stem))
                return "the buffer file of another output of this run";
    }
    return "";
}

bool sameBytes(const OpenedFile& a, const fs::path& existing) {
    OpenedFile b;
    try {
        b = openRegularFile(existing, true);
    } catch (const InputError&) {
        return false;
    }
    return sameBytes(a, b);
}

// Local buffer files a .gltf on disk refers to, resolved against its folder (nothing if it cannot be read).
std::vector<fs::path> bufferFilesOf(const fs::path& gltf) {
    std::vector<fs::path> files;
    try {
        OpenedFile f = openRegularFile(gltf);
        if (f.size() > (std::uint64_t(1) << 30)) return files;
        std::string text(std::size_t(f.size()), '\0');
        f.readAt(0, text.data(), text.size());
        for (const ResourceRef& r : uriResources(parseJson(text)))
            if (r.buffer && !isRemoteUri(r.uri)) files.push_back(outputDir(gltf) / fs::path(decodeUri(r.uri)));
    } catch (const std::exception&) {}
    return files;
}

// An EXT_/KHR_meshopt_compression that no bufferView uses any more (the animation views the run
// rewrote were the compressed ones) leaves extensionsUsed and extensionsRequired.
void pruneMeshoptExtensions(Json& j) {
    for (const char* name : {"EXT_meshopt_compression", "KHR_meshopt_compression"}) {
        bool used = false;
        forEachIn(j, "bufferViews", [&](const Json& bv) {
            const Json* ext = member(bv, "extensions");
            used = used || (ext && member(*ext, name));
        });
        if (used) continue;
        for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
            auto it = j.find(key);
            if (it == j.end() || !it->is_array()) continue;
            Json kept = Json::array();
            for (const Json& e : *it)
                if (e != name) kept.push_back(e);
            if (kept.size() == it->size()) continue;
            if (kept.empty()) j.erase(key);
            else *it = std::move(kept);
        }
    }
}

// Everything to standard output, once complete: a GLB, or a .gltf with its buffer and images embedded as
// data: URIs, so that the stream is one self-contained file.
void writeStdout(const std::string& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(STDOUT_FILENO, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw OutputError(std::string("cannot write to standard output: ") + std::strerror(errno));
        done += std::size_t(n);
    }
}

// The folder a batch's outputs must stay beneath (OutputClaims::root), or none.
const fs::path* batchRoot(const WriteOptions& options) {
    return options.claims && !options.claims->root.empty() ? &options.claims->root : nullptr;
}

// The document's own buffer layout, written as it is: for generators that need a particular layout.
std::vector<fs::path> writeKeepingLayout(const Document& doc, const fs::path& path, FileFormat format) {
    const Json& j = doc.json;
    const fs::path outDir = outputDir(path);
    OutputSet set;
    const std::size_t buffers = arraySize(j, "buffers");
    for (std::size_t i = 0; i < buffers; ++i) {
        const Json& b = required(j, "buffers")[i];
        if (!b.contains("uri")) {
            if (format != FileFormat::Glb || i != 0) throw OutputError("buffers[" + std::to_string(i) + "] has no uri");
            continue;
        }
        std::string uri = required(b, "uri");
        if (isDataUri(uri)) continue;
        set.write(outDir / fs::u8path(decodeUri(uri)), doc.buffers.at(i).data(), doc.buffers[i].size());
    }
    std::ostream& out = set.create(path);
    if (format == FileFormat::Glb) {
        BinLayout bin;
        if (buffers > 0 && !required(j, "buffers")[0].contains("uri"))
            bin.place(doc.buffers.at(0).runs(0, doc.buffers[0].size()), doc.buffers[0].size());
        writeGlb(out, j, bin);
    } else {
        out << j.dump(2, ' ', false, Json::error_handler_t::replace) << '\n';
    }
    set.finish(out);
    set.commit(path);
    return set.committed();
}

// A buffer without bytes to write (a meshopt fallback, whose views were decoded at load; a buffer without
// uri or a remote one whose views nothing read) stays a buffer of its own, its JSON as it was and its
// views at their offsets in it; the data buffer comes first.
bool isDataless(const Document& doc, std::size_t b, std::size_t sourceBuffers) {
    return b < sourceBuffers && ((b < doc.bufferDecoded.size() && doc.bufferDecoded[b]) ||
                                 (b < doc.bufferUnavailable.size() && !doc.bufferUnavailable[b].empty()));
}

// bufferViews, in order, into the one output buffer; views with the same source range stay shared.
// Returns the views left on dataless buffers, with their source buffer.
std::vector<std::pair<std::size_t, std::size_t>> placeBufferViews(const Document& doc, Json& j, Layout& layout) {
    std::map<std::tuple<std::size_t, std::size_t, std::size_t>, std::size_t> placed;
    auto place = [&](std::size_t b, std::size_t off, std::size_t len) {
        if (b >= doc.buffers.size() || off > doc.buffers[b].size() || len > doc.buffers[b].size() - off)
            throw std::logic_error("bufferView outside its buffer at write time");
        auto key = std::make_tuple(b, off, len);
        auto it = placed.find(key);
        const Bytes& bytes = doc.buffers[b];
        std::size_t at = it != placed.end() ? it->second : layout.place(bytes.runs(off, len), len);
        placed.emplace(key, at);
        return at;
    };
    const std::size_t sourceBuffers = j.contains("buffers") ? j["buffers"].size() : 0;
    std::vector<std::pair<std::size_t, std::size_t>> carriedViews;
    if (!j.contains("bufferViews")) return carriedViews;
    for (std::size_t v = 0; v < j["bufferViews"].size(); ++v) {
        Json& bv = j["bufferViews"][v];
        // Compressed views keep their compressed bytes as stored.
        if (Json* m = meshoptOf(bv)) {
            const std::size_t at = place((*m)["buffer"].get<std::size_t>(), m->value("byteOffset", std::size_t(0)),
                                         (*m)["byteLength"].get<std::size_t>());
            (*m)["buffer"] = 0;
            if (at != 0 || m->contains("byteOffset")) (*m)["byteOffset"] = at;
        }
        const std::size_t b = bv["buffer"];
        if (isDataless(doc, b, sourceBuffers)) {
            carriedViews.emplace_back(v, b);
            continue;
        }
        const std::size_t at = place(b, bv.value("byteOffset", std::size_t(0)), bv["byteLength"].get<std::size_t>());
        bv["buffer"] = 0;
        if (at != 0 || bv.contains("byteOffset")) bv["byteOffset"] = at;
    }
    return carriedViews;
}

// Where an external image goes when the .gltf is written to another folder.
struct Copy {
    const ImageFile* image;
    fs::path destination;
};

// How the output is being written, as the image and buffer steps need to know it.
struct Target {
    fs::path path, outDir;
    FileFormat format;
    bool toStdout = false;
    bool selfContained = false;  // a .gltf holding its buffer and images as data: URIs
};

// An image whose file is missing keeps its URI as written, in a .glb too (a GLB's image may name a file by
// URI): said in a warning, or with a strict boundary refused before anything is written. Nothing of it
// is read or copied, so nothing outside the roots is reached: ReadRoots::missing answers only for a URI
// inside them.
void keepMissingImage(const ImageFile& f, const ReadRoots& roots, const WriteOptions& options) {
    const std::string what =
        f.where() + " uri '" + literalText(f.uri) + "' names a missing file (" + literalText(f.source.string()) + ")";
    if (roots.strict())
        throw InputError(what + "; restore the file, or leave out `read.strict` to keep the URI as written");
    if (options.warnings)
        options.warnings->push_back(what + "; the output keeps the URI as written (`read.strict` refuses the file)");
}

// External images: embedded in a .glb or a self-contained .gltf, copied beside a .gltf written elsewhere.
// Every byte of them is read through the boundary (ReadRoots), and every copy lands inside the output's
// folder under a name no other file of the run has. Returns the copies to make.
std::vector<Copy> placeImages(const Document& doc, const std::vector<ImageFile>& images, const ReadRoots& roots,
                              const Target& to, const WriteOptions& options, Json& j, Layout& layout) {
    std::vector<Copy> copies;
    const bool sameDir = !to.toStdout && sameDirectory(doc, to.outDir);
    // Added before references into j are taken: ordered_json moves its values when a key is added.
    if (to.format == FileFormat::Glb && !images.empty() && !j.contains("bufferViews")) j["bufferViews"] = Json::array();
    for (const ImageFile& f : images) {
        if (f.problem.empty() && roots.missing(f.uri)) {
            keepMissingImage(f, roots, options);
            continue;
        }
        Json& img = j["images"][f.index];
        if (to.format == FileFormat::Glb) {
            const Mapping& m = mapImage(layout, roots, f);
            Json view = Json::object();
            view["buffer"] = 0;
            view["byteOffset"] = layout.place(m.bytes(), m.size);
            view["byteLength"] = m.size;
            j["bufferViews"].push_back(std::move(view));
            Json embedded = Json::object();  // same keys in the same order, uri -> bufferView + mimeType
            for (auto& [k, v] : img.items()) {
                if (k == "uri") {
                    embedded["bufferView"] = j["bufferViews"].size() - 1;
                    embedded["mimeType"] = img.value("mimeType", mimeFor(f.relative));
                } else if (k != "mimeType") {
                    embedded[k] = v;
                }
            }
            img = std::move(embedded);
        } else if (to.selfContained) {
            const Mapping& m = mapImage(layout, roots, f);
            img["uri"] =
                "data:" + img.value("mimeType", mimeFor(f.relative)) + ";base64," + encodeBase64(m.bytes(), m.size);
        } else if (!sameDir) {
            if (!f.problem.empty()) throw InputError(f.where() + " uri " + f.problem);
            const fs::path dst = (to.outDir / f.relative).lexically_normal();
            // A relative URI reaching out of the folder ("../textures/a.png") may already resolve to the
            // source file from the new place too: nothing to copy or read then.
            if (samePath(f.source, dst)) continue;
            if (f.relative.is_absolute() || f.relative.empty() || *f.relative.begin() == "..")
                throw InputError(f.where() + " uri '" + literalText(f.uri) +
                                 "' would be copied outside the output folder " + to.outDir.string() +
                                 "; write a .glb or embed the images instead");
            if (const std::string why = reservedBy(dst, to.path, options.claims.get()); !why.empty())
                throw InputError(f.where() + " uri '" + literalText(f.uri) + "' would be copied to " +
                                 literalText(dst.string()) + ", which is " + why);
            copies.push_back({&f, dst});
        }
    }
    return copies;
}

// The buffers list: one data buffer (keeping the first data buffer's own properties: name, extras,
// extensions) named `binName` or embedded, then the dataless buffers the carried views stay on.
void assembleBuffers(const Document& doc, const Target& to, Layout& layout,
                     const std::vector<std::pair<std::size_t, std::size_t>>& carriedViews, const std::string& binName,
                     Json& j) {
    const std::size_t sourceBuffers = j.contains("buffers") ? j["buffers"].size() : 0;
    Json buffer = Json::object();
    for (std::size_t b = 0; b < sourceBuffers; ++b)
        if (!isDataless(doc, b, sourceBuffers)) {
            buffer = j["buffers"][b];
            break;
        }
    buffer.erase("uri");
    std::map<std::size_t, std::size_t> carriedAt;  // source buffer -> output index
    Json carried = Json::array();
    for (const auto& [v, b] : carriedViews) carriedAt.emplace(b, 0);
    // A GLB's first buffer without uri is its BIN chunk (the validator's BUFFER_MISSING_GLB_DATA when there
    // is none): a buffer without uri and without data (a .gltf's, whose bytes nobody has) may not come
    // first. When nothing else has data, an unused 4-byte buffer of zeros takes the first place; the
    // buffer without uri stays one, its views on it, as in the source.
    if (to.format == FileFormat::Glb && layout.size == 0 && !carriedAt.empty() &&
        !j["buffers"][carriedAt.begin()->first].contains("uri")) {
        static const std::uint8_t kUnusedFirstBuffer[4] = {};
        layout.place(kUnusedFirstBuffer, sizeof kUnusedFirstBuffer);
    }
    std::size_t next = layout.size ? 1 : 0;
    for (auto& [b, at] : carriedAt) {  // in source order
        at = next++;
        carried.push_back(j["buffers"][b]);
    }
    for (const auto& [v, b] : carriedViews) j["bufferViews"][v]["buffer"] = carriedAt[b];
    forEachBufferRef(j, [&](const Json& ref) {
        if (!ref.is_number_integer() || ref.get<std::int64_t>() < 0 || ref.get<std::uint64_t>() >= next)
            throw std::logic_error("buffer reference left unplaced at write time");
    });
    pruneMeshoptExtensions(j);
    buffer["byteLength"] = layout.size;
    if (layout.size == 0) {
        j.erase("buffers");
        if (!carried.empty()) j["buffers"] = std::move(carried);
        return;
    }
    if (to.format == FileFormat::Gltf) {
        Json ordered = Json::object();
        if (to.selfContained) {
            std::ostringstream bin;
            writeSegments(bin, layout, layout.size);
            const std::string b = bin.str();
            ordered["uri"] = "data:application/octet-stream;base64," +
                             encodeBase64(reinterpret_cast<const std::uint8_t*>(b.data()), b.size());
        } else {
            ordered["uri"] = encodeUri(binName);
        }
        for (auto& [k, v] : buffer.items()) ordered[k] = v;
        buffer = std::move(ordered);
    }
    j["buffers"] = Json::array({buffer});
    for (Json& c : carried) j["buffers"].push_back(std::move(c));
}

// A .gltf with its buffer file and image copies, all old-or-new: written beside their final names,
// committed together. The buffer files the replaced .gltf referred to go once the new one is in place,
// unless a glTF beside them still names them, the source reads them and is not the file being replaced,
// or they are not the tool's own (output_files.hpp). So do buffer files this tool named for this output
// earlier and that a kill left.
std::vector<fs::path> commitGltfFiles(const Document& doc, const Target& to, const Json& j, const Layout& layout,
                                      const std::string& binName, const std::vector<Copy>& copies,
                                      const ReadRoots& roots, const WriteOptions& options) {
    OutputSet set;
    const fs::path binPath = to.outDir / binName;
    const fs::path* root = batchRoot(options);
    if (layout.size) {
        std::ostream& bin = set.create(binPath, root);
        writeSegments(bin, layout, layout.size);
        set.finish(bin);
    }
    for (const Copy& c : copies) {
        const OpenedFile source = roots.open(c.image->uri, c.image->where());
        if (sameBytes(source, c.destination)) continue;  // already there
        std::ostream& out = set.create(c.destination, root ? root : &to.outDir);
        source.stream([&](const std::uint8_t* p, std::size_t n) {
            out.write(reinterpret_cast<const char*>(p), std::streamsize(n));
        });
        set.finish(out);
    }
    {
        std::ostream& out = set.create(to.path, root);
        out << j.dump(2, ' ', false, Json::error_handler_t::replace) << '\n';
        set.finish(out);
    }
    const std::vector<fs::path> sourceFiles = options.replacesSource ? std::vector<fs::path>{} : referencedFiles(doc);
    set.commit(to.path, [&] {
        std::vector<fs::path> old = bufferFilesOf(to.path), obsolete;
        for (const std::string& name : toolBufferNamesIn(to.outDir, to.path.stem().string()))
            old.push_back(to.outDir / name);
        for (const fs::path& f : old) {
            bool keep = samePath(f, binPath);
            for (const fs::path& s : sourceFiles) keep = keep || samePath(f, s);
            if (!keep) obsolete.push_back(f);
        }
        return obsolete;
    });
    return set.committed();
}

// `memory`: the whole file into that string instead of any file (what "-" writes, not sent anywhere).
std::vector<fs::path> write(const Document& doc, const fs::path& path, FileFormat format, const WriteOptions& options,
                            std::string* memory = nullptr) {
    Target to;
    to.path = path, to.format = format;
    // A name that is a stream (a FIFO, a device, /proc/self/fd/1) the user named gets what "-" gets: one
    // self-contained file, written once complete and never replaced. Outputs of a folder (-o DIR) are
    // the tool's names inside it, where nothing is followed out of the folder: always replaced.
    const std::optional<struct stat> stream =
        path == "-" || memory || batchRoot(options) ? std::nullopt : streamTarget(path);
    to.toStdout = path == "-" || memory || stream;
    to.outDir = to.toStdout ? fs::path(".") : outputDir(path);
    to.selfContained = format == FileFormat::Gltf && (to.toStdout || options.embedResources);
    const std::shared_ptr<const ReadRoots> roots = rootsOf(doc);

    Json j = doc.json;
    Layout layout;
    const auto carriedViews = placeBufferViews(doc, j, layout);
    const std::vector<ImageFile> images = externalImages(doc, *roots);
    const std::vector<Copy> copies = placeImages(doc, images, *roots, to, options, j, layout);
    const std::string binName = toolBufferName(path.stem().string(), contentHash(layout, layout.size));
    assembleBuffers(doc, to, layout, carriedViews, binName, j);

    if (to.toStdout) {
        std::ostringstream out;
        if (format == FileFormat::Glb) writeGlb(out, j, layout);
        else out << j.dump(2, ' ', false, Json::error_handler_t::replace) << '\n';
        if (memory) *memory = std::move(out).str();
        else if (stream) writeStream(path, *stream, out.view().data(), out.view().size());
        else writeStdout(out.str());
        return {};
    }
    if (format == FileFormat::Glb || to.selfContained) {
        OutputSet set;
        std::ostream& out = set.create(path, batchRoot(options));
        if (format == FileFormat::Glb) writeGlb(out, j, layout);
        else out << j.dump(2, ' ', false, Json::error_handler_t::replace) << '\n';
        set.finish(out);
        set.commit(path);
        return set.committed();
    }
    return commitGltfFiles(doc, to, j, layout, binName, copies, *roots, options);
}

}  // namespace

std::optional<FileFormat> formatOf(const fs::path& path) {
    std::string ext = lower(path.extension().string());
    if (ext == ".gltf") return FileFormat::Gltf;
    // VRM models (.vrm) and VRM animations (.vrma) are GLB files under their own names.
    if (ext == ".glb" || ext == ".vrm" || ext == ".vrma") return FileFormat::Glb;
    return std::nullopt;
}

std::vector<fs::path> outputFiles(const Document& doc, const fs::path& path) {
    std::vector<fs::path> files{path};
    if (formatOf(path) != FileFormat::Gltf) return files;
    if (!sameDirectory(doc, outputDir(path))) {
        const std::shared_ptr<const ReadRoots> roots = rootsOf(doc);
        for (const ImageFile& f : externalImages(doc, *roots))
            if (f.problem.empty() && !samePath(f.source, outputDir(path) / f.relative) && !roots->missing(f.uri))
                files.push_back(outputDir(path) / f.relative);
    }
    return files;
}

std::string glbBytes(const Document& doc, std::vector<std::string>* warnings) {
    std::string bytes;
    WriteOptions options;
    options.warnings = warnings;
    write(doc, "-", FileFormat::Glb, options, &bytes);
    return bytes;
}

std::vector<std::byte> writeGlb(const Document& doc) {
    const std::string bytes = glbBytes(doc);
    std::vector<std::byte> out(bytes.size());
    if (!bytes.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
    return out;
}

std::vector<fs::path> writeDocument(const Document& doc, const fs::path& path, const WriteOptions& options) {
    auto format = path == "-" ? std::optional<FileFormat>(options.format.value_or(FileFormat::Glb)) : formatOf(path);
    if (!format) throw Error(ExitCode::Usage, path.string(), "output must end in .gltf, .glb, .vrm or .vrma");
    try {
        std::error_code ec;
        if (path != "-" && !path.parent_path().empty()) fs::create_directories(path.parent_path(), ec);
        if (options.keepLayout) return writeKeepingLayout(doc, path, *format);
        return write(doc, path, *format, options);
    } catch (const InputChanged& e) {
        const std::string input = watchedInput();
        throw Error(ExitCode::BadInput, input.empty() ? path.string() : input, e.what());
    } catch (const InputError& e) {
        throw Error(ExitCode::BadInput, doc.source.empty() ? path.string() : doc.source.string(), e.what());
    } catch (const OutputError& e) {
        throw Error(ExitCode::OutputFailed, path.string(), e.what());
    } catch (const fs::filesystem_error& e) {
        throw Error(ExitCode::OutputFailed, path.string(), e.what());
    }
}

}  // namespace retime
