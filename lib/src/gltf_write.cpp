#include "retime/gltf_write.hpp"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <unistd.h>

#include "retime/error.hpp"
#include "glb.hpp"
#include "output_files.hpp"
#include "retime/gltf_read.hpp"
#include "uri.hpp"

namespace retime {
namespace {

namespace fs = std::filesystem;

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
    OutputSet set;
    const std::size_t buffers = j.contains("buffers") ? j["buffers"].size() : 0;
    for (std::size_t i = 0; i < buffers; ++i) {
        const Json& b = j["buffers"][i];
        if (!b.contains("uri")) {
            if (format != FileFormat::Glb || i != 0) throw OutputError("buffers[" + std::to_string(i) + "] has no uri");
            continue;
        }
        std::string uri = b["uri"];
        if (isDataUri(uri)) continue;
        set.write(outDir / fs::u8path(decodeUri(uri)), doc.buffers.at(i).data(), doc.buffers[i].size());
    }
    std::ofstream out = set.create(path);
    if (format == FileFormat::Glb) {
        BinLayout bin;
        if (buffers > 0 && !j["buffers"][0].contains("uri")) bin.place(doc.buffers.at(0).data(), doc.buffers[0].size());
        writeGlb(out, j, bin);
    } else {
        out << j.dump(2, ' ', false, Json::error_handler_t::replace) << '\n';
    }
    set.finish(out);
    set.commit(path);
}

// 64 bits of the buffer's content, for its file name: equal bytes, equal name (so reruns are stable);
// different bytes, a different name (so a .gltf and its buffer switch together).
std::uint64_t contentHash(const BinLayout& bin) {
    std::uint64_t h = 0xcbf29ce484222325ull ^ bin.size;
    for (const BinLayout::Segment& seg : bin.segments) {
        h = (h ^ seg.offset) * 0x100000001B3ull;
        std::size_t i = 0;
        for (; i + 8 <= seg.size; i += 8) {
            std::uint64_t w;
            std::memcpy(&w, seg.data + i, 8);
            h = (h ^ w) * 0xC2B2AE3D27D4EB4Full;
            h ^= h >> 29;
        }
        for (; i < seg.size; ++i) h = (h ^ seg.data[i]) * 0x100000001B3ull;
    }
    return h ^ (h >> 32);
}

// Local buffer files a .gltf on disk refers to, resolved against its folder (nothing if it cannot be read).
std::vector<fs::path> bufferFilesOf(const fs::path& gltf) {
    std::vector<fs::path> files;
    std::ifstream in(gltf, std::ios::binary);
    if (!in) return files;
    try {
        Json j = Json::parse(in);
        if (j.contains("buffers") && j["buffers"].is_array())
            for (const Json& b : j["buffers"])
                if (b.is_object() && b.contains("uri") && b["uri"].is_string()) {
                    std::string uri = b["uri"];
                    if (!isDataUri(uri) && uri.find("://") == std::string::npos)
                        files.push_back(outputDir(gltf) / fs::u8path(decodeUri(uri)));
                }
    } catch (const std::exception&) {
    }
    return files;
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

void write(const Document& doc, const fs::path& path, FileFormat format, bool replacesSource) {
    Json j = doc.json;
    Layout layout;
    const bool toStdout = path == "-";
    const fs::path outDir = toStdout ? fs::path(".") : outputDir(path);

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
        } else if (toStdout) {
            const std::vector<std::uint8_t> bytes = slurp(f.source);
            img["uri"] = "data:" + img.value("mimeType", mimeFor(f.source)) + ";base64," + encodeBase64(bytes.data(), bytes.size());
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
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(contentHash(layout)));
    const std::string binName = path.stem().string() + "." + hash + ".bin";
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

    if (toStdout) {
        std::ostringstream out;
        if (format == FileFormat::Glb) {
            writeGlb(out, j, layout);
        } else {
            if (layout.size) {
                std::ostringstream bin;
                writeSegments(bin, layout, layout.size);
                const std::string b = bin.str();
                Json ordered = Json::object();
                ordered["uri"] = "data:application/octet-stream;base64," + encodeBase64(reinterpret_cast<const std::uint8_t*>(b.data()), b.size());
                for (auto& [k, v] : j["buffers"][0].items())
                    if (k != "uri") ordered[k] = v;
                j["buffers"][0] = std::move(ordered);
            }
            out << j.dump(2, ' ', false, Json::error_handler_t::replace) << '\n';
        }
        writeStdout(out.str());
        return;
    }
    OutputSet set;
    if (format == FileFormat::Glb) {
        std::ofstream out = set.create(path);
        writeGlb(out, j, layout);
        set.finish(out);
        set.commit(path);
        return;
    }
    const fs::path binPath = outDir / binName;
    if (layout.size) {
        std::ofstream bin = set.create(binPath);
        writeSegments(bin, layout, layout.size);
        set.finish(bin);
    }
    for (auto& [src, dst] : imageCopies) {
        std::error_code ec;
        fs::create_directories(dst.parent_path(), ec);
        std::vector<std::uint8_t> bytes = slurp(src);
        if (fs::is_regular_file(dst, ec) && slurp(dst) == bytes) continue;  // already there
        set.write(dst, bytes.data(), bytes.size());
    }
    {
        std::ofstream out = set.create(path);
        out << j.dump(2, ' ', false, Json::error_handler_t::replace) << '\n';
        set.finish(out);
    }
    // The buffer files the replaced .gltf referred to go once the new one is in place, unless a .gltf
    // beside them still names them or the source reads them and is not the file being replaced. So do
    // buffer files this tool named for this output earlier ("<name>.<16 hex>.bin") and that a kill left.
    const std::vector<fs::path> sourceFiles = replacesSource ? std::vector<fs::path>{} : referencedFiles(doc);
    set.commit(path, [&] {
        std::vector<fs::path> old = bufferFilesOf(path), obsolete;
        std::error_code ec;
        const std::string prefix = path.stem().string() + ".";
        for (auto it = fs::directory_iterator(outDir, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
            const std::string name = it->path().filename().string();
            if (name.size() == prefix.size() + 20 && name.compare(0, prefix.size(), prefix) == 0 &&
                name.compare(name.size() - 4, 4, ".bin") == 0 &&
                name.find_first_not_of("0123456789abcdef", prefix.size()) == name.size() - 4)
                old.push_back(it->path());
        }
        for (const fs::path& f : old) {
            bool keep = samePath(f, binPath) || !samePath(f.parent_path().empty() ? "." : f.parent_path(), outDir);
            for (const fs::path& s : sourceFiles) keep = keep || samePath(f, s);
            if (!keep) obsolete.push_back(f);
        }
        return obsolete;
    });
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
    if (!sameDirectory(doc, outputDir(path)))
        for (const ImageFile& f : externalImages(doc))
            if (!samePath(f.source, outputDir(path) / f.relative)) files.push_back(outputDir(path) / f.relative);
    return files;
}

void writeDocument(const Document& doc, const fs::path& path, const WriteOptions& options) {
    auto format = path == "-" ? std::optional<FileFormat>(options.format.value_or(FileFormat::Glb)) : formatOf(path);
    if (!format) throw Error(ExitCode::Usage, path.string(), "output must end in .gltf or .glb");
    try {
        std::error_code ec;
        if (path != "-" && !path.parent_path().empty()) fs::create_directories(path.parent_path(), ec);
        if (options.keepLayout) writeKeepingLayout(doc, path, *format);
        else write(doc, path, *format, options.replacesSource);
    } catch (const InputChanged& e) {
        const std::string input = watchedInput();
        throw Error(ExitCode::BadInput, input.empty() ? path.string() : input, e.what());
    } catch (const OutputError& e) {
        throw Error(ExitCode::OutputFailed, path.string(), e.what());
    } catch (const fs::filesystem_error& e) {
        throw Error(ExitCode::OutputFailed, path.string(), e.what());
    }
}

}  // namespace retime
