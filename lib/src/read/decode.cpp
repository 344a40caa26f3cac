#include "retime/impl/decode.hpp"

#include "core/checked.hpp"
#include "retime/format.hpp"
#include "read/component_type.hpp"
#include "read/json_check.hpp"
#include "read/stored_channels.hpp"
#include "core/pointer_targets.hpp"
#include "read/refs.hpp"
#include "core/lookup.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <regex>
#include <stdexcept>
#include <string>

namespace retime {
namespace {

const char* componentName(int type) {
    switch (type) {
        case kByte: return "BYTE";
        case kUByte: return "UNSIGNED_BYTE";
        case kShort: return "SHORT";
        case kUShort: return "UNSIGNED_SHORT";
        case kUInt: return "UNSIGNED_INT";
        case kFloat: return "FLOAT";
        default: return "an unknown component type";
    }
}

std::string name(const char* kind, std::size_t i) { return std::string(kind) + " " + std::to_string(i); }

// checkStructure (json_check) has run: the properties read here have their spec types and indices
// are in range; what is checked here is what the types alone cannot say.
std::uint64_t uintOr(const Json& j, const char* key, std::uint64_t dflt) {
    auto it = j.find(key);
    return it == j.end() || !it->is_number_unsigned() ? dflt : it->get<std::uint64_t>();
}

std::size_t indexIn(const Json& j, const char* key, std::size_t limit, const std::string& where, const char* kind) {
    auto it = j.find(key);
    if (it == j.end()) throw InputError(where + " has no " + key);
    if (!it->is_number_unsigned() || it->get<std::uint64_t>() >= limit)
        throw InputError(where + " refers to " + kind + " " + it->dump() + ", which does not exist");
    return std::size_t(it->get<std::uint64_t>());
}

// A pointer channel's target: the table's entry (none for pointers it does not list) and, for a
// weights array, the morph target count that gives its width.
struct PointerValues {
    const PointerTarget* target = nullptr;
    std::uint64_t weightsPerKey = 0;
};

struct View {
    const Bytes* bytes;
    std::uint64_t offset;  // in the buffer
    std::uint64_t length;
    std::uint64_t stride;  // 0 = tightly packed
};

View viewOf(const Document& doc, std::size_t v) {
    const Json& bv = required(doc.json, "bufferViews")[v];
    std::string where = name("bufferView", v);
    std::size_t buffer = indexIn(bv, "buffer", doc.buffers.size(), where, "buffer");
    if (buffer < doc.bufferUnavailable.size() && !doc.bufferUnavailable[buffer].empty())
        throw InputError(where + " lies in buffer " + std::to_string(buffer) +
                         ", which has no data: " + doc.bufferUnavailable[buffer]);
    const std::uint64_t off = uintOr(bv, "byteOffset", 0), len = uintOr(bv, "byteLength", 0);
    const auto end = checkedAdd(off, len);
    if (!end || *end > doc.buffers[buffer].size())
        throw InputError(where + " (" + std::to_string(len) + " bytes at offset " + std::to_string(off) +
                         ") runs past the end of buffer " + std::to_string(buffer) + " (" +
                         std::to_string(doc.buffers[buffer].size()) + " bytes)");
    return {&doc.buffers[buffer], off, len, uintOr(bv, "byteStride", 0)};
}

float decodeComponent(const std::uint8_t* p, int type, bool normalized) {
    switch (type) {
        case kFloat: {
            float f;
            std::memcpy(&f, p, 4);
            return f;
        }
        case kByte: {
            std::int8_t c;
            std::memcpy(&c, p, 1);
            return normalized ? normalizedValue(float(c), type) : float(c);
        }
        case kUByte: return normalized ? normalizedValue(float(p[0]), type) : float(p[0]);
        case kShort: {
            std::int16_t c;
            std::memcpy(&c, p, 2);
            return normalized ? normalizedValue(float(c), type) : float(c);
        }
        case kUShort: {
            std::uint16_t c;
            std::memcpy(&c, p, 2);
            return normalized ? normalizedValue(float(c), type) : float(c);
        }
        case kUInt: {
            std::uint32_t c;
            std::memcpy(&c, p, 4);
            return normalized ? float(normalizedValue(double(c), type)) : float(c);
        }
    }
    return 0.0f;
}

struct AccessorInfo {
    int componentType = 0, components = 0;
    std::uint64_t count = 0;
    bool normalized = false;
    std::uint64_t elementSize() const {
        return std::uint64_t(componentSize(componentType)) * std::uint64_t(components);
    }
};

// Nothing when the type or component type is not one the spec knows: an unused accessor may carry
// them (the validator only warns), a used one is refused where it is used.
std::optional<AccessorInfo> tryInfoOf(const Json& a) {
    AccessorInfo info;
    info.componentType = int(uintOr(a, "componentType", 0));
    const auto type = a.find("type");
    info.components = type != a.end() && type->is_string() ? typeComponents(type->get<std::string>()) : 0;
    if (componentSize(info.componentType) == 0 || info.components == 0) return std::nullopt;
    info.count = uintOr(a, "count", 0);
    auto n = a.find("normalized");
    info.normalized = n != a.end() && n->is_boolean() && n->get<bool>();
    return info;
}

AccessorInfo infoOf(const Json& a, const std::string& where) {
    auto info = tryInfoOf(a);
    if (!info) {
        if (componentSize(int(uintOr(a, "componentType", 0))) == 0)
            throw InputError(where + " has an invalid componentType");
        throw InputError(where + " has an invalid type");
    }
    return *info;
}

// Checks that `count` elements of `elemSize` bytes, `stride` apart from `offset`, fit in the view.
void checkRange(const View& v, std::uint64_t offset, std::uint64_t count, std::uint64_t elemSize, std::uint64_t stride,
                const std::string& where, std::size_t viewIndex) {
    if (count == 0) return;
    if (stride < elemSize)
        throw InputError(where + ": bufferView " + std::to_string(viewIndex) + " byteStride " + std::to_string(stride) +
                         " is smaller than the element size " + std::to_string(elemSize));
    const auto need = elementsEnd(offset, count, stride, elemSize);
    if (!need || *need > v.length)
        throw InputError(where + " reads past the end of bufferView " + std::to_string(viewIndex) + " (" +
                         std::to_string(count) + " elements of " + std::to_string(elemSize) + " bytes, stride " +
                         std::to_string(stride) + ", from offset " + std::to_string(offset) + "; the view has " +
                         std::to_string(v.length) + " bytes)");
}

void checkAccessor(const Document& doc, std::size_t i, const AccessorInfo& info) {
    const Json& a = required(doc.json, "accessors")[i];
    std::string where = name("accessor", i);
    const std::size_t views = arraySize(doc.json, "bufferViews");
    const std::uint64_t elemSize = info.elementSize();
    if (a.contains("bufferView")) {
        std::size_t v = indexIn(a, "bufferView", views, where, "bufferView");
        View view = viewOf(doc, v);
        checkRange(view, uintOr(a, "byteOffset", 0), info.count, elemSize, view.stride ? view.stride : elemSize, where,
                   v);
    } else if (info.count > kMaxElementsWithoutData) {
        throw InputError(where + " has no bufferView and a count of " + std::to_string(info.count) +
                         " zero elements, more than the " + std::to_string(kMaxElementsWithoutData) +
                         " gltf-retime allows");
    }
    if (auto sp = a.find("sparse"); sp != a.end()) {
        const std::uint64_t n = uintOr(*sp, "count", 0);
        if (n > info.count) throw InputError(where + ".sparse.count exceeds the accessor's count");
        const Json& idx = required(*sp, "indices");
        const Json& val = required(*sp, "values");
        std::size_t iv = indexIn(idx, "bufferView", views, where + ".sparse.indices", "bufferView");
        std::size_t vv = indexIn(val, "bufferView", views, where + ".sparse.values", "bufferView");
        int it = int(uintOr(idx, "componentType", 0));
        if (it != kUByte && it != kUShort && it != kUInt)
            throw InputError(where + ".sparse.indices has an invalid componentType");
        const std::uint64_t is = std::uint64_t(componentSize(it));
        checkRange(viewOf(doc, iv), uintOr(idx, "byteOffset", 0), n, is, is, where + ".sparse.indices", iv);
        checkRange(viewOf(doc, vv), uintOr(val, "byteOffset", 0), n, elemSize, elemSize, where + ".sparse.values", vv);
    }
}

// The common case, tightly packed floats without sparse parts: where they lie in their buffer.
std::optional<std::pair<const Bytes*, std::uint64_t>> packedFloats(const Document& doc, const Json& a,
                                                                   const AccessorInfo& info, const std::string& where) {
    if (!a.contains("bufferView") || info.componentType != kFloat || a.contains("sparse")) return std::nullopt;
    const std::uint64_t nc = std::uint64_t(info.components);
    std::size_t vi = indexIn(a, "bufferView", arraySize(doc.json, "bufferViews"), where, "bufferView");
    View v = viewOf(doc, vi);
    if (v.stride != 0 && v.stride != nc * 4) return std::nullopt;
    const std::uint64_t off = uintOr(a, "byteOffset", 0);
    checkRange(v, off, info.count, nc * 4, nc * 4, where, vi);
    return std::make_pair(v.bytes, v.offset + off);
}

// `n` elements of `elementSize` bytes every `stride` bytes from `at`: copied out of the buffer (a range
// checkRange has bounded), so the decoders below read plain memory.
std::vector<std::uint8_t> elementBytes(const View& v, std::uint64_t at, std::size_t n, std::size_t elementSize,
                                       std::size_t stride) {
    std::vector<std::uint8_t> bytes(n ? (n - 1) * stride + elementSize : 0);
    v.bytes->copy(std::size_t(v.offset + at), bytes.size(), bytes.data());
    return bytes;
}

std::vector<float> readAccessorChecked(const Document& doc, std::size_t accessorIndex, const AccessorInfo& info,
                                       const std::string& where) {
    const Json& a = required(doc.json, "accessors")[accessorIndex];
    checkAccessor(doc, accessorIndex, info);  // every size below is bounded by a view length (or the zeros limit)
    const std::size_t nc = std::size_t(info.components), cs = std::size_t(componentSize(info.componentType));
    const std::size_t n = std::size_t(info.count);
    std::vector<float> out;
    if (auto packed = packedFloats(doc, a, info, where)) {
        out.resize(n * nc);
        packed->first->copy(std::size_t(packed->second), out.size() * sizeof(float), out.data());
        return out;
    }
    out.assign(n * nc, 0.0f);
    if (a.contains("bufferView")) {
        View v = viewOf(doc, std::size_t(required(a, "bufferView").get<std::uint64_t>()));
        const std::size_t stride = std::size_t(v.stride ? v.stride : nc * cs);
        const std::vector<std::uint8_t> bytes = elementBytes(v, uintOr(a, "byteOffset", 0), n, nc * cs, stride);
        const std::uint8_t* p = bytes.data();
        for (std::size_t e = 0; e < n; ++e)
            for (std::size_t c = 0; c < nc; ++c)
                out[e * nc + c] = decodeComponent(p + e * stride + c * cs, info.componentType, info.normalized);
    }
    if (auto sp = a.find("sparse"); sp != a.end()) {
        const std::size_t m = std::size_t(uintOr(*sp, "count", 0));
        const Json& idx = required(*sp, "indices");
        const Json& val = required(*sp, "values");
        View iv = viewOf(doc, std::size_t(required(idx, "bufferView").get<std::uint64_t>()));
        View vv = viewOf(doc, std::size_t(required(val, "bufferView").get<std::uint64_t>()));
        const int it = int(uintOr(idx, "componentType", 0));
        const std::size_t is = std::size_t(componentSize(it));
        const std::vector<std::uint8_t> indices = elementBytes(iv, uintOr(idx, "byteOffset", 0), m, is, is);
        const std::vector<std::uint8_t> values = elementBytes(vv, uintOr(val, "byteOffset", 0), m, nc * cs, nc * cs);
        const std::uint8_t *ip = indices.data(), *vp = values.data();
        for (std::size_t s = 0; s < m; ++s) {
            std::uint32_t target = 0;
            if (is == 1) target = ip[s];
            else if (is == 2) {
                std::uint16_t t;
                std::memcpy(&t, ip + 2 * s, 2);
                target = t;
            } else std::memcpy(&target, ip + 4 * s, 4);
            if (target >= n) throw InputError(where + ".sparse has index " + std::to_string(target) + " past count");
            for (std::size_t c = 0; c < nc; ++c)
                out[target * nc + c] = decodeComponent(vp + (s * nc + c) * cs, info.componentType, info.normalized);
        }
    }
    return out;
}

// --- channels -------------------------------------------------------------------------------------

struct ChannelJson {
    const Json* channel;
    const Json* sampler;
    std::size_t samplerIndex;
    std::string where;  // "animation 0 'walk' channel 3"
};

ChannelJson channelJson(const Document& doc, std::size_t ai, std::size_t ci) {
    const Json& anim = required(doc.json, "animations")[ai];
    std::string name =
        anim.contains("name") && required(anim, "name").is_string() ? required(anim, "name").get<std::string>() : "";
    ChannelJson c;
    c.where = entryLabel("animation", ai, name) + " channel " + std::to_string(ci);
    c.channel = &required(anim, "channels")[ci];
    c.samplerIndex = indexIn(*c.channel, "sampler", arraySize(anim, "samplers"), c.where, "sampler");
    c.sampler = &required(anim, "samplers")[c.samplerIndex];
    return c;
}

// The accessor types the spec allows for each target path.
void checkAccessorKinds(const Track& t, const AccessorInfo& in, const AccessorInfo& out, const std::string& cw) {
    if (in.componentType != kFloat || in.components != 1)
        throw InputError(cw + ": sampler input must be FLOAT SCALAR times, not " + componentName(in.componentType) +
                         (in.components == 1 ? "" : " with " + std::to_string(in.components) + " components"));
    auto fail = [&](const char* allowed) {
        throw InputError(cw + ": " + toString(t.path) + " output stored as " + (out.normalized ? "normalized " : "") +
                         componentName(out.componentType) + " " + std::to_string(out.components) +
                         "-component elements; the spec allows " + allowed);
    };
    const bool normalizedInt = out.normalized && out.componentType != kUInt && out.componentType != kFloat;
    switch (t.path) {
        case TargetPath::Translation:
        case TargetPath::Scale:
            if (out.componentType != kFloat || out.components != 3) fail("FLOAT VEC3");
            break;
        case TargetPath::Rotation:
            if ((out.componentType != kFloat && !normalizedInt) || out.components != 4)
                fail("FLOAT or normalized BYTE, UNSIGNED_BYTE, SHORT, UNSIGNED_SHORT VEC4");
            break;
        case TargetPath::Weights:
            if ((out.componentType != kFloat && !normalizedInt) || out.components != 1)
                fail("FLOAT or normalized BYTE, UNSIGNED_BYTE, SHORT, UNSIGNED_SHORT SCALAR");
            break;
        case TargetPath::Pointer:
            if (t.rotation && ((out.componentType != kFloat && !normalizedInt) || out.components != 4))
                fail("FLOAT or normalized integer VEC4 for a rotation");
            break;
    }
}

std::string timeText(double t) {
    char b[32];
    std::snprintf(b, sizeof b, "%.9g", t);
    return b;
}

// Times: finite, >= 0, never decreasing. A key that repeats the previous key's time is dropped: a
// player shows the later key from that instant on, and glTF wants strictly increasing times.
// The common case, in one branch-free pass: all finite, >= 0 and strictly increasing, so there is
// nothing to report and no repeat to drop.
bool plainTimes(const std::vector<float>& t) {
    const std::size_t n = t.size();
    const float* times = t.data();
    bool plain = n == 0 || (times[0] >= 0.0f && times[0] <= std::numeric_limits<float>::max());
    for (std::size_t k = 1; k < n; ++k)
        plain &= (times[k] > times[k - 1]) & (times[k] <= std::numeric_limits<float>::max());
    return plain;
}

std::size_t nonFiniteCount(const std::vector<float>& times) {
    return std::size_t(std::count_if(times.begin(), times.end(), [](float s) { return !std::isfinite(s); }));
}

// Times that are not all finite say nothing of when the keys play; a user who knows the rate the keys
// were sampled at gives it, and key k plays at k / rate (the rate's exact ratio, as the resampler's grid).
void rebuildTimes(std::vector<float>& times, const FrameRate& rate, Repairs& r) {
    if (nonFiniteCount(times) == 0) return;
    for (std::size_t k = 0; k < times.size(); ++k) times[k] = float(rate.frameTime(std::int64_t(k)));
    r.rebuiltTimes = 1;
    r.rebuildRate = rate;
}

void checkTimes(Track& t, const std::string& cw, bool keepNegative, Repairs& r) {
    const std::size_t n = t.keyCount();
    if (plainTimes(t.times)) return;
    for (std::size_t k = 0; k < n; ++k) {
        const float s = t.times[k];
        if (!std::isfinite(s))
            throw InputError(cw + ": " + std::to_string(nonFiniteCount(t.times)) + " of its " + std::to_string(n) +
                             " key times are not finite (key " + std::to_string(k) +
                             " the first); `repair` drops such channels, `repairTimes` FPS rebuilds their times as k "
                             "/ FPS");
        if (s < 0 && !keepNegative)
            throw InputError(cw + ": key " + std::to_string(k) + " has the negative time " + timeText(s) +
                             "; `repair` moves the clip to start at 0");
        if (k && s < t.times[k - 1])
            throw InputError(cw + ": key times decrease at key " + std::to_string(k) + " (" + timeText(t.times[k - 1]) +
                             " then " + timeText(s) + ")");
    }
    std::size_t kept = 0;
    const std::size_t stride = std::size_t(t.components) * std::size_t(t.elementsPerKey());
    for (std::size_t k = 0; k < n; ++k) {
        if (k + 1 < n && t.times[k + 1] == t.times[k]) {
            ++r.duplicateTimes;
            continue;
        }
        if (kept != k) {
            t.times[kept] = t.times[k];
            std::copy_n(t.values.begin() + std::ptrdiff_t(k * stride), stride,
                        t.values.begin() + std::ptrdiff_t(kept * stride));
        }
        ++kept;
    }
    t.times.resize(kept);
    t.values.resize(kept * stride);
    if (kept < n / 2) t.times.shrink_to_fit(), t.values.shrink_to_fit();  // (all-zero times keep one key of 2^26)
}

// The common case, in passes compilers vectorize: every float finite (tangents too) and every rotation
// unit to float precision, so checkValues has nothing to refuse, repair or normalize.
bool plainValues(const Track& t, bool quat) {
    // A float is not finite when its exponent bits are all ones: adding one to that exponent carries
    // into the sign bit, and only then. Or-ed over the values as plain integers, a loop compilers
    // vectorize (a bool folded with &= was compiled one float at a time: 5% of a --no-measure run).
    std::uint32_t carries = 0;
    const float* x = t.values.data();
    for (std::size_t i = 0, n = t.values.size(); i < n; ++i) {
        std::uint32_t bits;
        std::memcpy(&bits, x + i, 4);
        carries |= (bits & 0x7f800000u) + 0x00800000u;
    }
    const bool finite = (carries & 0x80000000u) == 0;
    if (!finite || !quat) return finite;
    bool unit = true;
    const std::size_t n = t.keyCount(), stride = 4 * std::size_t(t.elementsPerKey());
    const float* v = t.keyCount() ? t.value(0) : nullptr;
    for (std::size_t k = 0; k < n; ++k, v += stride) {
        const double n2 = double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2] + double(v[3]) * v[3];
        unit &= std::abs(n2 - 1.0) <= 5e-7;
    }
    return unit;
}

// Values: finite everywhere, rotations of non-zero length and normalized. Invalid keys are refused,
// or with `repair` replaced by the nearest valid key before them (after them for leading ones).
void checkValues(Track& t, const std::string& cw, const DecodeOptions& o, Repairs& r) {
    const std::size_t n = t.keyCount(), nc = std::size_t(t.components);
    const bool cubic = t.interpolation == Interpolation::CubicSpline;
    const bool quat = t.rotation && nc == 4;
    if (plainValues(t, quat)) return;
    std::vector<char> bad(n, 0);
    std::size_t firstBad = n;
    std::string why;
    for (std::size_t k = 0; k < n; ++k) {
        float* v = t.value(k);
        bool ok = true;
        for (std::size_t c = 0; c < nc; ++c) ok = ok && std::isfinite(v[c]);
        if (!ok && why.empty()) why = "a non-finite value";
        if (ok && quat) {
            const double n2 = double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2] + double(v[3]) * v[3];
            if (n2 < 1e-12) {
                ok = false;
                if (why.empty()) why = "a zero-length rotation";
            }
        }
        if (cubic) {
            // Tangents: non-finite ones become 0 under repair.
            for (int side : {-1, 1}) {
                float* tan = v + side * int(nc);
                for (std::size_t c = 0; c < nc; ++c)
                    if (!std::isfinite(tan[c])) {
                        if (!o.repair)
                            throw InputError(cw + ": key " + std::to_string(k) + " at " + timeText(t.times[k]) +
                                             " s has a non-finite tangent (`repair` replaces it by 0)");
                        tan[c] = 0.0f, ++r.invalidValues;
                    }
            }
        }
        if (!ok) {
            bad[k] = 1;
            if (firstBad == n) firstBad = k;
        }
    }
    if (firstBad < n) {
        if (!o.repair)
            throw InputError(cw + ": key " + std::to_string(firstBad) + " at " + timeText(t.times[firstBad]) +
                             " s has " + why + " (`repair` replaces invalid keys by their neighbours)");
        std::size_t valid = n;
        for (std::size_t k = 0; k < n && valid == n; ++k)
            if (!bad[k]) valid = k;
        if (valid == n) throw InputError(cw + ": every key has " + why + "; nothing to repair it from");
        for (std::size_t k = 0; k < n; ++k) {
            if (!bad[k]) {
                valid = k;
                continue;
            }
            std::copy_n(t.value(valid), nc, t.value(k));
            ++r.invalidValues;
        }
    }
    if (!quat) return;
    for (std::size_t k = 0; k < n; ++k) {
        float* v = t.value(k);
        const double n2 = double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2] + double(v[3]) * v[3];
        // float32 rounding of a unit quaternion keeps its squared length within ~2.4e-7 of 1; anything further was stored non-unit
        // (or quantized) and is normalized, as every runtime does before use.
        if (std::abs(n2 - 1.0) <= 5e-7) continue;
        ++r.normalizedRotations;
        if (!o.normalizeRotations) continue;
        const double inv = 1.0 / std::sqrt(n2);
        for (std::size_t c = 0; c < 4; ++c) v[c] = float(v[c] * inv);
        if (cubic)
            for (int side : {-1, 1})
                for (std::size_t c = 0; c < 4; ++c) v[side * 4 + int(c)] = float(v[side * 4 + int(c)] * inv);
    }
}

}  // namespace

