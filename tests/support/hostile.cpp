#include "hostile.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

#include "boundary/base64.hpp"
#include "retime/document.hpp"

namespace support {

namespace fs = std::filesystem;
using retime::Json;

namespace {

constexpr int kFloat = 5126, kUByte = 5121, kUInt = 5125;
constexpr std::uint64_t k2p62 = std::uint64_t(1) << 62, k2p63 = std::uint64_t(1) << 63, k2p32 = std::uint64_t(1) << 32;

// A small glTF built in memory: one node, one animation, one buffer.
struct Mini {
    Json j = {
        {"asset", {{"version", "2.0"}}}, {"scene", 0}, {"scenes", {{{"nodes", {0}}}}}, {"nodes", {{{"name", "n"}}}}};
    std::vector<std::uint8_t> bin;

    int view(const void* data, std::size_t n) {
        while (bin.size() % 4) bin.push_back(0);
        Json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", n}};
        const auto* p = static_cast<const std::uint8_t*>(data);
        bin.insert(bin.end(), p, p + n);
        return push("bufferViews", v);
    }
    int floats(const std::vector<float>& v, const char* type, bool minMax) {
        int bv = view(v.data(), v.size() * 4);
        int width = std::string(type) == "SCALAR" ? 1 : std::string(type) == "VEC3" ? 3 : 4;
        Json a = {
            {"bufferView", bv}, {"componentType", kFloat}, {"count", v.size() / std::size_t(width)}, {"type", type}};
        if (minMax) {
            Json mn = Json::array(), mx = Json::array();
            for (int c = 0; c < width; ++c) {
                float lo = v[std::size_t(c)], hi = lo;
                for (std::size_t i = std::size_t(c); i < v.size(); i += std::size_t(width))
                    lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
                mn.push_back(lo), mx.push_back(hi);
            }
            a["min"] = mn, a["max"] = mx;
        }
        return push("accessors", a);
    }
    int push(const char* key, Json v) {
        if (!j.contains(key)) j[key] = Json::array();
        j[key].push_back(std::move(v));
        return int(j[key].size() - 1);
    }
    // One channel over accessors `input` and `output`.
    void channel(int input, int output, const char* path, const char* interp = "LINEAR") {
        if (!j.contains("animations"))
            j["animations"] = {{{"name", "clip"}, {"channels", Json::array()}, {"samplers", Json::array()}}};
        Json& a = j["animations"][0];
        a["samplers"].push_back({{"input", input}, {"output", output}, {"interpolation", interp}});
        a["channels"].push_back({{"sampler", a["samplers"].size() - 1}, {"target", {{"node", 0}, {"path", path}}}});
    }
};

std::vector<float> quats(const std::vector<std::array<float, 4>>& q) {
    std::vector<float> v;
    for (const auto& e : q) v.insert(v.end(), e.begin(), e.end());
    return v;
}

// A rotation turning about Y, one key per time.
Mini rotationClip(const std::vector<float>& times) {
    Mini m;
    std::vector<std::array<float, 4>> q;
    for (float t : times) {
        double a = 0.5 * std::fmod(double(t), 6.0);
        q.push_back({0.0f, float(std::sin(a)), 0.0f, float(std::cos(a))});
    }
    int in = m.floats(times, "SCALAR", true);
    m.channel(in, m.floats(quats(q), "VEC4", false), "rotation");
    return m;
}

enum class Storage { External, DataUri, Glb };

void put32(std::string& s, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) s += char(v >> (8 * i));
}

fs::path save(Mini m, const fs::path& dir, const std::string& stem, Storage storage, const std::string& trailing = "") {
    fs::create_directories(dir);
    while (m.bin.size() % 4) m.bin.push_back(0);
    Json buffer = {{"byteLength", m.bin.size()}};
    if (storage == Storage::External) {
        buffer["uri"] = stem + ".bin";
        std::ofstream(dir / (stem + ".bin"), std::ios::binary)
            .write(reinterpret_cast<const char*>(m.bin.data()), std::streamsize(m.bin.size()));
    } else if (storage == Storage::DataUri) {
        buffer["uri"] = "data:application/octet-stream;base64," + retime::encodeBase64(m.bin);
    }
    if (!m.bin.empty() || m.j.contains("bufferViews")) {
        if (!m.j.contains("buffers")) m.j["buffers"] = Json::array();
        m.j["buffers"].insert(m.j["buffers"].begin(), buffer);
    }
    if (storage != Storage::Glb) {
        fs::path p = dir / (stem + ".gltf");
        std::ofstream(p, std::ios::binary) << m.j.dump(1);
        return p;
    }
    std::string json = m.j.dump();
    while (json.size() % 4) json += ' ';
    std::string glb;
    put32(glb, 0x46546C67), put32(glb, 2),
        put32(glb, std::uint32_t(12 + 8 + json.size() + (m.bin.empty() ? 0 : 8 + m.bin.size())));
    put32(glb, std::uint32_t(json.size())), put32(glb, 0x4E4F534A);
    glb += json;
    if (!m.bin.empty()) {
        put32(glb, std::uint32_t(m.bin.size())), put32(glb, 0x004E4942);
        glb.append(reinterpret_cast<const char*>(m.bin.data()), m.bin.size());
    }
    glb += trailing;
    fs::path p = dir / (stem + ".glb");
    std::ofstream(p, std::ios::binary) << glb;
    return p;
}

// The three-key rotation clip with an edit to its JSON, saved as given.
std::function<fs::path(const fs::path&)> edited(std::function<void(Json&)> edit, Storage storage = Storage::External,
                                                std::vector<float> times = {0.0f, 0.5f, 1.0f}) {
    return [=](const fs::path& dir) {
        Mini m = rotationClip(times);
        edit(m.j);
        return save(m, dir, "in", storage);
    };
}

// A rotation clip with one key's value replaced.
std::function<fs::path(const fs::path&)> withKey(std::size_t key, std::array<float, 4> value) {
    return [=](const fs::path& dir) {
        Mini m = rotationClip({0.0f, 0.5f, 1.0f, 1.5f});
        std::memcpy(m.bin.data() + m.j["bufferViews"][1]["byteOffset"].get<std::size_t>() + key * 16, value.data(), 16);
        return save(m, dir, "in", Storage::External);
    };
}

// The rotation clip's node with a Draco-compressed triangle whose POSITION has `components` values per
// point (the accessor says VEC3) and whose indices accessor has `indexType`.
std::function<fs::path(const fs::path&)> dracoTriangle(int components, int indexType) {
    return [=](const fs::path& dir) {
        Mini m = rotationClip({0.0f, 0.5f, 1.0f});
        draco::Mesh mesh;
        mesh.set_num_points(3);
        draco::GeometryAttribute ga;
        ga.Init(draco::GeometryAttribute::POSITION, nullptr, std::int8_t(components), draco::DT_FLOAT32, false,
                draco::DataTypeLength(draco::DT_FLOAT32) * components, 0);
        const int id = mesh.AddAttribute(ga, true, 3);
        for (std::uint32_t p = 0; p < 3; ++p) {
            std::vector<float> v(std::size_t(components), 0.0f);
            v[0] = float(p & 1), v[1] = float(p >> 1);
            mesh.attribute(id)->SetAttributeValue(draco::AttributeValueIndex(p), v.data());
        }
        mesh.AddFace({draco::PointIndex(0), draco::PointIndex(1), draco::PointIndex(2)});
        draco::Encoder encoder;
        encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
        draco::EncoderBuffer encoded;
        if (!encoder.EncodeMeshToBuffer(mesh, &encoded).ok()) throw std::runtime_error("draco encoding failed");
        const int view = m.view(encoded.data(), encoded.size());
        const int pos =
            m.push("accessors",
                   {{"componentType", kFloat}, {"count", 3}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {1, 1, 0}}});
        const int idx = m.push("accessors", {{"componentType", indexType}, {"count", 3}, {"type", "SCALAR"}});
        m.push("meshes",
               {{"primitives",
                 {{{"attributes", {{"POSITION", pos}}},
                   {"indices", idx},
                   {"extensions",
                    {{"KHR_draco_mesh_compression", {{"bufferView", view}, {"attributes", {{"POSITION", id}}}}}}}}}}});
        m.j["nodes"][0]["mesh"] = 0;
        m.j["extensionsUsed"] = m.j["extensionsRequired"] = {"KHR_draco_mesh_compression"};
        return save(m, dir, "in", Storage::Glb);
    };
}

