// What real files carry beyond the samples: EXT_meshopt_compression in every mode and filter,
// KHR_animation_pointer on every animatable property, integers written as floats, buffers without data
// nothing reads, VRM files, and key times with an exporter's float jitter or our own exact clip ends.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <meshoptimizer.h>

#include "core/pointer_targets.hpp"
#include "../../samples/builder.hpp"
#include "retime/impl/decode.hpp"
#include "retime/impl/evaluate.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/inspect.hpp"
#include "retime/impl/rotation.hpp"
#include "support.hpp"

using namespace support;
using retime::Json;

namespace {

std::size_t lines(const std::string& s) { return std::size_t(std::count(s.begin(), s.end(), '\n')); }

void writeText(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

// A GLB of this JSON and BIN chunk, written as given (buffers without uri past the first allowed).
void writeGlbFile(const fs::path& p, Json j, std::vector<std::uint8_t> bin) {
    while (bin.size() % 4) bin.push_back(0);
    if (!j.contains("buffers")) j["buffers"] = Json::array();
    if (j["buffers"].empty()) j["buffers"].push_back(Json::object());
    j["buffers"][0]["byteLength"] = bin.size();
    std::string text = j.dump();
    while (text.size() % 4) text += ' ';
    std::vector<std::uint8_t> out;
    auto u32 = [&](std::uint32_t v) {
        for (int i = 0; i < 4; ++i) out.push_back(std::uint8_t(v >> (8 * i)));
    };
    u32(0x46546C67), u32(2), u32(std::uint32_t(12 + 8 + text.size() + 8 + bin.size()));
    u32(std::uint32_t(text.size())), u32(0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    u32(std::uint32_t(bin.size())), u32(0x004E4942);
    out.insert(out.end(), bin.begin(), bin.end());
    std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(out.data()), std::streamsize(out.size()));
}

// One node swinging about X at 30 fps for `seconds`: the smallest animated document.
samples::Builder swinging(double seconds, int fps = 30) {
    samples::Builder b;
    b.push("nodes", {{"name", "joint"}});
    b.json["scenes"] = {{{"nodes", {0}}}};
    b.json["scene"] = 0;
    std::vector<float> times, quats;
    const int keys = int(std::floor(seconds * fps)) + 1;
    for (int k = 0; k < keys; ++k) times.push_back(float(double(k) / fps));
    if (double(times.back()) < seconds) times.push_back(float(seconds));
    for (float t : times) quats.insert(quats.end(), {std::sin(0.4f * t), 0.0f, 0.0f, std::cos(0.4f * t)});
    const int in = b.floats(times, "SCALAR", true), out = b.floats(quats, "VEC4");
    b.push("animations", {{"name", "swing"},
                          {"samplers", {{{"input", in}, {"output", out}}}},
                          {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "rotation"}}}}}}});
    return b;
}

// --- EXT_meshopt_compression --------------------------------------------------------------------------

struct Encoded {
    std::vector<std::uint8_t> plain, compressed;
};

Encoded vertexStream(const std::vector<std::uint8_t>& plain, std::size_t stride) {
    Encoded e{plain, {}};
    e.compressed.resize(meshopt_encodeVertexBufferBound(plain.size() / stride, stride));
    e.compressed.resize(meshopt_encodeVertexBuffer(e.compressed.data(), e.compressed.size(), plain.data(),
                                                   plain.size() / stride, stride));
    return e;
}

template <class T>
std::vector<std::uint8_t> bytesOf(const std::vector<T>& v) {
    std::vector<std::uint8_t> b(v.size() * sizeof(T));
    std::memcpy(b.data(), v.data(), b.size());
    return b;
}