int typeComponents(const std::string& type) {
    if (type == "SCALAR") return 1;
    if (type == "VEC2") return 2;
    if (type == "VEC3") return 3;
    if (type == "VEC4") return 4;
    if (type == "MAT2") return 4;
    if (type == "MAT3") return 9;
    if (type == "MAT4") return 16;
    return 0;
}

bool viewReadable(const Document& doc, std::size_t v) {
    if (v >= arraySize(doc.json, "bufferViews")) return false;
    const Json& views = required(doc.json, "bufferViews");
    const std::uint64_t b = uintOr(views[v], "buffer", std::uint64_t(-1));
    return b < doc.buffers.size() &&
           (b >= doc.bufferUnavailable.size() || doc.bufferUnavailable[std::size_t(b)].empty());
}

std::pair<const std::uint8_t*, std::size_t> bufferViewBytes(const Document& doc, std::size_t v) {
    if (v >= arraySize(doc.json, "bufferViews"))
        throw InputError("bufferView " + std::to_string(v) + " does not exist");
    const View view = viewOf(doc, v);
    return {view.bytes->data() + view.offset, std::size_t(view.length)};
}

void checkReferences(const Document& doc) {
    const Json& j = doc.json;
    // Views in a buffer without data are checked where something reads them.
    for (std::size_t v = 0; v < arraySize(j, "bufferViews"); ++v)
        if (viewReadable(doc, v)) viewOf(doc, v);
    for (std::size_t a = 0; a < arraySize(j, "accessors"); ++a) {
        bool readable = true;
        forEachViewOfAccessor(required(j, "accessors")[a], [&](const Json& v) {
            readable = readable && viewReadable(doc, std::size_t(v.get<std::uint64_t>()));
        });
        if (auto info = tryInfoOf(required(j, "accessors")[a]); info && readable) checkAccessor(doc, a, *info);
    }
    // Extension bufferViews (Draco) and every non-animation accessor reference; tinygltf's Draco
    // decoding indexes with these unchecked.
    const std::size_t views = arraySize(j, "bufferViews"), accessors = arraySize(j, "accessors");
    auto checkIndex = [](std::size_t limit, const char* kind) {
        return [limit, kind](const Json& v) {
            if (!v.is_number_unsigned() || v.get<std::uint64_t>() >= limit)
                throw InputError(std::string("a reference to ") + kind + " " + v.dump() + ", which does not exist");
        };
    };
    forEachExtensionViewRef(j, checkIndex(views, "bufferView"));
    forEachNonAnimationAccessorRef(j, checkIndex(accessors, "accessor"));
    // Accessors that meshes, skins and instancing read must be ones the spec defines.
    forEachNonAnimationAccessorRef(j, [&](const Json& v) {
        infoOf(required(j, "accessors")[v.get<std::size_t>()], name("accessor", v.get<std::size_t>()));
    });
}

