// Load/save: round trips of every sample in all four format combinations, with the fidelity rule and
// the animation values asserted, and every written file validated.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "retime/impl/decode.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "measure/pose_player.hpp"
#include "support.hpp"

using namespace support;

namespace {

std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += "\n  " + x;
    return s;
}

class RoundTrip : public ::testing::TestWithParam<Sample> {};

TEST_P(RoundTrip, AllFormatCombinationsKeepEverything) {
    const Sample& sample = GetParam();
    const std::string stem = sample.path.stem().string();
    fs::path dir = freshDir("roundtrip-" + stem);
    retime::Asset source = retime::readAsset(sample.path);

    // The sample in both formats as inputs: itself, and its conversion to the other format.
    const bool isGlb = sample.path.extension() == ".glb";
    fs::path other = dir / "in" / (stem + (isGlb ? ".gltf" : ".glb"));
    ToolRun r = runTool({"convert", sample.path.string(), "-o", other.string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::vector<fs::path> written{other};
    for (const fs::path& input : {sample.path, other}) {
        for (const char* ext : {".gltf", ".glb"}) {
            fs::path out = dir / (input.extension().string().substr(1) + "-to-" + std::string(ext + 1)) / (stem + ext);
            ToolRun c = runTool({"convert", input.string(), "-o", out.string(), "--quiet"});
            ASSERT_EQ(c.exitCode, 0) << c.err;
            EXPECT_EQ(c.err, "");
            retime::Asset result = retime::readAsset(out);
            EXPECT_EQ(fidelityViolations(source, result), std::vector<std::string>{}) << input << " -> " << out;
            EXPECT_EQ(animationDifferences(source, result), std::vector<std::string>{}) << input << " -> " << out;
            // Storage is normalized: tight FLOAT, no stride, inputs with min/max.
            for (const auto& anim : result.document.json["animations"])
                for (const auto& s : anim["samplers"])
                    for (const char* k : {"input", "output"}) {
                        const auto& a = result.document.json["accessors"][s[k].get<std::size_t>()];
                        EXPECT_EQ(a["componentType"], 5126);
                        EXPECT_FALSE(result.document.json["bufferViews"][a["bufferView"].get<std::size_t>()].contains(
                            "byteStride"));
                        if (std::string(k) == "input") EXPECT_TRUE(a.contains("min") && a.contains("max"));
                    }
            written.push_back(out);
        }
    }
    std::string report;
    EXPECT_TRUE(validate(written, &report)) << report;
}

INSTANTIATE_TEST_SUITE_P(Samples, RoundTrip, ::testing::ValuesIn(support::samples()),
                         [](const auto& info) { return info.param.path.stem().string(); });

TEST(Samples, PassTheValidator) {
    for (const Sample& s : support::samples()) {
        std::string report;
        EXPECT_TRUE(validate({s.path}, &report, s.allowedErrors)) << report;
    }
}

TEST(Samples, StridedSampleReallyHasItsOneError) {
    std::string report;
    EXPECT_FALSE(validate({samplesDir() / "strided.glb"}, &report)) << report;
}

TEST(Samples, RegenerateByteIdentically) {
    fs::path dir = freshDir("regenerated");
    std::string cmd = std::string("'") + RETIME_GENERATOR_PATH + "' '" + dir.string() + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::size_t files = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        ++files;
        EXPECT_EQ(readBytes(e.path()), readBytes(samplesDir() / e.path().filename()))
            << e.path().filename() << " differs from the committed copy: run `cmake --build build --target samples`";
    }
    EXPECT_GE(files, 7u);
}

TEST(Decode, NormalizedIntegersUseTheSpecFormulas) {
    retime::Asset a = retime::readAsset(samplesDir() / "quantized.gltf");
    const auto& shorts = a.clips[0].tracks[0];
    const auto& bytes = a.clips[0].tracks[1];
    // Accessors: re-derived from raw bytes, c / 32767 and c / 127, clamped at -1. Tracks: the same
    // quaternions normalized (the decoded values are not unit length).
    auto check = [&](const retime::Track& t, int elemSize) {
        int out = a.document.json["animations"][0]["samplers"][t.sourceSampler]["output"];
        std::vector<std::uint8_t> raw =
            viewBytes(a.document, a.document.json["accessors"][std::size_t(out)]["bufferView"]);
        std::vector<float> decoded = retime::readAccessor(a.document, out);
        ASSERT_EQ(decoded.size(), t.values.size());
        for (std::size_t i = 0; i < decoded.size(); ++i) {
            float expect;
            if (elemSize == 2) {
                std::int16_t c;
                std::memcpy(&c, raw.data() + i * 2, 2);
                expect = std::max(c / 32767.0f, -1.0f);
            } else {
                expect = std::max(std::int8_t(raw[i]) / 127.0f, -1.0f);
            }
            EXPECT_EQ(decoded[i], expect);
        }
        for (std::size_t k = 0; k < t.keyCount(); ++k) {
            const float* d = &decoded[4 * k];
            double n = std::sqrt(double(d[0]) * d[0] + double(d[1]) * d[1] + double(d[2]) * d[2] + double(d[3]) * d[3]);
            for (int c = 0; c < 4; ++c) EXPECT_NEAR(t.values[4 * k + std::size_t(c)], d[c] / n, 3e-7);
        }
    };
    check(shorts, 2);
    check(bytes, 1);
    // Sparse: base (0, 1, 0) with keys 2, 5 and 9 substituted.
    const auto& sparse = a.clips[0].tracks[2];
    EXPECT_EQ(sparse.values[2 * 3 + 0], 0.5f);
    EXPECT_EQ(sparse.values[5 * 3 + 2], 0.25f);
    EXPECT_EQ(sparse.values[9 * 3 + 2], 3.0f);
    EXPECT_EQ(sparse.values[3 * 3 + 1], 1.0f);
}

TEST(Decode, StridedAccessorsReadTheirOwnElements) {
    retime::Asset a = retime::readAsset(samplesDir() / "strided.glb");
    const auto& tr = a.clips[0].tracks[0];
    ASSERT_EQ(tr.keyCount(), 26u);
    for (std::size_t k = 0; k < 26; ++k) {
        EXPECT_EQ(tr.times[k], float(double(k) / 25));
        EXPECT_EQ(tr.values[k * 3 + 2], 0.5f);
        EXPECT_EQ(tr.values[k * 3 + 1], tr.times[k]);
    }
}

TEST(Decode, GlbJsonChunkPaddedWithNulsLoads) {
    // Some exporters pad the JSON chunk with NULs rather than spaces.
    auto b = readBytes(samplesDir() / "multi_clip.glb");
    std::uint32_t jsonLen;
    std::memcpy(&jsonLen, &b[12], 4);
    std::string json(b.begin() + 20, b.begin() + 20 + jsonLen);
    while (!json.empty() && json.back() == ' ') json.pop_back();
    std::vector<std::uint8_t> out(b.begin(), b.begin() + 20);
    out.insert(out.end(), json.begin(), json.end());
    out.insert(out.end(), 4 + (4 - json.size() % 4) % 4, 0);
    std::uint32_t newLen = std::uint32_t(out.size() - 20);
    std::memcpy(&out[12], &newLen, 4);
    out.insert(out.end(), b.begin() + 20 + jsonLen, b.end());
    std::uint32_t total = std::uint32_t(out.size());
    std::memcpy(&out[8], &total, 4);
    fs::path dir = freshDir("nulpad");
    {
        std::ofstream f(dir / "m.glb", std::ios::binary);
        f.write(reinterpret_cast<const char*>(out.data()), std::streamsize(out.size()));
    }
    retime::Asset a = retime::readAsset(dir / "m.glb");
    EXPECT_EQ(a.clips.size(), 3u);
}

// Resident kilobytes of the mapping that holds `p` (from /proc/self/smaps), or -1.
long residentKilobytesOfMapping(const void* p) {
    std::ifstream smaps("/proc/self/smaps");
    std::string line;
    bool inside = false;
    const auto at = reinterpret_cast<std::uintptr_t>(p);
    while (std::getline(smaps, line)) {
        std::uintptr_t from = 0, to = 0;
        if (std::sscanf(line.c_str(), "%lx-%lx ", &from, &to) == 2 && line.find(':') > line.find(' '))
            inside = from <= at && at < to;
        else if (inside && line.rfind("Rss:", 0) == 0) return std::stol(line.substr(4));
    }
    return -1;
}

// Channels sharing a sampler input read its times once (TimesCache): every channel of every sample decodes
// to the same keys and repairs with the cache as without, and the cache holds each plain input once.
TEST(Decode, SharedTimesDecodeAsWithoutTheCache) {
    for (const auto& entry : fs::directory_iterator(samplesDir())) {
        const std::string ext = entry.path().extension().string();
        if (ext != ".gltf" && ext != ".glb") continue;
        const retime::Document doc = retime::readDocument(entry.path());
        for (std::size_t a = 0; a < retime::animationCount(doc); ++a) {
            retime::TimesCache cache;
            for (std::size_t c = 0; c < retime::channelCount(doc, a); ++c) {
                retime::Repairs plain, cached;
                const retime::Track t = retime::decodeChannel(doc, a, c, {}, &plain);
                const retime::Track u = retime::decodeChannel(doc, a, c, {}, &cached, &cache);
                EXPECT_EQ(t.times, u.times) << entry.path() << " channel " << c;
                EXPECT_EQ(t.values, u.values) << entry.path() << " channel " << c;
                EXPECT_EQ(plain.duplicateTimes, cached.duplicateTimes);
                const auto input = std::size_t(retime::samplerAccessors(doc, int(a), t.sourceSampler).input);
                ASSERT_NE(cache.find(input), nullptr) << entry.path() << " channel " << c;
                EXPECT_EQ(*cache.find(input), t.times);
            }
        }
    }
}

TEST(Decode, AnimationDataIsCopiedWithoutMappingItIn) {
    // One rotation channel of 250,000 keys: 4 MB of values and 1 MB of times in the GLB's BIN chunk.
    const fs::path file = freshDir("unmapped") / "long.glb";
    std::vector<float> quats;
    writeLongRotation(file, 250000, &quats);

    const retime::Document doc = retime::readDocument(file);
    const long loaded = residentKilobytesOfMapping(doc.buffers[0].data());
    const retime::Track t = retime::decodeChannel(doc, 0, 0);
    EXPECT_EQ(t.values, quats);
    EXPECT_EQ(t.times.size(), 250000u);
    // The JSON and the ends of the time accessor are read through the mapping (the kernel may map a
    // large folio around them); the 5 MB of keys are not.
    const long decoded = residentKilobytesOfMapping(doc.buffers[0].data());
    EXPECT_GE(loaded, 0);
    EXPECT_LE(decoded, loaded + 64) << "kB of the input mapped in by decoding, " << loaded << " before";
    EXPECT_LT(decoded, 2500) << "kB of the input mapped in";

    // A copy of owned bytes (standard input, data: URIs) is a plain copy.
    const retime::Bytes owned(std::vector<std::uint8_t>(std::size_t(1) << 20, 7));
    std::vector<std::uint8_t> copied(owned.size() - 10);
    owned.copy(10, copied.size(), copied.data());
    EXPECT_EQ(std::count(copied.begin(), copied.end(), 7), std::ptrdiff_t(copied.size()));
    EXPECT_THROW(owned.copy(10, owned.size(), copied.data()), std::logic_error);
}

// The encoder's new buffer is pieces over the tracks' arrays: read in runs by the writer, joined (zeros
// between) for anything that wants it whole, copied out of either way alike.
TEST(Bytes, PiecesReadAsRunsAndJoinedWithZerosBetween) {
    auto owner = std::make_shared<std::vector<std::vector<std::uint8_t>>>();
    owner->push_back({1, 2, 3, 4, 5});
    owner->push_back({6, 7, 8, 9});
    const retime::Bytes b(owner, {{0, (*owner)[0].data(), 5}, {8, (*owner)[1].data(), 4}}, 14);
    EXPECT_EQ(b.size(), 14u);
    const std::vector<std::uint8_t> whole(b.begin(), b.end());
    EXPECT_EQ(whole, (std::vector<std::uint8_t>{1, 2, 3, 4, 5, 0, 0, 0, 6, 7, 8, 9, 0, 0}));
    const std::vector<retime::Bytes::Run> runs =
        b.runs(3, 7);  // bytes 3..9: the end of one piece, the start of the next
    ASSERT_EQ(runs.size(), 2u);
    EXPECT_EQ(runs[0].at, 0u);
    EXPECT_EQ(runs[0].size, 2u);
    EXPECT_EQ(runs[0].data, (*owner)[0].data() + 3);
    EXPECT_EQ(runs[1].at, 5u);
    EXPECT_EQ(runs[1].size, 2u);
    EXPECT_EQ(runs[1].data, (*owner)[1].data());
    EXPECT_TRUE(b.runs(5, 3).empty());  // only zeros
    EXPECT_EQ(b.runs(12, 2).size(), 0u);
    EXPECT_THROW(b.runs(10, 5), std::logic_error);
    std::uint8_t out[6];
    b.copy(4, 6, out);
    EXPECT_EQ(std::vector<std::uint8_t>(out, out + 6), (std::vector<std::uint8_t>{5, 0, 0, 0, 6, 7}));
    EXPECT_THROW(retime::Bytes(owner, {{0, (*owner)[0].data(), 5}, {4, (*owner)[1].data(), 4}}, 14),
                 std::logic_error);  // overlapping
    // Held in one block, one run.
    const retime::Bytes plain(std::vector<std::uint8_t>{9, 8, 7});
    ASSERT_EQ(plain.runs(1, 2).size(), 1u);
    EXPECT_EQ(plain.runs(1, 2)[0].data, plain.data() + 1);
}

TEST(Convert, IsDeterministic) {
    fs::path dir = freshDir("determinism");
    std::vector<fs::path> written;
    for (const Sample& s : support::samples()) {
        for (const char* ext : {".glb", ".gltf"}) {
            fs::path a = dir / "a" / (s.path.stem().string() + ext), b = dir / "b" / (s.path.stem().string() + ext);
            ASSERT_EQ(runTool({"convert", s.path.string(), "-o", a.string(), "-q"}).exitCode, 0);
            ASSERT_EQ(runTool({"convert", s.path.string(), "-o", b.string(), "-q"}).exitCode, 0);
            EXPECT_EQ(readBytes(a), readBytes(b)) << a;
            written.push_back(a);
        }
    }
    std::string report;
    EXPECT_TRUE(validate(written, &report)) << report;
}

TEST(Convert, ExternalImagesAreCopiedOrEmbeddedByteExact) {
    fs::path dir = freshDir("images");
    auto png = readBytes(samplesDir() / "arm_albedo.png");
    ASSERT_EQ(
        runTool({"convert", (samplesDir() / "arm.gltf").string(), "-o", (dir / "elsewhere" / "arm.gltf").string()})
            .exitCode,
        0);
    EXPECT_EQ(readBytes(dir / "elsewhere" / "arm_albedo.png"), png);
    ASSERT_EQ(runTool({"convert", (samplesDir() / "arm.gltf").string(), "-o", (dir / "arm.glb").string()}).exitCode, 0);
    EXPECT_FALSE(fs::exists(dir / "arm_albedo.png"));  // embedded, not copied
    retime::Asset glb = retime::readAsset(dir / "arm.glb");
    const auto& img = glb.document.json["images"][0];
    ASSERT_TRUE(img.contains("bufferView"));
    EXPECT_EQ(img["mimeType"], "image/png");
    EXPECT_EQ(viewBytes(glb.document, img["bufferView"]), png);
    // And back out of the GLB: the image stays in the .bin, still byte-exact.
    ASSERT_EQ(runTool({"convert", (dir / "arm.glb").string(), "-o", (dir / "back" / "arm.gltf").string()}).exitCode, 0);
    retime::Asset back = retime::readAsset(dir / "back" / "arm.gltf");
    EXPECT_EQ(viewBytes(back.document, back.document.json["images"][0]["bufferView"]), png);
    std::string report;
    EXPECT_TRUE(validate({dir / "elsewhere" / "arm.gltf", dir / "arm.glb", dir / "back" / "arm.gltf"}, &report))
        << report;
}

TEST(Convert, SharedTextureFolderIsNotCopiedOntoItself) {
    // a/model.gltf uses ../textures/arm_albedo.png; writing to the sibling b/ resolves to the same image.
    fs::path dir = freshDir("shared-textures");
    fs::create_directories(dir / "a");
    fs::create_directories(dir / "textures");
    fs::copy_file(samplesDir() / "arm.bin", dir / "a" / "arm.bin");
    fs::copy_file(samplesDir() / "arm_albedo.png", dir / "textures" / "arm_albedo.png");
    retime::Json j = retime::Json::parse(std::ifstream(samplesDir() / "arm.gltf"));
    j["images"][0]["uri"] = "../textures/arm_albedo.png";
    std::ofstream(dir / "a" / "arm.gltf") << j.dump(2);
    ToolRun r = runTool(
        {"resample", (dir / "a" / "arm.gltf").string(), "-o", (dir / "b" / "arm.gltf").string(), "--fps", "30", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::string report;
    EXPECT_TRUE(validate({dir / "b" / "arm.gltf"}, &report)) << report;
    std::size_t files = 0;
    for (auto& e : fs::directory_iterator(dir / "textures")) ++files, (void)e;
    EXPECT_EQ(files, 1u);
}

// --- resources that are missing, buffers without data, bytes that are not glTF ------------------------

std::size_t lineCount(const std::string& s) { return std::size_t(std::count(s.begin(), s.end(), '\n')); }

void writeFile(const fs::path& p, const std::string& bytes) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << bytes;
}

// arm.gltf and its buffer in `dir`, without the image file it names (arm_albedo.png).
fs::path armWithoutItsImage(const fs::path& dir) {
    fs::create_directories(dir);
    fs::copy_file(samplesDir() / "arm.gltf", dir / "arm.gltf");
    fs::copy_file(samplesDir() / "arm.bin", dir / "arm.bin");
    return dir / "arm.gltf";
}

const char kMissingWarning[] = "gltf-retime: warning: ";

TEST(MissingImage, IsAWarningAndTheOutputKeepsItsUri) {
    const fs::path dir = freshDir("missing-image");
    const fs::path in = armWithoutItsImage(dir / "in");
    // .glb: the image stays an external URI (a GLB's image may have one), nothing embedded in its place.
    ToolRun r = runTool({"convert", in.string(), "-o", (dir / "glb" / "arm.glb").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find(std::string(kMissingWarning) + in.string() + ": images[0] uri 'arm_albedo.png'"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("the output keeps the URI as written (--strict refuses the file)"), std::string::npos)
        << r.err;
    const retime::Document glb = retime::readDocument(dir / "glb" / "arm.glb");
    EXPECT_EQ(glb.json["images"][0], retime::Json::parse(slurp(samplesDir() / "arm.gltf"))["images"][0]);
    // .gltf elsewhere: the URI as written, and no copy of a file that is not there.
    r = runTool({"resample", in.string(), "-o", (dir / "gltf" / "arm.gltf").string(), "--fps", "24"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(lineCount(r.err.substr(0, r.err.find(in.string() + ": 1 of 1"))), 1u) << r.err;
    EXPECT_NE(r.err.find("images[0] uri 'arm_albedo.png' names a missing file"), std::string::npos) << r.err;
    const retime::Document gltf = retime::readDocument(dir / "gltf" / "arm.gltf");
    EXPECT_EQ(gltf.json["images"][0]["uri"], "arm_albedo.png");
    EXPECT_FALSE(fs::exists(dir / "gltf" / "arm_albedo.png"));
    // .gltf beside the input, and --quiet says nothing.
    r = runTool({"convert", in.string(), "-o", (dir / "in" / "copy.gltf").string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "");
    // The outputs carry no validator error the input had not (it has the missing file's IO_ERROR too).
    const retime::Json codes = validationCodes({in, dir / "glb" / "arm.glb", dir / "gltf" / "arm.gltf"});
    EXPECT_EQ(newValidationIssues(codes, in, dir / "glb" / "arm.glb"), std::vector<std::string>{}) << codes.dump();
    EXPECT_EQ(newValidationIssues(codes, in, dir / "gltf" / "arm.gltf"), std::vector<std::string>{}) << codes.dump();
    // The page plays the file without the texture.
    r = runTool({"preview", in.string(), "-o", (dir / "page.html").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find(std::string(kMissingWarning) + in.string() + ": images[0] uri 'arm_albedo.png'"),
              std::string::npos)
        << r.err;
}

TEST(MissingImage, IsAnErrorWithStrictAndNothingIsWritten) {
    const fs::path dir = freshDir("missing-image-strict");
    const fs::path in = armWithoutItsImage(dir / "in");
    fs::create_directories(dir / "out");
    for (const char* name : {"arm.glb", "arm.gltf"}) {
        const ToolRun r = runTool({"convert", in.string(), "-o", (dir / "out" / name).string(), "--strict"});
        EXPECT_EQ(r.exitCode, 4) << r.err;
        EXPECT_EQ(lineCount(r.err), 1u) << r.err;
        EXPECT_NE(
            r.err.find("gltf-retime: error: " + in.string() + ": images[0] uri 'arm_albedo.png' names a missing file"),
            std::string::npos)
            << r.err;
        EXPECT_NE(r.err.find("restore the file, or leave out --strict to keep the URI as written"), std::string::npos)
            << r.err;
    }
    EXPECT_TRUE(fs::is_empty(dir / "out"));
    const ToolRun r = runTool({"preview", in.string(), "-o", (dir / "out" / "page.html").string(), "--strict"});
    EXPECT_EQ(r.exitCode, 4) << r.err;
    EXPECT_TRUE(fs::is_empty(dir / "out"));
    // A missing buffer file stays an error without --strict: its data cannot be written.
    fs::remove(dir / "in" / "arm.bin");
    fs::copy_file(samplesDir() / "arm_albedo.png", dir / "in" / "arm_albedo.png");
    const ToolRun b = runTool({"convert", in.string(), "-o", (dir / "out" / "arm.glb").string()});
    EXPECT_EQ(b.exitCode, 4) << b.err;
    EXPECT_NE(b.err.find("missing buffer file 'arm.bin'"), std::string::npos) << b.err;
}

// After glTF-Validator's test file root/named_objects.gltf: one of each object, each named, and the
// buffer without uri (valid in a .gltf: the bytes are simply not there) that the mesh's data lies in.
std::string namedObjectsGltf() {
    return R"({
  "asset": {"version": "2.0"},
  "accessors": [
    {"name": "Accessor name", "bufferView": 0, "componentType": 5126, "count": 1, "type": "VEC3",
     "min": [0, 0, 0], "max": [0, 0, 0]},
    {"name": "Times", "componentType": 5126, "count": 1, "type": "SCALAR", "min": [0], "max": [0]},
    {"name": "Translations", "componentType": 5126, "count": 1, "type": "VEC3"}
  ],
  "animations": [{"name": "Animation name",
                  "channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}],
                  "samplers": [{"input": 1, "output": 2}]}],
  "buffers": [{"name": "Buffer name", "byteLength": 12}],
  "bufferViews": [{"name": "Buffer view name", "buffer": 0, "byteLength": 12}],
  "cameras": [{"name": "Camera name", "type": "perspective", "perspective": {"yfov": 1.0, "znear": 0.1}}],
  "materials": [{"name": "Material name"}],
  "meshes": [{"name": "Mesh name", "primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
  "nodes": [{"name": "Node name", "mesh": 0}, {"name": "Camera node", "camera": 0}],
  "scene": 0,
  "scenes": [{"name": "Scene name", "nodes": [0, 1]}]
}
)";
}

TEST(BufferWithoutUri, AGltfsBufferWithoutDataComesOutValidAsGlbAndBack) {
    const fs::path dir = freshDir("buffer-without-uri");
    // As it is, and without its animation: then nothing of the output has bytes of its own.
    const fs::path withClip = dir / "named_objects.gltf", still = dir / "still" / "named_objects.gltf";
    writeFile(withClip, namedObjectsGltf());
    retime::Json j = retime::Json::parse(namedObjectsGltf());
    j.erase("animations");
    writeFile(still, j.dump(2));
    std::string report;
    ASSERT_TRUE(validate({withClip, still}, &report)) << "the case's premise: the validator accepts the input\n"
                                                      << report;
    std::vector<fs::path> outputs;
    for (const fs::path& in : {withClip, still}) {
        const fs::path out = dir / "out" / in.parent_path().filename();
        ToolRun r = runTool({"convert", in.string(), "-o", (out / "named.glb").string(), "-q"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        r = runTool({"resample", in.string(), "-o", (out / "resampled.glb").string(), "--fps", "30", "-q"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        // Back from the GLB to a .gltf, and once more to a GLB: each a file the tool reads again.
        r = runTool({"convert", (out / "named.glb").string(), "-o", (out / "back" / "named.gltf").string(), "-q"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        r = runTool(
            {"convert", (out / "back" / "named.gltf").string(), "-o", (out / "again" / "named.glb").string(), "-q"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        for (const fs::path& written :
             {out / "named.glb", out / "resampled.glb", out / "back" / "named.gltf", out / "again" / "named.glb"})
            outputs.push_back(written);
    }
    EXPECT_TRUE(validate(outputs, &report)) << report;
    // The buffer without uri is still one, named, its view on it; in a GLB it is not the first buffer,
    // which would be the (absent) BIN chunk.
    for (const fs::path& out : outputs) {
        const retime::Document d = retime::readDocument(out);
        const std::size_t view = d.json["accessors"][0]["bufferView"];
        const std::size_t buffer = d.json["bufferViews"][view]["buffer"];
        EXPECT_EQ(d.json["buffers"][buffer], retime::Json({{"name", "Buffer name"}, {"byteLength", 12}})) << out;
        if (out.extension() == ".glb") EXPECT_NE(buffer, 0u) << out;
        EXPECT_EQ(d.json["meshes"][0]["name"], "Mesh name") << out;
    }
}

// The error line of a file that is not glTF: exit 4, one line, naming the file and `expected`.
void expectRefusedAt(const fs::path& file, const std::string& expected) {
    const ToolRun r = runTool({"inspect", file.string()});
    EXPECT_EQ(r.exitCode, 4) << r.err;
    EXPECT_EQ(lineCount(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << "expected: " << expected << "\ngot: " << r.err;
}

TEST(NotGltf, JsonSyntaxErrorsNameTheirByteOffset) {
    const fs::path dir = freshDir("json-offsets");
    const std::string text = slurp(samplesDir() / "arm.gltf");
    // Cut short: the error lies at the end of what is there.
    writeFile(dir / "cut.gltf", text.substr(0, 300));
    expectRefusedAt(dir / "cut.gltf", "JSON syntax error at byte offset 300: parse error at line ");
    expectRefusedAt(dir / "cut.gltf", "unexpected end of input");
    // A stray character: its own offset (after a UTF-8 byte-order mark, which counts).
    std::string stray = "\xEF\xBB\xBF" + text;
    const std::size_t at = stray.find("\"asset\"");
    stray[at] = '#';
    writeFile(dir / "stray.gltf", stray);
    expectRefusedAt(dir / "stray.gltf",
                    "JSON syntax error at byte offset " + std::to_string(at) + ": parse error at line ");
    // In a GLB, the offset in the file: the JSON chunk starts after the 12-byte header and its own 8.
    ASSERT_EQ(
        runTool({"convert", (samplesDir() / "arm.gltf").string(), "-o", (dir / "arm.glb").string(), "-q"}).exitCode, 0);
    std::string glb = slurp(dir / "arm.glb");
    const std::size_t key = glb.find("\"asset\"");
    ASSERT_GT(key, 20u);
    glb[key] = '#';
    writeFile(dir / "stray.glb", glb);
    expectRefusedAt(dir / "stray.glb", "JSON syntax error at byte offset " + std::to_string(key) +
                                           ": parse error at line 1, column " + std::to_string(key - 20 + 1) + ":");
}

TEST(NotGltf, BadGlbHeadersNameTheirByteOffset) {
    const fs::path dir = freshDir("glb-offsets");
    ASSERT_EQ(
        runTool({"convert", (samplesDir() / "arm.gltf").string(), "-o", (dir / "arm.glb").string(), "-q"}).exitCode, 0);
    const std::string glb = slurp(dir / "arm.glb");
    auto edited = [&](const std::string& name, std::size_t at, std::uint32_t value) {
        std::string bytes = glb;
        std::memcpy(&bytes[at], &value, 4);  // little-endian, as GLB is
        writeFile(dir / name, bytes);
        return dir / name;
    };
    writeFile(dir / "short.glb", glb.substr(0, 12));
    expectRefusedAt(dir / "short.glb", "truncated GLB: the file ends at byte offset 12");
    expectRefusedAt(edited("version.glb", 4, 3), "unsupported GLB version 3 at byte offset 4");
    expectRefusedAt(edited("length.glb", 8, std::uint32_t(glb.size() + 100)),
                    "truncated GLB: the header says " + std::to_string(glb.size() + 100) +
                        " bytes (at byte offset 8), the file ends at byte offset " + std::to_string(glb.size()));
    expectRefusedAt(edited("type.glb", 16, 0x12345678), "the first chunk is not JSON (its type at byte offset 16");
    expectRefusedAt(edited("json-length.glb", 12, std::uint32_t(glb.size())),
                    "the JSON chunk's " + std::to_string(glb.size()) + " bytes (length at byte offset 12)");
    // Neither GLB nor JSON: where the first byte that cannot start a glTF lies.
    writeFile(dir / "text.gltf", "  \n PK\x03\x04");
    expectRefusedAt(dir / "text.gltf", "not a glTF file (neither GLB nor JSON): byte offset 4");
}

TEST(Convert, DracoPassesThroughCompressed) {
    fs::path dir = freshDir("draco");
    retime::Asset src = retime::readAsset(samplesDir() / "draco_arm.glb");
    ASSERT_EQ(runTool({"convert", (samplesDir() / "draco_arm.glb").string(), "-o", (dir / "d.glb").string()}).exitCode,
              0);
    retime::Asset out = retime::readAsset(dir / "d.glb");
    auto view = [](const retime::Asset& a) {
        return a.document.json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"]
            .get<std::size_t>();
    };
    EXPECT_EQ(viewBytes(src.document, view(src)), viewBytes(out.document, view(out)));
    // The file does not grow by a decoded mesh.
    EXPECT_LE(fs::file_size(dir / "d.glb"), fs::file_size(samplesDir() / "draco_arm.glb") + 64);
    std::string report;
    EXPECT_TRUE(validate({dir / "d.glb"}, &report)) << report;
}

}  // namespace