TEST(Meshopt, EveryModeAndFilterDecodesAndIsWrittenBackAsStored) {
    const fs::path dir = freshDir("meshopt-modes");
    // A 64-vertex strip mesh whose attributes use every filter, plus a TRIANGLES index buffer and an
    // INDICES view; and a one-channel animation, itself compressed, which the run rewrites plain.
    const std::size_t n = 64;
    std::vector<float> positions, uvs;
    std::vector<float> normals, tangents;  // unit vectors and quaternions to filter
    for (std::size_t i = 0; i < n; ++i) {
        const float a = float(i) * 0.2f;
        positions.insert(positions.end(), {std::cos(a), float(i) * 0.05f, std::sin(a)});
        normals.insert(normals.end(), {std::cos(a), 0.0f, std::sin(a), 0.0f});
        const float h = a * 0.5f;
        tangents.insert(tangents.end(), {0.0f, std::sin(h), 0.0f, std::cos(h)});
        uvs.insert(uvs.end(), {float(i) / n, 0.5f});
    }
    std::vector<std::uint8_t> oct(n * 4), quat(n * 8), exp(n * 12);
    meshopt_encodeFilterOct(oct.data(), n, 4, 8, normals.data());
    meshopt_encodeFilterQuat(quat.data(), n, 8, 12, tangents.data());
    meshopt_encodeFilterExp(exp.data(), n, 12, 15, positions.data());
    std::vector<std::uint16_t> triangles, sequence;
    for (std::uint16_t i = 0; i + 2 < n; ++i)
        triangles.insert(triangles.end(), {i, std::uint16_t(i + 1), std::uint16_t(i + 2)});
    for (std::uint16_t i = 0; i < 30; ++i) sequence.push_back(std::uint16_t(i * 2));
    std::vector<std::uint8_t> triCompressed(meshopt_encodeIndexBufferBound(triangles.size(), n));
    triCompressed.resize(
        meshopt_encodeIndexBuffer(triCompressed.data(), triCompressed.size(), triangles.data(), triangles.size()));
    std::vector<std::uint8_t> seqCompressed(meshopt_encodeIndexSequenceBound(sequence.size(), n));
    seqCompressed.resize(
        meshopt_encodeIndexSequence(seqCompressed.data(), seqCompressed.size(), sequence.data(), sequence.size()));

    std::vector<float> times = {0.0f, 0.5f, 1.0f}, angles = {0, 0, 0, 1, 0.5f, 0, 0, 0.8660254f, 1, 0, 0, 0};
    struct Stream {
        std::vector<std::uint8_t> compressed;
        std::size_t stride, count, length;
        const char* mode;
        const char* filter;
    };
    const Encoded timesEnc = vertexStream(bytesOf(times), 4), anglesEnc = vertexStream(bytesOf(angles), 16);
    const std::vector<Stream> streams = {
        {vertexStream(bytesOf(positions), 12).compressed, 12, n, n * 12, "ATTRIBUTES", nullptr},
        {vertexStream(oct, 4).compressed, 4, n, n * 4, "ATTRIBUTES", "OCTAHEDRAL"},
        {vertexStream(quat, 8).compressed, 8, n, n * 8, "ATTRIBUTES", "QUATERNION"},
        {vertexStream(exp, 12).compressed, 12, n, n * 12, "ATTRIBUTES", "EXPONENTIAL"},
        {vertexStream(bytesOf(uvs), 8).compressed, 8, n, n * 8, "ATTRIBUTES", "NONE"},
        {triCompressed, 2, triangles.size(), triangles.size() * 2, "TRIANGLES", nullptr},
        {seqCompressed, 2, sequence.size(), sequence.size() * 2, "INDICES", nullptr},
        {timesEnc.compressed, 4, times.size(), times.size() * 4, "ATTRIBUTES", nullptr},
        {anglesEnc.compressed, 16, 3, 48, "ATTRIBUTES", nullptr},
    };
    Json j = {
        {"asset", {{"version", "2.0"}}},
        {"extensionsUsed", {"EXT_meshopt_compression", "KHR_mesh_quantization"}},
        {"extensionsRequired", {"EXT_meshopt_compression", "KHR_mesh_quantization"}},
        {"buffers",
         {Json::object(), {{"byteLength", 0}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}}},
        {"bufferViews", Json::array()}};
    std::vector<std::uint8_t> bin;
    std::size_t fallback = 0;
    for (const Stream& s : streams) {
        Json ext = {
            {"buffer", 0},    {"byteOffset", bin.size()}, {"byteLength", s.compressed.size()}, {"byteStride", s.stride},
            {"mode", s.mode}, {"count", s.count}};
        if (s.filter) ext["filter"] = s.filter;
        bin.insert(bin.end(), s.compressed.begin(), s.compressed.end());
        while (bin.size() % 4) bin.push_back(0);
        Json view = {{"buffer", 1},
                     {"byteOffset", fallback},
                     {"byteLength", s.length},
                     {"extensions", {{"EXT_meshopt_compression", ext}}}};
        if (std::string(s.mode) == "ATTRIBUTES" && j["bufferViews"].size() < 5) view["byteStride"] = s.stride;
        j["bufferViews"].push_back(view);
        fallback += (s.length + 3) / 4 * 4;
    }
    j["buffers"][1]["byteLength"] = fallback;
    j["accessors"] = {
        {{"bufferView", 0},
         {"componentType", 5126},
         {"count", n},
         {"type", "VEC3"},
         {"min", {-1, 0, -1}},
         {"max", {1, 3.15, 1}}},
        {{"bufferView", 1}, {"componentType", 5120}, {"normalized", true}, {"count", n}, {"type", "VEC3"}},
        {{"bufferView", 2}, {"componentType", 5122}, {"normalized", true}, {"count", n}, {"type", "VEC4"}},
        {{"bufferView", 3},
         {"componentType", 5126},
         {"count", n},
         {"type", "VEC3"},
         {"min", {-1, 0, -1}},
         {"max", {1, 3.15, 1}}},
        {{"bufferView", 4}, {"componentType", 5126}, {"count", n}, {"type", "VEC2"}},
        {{"bufferView", 5}, {"componentType", 5123}, {"count", triangles.size()}, {"type", "SCALAR"}},
        {{"bufferView", 6}, {"componentType", 5123}, {"count", sequence.size()}, {"type", "SCALAR"}},
        {{"bufferView", 7}, {"componentType", 5126}, {"count", 3}, {"type", "SCALAR"}, {"min", {0}}, {"max", {1}}},
        {{"bufferView", 8}, {"componentType", 5126}, {"count", 3}, {"type", "VEC4"}},
    };
    j["meshes"] = {{{"primitives",
                     {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 4}}}, {"indices", 5}},
                      {{"attributes", {{"POSITION", 3}}}, {"indices", 6}, {"mode", 0}}}}}};
    j["nodes"] = {{{"mesh", 0}}};
    j["scenes"] = {{{"nodes", {0}}}};
    j["animations"] = {{{"samplers", {{{"input", 7}, {"output", 8}}}},
                        {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "rotation"}}}}}}}};
    const fs::path input = dir / "meshopt.glb";
    writeGlbFile(input, j, bin);
    std::string report;
    ASSERT_TRUE(validate({input}, &report)) << report;

    const retime::Document doc = retime::readDocument(input);
    EXPECT_EQ(viewBytes(doc, 0), bytesOf(positions));  // no filter: the very bytes
    EXPECT_EQ(viewBytes(doc, 4), bytesOf(uvs));
    // The index codec keeps each triangle and its winding but may start it at another corner.
    const std::vector<float> tri = retime::readAccessor(doc, 5);
    ASSERT_EQ(tri.size(), triangles.size());
    for (std::size_t t = 0; t < tri.size(); t += 3) {
        bool same = false;
        for (std::size_t r = 0; r < 3; ++r)
            same = same || (tri[t] == triangles[t + r] && tri[t + 1] == triangles[t + (r + 1) % 3] &&
                            tri[t + 2] == triangles[t + (r + 2) % 3]);
        EXPECT_TRUE(same) << "triangle " << t / 3;
    }
    EXPECT_EQ(viewBytes(doc, 6), bytesOf(sequence));
    int components = 0;
    const std::vector<float> nrm = retime::readAccessor(doc, 1, &components), tan = retime::readAccessor(doc, 2),
                             pos = retime::readAccessor(doc, 3);
    for (std::size_t i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(nrm[3 * i + std::size_t(c)], normals[4 * i + std::size_t(c)], 0.02) << "octahedral " << i;
        double dot = 0;
        for (int c = 0; c < 4; ++c) dot += double(tan[4 * i + std::size_t(c)]) * tangents[4 * i + std::size_t(c)];
        EXPECT_GT(std::abs(dot), 0.9999) << "quaternion " << i;  // 12 bits
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(pos[3 * i + std::size_t(c)], positions[3 * i + std::size_t(c)], 1e-3) << "exponential " << i;
    }

    // Resampled: the mesh views keep their compressed bytes, the animation comes out plain.
    ToolRun r = runTool({"resample", input.string(), "-o", (dir / "out.glb").string(), "--fps", "10", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    ASSERT_TRUE(validate({dir / "out.glb"}, &report)) << report;
    const retime::Asset src = retime::readAsset(input), out = retime::readAsset(dir / "out.glb");
    EXPECT_EQ(fidelityViolations(src, out), std::vector<std::string>{});
    EXPECT_EQ(out.clips[0].tracks[0].keyCount(), 11u);
    const Json& oj = out.document.json;
    EXPECT_EQ(oj["buffers"].size(), 2u);
    EXPECT_TRUE(oj["buffers"][1]["extensions"]["EXT_meshopt_compression"]["fallback"].get<bool>());
    EXPECT_FALSE(oj["buffers"][1].contains("uri"));
    // A file whose only compressed views are animation data: rewritten plain, nothing uses the extension
    // any more, and it leaves extensionsUsed and extensionsRequired with the fallback buffer.
    Json a = j;
    a.erase("meshes");
    a["nodes"] = Json::array({Json::object()});
    a["bufferViews"] = {j["bufferViews"][7], j["bufferViews"][8]};
    a["accessors"] = {j["accessors"][7], j["accessors"][8]};
    a["accessors"][0]["bufferView"] = 0, a["accessors"][1]["bufferView"] = 1;
    a["animations"][0]["samplers"][0] = {{"input", 0}, {"output", 1}};
    a["extensionsUsed"] = a["extensionsRequired"] = {"EXT_meshopt_compression"};
    writeGlbFile(dir / "animation_only.glb", a, bin);
    r = runTool({"convert", (dir / "animation_only.glb").string(), "-o", (dir / "plain.glb").string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const retime::Document plain = retime::readDocument(dir / "plain.glb");
    EXPECT_FALSE(plain.json.contains("extensionsRequired")) << plain.json.dump();
    EXPECT_EQ(plain.json["buffers"].size(), 1u);
    ASSERT_TRUE(validate({dir / "plain.glb"}, &report)) << report;
}

// --- numbers and buffers ------------------------------------------------------------------------------

TEST(Formats, IntegersWrittenAsFloatsAreIntegers) {
    const fs::path dir = freshDir("integral-floats");
    fs::copy_file(samplesDir() / "arm.bin", dir / "arm.bin");
    fs::copy_file(samplesDir() / "arm_albedo.png", dir / "arm_albedo.png");
    std::string text = Json::parse(std::ifstream(samplesDir() / "arm.gltf")).dump(1);
    // Every integer the file has becomes N.0: byteLength, byteOffset, count, componentType, indices.
    std::string floats;
    for (std::size_t i = 0; i < text.size(); ++i) {
        floats += text[i];
        const bool digit = std::isdigit(static_cast<unsigned char>(text[i]));
        const bool ends = i + 1 == text.size() || !(std::isdigit(static_cast<unsigned char>(text[i + 1])) ||
                                                    text[i + 1] == '.' || text[i + 1] == 'e');
        std::size_t s = i;
        while (s > 0 && (std::isdigit(static_cast<unsigned char>(text[s - 1])) || text[s - 1] == '-')) --s;
        const bool whole = s == 0 || text[s - 1] == ' ' || text[s - 1] == '[' || text[s - 1] == ':';
        if (digit && ends && whole && text[s] != '-') floats += ".0";
    }
    ASSERT_NE(floats.find("\"byteLength\": 13212.0"), std::string::npos);
    writeText(dir / "floats.gltf", floats);
    std::string report;
    ASSERT_TRUE(validate({dir / "floats.gltf"}, &report)) << report;
    ToolRun r =
        runTool({"resample", (dir / "floats.gltf").string(), "-o", (dir / "out.glb").string(), "--fps", "30", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    ASSERT_TRUE(validate({dir / "out.glb"}, &report)) << report;
    r = runTool({"inspect", (dir / "floats.gltf").string()});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    // A fraction stays refused, naming where.
    std::string fractional = floats;
    fractional.replace(fractional.find("\"byteLength\": 13212.0"), 21, "\"byteLength\": 13212.5");
    writeText(dir / "fraction.gltf", fractional);
    r = runTool({"convert", (dir / "fraction.gltf").string(), "-o", (dir / "x.glb").string()});
    EXPECT_EQ(r.exitCode, 4);
    EXPECT_EQ(lines(r.err), 1u);
    EXPECT_NE(r.err.find("/buffers/0/byteLength: expected a non-negative integer, got a fractional number"),
              std::string::npos)
        << r.err;
}

TEST(Formats, ABufferWithoutDataIsAnErrorOnlyWhereSomethingReadsIt) {
    const fs::path dir = freshDir("dataless-buffer");
    samples::Builder b = swinging(1.0);
    b.json["buffers"] = {Json::object(), {{"byteLength", 64}}};
    b.push("bufferViews", {{"buffer", 1}, {"byteLength", 64}});  // in a GLB, a second buffer without uri has no bytes
    retime::Document d = b.finish("");
    writeGlbFile(dir / "in.glb", d.json, b.buffers[0]);
    ToolRun r = runTool({"resample", (dir / "in.glb").string(), "-o", (dir / "out.glb").string(), "--fps", "24", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const retime::Document out = retime::readDocument(dir / "out.glb");
    EXPECT_EQ(out.json["buffers"].size(), 2u);
    EXPECT_EQ(out.json["buffers"][1], Json({{"byteLength", 64}}));  // kept as it was
    const Json codes = validationCodes({dir / "in.glb", dir / "out.glb"});
    EXPECT_EQ(newValidationIssues(codes, dir / "in.glb", dir / "out.glb"), std::vector<std::string>{});
    // The animation's times moved into that buffer: now a stage must read it.
    Json j = d.json;
    j["bufferViews"][0]["buffer"] = 1;
    writeGlbFile(dir / "needed.glb", j, b.buffers[0]);
    r = runTool({"convert", (dir / "needed.glb").string(), "-o", (dir / "x.glb").string()});
    EXPECT_EQ(r.exitCode, 4);
    EXPECT_EQ(lines(r.err), 1u);
    EXPECT_NE(r.err.find("bufferView 0 lies in buffer 1, which has no data: buffers[1] has no uri"), std::string::npos)
        << r.err;
}

// --- VRM -----------------------------------------------------------------------------------------------

// A VRM animation (VRMC_vrm_animation 1.0): its required specVersion, a humanoid bone map naming nodes,
// and the clip; `extra` VRMC_ extensions ride along.
fs::path writeVrma(const fs::path& path) {
    samples::Builder b;
    for (const char* name : {"hips", "spine", "chest", "neck", "head"}) b.push("nodes", {{"name", name}});
    for (int i = 0; i < 4; ++i) b.json["nodes"][i]["children"] = {i + 1};
    b.json["nodes"][1]["translation"] = {0, 0.1, 0};
    b.json["scenes"] = {{{"nodes", {0}}}};
    b.json["scene"] = 0;
    std::vector<float> times, spine, hips;
    for (int k = 0; k <= 60; ++k) times.push_back(float(k / 60.0));
    for (float t : times) {
        spine.insert(spine.end(), {0.0f, std::sin(0.5f * t), 0.0f, std::cos(0.5f * t)});
        hips.insert(hips.end(), {0.0f, 0.9f + 0.02f * std::sin(6.0f * t), 0.0f});
    }
    const int in = b.floats(times, "SCALAR", true), rot = b.floats(spine, "VEC4"), pos = b.floats(hips, "VEC3");
    b.push("animations", {{"samplers", {{{"input", in}, {"output", rot}}, {{"input", in}, {"output", pos}}}},
                          {"channels",
                           {{{"sampler", 0}, {"target", {{"node", 1}, {"path", "rotation"}}}},
                            {{"sampler", 1}, {"target", {{"node", 0}, {"path", "translation"}}}}}}});
    b.json["extensionsUsed"] = {"VRMC_vrm_animation"};
    b.json["extensions"]["VRMC_vrm_animation"] = {{"specVersion", "1.0"},
                                                  {"humanoid",
                                                   {{"humanBones",
                                                     {{"hips", {{"node", 0}}},
                                                      {"spine", {{"node", 1}}},
                                                      {"chest", {{"node", 2}}},
                                                      {"neck", {{"node", 3}}},
                                                      {"head", {{"node", 4}}}}}}}};
    retime::writeDocument(b.finish(""), path, {true});
    return path;
}

TEST(Formats, VrmAnimationsAreReadRetimedAndWrittenAsVrma) {
    const fs::path dir = freshDir("vrma");
    fs::create_directories(dir / "in");
    const fs::path input = writeVrma(dir / "in" / "walk.vrma");
    std::string report;
    ASSERT_TRUE(validate({input}, &report)) << report;
    ToolRun r = runTool({"resample", input.string(), "-o", (dir / "walk30.vrma").string(), "--fps", "30", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto bytes = readBytes(dir / "walk30.vrma");
    ASSERT_GE(bytes.size(), 4u);
    EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 4), "glTF");  // GLB under its VRM name
    ASSERT_TRUE(validate({dir / "walk30.vrma"}, &report)) << report;
    const retime::Asset src = retime::readAsset(input), out = retime::readAsset(dir / "walk30.vrma");
    EXPECT_EQ(out.document.json["extensions"].dump(),
              src.document.json["extensions"].dump());  // bone map byte for byte
    EXPECT_EQ(fidelityViolations(src, out), std::vector<std::string>{});
    EXPECT_EQ(out.clips[0].tracks[0].keyCount(), 31u);
    // A VRM model beside it: a directory scan finds both, and their names stay.
    fs::copy_file(input, dir / "in" / "avatar.vrm");
    r = runTool({"convert", (dir / "in").string(), "-o", (dir / "scanned").string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir / "scanned" / "walk.vrma"));
    EXPECT_TRUE(fs::exists(dir / "scanned" / "avatar.vrm"));
    r = runTool({"convert", (dir / "in").string(), "-o", (dir / "asglb").string(), "--format", "glb", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir / "asglb" / "walk.vrma"));
    r = runTool({"convert", input.string(), "-o", (dir / "x.fbx").string()});
    EXPECT_EQ(r.exitCode, 2);
}

// --- rates -----------------------------------------------------------------------------------------------

TEST(Formats, RatesOfRealExportsAndOfOurOwnOutput) {
    // CesiumMan's 24 fps keys, as its exporter wrote them: k / 24 plus a few microseconds of float noise.
    std::vector<float> jitter;
    for (int k = 0; k < 49; ++k) jitter.push_back(float(k / 24.0 + (k % 3 - 1) * 3e-6));
    EXPECT_EQ(retime::estimateRate(jitter).rate->toString(), "24");
    // More than 1e-4 of a frame off the grid is irregular.
    std::vector<float> off = jitter;
    off[10] += float(2e-4 / 24);
    EXPECT_FALSE(retime::estimateRate(off).rate);
    EXPECT_EQ(retime::describeRate(retime::estimateRate(off)).rfind("irregular (median step 0.04167 s)", 0), 0u);

    const fs::path dir = freshDir("rates");
    retime::writeDocument(swinging(1.01, 60).finish(""), dir / "clip.glb", {true});
    for (const auto& [fps, want] :
         std::vector<std::pair<std::string, std::string>>{{"30", "30"}, {"29.97", "30000/1001"}, {"24", "24"}}) {
        const fs::path out = dir / ("at" + fps + ".glb");
        ToolRun r = runTool({"resample", (dir / "clip.glb").string(), "-o", out.string(), "--fps", fps, "-q"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        r = runTool({"inspect", out.string(), "--json", "--channels"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const Json facts = Json::parse(r.out);
        EXPECT_EQ(facts["animations"][0]["rate"]["fps"], want) << fps;
        EXPECT_EQ(facts["animations"][0]["channelList"][0]["rate"]["fps"], want) << fps;
        EXPECT_EQ(facts["animations"][0]["rate"]["endsOffGrid"], 1) << fps;  // 1.01 s is no frame of these rates
        r = runTool({"inspect", out.string()});
        EXPECT_NE(r.out.find(want + " fps, last key at the clip's end"), std::string::npos) << r.out;
    }
}

// --- KHR_animation_pointer -------------------------------------------------------------------------------

// Every property of the table animated through a pointer, as UnityGLTF writes them: its objects exist
// (materials with each extension and texture transform, both camera kinds, a spot light, a node with a
// two-target mesh), and each channel's output has the table's width (weights: one per morph target).
fs::path writeEveryPointer(const fs::path& path, std::vector<std::string>* pointers) {
    samples::Builder b;
    const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0}, d1 = {0, 0, 0.1f, 0, 0, 0.1f, 0, 0, 0.1f},
                             d2 = {0.1f, 0, 0, 0.1f, 0, 0, 0.1f, 0, 0};
    const int p = b.floats(pos, "VEC3", true), t1 = b.floats(d1, "VEC3", true), t2 = b.floats(d2, "VEC3", true);
    const int uv = b.floats({0, 0, 1, 0, 0, 1}, "VEC2");
    b.push("meshes", {{"primitives",
                       {{{"attributes", {{"POSITION", p}, {"TEXCOORD_0", uv}}},
                         {"material", 0},
                         {"targets", {{{"POSITION", t1}}, {{"POSITION", t2}}}}}}},
                      {"weights", {0, 0}}});
    Json textureInfo = {
        {"index", 0},
        {"extensions", {{"KHR_texture_transform", {{"offset", {0, 0}}, {"rotation", 0}, {"scale", {1, 1}}}}}}};
    Json material = {
        {"pbrMetallicRoughness", {{"baseColorTexture", textureInfo}, {"metallicRoughnessTexture", textureInfo}}},
        {"normalTexture", textureInfo},
        {"occlusionTexture", textureInfo},
        {"emissiveTexture", textureInfo},
        {"alphaMode", "MASK"},
        {"emissiveFactor", {0, 0, 0}}};
    Json& ext = material["extensions"];
    ext["KHR_materials_anisotropy"] = {{"anisotropyTexture", textureInfo}};
    ext["KHR_materials_clearcoat"] = {{"clearcoatTexture", textureInfo},
                                      {"clearcoatRoughnessTexture", textureInfo},
                                      {"clearcoatNormalTexture", textureInfo}};
    ext["KHR_materials_iridescence"] = {{"iridescenceTexture", textureInfo},
                                        {"iridescenceThicknessTexture", textureInfo}};
    ext["KHR_materials_sheen"] = {{"sheenColorTexture", textureInfo}, {"sheenRoughnessTexture", textureInfo}};
    ext["KHR_materials_specular"] = {{"specularTexture", textureInfo}, {"specularColorTexture", textureInfo}};
    ext["KHR_materials_transmission"] = {{"transmissionTexture", textureInfo}};
    ext["KHR_materials_volume"] = {{"thicknessTexture", textureInfo}, {"attenuationDistance", 1.0}};
    for (const char* e : {"KHR_materials_dispersion", "KHR_materials_emissive_strength", "KHR_materials_ior"})
        ext[e] = Json::object();
    b.push("materials", material);
    b.json["textures"] = {{{"source", 0}}};
    b.json["images"] = {
        {{"uri",
          "data:image/"
          "png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQGAhKmMIQAAAABJRU5ErkJggg="
          "="}}};
    b.push("cameras", {{"type", "perspective"},
                       {"perspective", {{"yfov", 0.8}, {"znear", 0.1}, {"zfar", 100}, {"aspectRatio", 1.5}}}});
    b.push("cameras",
           {{"type", "orthographic"}, {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.1}, {"zfar", 100}}}});
    b.json["extensions"]["KHR_lights_punctual"] = {
        {"lights", {{{"type", "spot"}, {"range", 10}, {"spot", Json::object()}}}}};
    b.json["extensions"]["EXT_lights_image_based"] = {
        {"lights", {{{"rotation", {0, 0, 0, 1}}, {"intensity", 1}, {"specularImageSize", 1}}}}};
    b.push("nodes", {{"name", "model"},
                     {"mesh", 0},
                     {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}, {"EXT_lights_ies", Json::object()}}}});
    b.push("nodes", {{"name", "camera"}, {"camera", 0}});
    b.json["scenes"] = {{{"nodes", {0, 1}}}};
    b.json["scene"] = 0;

    std::vector<float> times;
    for (int k = 0; k <= 20; ++k) times.push_back(float(k / 20.0));
    const int in = b.floats(times, "SCALAR", true);
    Json samplers = Json::array(), channels = Json::array();
    std::set<std::string> seen;
    for (const retime::PointerTarget& t : retime::pointerTargets()) {
        std::string pointer(t.pattern);
        // camera 1 is the orthographic one; every other {} is the first object
        const std::string first = pointer.find("orthographic") != std::string::npos ? "1" : "0";
        for (std::size_t at, i = 0; (at = pointer.find("{}")) != std::string::npos; ++i)
            pointer.replace(at, 2, i ? "0" : first);
        if (pointer.rfind("/nodes/0/weights/", 0) == 0 || pointer.rfind("/meshes/", 0) == 0 ||
            pointer.find("/extras") != std::string::npos)
            continue;
        // one channel per property: the node's weights array and its translation by pointer, not the mesh's too
        if (!seen.insert(pointer).second) continue;
        const int width = t.components ? t.components : 2;
        std::vector<float> values;
        for (std::size_t k = 0; k < times.size(); ++k) {
            const float s = 0.5f + 0.4f * std::sin(float(k) * 0.3f);
            if (t.kind == retime::ValueKind::Quaternion)
                values.insert(values.end(), {0.0f, std::sin(s / 2), 0.0f, std::cos(s / 2)});
            else
                for (int c = 0; c < width; ++c) values.push_back(s + 0.01f * float(c));
        }
        const int out = b.floats(values, t.components == 0 ? "SCALAR"
                                         : width == 1      ? "SCALAR"
                                         : width == 2      ? "VEC2"
                                         : width == 3      ? "VEC3"
                                                           : "VEC4");
        samplers.push_back({{"input", in}, {"output", out}});
        channels.push_back(
            {{"sampler", samplers.size() - 1},
             {"target", {{"path", "pointer"}, {"extensions", {{"KHR_animation_pointer", {{"pointer", pointer}}}}}}}});
        pointers->push_back(pointer);
    }
    b.push("animations", {{"name", "everything"}, {"samplers", samplers}, {"channels", channels}});
    Json used = {"KHR_animation_pointer", "KHR_texture_transform", "KHR_lights_punctual", "EXT_lights_image_based",
                 "EXT_lights_ies"};
    for (auto& [k, v] : ext.items()) used.push_back(k);
    b.json["extensionsUsed"] = used;
    retime::writeDocument(b.finish(""), path, {true});
    return path;
}

TEST(Pointer, TheTableMatchesPointersAndTellsKindsAndUnits) {
    auto unit = [](const char* p) { return std::string(retime::pointerDeviationUnit(p)); };
    EXPECT_EQ(unit("/materials/3/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform/rotation"),
              "radians");
    EXPECT_EQ(unit("/nodes/12/rotation"), "degrees");
    EXPECT_EQ(unit("/extensions/EXT_lights_image_based/lights/0/rotation"), "degrees");
    EXPECT_EQ(unit("/cameras/0/perspective/yfov"), "radians");
    EXPECT_EQ(unit("/nodes/0/translation"), "units");
    EXPECT_EQ(unit("/materials/0/emissiveFactor"), "linear RGB");
    const auto m = retime::matchPointer("/nodes/43/weights/1");
    ASSERT_TRUE(m);
    EXPECT_EQ(m->indices, (std::vector<std::size_t>{43, 1}));
    EXPECT_EQ(m->target->kind, retime::ValueKind::Weights);
    EXPECT_TRUE(retime::isWeightsArray("/nodes/43/weights"));
    EXPECT_FALSE(retime::isWeightsArray("/nodes/43/weights/1"));
    for (const char* bad :
         {"/nodes/01/rotation", "/nodes/-1/rotation", "/nodes/0/rotation/0", "/nodes/0/matrix", "/extras/speed",
          "/nodes/0/extras/x", "/materials/0/pbrMetallicRoughness/baseColorFactor/", "/nodes/1234567890/rotation"})
        EXPECT_FALSE(retime::matchPointer(bad)) << bad;
    // One entry per pattern; quaternions are the only four-wide rotations; angles are scalars.
    std::set<std::string_view> patterns;
    for (const retime::PointerTarget& t : retime::pointerTargets()) {
        EXPECT_TRUE(patterns.insert(t.pattern).second) << t.pattern;
        if (t.kind == retime::ValueKind::Angle) EXPECT_EQ(t.components, 1) << t.pattern;
        if (t.kind == retime::ValueKind::Quaternion) EXPECT_EQ(t.components, 4) << t.pattern;
    }
    EXPECT_EQ(patterns.size(), 51u + 17u * 3u);
}

TEST(Pointer, EveryAnimatableTargetIsRetimedWithItsKindAndUnit) {
    const fs::path dir = freshDir("pointer-all");
    std::vector<std::string> pointers;
    const fs::path input = writeEveryPointer(dir / "everything.glb", &pointers);
    const Json inCodes = validationCodes({input});
    ASSERT_TRUE(inCodes[input.string()]["errors"].empty()) << inCodes.dump();
    ToolRun r = runTool({"resample", input.string(), "-o", (dir / "out.glb").string(), "--fps", "30", "--report",
                         (dir / "r.json").string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json codes = validationCodes({input, dir / "out.glb"});
    EXPECT_EQ(newValidationIssues(codes, input, dir / "out.glb"), std::vector<std::string>{});
    const retime::Asset src = retime::readAsset(input), out = retime::readAsset(dir / "out.glb");
    EXPECT_EQ(fidelityViolations(src, out), std::vector<std::string>{});
    const Json report = Json::parse(std::ifstream(dir / "r.json"));
    const Json& channels = report["files"][0]["animations"][0]["channels"];
    ASSERT_EQ(channels.size(), pointers.size());
    for (std::size_t c = 0; c < pointers.size(); ++c) {
        const retime::Track &a = src.clips[0].tracks[c], &b = out.clips[0].tracks[c];
        const auto m = retime::matchPointer(pointers[c]);
        ASSERT_TRUE(m) << pointers[c];
        EXPECT_EQ(a.rotation, m->target->kind == retime::ValueKind::Quaternion) << pointers[c];  // slerped only then
        EXPECT_EQ(a.components, m->target->components ? m->target->components : 2) << pointers[c];
        EXPECT_EQ(channels[c]["maxDeviation"]["unit"], retime::deviationUnit(*m->target)) << pointers[c];
        std::vector<float> v(std::size_t(a.components));
        for (std::size_t k = 0; k < b.keyCount(); ++k) {
            retime::evaluate(a, b.times[k], v.data());
            for (int i = 0; i < a.components; ++i)
                ASSERT_NEAR(b.value(k)[i], v[std::size_t(i)], 1e-6) << pointers[c] << " key " << k;
        }
    }
    // inspect knows every one of them: no warning about unknown targets.
    r = runTool({"inspect", input.string(), "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(Json::parse(r.out)["warnings"].dump().find("not animatable"), std::string::npos) << r.out;
}

TEST(Pointer, UnknownTargetsPassThroughAsStoredWithAWarning) {
    const fs::path dir = freshDir("pointer-unknown");
    samples::Builder b = swinging(1.0);
    const std::vector<float> values = {1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12, 13, 14, 15, 16,
                                       17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31};
    const int out = b.floats(values, "SCALAR");
    b.json["animations"][0]["samplers"].push_back({{"input", 0}, {"output", out}, {"interpolation", "STEP"}});
    b.json["animations"][0]["channels"].push_back(
        {{"sampler", 1},
         {"target",
          {{"path", "pointer"}, {"extensions", {{"KHR_animation_pointer", {{"pointer", "/nodes/0/extras/score"}}}}}}}});
    b.json["nodes"][0]["extras"] = {{"score", 0}};
    b.json["extensionsUsed"] = {"KHR_animation_pointer"};
    retime::writeDocument(b.finish(""), dir / "in.glb", {true});
    ToolRun r = runTool({"inspect", (dir / "in.glb").string(), "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(Json::parse(r.out)["warnings"].dump().find("/nodes/0/extras/score"), std::string::npos) << r.out;
    r = runTool({"convert", (dir / "in.glb").string(), "-o", (dir / "out.glb").string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const retime::Document src = retime::readDocument(dir / "in.glb"), res = retime::readDocument(dir / "out.glb");
    const Json &s = src.json["animations"][0]["samplers"][1], &o = res.json["animations"][0]["samplers"][1];
    EXPECT_EQ(s, o);  // the sampler as it was, and its accessors' bytes
    for (const char* k : {"input", "output"})
        EXPECT_EQ(viewBytes(src, src.json["accessors"][s[k].get<std::size_t>()]["bufferView"]),
                  viewBytes(res, res.json["accessors"][o[k].get<std::size_t>()]["bufferView"]));
    // A pointer into something the file does not have is bad input, one line.
    b.json["animations"][0]["channels"][1]["target"]["extensions"]["KHR_animation_pointer"]["pointer"] =
        "/materials/4/alphaCutoff";
    retime::writeDocument(b.finish(""), dir / "bad.glb", {true});
    r = runTool({"convert", (dir / "bad.glb").string(), "-o", (dir / "x.glb").string()});
    EXPECT_EQ(r.exitCode, 4);
    EXPECT_EQ(lines(r.err), 1u);
    EXPECT_NE(r.err.find("names materials 4, which the file does not have"), std::string::npos) << r.err;
}

TEST(Pointer, WeightsArrayHasOneValuePerMorphTargetAKey) {
    // UnityGLTF's /nodes/43/weights: a node whose mesh has 2 morph targets, 301 keys, 602 outputs.
    const fs::path dir = freshDir("pointer-weights");
    samples::Builder b = swinging(10.0);
    const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0}, d = {0, 0, 1, 0, 0, 1, 0, 0, 1};
    const int p = b.floats(pos, "VEC3", true), t = b.floats(d, "VEC3", true);
    b.push("meshes", {{"primitives",
                       {{{"attributes", {{"POSITION", p}}}, {"targets", {{{"POSITION", t}}, {{"POSITION", t}}}}}}}});
    b.json["nodes"][0]["mesh"] = 0;
    std::vector<float> w;
    for (int k = 0; k < 301; ++k) w.insert(w.end(), {float(k) / 300, 1 - float(k) / 300});
    const int weightsOut = b.floats(w, "SCALAR");
    b.json["animations"][0]["samplers"].push_back({{"input", 0}, {"output", weightsOut}});
    b.json["animations"][0]["channels"].push_back(
        {{"sampler", 1},
         {"target",
          {{"path", "pointer"}, {"extensions", {{"KHR_animation_pointer", {{"pointer", "/nodes/0/weights"}}}}}}}});
    b.json["extensionsUsed"] = {"KHR_animation_pointer"};
    retime::writeDocument(b.finish(""), dir / "in.glb", {true});
    for (const char* cmd : {"inspect", "convert", "resample"}) {
        std::vector<std::string> args = {cmd, (dir / "in.glb").string()};
        if (std::string(cmd) != "inspect")
            args.insert(args.end(), {"-o", (dir / (std::string(cmd) + ".glb")).string(), "-q"});
        if (std::string(cmd) == "resample") args.insert(args.end(), {"--fps", "24"});
        ToolRun r = runTool(args);
        ASSERT_EQ(r.exitCode, 0) << cmd << ": " << r.err;
    }
    const retime::Asset out = retime::readAsset(dir / "resample.glb");
    const retime::Track& weights = out.clips[0].tracks[1];
    EXPECT_EQ(weights.components, 2);
    EXPECT_EQ(weights.keyCount(), 241u);
    const Json& j = out.document.json;
    const Json& acc =
        j["accessors"][j["animations"][0]["samplers"][std::size_t(weights.sourceSampler)]["output"].get<std::size_t>()];
    EXPECT_EQ(acc["type"], "SCALAR");
    EXPECT_EQ(acc["count"], 482);
    std::string report;
    EXPECT_TRUE(validate({dir / "resample.glb"}, &report)) << report;
}

}  // namespace