std::vector<float> readAccessor(const Document& doc, int accessorIndex, int* componentsOut) {
    if (accessorIndex < 0 || std::size_t(accessorIndex) >= arraySize(doc.json, "accessors"))
        throw InputError("accessor " + std::to_string(accessorIndex) + " does not exist");
    const std::string where = name("accessor", std::size_t(accessorIndex));
    AccessorInfo info = infoOf(required(doc.json, "accessors")[std::size_t(accessorIndex)], where);
    if (componentsOut) *componentsOut = info.components;
    return readAccessorChecked(doc, std::size_t(accessorIndex), info, where);
}

SamplerAccessors samplerAccessors(const Document& doc, int animation, int sampler) {
    const Json& s =
        required(required(doc.json, "animations")[std::size_t(animation)], "samplers")[std::size_t(sampler)];
    return {int(uintOr(s, "input", std::uint64_t(-1))), int(uintOr(s, "output", std::uint64_t(-1)))};
}

std::size_t animationCount(const Document& doc) { return arraySize(doc.json, "animations"); }

std::size_t channelCount(const Document& doc, std::size_t animation) {
    return arraySize(required(doc.json, "animations")[animation], "channels");
}

std::string animationName(const Document& doc, std::size_t animation) {
    const Json& a = required(doc.json, "animations")[animation];
    auto it = a.find("name");
    return it != a.end() && it->is_string() ? it->get<std::string>() : std::string();
}

