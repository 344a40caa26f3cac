// Load/save: round trips of every sample in all four format combinations, with the fidelity rule and
// the animation values asserted, and every written file validated.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "retime/decode.hpp"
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
