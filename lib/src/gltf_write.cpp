#include "retime/gltf_write.hpp"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <fstream>
#include <map>
#include <unistd.h>

#include "retime/error.hpp"
#include "glb.hpp"
#include "uri.hpp"

namespace retime {
namespace {

namespace fs = std::filesystem;

struct OutputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

}  // namespace

bool samePath(const fs::path& a, const fs::path& b) {
    std::error_code ec;
    if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
    return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

namespace {

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// The output buffer: ranges borrowed from the document, plus the bytes of embedded images it owns.
struct Layout : BinLayout {
    std::vector<std::vector<std::uint8_t>> owned;
};

std::string mimeFor(const fs::path& p) {
    std::string ext = lower(p.extension().string());
    if (ext == ".png") return "image/png";
    if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
    if (ext == ".webp") return "image/webp";
    if (ext == ".ktx2") return "image/ktx2";
    return "application/octet-stream";
}

std::vector<std::uint8_t> slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) throw OutputError("cannot read image " + p.string());
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

std::string encodeUri(const std::string& s) {
    static const char* hex = "0123456789ABCDEF";
    std::string out;
    for (unsigned char c : s) {
        if (std::isalnum(c) || std::strchr("-._~/!$&'()*+,;=:@", c)) out += char(c);
        else out += '%', out += hex[c >> 4], out += hex[c & 15];
    }
    return out;
}

// Temporary files beside their destination, renamed into place only when everything is written.
class Transaction {
public:
    ~Transaction() {
        std::error_code ec;
        for (auto& [tmp, dst] : pending_) fs::remove(tmp, ec);
    }
    std::ofstream open(const fs::path& dst, fs::path* tmpOut) {
        static std::atomic<unsigned> counter{0};
        fs::path tmp = dst.parent_path() / ("." + dst.filename().string() + ".tmp" + std::to_string(::getpid()) + "-" +
                                            std::to_string(counter++));
        pending_.emplace_back(tmp, dst);
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw OutputError("cannot create " + tmp.string() + ": " + std::strerror(errno));
        *tmpOut = tmp;
        return out;
    }
    void close(std::ofstream& out, const fs::path& tmp) {
        out.close();
        if (!out) throw OutputError("write failed for " + tmp.string() + ": " + std::strerror(errno));
    }
    void commit() {
        for (auto& [tmp, dst] : pending_) {
            std::error_code ec;
            fs::rename(tmp, dst, ec);
            if (ec) throw OutputError("cannot rename into " + dst.string() + ": " + ec.message());
        }
        pending_.clear();
    }

private:
    std::vector<std::pair<fs::path, fs::path>> pending_;
};

void writeGlb(std::ostream& out, const Json& j, const BinLayout& bin) {
    try {
        writeGlb(out, j.dump(-1, ' ', false, Json::error_handler_t::replace), bin);
    } catch (const std::length_error& e) {
        throw OutputError(e.what());
    }
}

bool sameDirectory(const Document& doc, const fs::path& outDir) {
    std::error_code ec;
    return fs::equivalent(doc.baseDir.empty() ? fs::path(".") : doc.baseDir, outDir, ec);
}

fs::path outputDir(const fs::path& path) { return path.parent_path().empty() ? fs::path(".") : path.parent_path(); }

// External image files of a document: (images index, source path, URI as a relative path).
struct ImageFile {
    std::size_t index;
    fs::path source, relative;
};
std::vector<ImageFile> externalImages(const Document& doc) {
    std::vector<ImageFile> out;
    if (!doc.json.contains("images")) return out;
    for (std::size_t i = 0; i < doc.json["images"].size(); ++i) {
        const Json& img = doc.json["images"][i];
        if (!img.contains("uri") || !img["uri"].is_string()) continue;
        std::string uri = img["uri"];
        if (isDataUri(uri) || uri.find("://") != std::string::npos) continue;
        fs::path rel = fs::u8path(decodeUri(uri));
        out.push_back({i, doc.baseDir / rel, rel});
    }
    return out;
}

// The document's own buffer layout, written as it is.
void writeKeepingLayout(const Document& doc, const fs::path& path, FileFormat format) {
    const Json& j = doc.json;
    const fs::path outDir = outputDir(path);
    Transaction tx;
    fs::path tmp;
    const std::size_t buffers = j.contains("buffers") ? j["buffers"].size() : 0;
    for (std::size_t i = 0; i < buffers; ++i) {
        const Json& b = j["buffers"][i];
        if (!b.contains("uri")) {
            if (format != FileFormat::Glb || i != 0) throw OutputError("buffers[" + std::to_string(i) + "] has no uri");
            continue;
        }
        std::string uri = b["uri"];
        if (isDataUri(uri)) continue;
        std::ofstream out = tx.open(outDir / fs::u8path(decodeUri(uri)), &tmp);
        out.write(reinterpret_cast<const char*>(doc.buffers.at(i).data()), std::streamsize(doc.buffers[i].size()));
        tx.close(out, tmp);
    }
    std::ofstream out = tx.open(path, &tmp);
    if (format == FileFormat::Glb) {
        BinLayout bin;
        if (buffers > 0 && !j["buffers"][0].contains("uri")) bin.place(doc.buffers.at(0).data(), doc.buffers[0].size());
        writeGlb(out, j, bin);
    } else {
        out << j.dump(2, ' ', false, Json::error_handler_t::replace) << '\n';
    }
    tx.close(out, tmp);
    tx.commit();
}

void write(const Document& doc, const fs::path& path, FileFormat format, const std::string& binPath) {
    Json j = doc.json;
    Layout layout;
    const fs::path outDir = outputDir(path);

    // bufferViews, in order, into one buffer; views with the same source range stay shared.
    std::map<std::tuple<std::size_t, std::size_t, std::size_t>, std::size_t> placed;
    if (j.contains("bufferViews")) {
        for (Json& bv : j["bufferViews"]) {
            std::size_t b = bv["buffer"], off = bv.value("byteOffset", std::size_t(0)), len = bv["byteLength"];
            if (b >= doc.buffers.size() || off + len > doc.buffers[b].size())
                throw std::logic_error("bufferView outside its buffer at write time");
            auto key = std::make_tuple(b, off, len);
            auto it = placed.find(key);
            std::size_t at = it != placed.end() ? it->second : layout.place(doc.buffers[b].data() + off, len);
            placed.emplace(key, at);
            bv["buffer"] = 0;
            if (at != 0 || bv.contains("byteOffset")) bv["byteOffset"] = at;
        }
    }

    // External images: embedded in a .glb, copied beside a .gltf written elsewhere.
    std::vector<std::pair<fs::path, fs::path>> imageCopies;
    const bool sameDir = sameDirectory(doc, outDir);
    const std::vector<ImageFile> images = externalImages(doc);
    // Added before references into j are taken: ordered_json moves its values when a key is added.
    if (format == FileFormat::Glb && !images.empty() && !j.contains("bufferViews")) j["bufferViews"] = Json::array();
    for (const ImageFile& f : images) {
        std::error_code ec;
        if (!fs::is_regular_file(f.source, ec))
            throw Error(ExitCode::BadInput, f.source.string(), "image file of images[" + std::to_string(f.index) + "] is missing");
        Json& img = j["images"][f.index];
        if (format == FileFormat::Glb) {
            layout.owned.push_back(slurp(f.source));
            const auto& bytes = layout.owned.back();
            Json view = Json::object();
            view["buffer"] = 0;
            view["byteOffset"] = layout.place(bytes.data(), bytes.size());
            view["byteLength"] = bytes.size();
            j["bufferViews"].push_back(std::move(view));
            Json embedded = Json::object();  // same keys in the same order, uri -> bufferView + mimeType
            for (auto& [k, v] : img.items()) {
                if (k == "uri") {
                    embedded["bufferView"] = j["bufferViews"].size() - 1;
                    embedded["mimeType"] = img.value("mimeType", mimeFor(f.source));
                } else if (k != "mimeType") {
                    embedded[k] = v;
                }
            }
            img = std::move(embedded);
        } else if (!sameDir) {
            // A relative URI reaching out of the folder ("../textures/a.png") may already resolve to the
            // source file from the new place too: nothing to copy then.
            if (!samePath(f.source, outDir / f.relative)) imageCopies.emplace_back(f.source, outDir / f.relative);
        }
    }

    // One buffer keeps the first buffer's own properties (name, extras, extensions).
    Json buffer = j.contains("buffers") && !j["buffers"].empty() ? j["buffers"][0] : Json::object();
    buffer.erase("uri");
    buffer["byteLength"] = layout.size;
    const std::string binName = binPath.empty() ? path.stem().string() + ".bin" : binPath;
    if (layout.size == 0) {
        j.erase("buffers");
    } else {
        if (format == FileFormat::Gltf) {
            Json ordered = Json::object();
            ordered["uri"] = encodeUri(binName);
            for (auto& [k, v] : buffer.items()) ordered[k] = v;
            buffer = std::move(ordered);
        }
        j["buffers"] = Json::array({buffer});
    }

    Transaction tx;
    fs::path tmp;
    if (format == FileFormat::Glb) {
        std::ofstream out = tx.open(path, &tmp);
        writeGlb(out, j, layout);
        tx.close(out, tmp);
    } else {
        if (layout.size) {
            std::ofstream bin = tx.open(outDir / binName, &tmp);
            writeSegments(bin, layout, layout.size);
            tx.close(bin, tmp);
        }
        for (auto& [src, dst] : imageCopies) {
            std::error_code ec;
            fs::create_directories(dst.parent_path(), ec);
            std::vector<std::uint8_t> bytes = slurp(src);
            std::ofstream img = tx.open(dst, &tmp);
            img.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
            tx.close(img, tmp);
        }
        std::ofstream out = tx.open(path, &tmp);
        out << j.dump(2, ' ', false, Json::error_handler_t::replace) << '\n';
        tx.close(out, tmp);
    }
    tx.commit();
}

}  // namespace

std::optional<FileFormat> formatOf(const fs::path& path) {
    std::string ext = lower(path.extension().string());
    if (ext == ".gltf") return FileFormat::Gltf;
    if (ext == ".glb") return FileFormat::Glb;
    return std::nullopt;
}

std::vector<fs::path> outputFiles(const Document& doc, const fs::path& path) {
    std::vector<fs::path> files{path};
    if (formatOf(path) != FileFormat::Gltf) return files;
    files.push_back(outputDir(path) / (path.stem().string() + ".bin"));
    if (!sameDirectory(doc, outputDir(path)))
        for (const ImageFile& f : externalImages(doc))
            if (!samePath(f.source, outputDir(path) / f.relative)) files.push_back(outputDir(path) / f.relative);
    return files;
}

void writeDocument(const Document& doc, const fs::path& path, const WriteOptions& options) {
    auto format = formatOf(path);
    if (!format) throw Error(ExitCode::Usage, path.string(), "output must end in .gltf or .glb");
    try {
        std::error_code ec;
        if (!path.parent_path().empty()) fs::create_directories(path.parent_path(), ec);
        if (options.keepLayout) writeKeepingLayout(doc, path, *format);
        else write(doc, path, *format, options.binPath);
    } catch (const OutputError& e) {
        throw Error(ExitCode::OutputFailed, path.string(), e.what());
    } catch (const fs::filesystem_error& e) {
        throw Error(ExitCode::OutputFailed, path.string(), e.what());
    }
}

}  // namespace retime
