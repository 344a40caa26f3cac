// The one translation unit that compiles tinygltf. Compiled here rather than linked from Debian's
// libtinygltf.so because that build decodes images (re-encoding them on save) and lacks Draco: here it
// is built with Draco decoding and without stb_image, and an image callback that keeps nothing, so image
// bytes are never decoded. tinygltf only checks and loads; the writer patches our own copy of the JSON.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_ENABLE_DRACO
#include <tiny_gltf.h>

#include "retime/gltf_read.hpp"

#include <cstring>
#include <fstream>

#include "retime/decode.hpp"
#include "retime/error.hpp"
#include "uri.hpp"

namespace retime {
namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kGlbMagic = 0x46546C67, kJsonChunk = 0x4E4F534A, kBinChunk = 0x004E4942;

std::uint32_t le32(const std::uint8_t* p) { return std::uint32_t(p[0]) | p[1] << 8 | p[2] << 16 | std::uint32_t(p[3]) << 24; }

std::vector<std::uint8_t> readFile(const fs::path& path) {
    std::error_code ec;
    auto status = fs::status(path, ec);
    if (ec || !fs::exists(status)) throw InputError("no such file");
    if (fs::is_directory(status)) throw InputError("is a directory, not a glTF file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(std::string("cannot open: ") + std::strerror(errno));
    in.seekg(0, std::ios::end);
    auto size = in.tellg();
    if (size < 0) throw InputError("cannot read");
    in.seekg(0);
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
    if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) throw InputError("cannot read");
    return bytes;
}

struct GlbChunks {
    const std::uint8_t* json = nullptr;
    std::size_t jsonSize = 0;
    const std::uint8_t* bin = nullptr;
    std::size_t binSize = 0;
};

GlbChunks splitGlb(const std::vector<std::uint8_t>& b) {
    if (b.size() < 20) throw InputError("truncated GLB: " + std::to_string(b.size()) + " bytes, not even a header");
    std::uint32_t version = le32(&b[4]), length = le32(&b[8]);
    if (version != 2) throw InputError("unsupported GLB version " + std::to_string(version));
    if (length > b.size())
        throw InputError("truncated GLB: header says " + std::to_string(length) + " bytes, file has " +
                         std::to_string(b.size()));
    if (length < b.size())
        throw InputError("corrupt GLB: header says " + std::to_string(length) + " bytes, file has " +
                         std::to_string(b.size()));
    GlbChunks c;
    std::size_t jsonLen = le32(&b[12]);
    if (le32(&b[16]) != kJsonChunk) throw InputError("corrupt GLB: first chunk is not JSON");
    if (20 + jsonLen > length) throw InputError("truncated GLB: JSON chunk runs past the end of the file");
    c.json = &b[20];
    c.jsonSize = jsonLen;
    std::size_t at = 20 + jsonLen;
    if (at % 4) throw InputError("corrupt GLB: JSON chunk length is not a multiple of 4");
    if (at < length) {
        if (at + 8 > length) throw InputError("truncated GLB: chunk header cut off");
        std::size_t binLen = le32(&b[at]);
        if (at + 8 + binLen > length) throw InputError("truncated GLB: BIN chunk runs past the end of the file");
        if (le32(&b[at + 4]) == kBinChunk) c.bin = &b[at + 8], c.binSize = binLen;
    }
    return c;
}

Json parseJson(const std::uint8_t* p, std::size_t n) {
    if (n >= 3 && p[0] == 0xEF && p[1] == 0xBB && p[2] == 0xBF) p += 3, n -= 3;  // UTF-8 BOM
    try {
        return Json::parse(p, p + n);
    } catch (const Json::parse_error& e) {
        std::string what = e.what();
        if (auto pos = what.find("] "); pos != std::string::npos) what = what.substr(pos + 2);
        throw InputError("JSON syntax error: " + what);
    }
}

void checkTopLevel(const Json& j) {
    if (!j.is_object()) throw InputError("not a glTF file: the JSON is not an object");
    auto asset = j.find("asset");
    if (asset == j.end() || !asset->is_object() || !asset->contains("version") || !(*asset)["version"].is_string())
        throw InputError("not a glTF file: no asset.version");
    std::string version = (*asset)["version"];
    if (version.rfind("2.", 0) != 0) throw InputError("unsupported glTF version " + version + " (need 2.x)");
    for (const char* key : {"extensionsUsed", "extensionsRequired"})
        if (auto it = j.find(key); it != j.end() && it->is_array())
            for (const Json& e : *it)
                if (e == "EXT_meshopt_compression" || e == "KHR_meshopt_compression")
                    throw InputError("uses " + e.get<std::string>() +
                                     ", whose compressed bufferViews gltf-retime cannot decode or rewrite");
}

// Buffer files are checked here so a missing .bin gets a plain message rather than tinygltf's.
void checkBufferSources(const Json& j, const fs::path& baseDir, bool glb, std::size_t binSize) {
    auto it = j.find("buffers");
    if (it == j.end()) return;
    if (!it->is_array()) throw InputError("buffers is not an array");
    for (std::size_t i = 0; i < it->size(); ++i) {
        const Json& b = (*it)[i];
        std::string where = "buffers[" + std::to_string(i) + "]";
        if (!b.is_object() || !b.contains("byteLength") || !b["byteLength"].is_number_unsigned())
            throw InputError(where + " has no valid byteLength");
        std::uint64_t len = b["byteLength"];
        if (!b.contains("uri")) {
            if (!glb || i != 0) throw InputError(where + " has no uri");
            if (binSize < len)
                throw InputError("GLB BIN chunk (" + std::to_string(binSize) + " bytes) is shorter than " + where +
                                 ".byteLength " + std::to_string(len));
            continue;
        }
        std::string uri = b["uri"];
        if (isDataUri(uri)) continue;
        fs::path p = baseDir / fs::u8path(decodeUri(uri));
        std::error_code ec;
        if (!fs::is_regular_file(p, ec)) throw InputError("missing buffer file '" + uri + "' (" + where + ")");
        auto size = fs::file_size(p, ec);
        if (ec || size < len)
            throw InputError("buffer file '" + uri + "' is shorter than " + where + ".byteLength (" +
                             std::to_string(size) + " < " + std::to_string(len) + ")");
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

// tinygltf 2.7 refuses channels without target.node (KHR_animation_pointer). Animations are decoded from
// our own JSON anyway, so tinygltf gets a copy without them when that happens.
bool needsAnimationFreeCopy(const Json& j) {
    auto anims = j.find("animations");
    if (anims == j.end() || !anims->is_array()) return false;
    for (const Json& a : *anims)
        if (a.is_object() && a.contains("channels") && a["channels"].is_array())
            for (const Json& c : a["channels"])
                if (!c.is_object() || !c.contains("target") || !c["target"].is_object() || !c["target"].contains("node"))
                    return true;
    return false;
}

std::vector<std::uint8_t> glbWith(const std::string& json, const GlbChunks& c) {
    std::size_t jsonLen = (json.size() + 3) & ~std::size_t(3), binLen = (c.binSize + 3) & ~std::size_t(3);
    std::size_t total = 12 + 8 + jsonLen + (c.bin ? 8 + binLen : 0);
    std::vector<std::uint8_t> out(total, 0);
    auto put = [&](std::size_t at, std::uint32_t v) { std::memcpy(&out[at], &v, 4); };
    put(0, kGlbMagic), put(4, 2), put(8, std::uint32_t(total)), put(12, std::uint32_t(jsonLen)), put(16, kJsonChunk);
    std::memcpy(&out[20], json.data(), json.size());
    std::memset(&out[20 + json.size()], ' ', jsonLen - json.size());
    if (c.bin) {
        put(20 + jsonLen, std::uint32_t(binLen)), put(24 + jsonLen, kBinChunk);
        std::memcpy(&out[28 + jsonLen], c.bin, c.binSize);
    }
    return out;
}

Document loadDocument(const fs::path& path) {
    std::vector<std::uint8_t> bytes = readFile(path);
    Document doc;
    doc.baseDir = path.parent_path();
    const bool glb = bytes.size() >= 4 && le32(bytes.data()) == kGlbMagic;
    GlbChunks chunks;
    if (glb) {
        chunks = splitGlb(bytes);
        doc.json = parseJson(chunks.json, chunks.jsonSize);
    } else {
        std::size_t i = 0;
        if (bytes.size() >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF) i = 3;
        while (i < bytes.size() && std::isspace(bytes[i])) ++i;
        if (i == bytes.size() || bytes[i] != '{') throw InputError("not a glTF file (neither GLB nor JSON)");
        doc.json = parseJson(bytes.data(), bytes.size());
    }
    checkTopLevel(doc.json);
    checkBufferSources(doc.json, doc.baseDir, glb, chunks.binSize);

    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(keepNoImage, nullptr);
    loader.SetStoreOriginalJSONForExtrasAndExtensions(false);
    tinygltf::Model model;
    std::string err, warn;
    const std::string base = doc.baseDir.string();
    std::vector<std::uint8_t> copy;
    std::string jsonCopy;
    if (needsAnimationFreeCopy(doc.json)) {
        Json stripped = doc.json;
        stripped.erase("animations");
        jsonCopy = stripped.dump();
        if (glb) copy = glbWith(jsonCopy, chunks);
    }
    bool ok;
    if (glb) {
        const std::vector<std::uint8_t>& src = copy.empty() ? bytes : copy;
        ok = loader.LoadBinaryFromMemory(&model, &err, &warn, src.data(), unsigned(src.size()), base);
    } else {
        const char* text = jsonCopy.empty() ? reinterpret_cast<const char*>(bytes.data()) : jsonCopy.data();
        std::size_t size = jsonCopy.empty() ? bytes.size() : jsonCopy.size();
        ok = loader.LoadASCIIFromString(&model, &err, &warn, text, unsigned(size), base);
    }
    if (!ok) throw InputError(firstLine(err));
    bytes = {};  // the buffers live on in the model; drop the file before decoding
    copy = {};
    std::size_t count = doc.json.contains("buffers") ? doc.json["buffers"].size() : 0;
    if (model.buffers.size() < count) throw InputError("tinygltf loaded fewer buffers than the file declares");
    doc.buffers.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
        doc.buffers[i] = std::move(model.buffers[i].data);
        std::size_t declared = doc.json["buffers"][i]["byteLength"];
        doc.buffers[i].resize(declared);  // GLB padding past byteLength is not part of the buffer
    }
    return doc;
}

}  // namespace

Asset readAsset(const fs::path& path) {
    try {
        Asset a;
        a.document = loadDocument(path);
        checkReferences(a.document);
        a.clips = decodeAnimations(a.document);
        return a;
    } catch (const InputError& e) {
        throw Error(ExitCode::BadInput, path.string(), e.what());
    } catch (const Json::exception& e) {
        throw Error(ExitCode::BadInput, path.string(), std::string("malformed glTF: ") + e.what());
    } catch (const std::bad_alloc&) {
        throw Error(ExitCode::BadInput, path.string(), "out of memory while loading");
    }
}

}  // namespace retime