std::shared_ptr<const std::vector<float>> TimesCache::find(std::size_t accessor) {
    std::lock_guard<std::mutex> g(lock);
    auto it = byAccessor.find(accessor);
    return it == byAccessor.end() ? nullptr : it->second;
}

std::shared_ptr<TimesCache::SharedKeys> TimesCache::sharedKeys(const Document& doc, std::size_t ai, std::size_t sampler,
                                                               const Track& kind) {
    std::lock_guard<std::mutex> g(lock);
    if (!usersCounted_) {
        usersCounted_ = true;
        const Json& channels = required(required(doc.json, "animations")[ai], "channels");
        for (const Json& c : channels) {
            auto& [total, left] = samplerUsers_[std::size_t(uintOr(c, "sampler", std::uint64_t(-1)))];
            ++total, ++left;
        }
    }
    auto users = samplerUsers_.find(sampler);
    if (users == samplerUsers_.end() || users->second.first < 2 || users->second.second == 0) return nullptr;
    const auto key = std::make_tuple(sampler, int(kind.path), kind.components, kind.rotation, kind.pointer);
    std::shared_ptr<SharedKeys> entry = bySampler_.try_emplace(key, std::make_shared<SharedKeys>()).first->second;
    if (--users->second.second == 0)  // the last channel naming it: nobody needs the keys after this one
        for (auto it = bySampler_.begin(); it != bySampler_.end();)
            it = std::get<0>(it->first) == sampler ? bySampler_.erase(it) : std::next(it);
    return entry;
}

