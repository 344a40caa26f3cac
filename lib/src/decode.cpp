#include "retime/decode.hpp"

#include "refs.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <regex>
#include <string>

namespace retime {
namespace {

constexpr int kByte = 5120, kUByte = 5121, kShort = 5122, kUShort = 5123, kUInt = 5125, kFloat = 5126;

int componentSize(int type) {
    switch (type) {
        case kByte: case kUByte: return 1;
        case kShort: case kUShort: return 2;
        case kUInt: case kFloat: return 4;
        default: return 0;
    }
}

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

std::string name(const char* kind, std::size_t i) { return std::string(kind) + " " + std::to_string(i); }

const Json& at(const Json& j, const char* key, const std::string& where) {
    auto it = j.find(key);
    if (it == j.end()) throw InputError(where + " has no " + key);
    return *it;
}

std::size_t index(const Json& j, const char* key, std::size_t limit, const std::string& where, const char* kind) {
    const Json& v = at(j, key, where);
    if (!v.is_number_integer() || v.get<std::int64_t>() < 0 || std::size_t(v.get<std::int64_t>()) >= limit)
        throw InputError(where + " refers to " + kind + " " + v.dump() + ", which does not exist");
    return v.get<std::size_t>();
}

std::size_t count(const Json& j, const char* key) {
    auto it = j.find(key);
    return it != j.end() && it->is_array() ? it->size() : 0;
}

std::uint64_t uintOr(const Json& j, const char* key, std::uint64_t dflt, const std::string& where) {
    auto it = j.find(key);
    if (it == j.end()) return dflt;
    if (!it->is_number_unsigned()) throw InputError(where + "." + key + " is not a non-negative integer");
    return it->get<std::uint64_t>();
}

struct View {
    const std::uint8_t* data;
    std::size_t length;
    std::size_t stride;  // 0 = tightly packed
};

View viewOf(const Document& doc, std::size_t v) {
    const Json& bv = doc.json["bufferViews"][v];
    std::string where = name("bufferView", v);
    std::size_t buffer = index(bv, "buffer", doc.buffers.size(), where, "buffer");
    std::uint64_t off = uintOr(bv, "byteOffset", 0, where), len = uintOr(bv, "byteLength", 0, where);
    if (off + len > doc.buffers[buffer].size())
        throw InputError(where + " (bytes " + std::to_string(off) + " to " + std::to_string(off + len) +
                         ") runs past the end of buffer " + std::to_string(buffer) + " (" +
                         std::to_string(doc.buffers[buffer].size()) + " bytes)");
    return {doc.buffers[buffer].data() + off, std::size_t(len), std::size_t(uintOr(bv, "byteStride", 0, where))};
}

float decodeComponent(const std::uint8_t* p, int type, bool normalized) {
    switch (type) {
        case kFloat: { float f; std::memcpy(&f, p, 4); return f; }
        case kByte: { std::int8_t c; std::memcpy(&c, p, 1); return normalized ? std::max(c / 127.0f, -1.0f) : float(c); }
        case kUByte: return normalized ? p[0] / 255.0f : float(p[0]);
        case kShort: { std::int16_t c; std::memcpy(&c, p, 2); return normalized ? std::max(c / 32767.0f, -1.0f) : float(c); }
        case kUShort: { std::uint16_t c; std::memcpy(&c, p, 2); return normalized ? c / 65535.0f : float(c); }
        case kUInt: { std::uint32_t c; std::memcpy(&c, p, 4); return normalized ? float(c / 4294967295.0) : float(c); }
    }
    return 0.0f;
}

struct AccessorInfo {
    int componentType, components;
    std::size_t count;
    bool normalized;
};

AccessorInfo infoOf(const Json& a, const std::string& where) {
    AccessorInfo info;
    const Json& ct = at(a, "componentType", where);
    info.componentType = ct.is_number_integer() ? ct.get<int>() : 0;
    if (componentSize(info.componentType) == 0) throw InputError(where + " has an invalid componentType");
    const Json& type = at(a, "type", where);
    info.components = type.is_string() ? typeComponents(type.get<std::string>()) : 0;
    if (info.components == 0) throw InputError(where + " has an invalid type");
    info.count = uintOr(a, "count", 0, where);
    info.normalized = a.value("normalized", false);
    return info;
}

// Checks that `count` elements of `elemSize` bytes, `stride` apart from `offset`, fit in the view.
void checkRange(const View& v, std::uint64_t offset, std::size_t count, std::size_t elemSize, std::size_t stride,
                const std::string& where, std::size_t viewIndex) {
    if (count == 0) return;
    std::uint64_t need = offset + std::uint64_t(stride) * (count - 1) + elemSize;
    if (need > v.length)
        throw InputError(where + " reads past the end of bufferView " + std::to_string(viewIndex) + " (needs " +
                         std::to_string(need) + " bytes, has " + std::to_string(v.length) + ")");
}

void checkAccessor(const Document& doc, std::size_t i) {
    const Json& a = doc.json["accessors"][i];
    std::string where = name("accessor", i);
    AccessorInfo info = infoOf(a, where);
    const std::size_t views = count(doc.json, "bufferViews");
    std::size_t elemSize = std::size_t(componentSize(info.componentType)) * std::size_t(info.components);
    if (a.contains("bufferView")) {
        std::size_t v = index(a, "bufferView", views, where, "bufferView");
        View view = viewOf(doc, v);
        checkRange(view, uintOr(a, "byteOffset", 0, where), info.count, elemSize,
                   view.stride ? view.stride : elemSize, where, v);
    }
    if (auto sp = a.find("sparse"); sp != a.end()) {
        std::size_t n = uintOr(*sp, "count", 0, where + ".sparse");
        if (n > info.count) throw InputError(where + ".sparse.count exceeds the accessor's count");
        const Json& idx = at(*sp, "indices", where + ".sparse");
        const Json& val = at(*sp, "values", where + ".sparse");
        std::size_t iv = index(idx, "bufferView", views, where + ".sparse.indices", "bufferView");
        std::size_t vv = index(val, "bufferView", views, where + ".sparse.values", "bufferView");
        int it = idx.value("componentType", 0);
        if (it != kUByte && it != kUShort && it != kUInt) throw InputError(where + ".sparse.indices has an invalid componentType");
        checkRange(viewOf(doc, iv), uintOr(idx, "byteOffset", 0, where), n, std::size_t(componentSize(it)),
                   std::size_t(componentSize(it)), where + ".sparse.indices", iv);
        checkRange(viewOf(doc, vv), uintOr(val, "byteOffset", 0, where), n, elemSize, elemSize, where + ".sparse.values", vv);
    }
}

// The common case, tightly packed aligned floats without sparse parts: the data where it lies, or null.
const float* floatsInPlace(const Document& doc, const Json& a, const AccessorInfo& info, const std::string& where) {
    if (!a.contains("bufferView") || info.componentType != kFloat || a.contains("sparse")) return nullptr;
    const std::size_t nc = std::size_t(info.components);
    std::size_t vi = index(a, "bufferView", count(doc.json, "bufferViews"), where, "bufferView");
    View v = viewOf(doc, vi);
    if (v.stride != 0 && v.stride != nc * 4) return nullptr;
    const std::uint64_t off = uintOr(a, "byteOffset", 0, where);
    checkRange(v, off, info.count, nc * 4, nc * 4, where, vi);
    const float* p = reinterpret_cast<const float*>(v.data + off);
    return reinterpret_cast<std::uintptr_t>(p) % alignof(float) == 0 ? p : nullptr;
}

}  // namespace

void checkReferences(const Document& doc) {
    const Json& j = doc.json;
    for (std::size_t v = 0; v < count(j, "bufferViews"); ++v) viewOf(doc, v);
    for (std::size_t a = 0; a < count(j, "accessors"); ++a) checkAccessor(doc, a);
    for (std::size_t i = 0; i < count(j, "images"); ++i)
        if (j["images"][i].contains("bufferView"))
            index(j["images"][i], "bufferView", count(j, "bufferViews"), name("image", i), "bufferView");
    // Extension bufferViews (Draco) and every non-animation accessor reference; tinygltf's Draco
    // decoding indexes with these unchecked.
    const std::size_t views = count(j, "bufferViews"), accessors = count(j, "accessors");
    auto checkIndex = [](std::size_t limit, const char* kind) {
        return [limit, kind](const Json& v) {
            if (!v.is_number_integer() || v.get<std::int64_t>() < 0 || std::size_t(v.get<std::int64_t>()) >= limit)
                throw InputError(std::string("a reference to ") + kind + " " + v.dump() + ", which does not exist");
        };
    };
    forEachExtensionViewRef(j, checkIndex(views, "bufferView"));
    forEachNonAnimationAccessorRef(j, checkIndex(accessors, "accessor"));
}

std::vector<float> readAccessor(const Document& doc, int accessorIndex, int* componentsOut) {
    if (accessorIndex < 0 || std::size_t(accessorIndex) >= count(doc.json, "accessors"))
        throw InputError("accessor " + std::to_string(accessorIndex) + " does not exist");
    const Json& a = doc.json["accessors"][std::size_t(accessorIndex)];
    std::string where = name("accessor", std::size_t(accessorIndex));
    AccessorInfo info = infoOf(a, where);
    if (componentsOut) *componentsOut = info.components;
    const std::size_t nc = std::size_t(info.components), cs = std::size_t(componentSize(info.componentType));
    std::vector<float> out;
    if (const float* p = floatsInPlace(doc, a, info, where)) {
        out.assign(p, p + info.count * nc);
        return out;
    }
    out.assign(info.count * nc, 0.0f);
    if (a.contains("bufferView")) {
        std::size_t vi = index(a, "bufferView", count(doc.json, "bufferViews"), where, "bufferView");
        View v = viewOf(doc, vi);
        const std::size_t stride = v.stride ? v.stride : nc * cs;
        const std::uint64_t off = uintOr(a, "byteOffset", 0, where);
        checkRange(v, off, info.count, nc * cs, stride, where, vi);
        const std::uint8_t* p = v.data + off;
        for (std::size_t e = 0; e < info.count; ++e)
            for (std::size_t c = 0; c < nc; ++c)
                out[e * nc + c] = decodeComponent(p + e * stride + c * cs, info.componentType, info.normalized);
    }
    if (auto sp = a.find("sparse"); sp != a.end()) {
        checkAccessor(doc, std::size_t(accessorIndex));
        std::size_t n = sp->value("count", std::size_t(0));
        const Json& idx = (*sp)["indices"];
        const Json& val = (*sp)["values"];
        View iv = viewOf(doc, idx["bufferView"].get<std::size_t>());
        View vv = viewOf(doc, val["bufferView"].get<std::size_t>());
        int it = idx.value("componentType", 0);
        std::size_t is = std::size_t(componentSize(it));
        const std::uint8_t* ip = iv.data + idx.value("byteOffset", std::size_t(0));
        const std::uint8_t* vp = vv.data + val.value("byteOffset", std::size_t(0));
        for (std::size_t s = 0; s < n; ++s) {
            std::uint32_t target = 0;
            if (is == 1) target = ip[s];
            else if (is == 2) { std::uint16_t t; std::memcpy(&t, ip + 2 * s, 2); target = t; }
            else std::memcpy(&target, ip + 4 * s, 4);
            if (target >= info.count) throw InputError(where + ".sparse has index " + std::to_string(target) + " past count");
            for (std::size_t c = 0; c < nc; ++c)
                out[target * nc + c] = decodeComponent(vp + (s * nc + c) * cs, info.componentType, info.normalized);
        }
    }
    return out;
}

SamplerAccessors samplerAccessors(const Document& doc, int animation, int sampler) {
    const Json& s = doc.json["animations"][std::size_t(animation)]["samplers"][std::size_t(sampler)];
    return {s.value("input", -1), s.value("output", -1)};
}

std::size_t animationCount(const Document& doc) { return count(doc.json, "animations"); }

std::size_t channelCount(const Document& doc, std::size_t animation) {
    return count(doc.json["animations"][animation], "channels");
}

std::string animationName(const Document& doc, std::size_t animation) {
    return doc.json["animations"][animation].value("name", std::string());
}

Track decodeChannel(const Document& doc, std::size_t ai, std::size_t ci) {
    static const std::regex nodeRotation("^/nodes/([0-9]+)/rotation$");
    const Json& anim = doc.json["animations"][ai];
    std::string where = name("animation", ai);
    const std::size_t samplers = count(anim, "samplers");
    const Json& ch = anim["channels"][ci];
    std::string cw = where + " channel " + std::to_string(ci);
    Track t;
    std::size_t si = index(ch, "sampler", samplers, cw, "sampler");
    const Json& s = anim["samplers"][si];
    std::string sw = where + " sampler " + std::to_string(si);
    t.sourceSampler = int(si);
    const Json& target = at(ch, "target", cw);
    const Json& pathJson = at(target, "path", cw + ".target");
    if (!pathJson.is_string()) throw InputError(cw + ".target.path is not a string");
    std::string path = pathJson.get<std::string>();
    t.node = target.value("node", -1);
    if (path == "translation") t.path = TargetPath::Translation, t.components = 3;
    else if (path == "rotation") t.path = TargetPath::Rotation, t.components = 4, t.rotation = true;
    else if (path == "scale") t.path = TargetPath::Scale, t.components = 3;
    else if (path == "weights") t.path = TargetPath::Weights, t.components = 0;
    else if (path == "pointer") {
        t.path = TargetPath::Pointer, t.components = 0;
        auto ext = target.find("extensions");
        if (ext == target.end() || !ext->contains("KHR_animation_pointer"))
            throw InputError(cw + " targets a pointer without KHR_animation_pointer");
        t.pointer = (*ext)["KHR_animation_pointer"].value("pointer", std::string());
        std::smatch m;
        if (std::regex_match(t.pointer, m, nodeRotation)) t.rotation = true, t.node = std::stoi(m[1]);
    } else throw InputError(cw + " has unknown target path '" + path + "'");
    std::string interp = s.value("interpolation", std::string("LINEAR"));
    if (interp == "LINEAR") t.interpolation = Interpolation::Linear;
    else if (interp == "STEP") t.interpolation = Interpolation::Step;
    else if (interp == "CUBICSPLINE") t.interpolation = Interpolation::CubicSpline;
    else throw InputError(sw + " has unknown interpolation '" + interp + "'");

    int inComponents = 0, outComponents = 0;
    t.times = readAccessor(doc, s.value("input", -1), &inComponents);
    if (inComponents != 1) throw InputError(sw + " input is not SCALAR");
    t.values = readAccessor(doc, s.value("output", -1), &outComponents);
    const std::size_t keys = t.times.size(), perKey = t.interpolation == Interpolation::CubicSpline ? 3 : 1;
    if (keys == 0) throw InputError(sw + " has no keys");
    if (t.components == 0) {
        // weights / pointer: the width follows from the counts
        if (t.values.size() % (keys * perKey))
            throw InputError(sw + ": output has " + std::to_string(t.values.size()) + " floats, not a multiple of " +
                             std::to_string(keys * perKey) + " (keys" + (perKey == 3 ? " x 3" : "") + ")");
        t.components = int(t.values.size() / (keys * perKey));
        if (t.path == TargetPath::Pointer && t.components != outComponents)
            throw InputError(sw + ": output has " + std::to_string(t.values.size() / std::size_t(outComponents)) +
                             " elements for " + std::to_string(keys) + " keys");
    } else if (outComponents != t.components || t.values.size() != keys * perKey * std::size_t(t.components)) {
        throw InputError(sw + ": output has " + std::to_string(t.values.size() / std::size_t(std::max(outComponents, 1))) +
                         " elements for " + std::to_string(keys) + " keys" + (perKey == 3 ? " (CUBICSPLINE needs 3 per key)" : ""));
    }
    for (std::size_t k = 0; k < keys; ++k) {
        if (!std::isfinite(t.times[k])) throw InputError(sw + " input has a non-finite time");
        if (k && t.times[k] < t.times[k - 1]) throw InputError(sw + " input times decrease at key " + std::to_string(k));
    }
    return t;
}

std::pair<double, double> channelTimeRange(const Document& doc, std::size_t ai, std::size_t ci) {
    const Json& anim = doc.json["animations"][ai];
    std::string cw = name("animation", ai) + " channel " + std::to_string(ci);
    std::size_t si = index(anim["channels"][ci], "sampler", count(anim, "samplers"), cw, "sampler");
    int input = anim["samplers"][si].value("input", -1);
    // Tightly packed float times (the norm): read the two ends in place.
    if (input >= 0 && std::size_t(input) < count(doc.json, "accessors")) {
        const Json& a = doc.json["accessors"][std::size_t(input)];
        std::string where = name("accessor", std::size_t(input));
        AccessorInfo info = infoOf(a, where);
        if (const float* p = info.components == 1 && info.count > 0 ? floatsInPlace(doc, a, info, where) : nullptr)
            return {p[0], p[info.count - 1]};
    }
    std::vector<float> times = readAccessor(doc, input);
    if (times.empty()) throw InputError(name("animation", ai) + " sampler " + std::to_string(si) + " has no keys");
    return {times.front(), times.back()};
}

std::vector<Clip> decodeAnimations(const Document& doc) {
    std::vector<Clip> clips;
    for (std::size_t ai = 0; ai < animationCount(doc); ++ai) {
        Clip clip;
        clip.sourceIndex = int(ai);
        clip.name = animationName(doc, ai);
        for (std::size_t ci = 0; ci < channelCount(doc, ai); ++ci) clip.tracks.push_back(decodeChannel(doc, ai, ci));
        clips.push_back(std::move(clip));
    }
    return clips;
}

}  // namespace retime
