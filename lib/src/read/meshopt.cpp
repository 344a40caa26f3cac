#include "read/meshopt.hpp"

#include <map>
#include <string>
#include <vector>

#include <meshoptimizer.h>

#include "core/checked.hpp"
#include "read/json_check.hpp"
#include "retime/error.hpp"

namespace retime {

namespace {

constexpr const char* kExtensions[] = {"EXT_meshopt_compression", "KHR_meshopt_compression"};

template <class J>
J* compression(J& view) {
    if (!view.is_object()) return nullptr;
    auto ext = view.find("extensions");
    if (ext == view.end() || !ext->is_object()) return nullptr;
    for (const char* name : kExtensions)
        if (auto it = ext->find(name); it != ext->end()) return &*it;
    return nullptr;
}

std::string extensionName(const Json& view) {
    for (const char* name : kExtensions)
        if (required(view, "extensions").contains(name)) return name;
    return "";
}

std::uint64_t uintOr(const Json& j, const char* key, std::uint64_t dflt) {
    auto it = j.find(key);
    return it == j.end() || !it->is_number_unsigned() ? dflt : it->get<std::uint64_t>();
}

std::string hexByte(std::uint8_t b) {
    static const char* digits = "0123456789abcdef";
    return std::string("0x") + digits[b >> 4] + digits[b & 15];
}

// The largest decoded size the codecs can produce from `compressed` bytes: vertex data costs at least 2
// header bits per 16 bytes of output (64x), index data at least a byte per triangle (12x). A view claiming
// more is refused before anything is allocated for it.
constexpr std::uint64_t kMaxExpansion = 64;

// Decodes view `v` (compression object `m`) into `out` at the view's own offset.
void decodeView(const Document& doc, std::size_t v, const Json& m, std::vector<std::uint8_t>& out) {
    const Json& view = required(doc.json, "bufferViews")[v];
    const std::string where = "bufferView " + std::to_string(v) + " " + extensionName(view);
    const std::size_t source = std::size_t(required(m, "buffer").get<std::uint64_t>());
    if (source >= doc.buffers.size()) throw InputError(where + " refers to a buffer that does not exist");
    if (source < doc.bufferUnavailable.size() && !doc.bufferUnavailable[source].empty())
        throw InputError(where + ": its compressed data lies in buffer " + std::to_string(source) +
                         ", which has no data: " + doc.bufferUnavailable[source]);
    const Bytes& src = doc.buffers[source];
    const std::uint64_t offset = uintOr(m, "byteOffset", 0), length = uintOr(m, "byteLength", 0);
    const auto srcEnd = checkedAdd(offset, length);
    if (!srcEnd || *srcEnd > src.size())
        throw InputError(where + ": its compressed data (" + std::to_string(length) + " bytes at offset " +
                         std::to_string(offset) + ") runs past the end of buffer " + std::to_string(source) + " (" +
                         std::to_string(src.size()) + " bytes)");
    const std::uint64_t stride = uintOr(m, "byteStride", 0), count = uintOr(m, "count", 0);
    const std::string mode = required(m, "mode").get<std::string>();
    const std::string filter = m.value("filter", std::string("NONE"));
    const auto size = checkedMul(count, stride);
    const std::uint64_t viewOffset = uintOr(view, "byteOffset", 0), viewLength = uintOr(view, "byteLength", 0);
    const auto viewEnd = checkedAdd(viewOffset, viewLength);
    if (!viewEnd || *viewEnd > out.size())
        throw InputError(where + ": the view (" + std::to_string(viewLength) + " bytes at offset " +
                         std::to_string(viewOffset) + ") runs past the end of its buffer (" +
                         std::to_string(out.size()) + " bytes)");
    if (!size || *size > viewLength)
        throw InputError(where + ": count " + std::to_string(count) + " x byteStride " + std::to_string(stride) +
                         " is more than the view's byteLength " + std::to_string(viewLength));
    if (*size > length * kMaxExpansion + 1024)
        throw InputError(where + ": " + std::to_string(*size) + " bytes cannot be decoded from " +
                         std::to_string(length) + " compressed bytes");
    if (mode == "ATTRIBUTES") {
        if (stride == 0 || stride % 4 || stride > 256)
            throw InputError(where + ": ATTRIBUTES need a byteStride that is a multiple of 4 up to 256, not " +
                             std::to_string(stride));
        const bool ok = filter == "NONE" || (filter == "OCTAHEDRAL" && (stride == 4 || stride == 8)) ||
                        (filter == "QUATERNION" && stride == 8) || filter == "EXPONENTIAL";
        if (filter == "COLOR")
            throw InputError(where + ": the COLOR filter needs a newer meshoptimizer than the " +
                             std::to_string(MESHOPTIMIZER_VERSION / 1000) + "." +
                             std::to_string(MESHOPTIMIZER_VERSION % 1000 / 10) + " this build uses");
        if (!ok)
            throw InputError(where + ": filter " + filter + " with byteStride " + std::to_string(stride) +
                             " is not one the extension defines");
    } else if (mode == "TRIANGLES" || mode == "INDICES") {
        if (stride != 2 && stride != 4)
            throw InputError(where + ": " + mode + " need a byteStride of 2 or 4, not " + std::to_string(stride));
        if (mode == "TRIANGLES" && count % 3)
            throw InputError(where + ": TRIANGLES need a count that is a multiple of 3, not " + std::to_string(count));
        if (filter != "NONE") throw InputError(where + ": " + mode + " take no filter (" + filter + ")");
    } else {
        throw InputError(where + " has unknown mode '" + literalText(mode) + "'");
    }
    std::vector<std::uint8_t> decoded(static_cast<std::size_t>(*size));
    const unsigned char* data = src.data() + offset;
    int rc = 0;
    if (mode == "ATTRIBUTES")
        rc = meshopt_decodeVertexBuffer(decoded.data(), std::size_t(count), std::size_t(stride), data,
                                        std::size_t(length));
    else if (mode == "TRIANGLES")
        rc = meshopt_decodeIndexBuffer(decoded.data(), std::size_t(count), std::size_t(stride), data,
                                       std::size_t(length));
    else
        rc = meshopt_decodeIndexSequence(decoded.data(), std::size_t(count), std::size_t(stride), data,
                                         std::size_t(length));
    if (rc != 0)
        throw InputError(where + ": cannot decode its " + mode + " data (meshoptimizer " + std::to_string(rc) +
                         "; header byte " + (length ? hexByte(data[0]) : std::string("missing")) +
                         "): it is corrupt, or uses a codec version newer than this build's meshoptimizer decodes");
    if (filter == "OCTAHEDRAL") meshopt_decodeFilterOct(decoded.data(), std::size_t(count), std::size_t(stride));
    else if (filter == "QUATERNION") meshopt_decodeFilterQuat(decoded.data(), std::size_t(count), std::size_t(stride));
    else if (filter == "EXPONENTIAL") meshopt_decodeFilterExp(decoded.data(), std::size_t(count), std::size_t(stride));
    std::copy(decoded.begin(), decoded.end(), out.begin() + std::ptrdiff_t(viewOffset));
}

}  // namespace

const Json* meshoptOf(const Json& bufferView) { return compression(bufferView); }
Json* meshoptOf(Json& bufferView) { return compression(bufferView); }

void decodeMeshoptViews(Document& doc) {
    const Json& j = doc.json;
    doc.bufferDecoded.assign(doc.buffers.size(), false);
    if (!j.contains("bufferViews")) return;
    const Json& views = required(j, "bufferViews");
    // Per buffer without data, the compressed views to decode into it; a buffer with data of its own (a
    // real fallback) is read as stored.
    std::map<std::size_t, std::vector<std::size_t>> into;
    std::map<std::size_t, std::uint64_t> compressedBytes;
    for (std::size_t v = 0; v < views.size(); ++v) {
        const Json* m = meshoptOf(views[v]);
        if (!m) continue;
        const std::size_t b = std::size_t(required(views[v], "buffer").get<std::uint64_t>());
        if (b >= doc.bufferUnavailable.size() || doc.bufferUnavailable[b].empty()) continue;
        into[b].push_back(v);
        const auto sum = checkedAdd(compressedBytes[b], uintOr(*m, "byteLength", 0));
        if (!sum) throw InputError("bufferView " + std::to_string(v) + ": compressed sizes overflow");
        compressedBytes[b] = *sum;
    }
    for (const auto& [b, list] : into) {
        for (std::size_t v = 0; v < views.size(); ++v)
            if (!meshoptOf(views[v]) && required(views[v], "buffer").get<std::uint64_t>() == b)
                throw InputError(
                    "bufferView " + std::to_string(v) + " lies in buffer " + std::to_string(b) +
                    ", which holds no data but what compressed views decode into it, and is not compressed");
        const std::uint64_t length = required(required(j, "buffers")[b], "byteLength").get<std::uint64_t>();
        const auto bound = checkedMul(compressedBytes[b], kMaxExpansion);
        if (!bound || length > *bound + 1024 * list.size())
            throw InputError("buffers[" + std::to_string(b) + "] (byteLength " + std::to_string(length) +
                             ", no data) cannot be decoded from the " + std::to_string(compressedBytes[b]) +
                             " compressed bytes of its views");
        std::vector<std::uint8_t> bytes(std::size_t(length), 0);
        for (std::size_t v : list) decodeView(doc, v, *meshoptOf(views[v]), bytes);
        doc.buffers[b] = Bytes(std::move(bytes));
        doc.bufferUnavailable[b].clear();
        doc.bufferDecoded[b] = true;
    }
}

}  // namespace retime