Track decodeChannel(const Document& doc, std::size_t ai, std::size_t ci, const DecodeOptions& options,
                    Repairs* repairs) {
    return decodeChannel(doc, ai, ci, options, repairs, nullptr);
}

namespace {

// Morph targets of a mesh: its primitives all have the same number (the spec requires it).
std::size_t morphTargets(const Json& mesh) {
    const Json* prims = member(mesh, "primitives");
    if (!prims || !prims->is_array() || prims->empty()) return 0;
    const Json* targets = member((*prims)[0], "targets");
    return targets && targets->is_array() ? targets->size() : 0;
}

// What a KHR_animation_pointer channel's pointer names (pointer_targets.hpp), checked against the file:
// the object it points into exists, and a weights array's width is its mesh's morph target count.
// Pointers the table does not list are kept as stored (the writer copies their sampler and accessors).
std::optional<PointerValues> pointerValues(const Document& doc, Track& t, const std::string& cw) {
    PointerValues p;
    const auto match = matchPointer(t.pointer);
    if (!match) {
        t.keepSource = true;
        return p;
    }
    p.target = match->target;
    const std::string_view pattern = match->target->pattern;
    // The array the first {} indexes ("/materials", "/extensions/KHR_lights_punctual/lights").
    const std::string array(pattern.substr(0, pattern.find("/{}")));
    const Json::json_pointer at(array);
    const Json* items = doc.json.contains(at) ? &doc.json[at] : nullptr;
    const std::size_t index = match->indices.at(0);
    if (!items || !items->is_array() || index >= items->size())
        throw InputError(cw + ": pointer " + t.pointer + " names " + array.substr(array.rfind('/') + 1) + " " +
                         std::to_string(index) + ", which the file does not have");
    t.rotation = match->target->kind == ValueKind::Quaternion;
    // A node rotation by pointer is measured and aligned as the node's rotation channel is.
    if (t.rotation && array == "/nodes") t.node = int(index);
    if (match->target->components == 0) {
        const Json* mesh = nullptr;
        if (array == "/meshes") mesh = &(*items)[index];
        else if (const Json* m = member((*items)[index], "mesh");
                 m && m->is_number_unsigned() && m->get<std::size_t>() < arraySize(doc.json, "meshes"))
            mesh = &required(doc.json, "meshes")[m->get<std::size_t>()];
        if (!mesh) throw InputError(cw + ": pointer " + t.pointer + " animates the weights of a node without a mesh");
        p.weightsPerKey = morphTargets(*mesh);
        if (p.weightsPerKey == 0)
            throw InputError(cw + ": pointer " + t.pointer + " animates the weights of a mesh without morph targets");
    } else if (match->indices.size() > 1 && pattern.ends_with("/weights/{}")) {
        const Json* mesh = array == "/meshes" ? &(*items)[index] : nullptr;
        if (!mesh)
            if (const Json* m = member((*items)[index], "mesh");
                m && m->is_number_unsigned() && m->get<std::size_t>() < arraySize(doc.json, "meshes"))
                mesh = &required(doc.json, "meshes")[m->get<std::size_t>()];
        if (!mesh || match->indices[1] >= morphTargets(*mesh))
            throw InputError(cw + ": pointer " + t.pointer + " names a morph target weight the mesh does not have");
    }
    return p;
}

}  // namespace