const std::vector<float> kSixtySeconds = {0.0f, 20.0f, 40.0f, 60.0f};

HostileCase timing(const std::string& name, std::vector<float> times, std::vector<std::string> options) {
    HostileCase c{name, edited([](Json&) {}, Storage::External, times), {"resample"}, 2, "--max-keys", true};
    c.command.insert(c.command.end(), options.begin(), options.end());
    return c;
}

}  // namespace

std::vector<HostileCase> hostileCases() {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    std::vector<HostileCase> cases = {
        // --- sizes from the file that overflow 64-bit arithmetic or exhaust memory
        {"count_2p62_external",
         edited([](Json& j) { j["accessors"][0]["count"] = k2p62; }),
         {"convert"},
         4,
         "accessor 0 reads past"},
        {"count_2p62_data_uri",
         edited([](Json& j) { j["accessors"][0]["count"] = k2p62; }, Storage::DataUri),
         {"resample", "--fps", "30"},
         4,
         "accessor 0 reads past"},
        {"stride_2p63",
         edited([](Json& j) { j["bufferViews"][1]["byteStride"] = k2p63; }),
         {"convert"},
         4,
         "accessor 1 reads past"},
        {"accessor_offset_2p64m4",
         edited([](Json& j) { j["accessors"][1]["byteOffset"] = std::uint64_t(-4); }),
         {"convert"},
         4,
         "accessor 1 reads past"},
        {"view_offset_2p64m8",
         edited([](Json& j) { j["bufferViews"][0]["byteOffset"] = std::uint64_t(-8); }),
         {"convert"},
         4,
         "bufferView 0"},
        {"stride_2p32_count_2p32p1",
         edited([](Json& j) {
             j["bufferViews"][1]["byteStride"] = k2p32;
             j["accessors"][1]["count"] = k2p32 + 1;
             j["accessors"][0]["count"] = k2p32 + 1;
         }),
         {"convert"},
         4,
         "reads past"},
        {"no_view_count_2p40",
         edited([](Json& j) {
             j["accessors"][1].erase("bufferView");
             j["accessors"][1]["count"] = std::uint64_t(1) << 40;
         }),
         {"convert"},
         4,
         "no bufferView and a count of"},
        {"weights_count_2p62",
         [](const fs::path& dir) {
             Mini m = rotationClip({0.0f, 1.0f});
             int w = m.floats({0.0f, 1.0f}, "SCALAR", false);
             m.j["accessors"][std::size_t(w)]["count"] = k2p62;
             m.channel(0, w, "weights");
             return save(m, dir, "in", Storage::External);
         },
         {"convert"},
         4,
         "reads past"},
        // --- absurd timing: refused from the estimate before any work
        timing("times_1e30", {0.0f, 1e30f, 2e30f, 3e30f}, {"--fps", "30"}),
        timing("fps_1e9", kSixtySeconds, {"--fps", "1000000000"}),
        timing("fps_int64_max", kSixtySeconds, {"--fps", "9223372036854775807"}),
        timing("fps_1e9_decimal", kSixtySeconds, {"--fps", "1000000000.999999999"}),
        timing("fps_1e6_exponent", kSixtySeconds, {"--fps", "1e6"}),
        timing("speed_1em12", kSixtySeconds, {"--speed", "1e-12", "--fps", "30"}),
        {"duration_1e300",
         edited([](Json&) {}, Storage::External, kSixtySeconds),
         {"resample", "--duration", "1e300", "--fps", "30"},
         2,
         "float32",
         true},
        timing("duration_1e9", kSixtySeconds, {"--duration", "1e9", "--fps", "30"}),
        {"duration_1e300_float_overflow",
         edited([](Json&) {}, Storage::External, kSixtySeconds),
         {"resample", "--duration", "1e300"},
         2,
         "float32",
         true},
        {"speed_1em40_float_overflow",
         edited([](Json&) {}, Storage::External, kSixtySeconds),
         {"resample", "--speed", "1e-40"},
         2,
         "float32",
         true},
        // --- invalid values never pass through
        {"nan_key",
         withKey(1, {nan, 0, 0, 1}),
         {"resample", "--fps", "30"},
         4,
         "key 1 at 0.5 s has a non-finite value"},
        {"inf_key", withKey(2, {0, inf, 0, 1}), {"convert"}, 4, "key 2 at 1 s has a non-finite value"},
        {"zero_quaternion", withKey(3, {0, 0, 0, 0}), {"convert"}, 4, "key 3 at 1.5 s has a zero-length rotation"},
        {"nan_key_repaired", withKey(1, {nan, 0, 0, 1}), {"resample", "--fps", "30", "--repair"}, 0, ""},
        {"zero_quaternion_repaired", withKey(0, {0, 0, 0, 0}), {"convert", "--repair"}, 0, ""},
        {"non_unit_rotation_normalized", withKey(1, {0, 0.5f, 0, 0.5f}), {"convert"}, 0, ""},
        {"negative_time",
         edited([](Json&) {}, Storage::External, {-0.5f, 0.0f, 1.0f}),
         {"convert"},
         4,
         "starts at -0.5 s; glTF key times are finite and never negative. --repair moves a clip that starts before 0 "
         "to start at 0"},
        {"negative_time_repaired",
         edited([](Json&) {}, Storage::External, {-0.5f, 0.0f, 1.0f}),
         {"resample", "--fps", "30", "--repair"},
         0,
         ""},
        {"infinite_times",
         edited([](Json& j) { j["accessors"][0].erase("max"); }, Storage::External, {0.0f, inf, inf}),
         {"convert"},
         4,
         "1 of its 1 channels have key times that are not finite (2 keys)"},
        {"decreasing_time",
         edited([](Json&) {}, Storage::External, {0.0f, 1.0f, 0.5f}),
         {"convert"},
         4,
         "key times decrease at key 2"},
        {"duplicate_time_repaired",
         edited([](Json&) {}, Storage::External, {0.0f, 1.0f, 1.0f, 2.0f}),
         {"convert"},
         0,
         ""},
        {"target_node_99",
         edited([](Json& j) { j["animations"][0]["channels"][0]["target"]["node"] = 99; }),
         {"convert"},
         4,
         "/animations/0/channels/0/target/node: refers to nodes[99]"},
        {"target_node_negative",
         edited([](Json& j) { j["animations"][0]["channels"][0]["target"]["node"] = -5; }),
         {"convert"},
         4,
         "/animations/0/channels/0/target/node: expected an index"},
        {"rotation_unsigned_int",
         edited([](Json& j) { j["accessors"][1]["componentType"] = kUInt; }),
         {"convert"},
         4,
         "rotation output stored as UNSIGNED_INT"},
        {"input_unsigned_byte",
         edited([](Json& j) { j["accessors"][0]["componentType"] = kUByte; }),
         {"convert"},
         4,
         "sampler input must be FLOAT SCALAR"},
        {"rotation_not_normalized_byte",
         edited([](Json& j) { j["accessors"][1]["componentType"] = 5120; }),
         {"convert"},
         4,
         "rotation output stored as BYTE"},
        // --- wrong JSON types are bad input with their JSON path
        {"target_node_string",
         edited([](Json& j) { j["animations"][0]["channels"][0]["target"]["node"] = "0"; }),
         {"convert"},
         4,
         "/animations/0/channels/0/target/node: expected an index (a non-negative integer), got a string"},
        {"animations_of_numbers",
         edited([](Json& j) { j["animations"] = {42}; }),
         {"convert"},
         4,
         "/animations/0: expected an object, got an integer"},
        {"channels_object",
         edited([](Json& j) { j["animations"][0]["channels"] = Json::object(); }),
         {"convert"},
         4,
         "/animations/0/channels: expected an array, got an object"},
        {"normalized_string",
         edited([](Json& j) { j["accessors"][1]["normalized"] = "yes"; }),
         {"convert"},
         4,
         "/accessors/1/normalized: expected a boolean, got a string"},
        {"interpolation_number",
         edited([](Json& j) { j["animations"][0]["samplers"][0]["interpolation"] = 1; }),
         {"convert"},
         4,
         "/animations/0/samplers/0/interpolation: expected a string"},
        {"name_number",
         edited([](Json& j) { j["nodes"][0]["name"] = 7; }),
         {"convert"},
         4,
         "/nodes/0/name: expected a string"},
        {"byte_length_float",
         edited([](Json& j) { j["bufferViews"][0]["byteLength"] = 12.5; }),
         {"convert"},
         4,
         "/bufferViews/0/byteLength: expected a non-negative integer, got a fractional number"},
        // --- files the validator accepts must work, and come out valid
        {"primitive_without_attributes",
         edited([](Json& j) {
             j["meshes"] = {{{"primitives", {{{"mode", 4}}}}}};
             j["nodes"][0]["mesh"] = 0;
         }),
         {"resample", "--fps", "30"},
         4,
         "/meshes/0/primitives/0: has no attributes"},
        {"draco_triangle_valid", dracoTriangle(3, 5123), {"resample", "--fps", "30"}, 0, "", true},
        {"draco_position_five_components",
         dracoTriangle(5, 5123),
         {"resample", "--fps", "30"},
         4,
         "attribute POSITION has 5 components in the compressed mesh, its accessor is VEC3"},
        {"draco_indices_float",
         dracoTriangle(3, kFloat),
         {"resample", "--fps", "30"},
         4,
         "the indices accessor has componentType 5126"},
        {"glb_placeholder_buffer",
         [](const fs::path& dir) {
             Mini m = rotationClip({0.0f, 1.0f});
             m.j["buffers"] = {{{"byteLength", 16}}};  // buffer 1: no uri, no data (after the BIN chunk's buffer 0)
             return save(m, dir, "in", Storage::Glb);
         },
         {"resample", "--fps", "24"},
         0,
         "",
         true},
        {"gltf_unused_buffer_without_uri",
         [](const fs::path& dir) {
             Mini m = rotationClip({0.0f, 1.0f});
             m.j["buffers"] = {{{"byteLength", 8}}};
             return save(m, dir, "in", Storage::External);
         },
         {"convert"},
         0,
         "",
         true},
        {"mesh_accessor_without_bufferview",
         [](const fs::path& dir) {
             Mini m = rotationClip({0.0f, 1.0f});
             int pos = m.push(
                 "accessors",
                 {{"componentType", kFloat}, {"count", 3}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {0, 0, 0}}});
             m.push("meshes", {{"primitives", {{{"attributes", {{"POSITION", pos}}}}}}});
             m.j["nodes"][0]["mesh"] = 0;
             return save(m, dir, "in", Storage::External);
         },
         {"resample", "--fps", "30"},
         0,
         "",
         true},
        {"unused_accessor_unknown_type",
         [](const fs::path& dir) {
             Mini m = rotationClip({0.0f, 1.0f});
             m.push("accessors", {{"componentType", kFloat}, {"count", 24}, {"type", "NotaVEC3"}});
             return save(m, dir, "in", Storage::External);
         },
         {"convert"},
         0,
         "",
         true},
        {"glb_trailing_bytes",
         [](const fs::path& dir) {
             return save(rotationClip({0.0f, 1.0f}), dir, "in", Storage::Glb, std::string(16, '\0'));
         },
         {"resample", "--fps", "30"},
         0,
         "",
         true},
        {"pointer_path_without_extension",
         [](const fs::path& dir) {
             // An animation-pointer channel whose extension is neither declared nor present: a path this tool
             // cannot place, kept as plain values and retimed with the rest.
             Mini m = rotationClip({0.0f, 1.0f});
             m.j["animations"][0]["channels"][0]["target"] = {{"path", "pointer"}};
             return save(m, dir, "in", Storage::External);
         },
         {"resample", "--fps", "30"},
         0,
         "",
         true},
        {"input_without_bufferview",
         [](const fs::path& dir) {
             // All-zero times: the player holds the last key from t = 0; written as that one key.
             Mini m = rotationClip({0.0f, 1.0f, 2.0f});
             m.j["accessors"][0].erase("bufferView");
             m.j["accessors"][0]["min"] = {0.0};
             m.j["accessors"][0]["max"] = {0.0};
             return save(m, dir, "in", Storage::External);
         },
         {"convert"},
         0,
         "",
         true},
        {"sparse_input_without_bufferview",
         [](const fs::path& dir) {
             Mini m = rotationClip({0.0f, 1.0f, 2.0f});
             std::vector<std::uint8_t> idx = {1, 2, 0, 0};
             std::vector<float> val = {1.0f, 2.0f};
             int iv = m.view(idx.data(), 2), vv = m.view(val.data(), 8);
             m.j["accessors"][0].erase("bufferView");
             m.j["accessors"][0]["sparse"] = {{"count", 2},
                                              {"indices", {{"bufferView", iv}, {"componentType", kUByte}}},
                                              {"values", {{"bufferView", vv}}}};
             return save(m, dir, "in", Storage::External);
         },
         {"resample", "--fps", "10"},
         0,
         "",
         true},
        {"remote_buffer_unused",
         [](const fs::path& dir) {
             Mini m = rotationClip({0.0f, 1.0f});
             m.j["buffers"] = {{{"uri", "http://example.com/a.bin"}, {"byteLength", 8}}};
             return save(m, dir, "in", Storage::External);
         },
         {"convert"},
         0,
         "",
         false},
        {"remote_buffer_used",
         [](const fs::path& dir) {
             Mini m = rotationClip({0.0f, 1.0f});
             m.j["buffers"] = {{{"uri", "https://example.com/a.bin"}, {"byteLength", 64}}};
             m.j["bufferViews"][1]["buffer"] = 1;
             m.j["bufferViews"][1]["byteOffset"] = 0;
             return save(m, dir, "in", Storage::External);
         },
         {"convert"},
         4,
         "is remote ('https://example.com/a.bin'); gltf-retime reads local files only"},
    };
    return cases;
}

}  // namespace support
