#pragma once
// A small helper for writing glTF documents by hand: appends bytes to a buffer and creates
// bufferViews/accessors over them. Used by the sample generator and the benchmark generator.
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "retime/document.hpp"

namespace samples {

using retime::Json;

constexpr int kFloat = 5126, kUByte = 5121, kByte = 5120, kShort = 5122, kUShort = 5123, kUInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

struct Builder {
    Json json = Json::object();
    std::vector<std::vector<std::uint8_t>> buffers{{}};

    Builder() {
        json["asset"] = {{"version", "2.0"}, {"generator", "gltf-retime samples"}};
    }

    // Appends raw bytes to buffer `b` (4-byte aligned) and returns a new bufferView over them.
    int view(const void* data, std::size_t n, std::optional<int> target = {}, std::optional<int> stride = {}, int b = 0) {
        auto& buf = buffers[std::size_t(b)];
        while (buf.size() % 4) buf.push_back(0);
        std::size_t off = buf.size();
        const auto* p = static_cast<const std::uint8_t*>(data);
        buf.insert(buf.end(), p, p + n);
        Json v = {{"buffer", b}, {"byteOffset", off}, {"byteLength", n}};
        if (stride) v["byteStride"] = *stride;
        if (target) v["target"] = *target;
        return push("bufferViews", std::move(v));
    }

    int accessor(int view, std::size_t offset, int componentType, std::size_t count, const char* type,
                 bool normalized = false, const Json& min = nullptr, const Json& max = nullptr) {
        Json a = Json::object();
        if (view >= 0) a["bufferView"] = view;
        if (offset) a["byteOffset"] = offset;
        a["componentType"] = componentType;
        if (normalized) a["normalized"] = true;
        a["count"] = count;
        a["type"] = type;
        if (!min.is_null()) a["min"] = min;
        if (!max.is_null()) a["max"] = max;
        return push("accessors", std::move(a));
    }

    static int width(const char* type) {
        std::string t = type;
        return t == "SCALAR" ? 1 : t == "VEC2" ? 2 : t == "VEC3" ? 3 : t == "VEC4" ? 4 : t == "MAT4" ? 16 : 0;
    }

    // Tightly packed floats in their own bufferView; min/max when asked (required for inputs, POSITION).
    int floats(const std::vector<float>& v, const char* type, bool minMax = false, std::optional<int> target = {}) {
        int w = width(type);
        int bv = view(v.data(), v.size() * 4, target);
        Json mn = nullptr, mx = nullptr;
        if (minMax) {
            mn = Json::array(), mx = Json::array();
            for (int c = 0; c < w; ++c) {
                float lo = v[std::size_t(c)], hi = v[std::size_t(c)];
                for (std::size_t i = std::size_t(c); i < v.size(); i += std::size_t(w)) lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
                mn.push_back(double(lo)), mx.push_back(double(hi));
            }
        }
        return accessor(bv, 0, kFloat, v.size() / std::size_t(w), type, false, mn, mx);
    }

    int push(const char* key, Json value) {
        if (!json.contains(key)) json[key] = Json::array();
        json[key].push_back(std::move(value));
        return int(json[key].size() - 1);
    }

    // Sets the buffers' byteLength entries; buffer 0 gets `uri0` (empty for the GLB BIN chunk).
    retime::Document finish(const std::string& uri0) {
        retime::Document doc;
        for (std::size_t b = 0; b < buffers.size(); ++b) {
            while (buffers[b].size() % 4) buffers[b].push_back(0);
            if (b >= json["buffers"].size()) json["buffers"].push_back(Json::object());
            Json& jb = json["buffers"][b];
            Json ordered = Json::object();
            if (b == 0 && !uri0.empty()) ordered["uri"] = uri0;
            for (auto& [k, v] : jb.items()) ordered[k] = v;
            ordered["byteLength"] = buffers[b].size();
            jb = std::move(ordered);
        }
        doc.json = json;
        for (auto& b : buffers) doc.buffers.emplace_back(b);
        return doc;
    }
};

}  // namespace samples