Track decodeChannel(const Document& doc, std::size_t ai, std::size_t ci, const DecodeOptions& options, Repairs* repairs,
                    TimesCache* timesCache) {
    ChannelJson cj = channelJson(doc, ai, ci);
    const std::string& cw = cj.where;
    const Json& s = *cj.sampler;
    Track t;
    t.sourceSampler = int(cj.samplerIndex);
    const Json& target = required(*cj.channel, "target");
    const std::string path = required(target, "path").get<std::string>();
    std::optional<PointerValues> pointed;
    t.node = int(uintOr(target, "node", std::uint64_t(-1)));
    if (!target.contains("node")) t.node = -1;
    if (path == "translation") t.path = TargetPath::Translation, t.components = 3;
    else if (path == "rotation") t.path = TargetPath::Rotation, t.components = 4, t.rotation = true;
    else if (path == "scale") t.path = TargetPath::Scale, t.components = 3;
    else if (path == "weights") t.path = TargetPath::Weights, t.components = 0;
    else {
        // KHR_animation_pointer, and paths this tool does not know (an extension's): plain values whose
        // width comes from the output accessor, interpolated as the sampler says, target JSON kept.
        t.path = TargetPath::Pointer, t.components = 0;
        if (path == "pointer")
            if (auto ext = target.find("extensions"); ext != target.end() && ext->contains("KHR_animation_pointer"))
                t.pointer = required(required(*ext, "KHR_animation_pointer"), "pointer").get<std::string>();
        pointed = pointerValues(doc, t, cw);
    }
    if (t.node >= 0 && std::size_t(t.node) >= arraySize(doc.json, "nodes"))
        throw InputError(cw + " targets node " + std::to_string(t.node) + ", which does not exist");
    const std::string interp = s.value("interpolation", std::string("LINEAR"));
    if (interp == "LINEAR") t.interpolation = Interpolation::Linear;
    else if (interp == "STEP") t.interpolation = Interpolation::Step;
    else if (interp == "CUBICSPLINE") t.interpolation = Interpolation::CubicSpline;
    else throw InputError(cw + " has unknown interpolation '" + literalText(interp) + "'");

    const std::size_t inIndex = std::size_t(required(s, "input").get<std::uint64_t>()),
                      outIndex = std::size_t(required(s, "output").get<std::uint64_t>());
    const AccessorInfo in = infoOf(required(doc.json, "accessors")[inIndex], name("accessor", inIndex));
    const AccessorInfo out = infoOf(required(doc.json, "accessors")[outIndex], name("accessor", outIndex));
    checkAccessorKinds(t, in, out, cw);
    // Bounds first, in overflow-free 64 bits: after this every count is bounded by a view's length.
    checkAccessor(doc, inIndex, in);
    checkAccessor(doc, outIndex, out);
    const std::uint64_t keys = in.count, perKey = t.interpolation == Interpolation::CubicSpline ? 3 : 1;
    if (keys == 0) throw InputError(cw + ": its sampler has no keys");
    if (pointed && pointed->weightsPerKey) {
        // a weights array by pointer: SCALAR, one element per morph target per key, as for core weights
        if (out.components != 1)
            throw InputError(cw + ": pointer " + t.pointer +
                             " is a weights array; its output accessor must be SCALAR, not " +
                             std::to_string(out.components) + "-component");
        const auto need = checkedMul(keys * perKey, pointed->weightsPerKey);
        if (!need || out.count != *need)
            throw InputError(cw + ": output has " + std::to_string(out.count) + " elements for " +
                             std::to_string(keys) + " keys of " + std::to_string(pointed->weightsPerKey) +
                             " morph target weights" + (perKey == 3 ? " (CUBICSPLINE needs 3 per key)" : ""));
        t.components = int(pointed->weightsPerKey);
    } else if (pointed && pointed->target) {
        if (out.components != pointed->target->components)
            throw InputError(cw + ": pointer " + t.pointer + " holds " + std::to_string(pointed->target->components) +
                             " values a key (" + toString(pointed->target->kind) + "), its output accessor has " +
                             std::to_string(out.components) + "-component elements");
        t.components = out.components;
        if (out.count != keys * perKey)
            throw InputError(cw + ": output has " + std::to_string(out.count) + " elements for " +
                             std::to_string(keys) + " keys" + (perKey == 3 ? " (CUBICSPLINE needs 3 per key)" : ""));
    } else if (t.path == TargetPath::Weights) {
        // one SCALAR per morph target per element
        if (out.count == 0 || out.count % (keys * perKey) != 0)
            throw InputError(cw + ": output has " + std::to_string(out.count) + " elements, not a multiple of " +
                             std::to_string(keys * perKey) + " (keys" + (perKey == 3 ? " x 3" : "") + ")");
        const std::uint64_t targets = out.count / (keys * perKey);
        if (targets > (1u << 16))
            throw InputError(cw + ": " + std::to_string(targets) + " morph target weights per key");
        t.components = int(targets);
    } else {
        if (t.components == 0) t.components = out.components;
        if (out.count != keys * perKey)
            throw InputError(cw + ": output has " + std::to_string(out.count) + " elements for " +
                             std::to_string(keys) + " keys" + (perKey == 3 ? " (CUBICSPLINE needs 3 per key)" : ""));
    }
    // A sampler other channels play too: decoded once, by the first of them to get here.
    std::shared_ptr<TimesCache::SharedKeys> shared;
    std::unique_lock<std::mutex> sharedHold;
    if (timesCache && options.normalizeRotations) shared = timesCache->sharedKeys(doc, ai, cj.samplerIndex, t);
    if (shared) {
        sharedHold = std::unique_lock<std::mutex>(shared->lock);
        if (shared->done) {
            t.times = shared->times, t.values = shared->values;
            t.dropped = shared->dropped, t.keepSource = shared->keepSource;
            if (repairs) *repairs = shared->repairs;
            return t;
        }
    }
    auto share = [&](const Repairs& r) {
        if (!shared) return;
        shared->times = t.times, shared->values = t.values, shared->repairs = r;
        shared->dropped = t.dropped, shared->keepSource = t.keepSource;
        shared->done = true;
    };
    bool timesPlain = false;
    if (timesCache) {
        // The first channel of an input reads it (the others wait for it); plain times are kept.
        std::lock_guard<std::mutex> g(timesCache->lock);
        auto [it, added] = timesCache->byAccessor.try_emplace(inIndex);
        if (added) {
            t.times = readAccessorChecked(doc, inIndex, in, name("accessor", inIndex));
            if (plainTimes(t.times)) it->second = std::make_shared<const std::vector<float>>(t.times);
        } else if (it->second) {
            t.times = *it->second;
        } else {
            t.times = readAccessorChecked(doc, inIndex, in, name("accessor", inIndex));
        }
        timesPlain = it->second != nullptr;
    } else {
        t.times = readAccessorChecked(doc, inIndex, in, name("accessor", inIndex));
    }
    Repairs r;
    if (options.rebuildTimes && !timesPlain) {
        rebuildTimes(t.times, *options.rebuildTimes, r);
        if (r.rebuiltTimes) t.keepSource = false;  // its stored times are the ones that say nothing
    }
    if (options.repair && !timesPlain) {
        // Times NaN or infinite say nothing of when the keys play: the channel is left out.
        r.nonFiniteTimes = nonFiniteCount(t.times);
        if (r.nonFiniteTimes) {
            r.droppedChannels = 1;
            t.times = std::vector<float>();
            t.dropped = true;
            if (repairs) *repairs = r;
            share(r);
            return t;
        }
    }
    if (options.repair) {
        // The clip moved to start at 0, every channel by the same amount, so they stay in step.
        const double shift = options.timeShift ? *options.timeShift : clipTimes(doc, ai).shift();
        if (shift != 0) {
            for (float& s : t.times) s = float(double(s) + shift);
            r.timeShift = shift;
            timesPlain = false;
            t.keepSource = false;  // its stored times are the unshifted ones
        }
    }
    t.values = readAccessorChecked(doc, outIndex, out, name("accessor", outIndex));

    std::string described = cw + " (" + (t.node >= 0 ? "node " + std::to_string(t.node) + " " : "") +
                            (t.pointer.empty() ? path : t.pointer) + ")";
    if (!timesPlain) checkTimes(t, described, options.keepNegativeTimes, r);
    checkValues(t, described, options, r);
    if (repairs) *repairs = r;
    share(r);
    return t;
}

std::optional<StoredValues> storedValues(const Document& doc, std::size_t ai, std::size_t ci, const Track& decoded) {
    ChannelJson cj = channelJson(doc, ai, ci);
    const std::size_t outIndex = std::size_t(required(*cj.sampler, "output").get<std::uint64_t>());
    const std::string where = name("accessor", outIndex);
    const Json& a = required(doc.json, "accessors")[outIndex];
    const AccessorInfo info = infoOf(a, where);
    const std::size_t keys = decoded.keyCount();
    if (keys == 0 || info.count * std::uint64_t(info.components) != decoded.values.size() ||
        decoded.values.size() % keys)
        return std::nullopt;
    checkAccessor(doc, outIndex, info);
    const auto packed = packedFloats(doc, a, info, where);
    if (!packed) return std::nullopt;
    return StoredValues{packed->first, packed->second, decoded.values.size() / keys, keys};
}

void StoredValues::read(std::size_t first, std::size_t count, float* to) const {
    if (first > keys || count > keys - first) throw std::logic_error("StoredValues::read outside the keys");
    bytes->reread(std::size_t(offset + first * floatsPerKey * 4), count * floatsPerKey * 4, to);
}

std::size_t channelKeyCount(const Document& doc, std::size_t ai, std::size_t ci) {
    ChannelJson cj = channelJson(doc, ai, ci);
    const std::size_t input = std::size_t(required(*cj.sampler, "input").get<std::uint64_t>());
    return std::size_t(uintOr(required(doc.json, "accessors")[input], "count", 0));
}

namespace {

// A channel's first and last key times, read in place when they are tightly packed floats; nothing when
// they are stored otherwise.
std::optional<std::pair<float, float>> storedTimeEnds(const Document& doc, std::size_t ai, std::size_t ci) {
    ChannelJson cj = channelJson(doc, ai, ci);
    const std::size_t input = std::size_t(required(*cj.sampler, "input").get<std::uint64_t>());
    const std::string where = name("accessor", input);
    const AccessorInfo info = infoOf(required(doc.json, "accessors")[input], where);
    if (info.count == 0) throw InputError(cj.where + ": its sampler has no keys");
    if (info.componentType != kFloat || info.components != 1) return std::nullopt;
    const Json& a = required(doc.json, "accessors")[input];
    if (a.contains("bufferView")) checkAccessor(doc, input, info);
    // no bufferView and no sparse part: zeros, which need no reading (checked for their count when decoded)
    else if (!a.contains("sparse") && info.count <= kMaxElementsWithoutData) return std::make_pair(0.0f, 0.0f);
    const auto packed = packedFloats(doc, a, info, where);
    if (!packed) return std::nullopt;
    float first, last;
    packed->first->copy(std::size_t(packed->second), 4, &first);
    packed->first->copy(std::size_t(packed->second + (info.count - 1) * 4), 4, &last);
    return std::make_pair(first, last);
}

bool endsPlain(float first, float last) {
    return std::isfinite(first) && std::isfinite(last) && first >= 0 && last >= first;
}

// A channel's times as stored: read whole (through the accessor's own checks, not the channel's).
std::vector<float> storedTimes(const Document& doc, std::size_t ai, std::size_t ci) {
    ChannelJson cj = channelJson(doc, ai, ci);
    return readAccessor(doc, int(required(*cj.sampler, "input").get<std::uint64_t>()));
}

}  // namespace

std::pair<double, double> channelTimeRange(const Document& doc, std::size_t ai, std::size_t ci,
                                           const DecodeOptions& options) {
    // Tightly packed float times (the norm): the two ends read in place.
    if (const auto ends = storedTimeEnds(doc, ai, ci); ends && endsPlain(ends->first, ends->second)) {
        const double shift = !options.repair     ? 0.0
                             : options.timeShift ? *options.timeShift
                                                 : clipTimes(doc, ai).shift();
        if (shift == 0) return {ends->first, ends->second};
        return {float(double(ends->first) + shift), float(double(ends->second) + shift)};
    }
    // Anything else: decode the channel, which checks every rule and names what breaks one.
    Track t = decodeChannel(doc, ai, ci, options);
    return {t.startTime(), t.endTime()};
}

ClipTimes clipTimes(const Document& doc, std::size_t ai, const std::optional<FrameRate>& rebuildTimes) {
    ClipTimes c;
    c.channels = channelCount(doc, ai);
    bool any = false;
    for (std::size_t ci = 0; ci < c.channels; ++ci) {
        const auto ends = storedTimeEnds(doc, ai, ci);
        double first, last;
        if (ends && endsPlain(ends->first, ends->second)) {
            first = ends->first, last = ends->second;
        } else {
            const std::vector<float> times = storedTimes(doc, ai, ci);
            if (const std::size_t bad = nonFiniteCount(times); bad && rebuildTimes) {
                // timed k / rate, as decodeChannel rebuilds them
                c.rebuiltChannels.push_back(ci);
                first = 0.0, last = float(rebuildTimes->frameTime(std::int64_t(times.size()) - 1));
            } else if (bad) {
                c.nonFiniteChannels.push_back(ci);
                c.nonFiniteKeys += bad;
                continue;
            } else {
                // (times that decrease are refused where the channel is decoded)
                first = *std::min_element(times.begin(), times.end()),
                last = *std::max_element(times.begin(), times.end());
            }
        }
        c.start = any ? std::min(c.start, first) : first;
        c.end = any ? std::max(c.end, last) : last;
        any = true;
    }
    return c;
}

bool ClipTimes::isNonFinite(std::size_t channel) const {
    return std::binary_search(nonFiniteChannels.begin(), nonFiniteChannels.end(), channel);
}

std::string describeRepairs(const Repairs& r) {
    std::string s;
    auto item = [&](std::size_t n, const std::string& what) {
        if (n) s += (s.empty() ? "" : ", ") + std::to_string(n) + " " + what;
    };
    item(r.duplicateTimes, "keys with a repeated time dropped");
    item(r.invalidValues, "invalid values replaced");
    item(r.normalizedRotations, "rotation keys normalized");
    item(r.droppedChannels, std::string(r.droppedChannels == 1 ? "channel" : "channels") +
                                " dropped: " + std::to_string(r.nonFiniteTimes) + " key times not finite");
    if (r.timeShift != 0)
        s += std::string(s.empty() ? "" : ", ") + "key times moved " + formatNumber(r.timeShift) +
             " s later so that the clip starts at 0";
    item(r.rebuiltTimes, std::string(r.rebuiltTimes == 1 ? "channel" : "channels") +
                             " of key times that were not finite retimed k / " +
                             (r.rebuildRate ? r.rebuildRate->toString() : std::string("FPS")) + " s");
    item(r.normalizedWeights, "vertices' skin weights normalized to sum to 1");
    item(r.unrepairedWeights, "vertices' skin weights not normalized (Draco-compressed, left as stored)");
    item(r.inverseBindRows, "inverse bind matrices given the exact last row (0, 0, 0, 1)");
    item(r.matrixNodes, std::string(r.matrixNodes == 1 ? "animated node's" : "animated nodes'") +
                            " matrix replaced by its translation, rotation and scale");
    return s;
}

std::vector<Clip> decodeAnimations(const Document& doc, const DecodeOptions& options) {
    std::vector<Clip> clips;
    for (std::size_t ai = 0; ai < animationCount(doc); ++ai) {
        Clip clip;
        clip.sourceIndex = int(ai);
        clip.name = animationName(doc, ai);
        for (std::size_t ci = 0; ci < channelCount(doc, ai); ++ci)
            clip.tracks.push_back(decodeChannel(doc, ai, ci, options));
        clips.push_back(std::move(clip));
    }
    return clips;
}

}  // namespace retime
