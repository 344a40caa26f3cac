// Files real tools make (tests/corpus/build.sh: Blender's exporter, three.js's GLTFExporter, gltfpack,
// glTF-Transform), each through every command: inspect, convert, resample at 24, 30 and 29.97 fps with
// and without --reduce, tracks export and plot. Every output validates with no issue its input did not
// have, keeps everything that is not animation (compressed meshes byte for byte), and its keys are the
// source evaluated on the frame grid.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "retime/impl/evaluate.hpp"
#include "retime/gltf_read.hpp"
#include "retime/impl/rate.hpp"
#include "retime/impl/rotation.hpp"
#include "support.hpp"

using namespace support;
using retime::Json;
using retime::Track;

namespace {

fs::path corpusDir() { return RETIME_CORPUS_DIR; }

bool blenderInstalled() { return std::system("command -v blender >/dev/null 2>&1") == 0; }

struct CorpusFile {
    std::string name;
    const char* rate;  // what inspect must find for every animation
};
void PrintTo(const CorpusFile& f, std::ostream* os) { *os << f.name; }

// Blender writes 24 fps from frame 1 (1/24 s); gltfpack resamples at 30 Hz from that start, which puts
// every key on a 1/120 s grid; three.js's clips are 30 and 25 fps from 0.
std::vector<CorpusFile> corpus() {
    std::vector<CorpusFile> files = {{"blender_character.glb", "24"}, {"blender_character.gltf", "24"},
                                     {"blender_prop.glb", "30"},      {"three_arm.glb", "30"},
                                     {"three_arm.gltf", "30"},        {"three_prop.glb", "25"}};
    for (const char* stem : {"character", "arm"}) {
        const bool blender = std::string(stem) == "character";
        for (const char* v : {"", "c_", "cc_", "kn_"})
            files.push_back({std::string("gltfpack_") + v + stem + ".glb", blender ? "120" : "30"});
        for (const char* c : {"meshopt", "quantize", "draco", "resample", "dedup"})
            files.push_back({std::string("transform_") + c + "_" + stem + ".glb", blender ? "24" : "30"});
    }
    return files;
}

bool madeByBlender(const std::string& name) {
    return name.rfind("blender_", 0) == 0 || name.find("_character") != std::string::npos;
}

double angleDeg(const float* a, const float* b) {
    return retime::angleBetween(retime::fromXYZW(a), retime::fromXYZW(b)) * 180.0 / M_PI;
}

// The output's keys: its ends are the source's, interior keys sit on the frame grid, and every key is
// the source evaluated at its time (rotations by angle, other values relative to their size).
void expectResampled(const retime::Asset& src, const retime::Asset& out, const retime::FrameRate& rate,
                     const std::string& where) {
    ASSERT_EQ(src.clips.size(), out.clips.size()) << where;
    for (std::size_t c = 0; c < src.clips.size(); ++c) {
        ASSERT_EQ(src.clips[c].tracks.size(), out.clips[c].tracks.size()) << where;
        for (std::size_t t = 0; t < src.clips[c].tracks.size(); ++t) {
            const Track &a = src.clips[c].tracks[t], &b = out.clips[c].tracks[t];
            const std::string at = where + " animation " + std::to_string(c) + " channel " + std::to_string(t);
            ASSERT_EQ(b.times.front(), a.times.front()) << at;
            ASSERT_EQ(b.times.back(), a.times.back()) << at;
            std::vector<float> v(std::size_t(a.components));
            for (std::size_t k = 0; k < b.keyCount(); ++k) {
                if (k > 0 && k + 1 < b.keyCount()) {
                    ASSERT_EQ(b.times[k], float(rate.frameTime(std::llround(double(b.times[k]) * rate.fps()))))
                        << at << " key " << k;
                }
                retime::evaluate(a, b.times[k], v.data());
                if (a.rotation) {
                    ASSERT_LT(angleDeg(v.data(), b.value(k)), 2e-5) << at << " key " << k;
                } else {
                    for (int i = 0; i < a.components; ++i)
                        ASSERT_NEAR(b.value(k)[i], v[std::size_t(i)],
                                    1e-6 * std::max(1.0f, std::abs(v[std::size_t(i)])))
                            << at << " key " << k;
                }
            }
        }
    }
}

class RealFile : public ::testing::TestWithParam<CorpusFile> {};

TEST_P(RealFile, EveryCommandGivesAValidFaithfulResult) {
    const CorpusFile& f = GetParam();
    const fs::path input = corpusDir() / f.name;
    if (!fs::exists(input)) {
        if (madeByBlender(f.name) && !blenderInstalled())
            GTEST_SKIP() << "blender is not installed (scripts/install-deps.sh --tests installs it): " << f.name
                         << " is not made";
        FAIL() << input << " was not made by tests/corpus/build.sh";
    }
    const fs::path dir = freshDir("real-" + f.name);
    const retime::Json inputCodes = validationCodes({input});
    ASSERT_TRUE(inputCodes.contains(input.string())) << "the validator did not run";
    ASSERT_TRUE(inputCodes[input.string()]["errors"].empty())
        << f.name << " is not validator-clean: " << inputCodes.dump();

    ToolRun r = runTool({"inspect", input.string(), "--channels"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runTool({"inspect", input.string(), "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json facts = Json::parse(r.out);
    for (const Json& a : facts["animations"]) EXPECT_EQ(a["rate"]["fps"], f.rate) << a.dump();

    const retime::Asset src = retime::readAsset(input);
    std::vector<fs::path> outputs;
    const fs::path converted = dir / ("convert" + input.extension().string());
    r = runTool({"convert", input.string(), "-o", converted.string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    outputs.push_back(converted);
    {
        const retime::Asset out = retime::readAsset(converted);
        EXPECT_EQ(fidelityViolations(src, out), std::vector<std::string>{}) << "convert";
        EXPECT_EQ(animationDifferences(src, out), std::vector<std::string>{}) << "convert";
    }
    for (const char* fps : {"24", "30", "29.97"})
        for (bool reduce : {false, true}) {
            const fs::path out = dir / (std::string("at") + fps + (reduce ? "r" : "") + ".glb");
            std::vector<std::string> args = {"resample", input.string(), "-o", out.string(), "--fps", fps, "-q"};
            if (reduce) args.push_back("--reduce");
            r = runTool(args);
            ASSERT_EQ(r.exitCode, 0) << fps << (reduce ? " --reduce: " : ": ") << r.err;
            outputs.push_back(out);
            const retime::Asset result = retime::readAsset(out);
            EXPECT_EQ(fidelityViolations(src, result), std::vector<std::string>{})
                << fps << (reduce ? " --reduce" : "");
            if (!reduce) expectResampled(src, result, *retime::parseFrameRate(fps), f.name + " at " + fps);
            // Our own output's rate is found again, its exact clip ends off the grid or not.
            r = runTool({"inspect", out.string(), "--json"});
            ASSERT_EQ(r.exitCode, 0) << r.err;
            const Json outFacts = Json::parse(r.out);
            for (const Json& a : outFacts["animations"])
                EXPECT_EQ(a["rate"]["fps"], retime::parseFrameRate(fps)->toString())
                    << fps << (reduce ? " --reduce " : " ") << a.dump();
        }
    r = runTool({"tracks", "export", input.string(), "-o", (dir / "tracks.csv").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_GT(fs::file_size(dir / "tracks.csv"), 100u);
    r = runTool({"plot", input.string(), "-o", (dir / "plot.html").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_GT(fs::file_size(dir / "plot.html"), 1000u);

    const Json codes = validationCodes(outputs);
    Json all = codes;
    all[input.string()] = inputCodes[input.string()];
    for (const fs::path& out : outputs)
        EXPECT_EQ(newValidationIssues(all, input, out), std::vector<std::string>{}) << out;
}

INSTANTIATE_TEST_SUITE_P(Corpus, RealFile, ::testing::ValuesIn(corpus()), [](const auto& i) {
    std::string n = i.param.name;
    for (char& c : n)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return n;
});

// gltfpack stores the character's positions as integers and folds their dequantization into the inverse
// bind matrices: the skin's size for the relative figure is its bind pose in scene units, the same as the
// unquantized export's, so a relative limit means the same on both.
TEST(RealFiles, QuantizedSkinIsMeasuredInSceneUnits) {
    const fs::path plain = corpusDir() / "blender_character.glb", packed = corpusDir() / "gltfpack_character.glb";
    if (!fs::exists(plain)) {
        if (!blenderInstalled()) GTEST_SKIP() << "blender is not installed: the Blender character is not made";
        FAIL() << plain << " was not made";
    }
    const fs::path dir = freshDir("real-quantized-skin");
    auto diagonal = [&](const fs::path& in) {
        ToolRun r = runTool({"resample", in.string(), "-o", (dir / "out.glb").string(), "--fps", "30", "--report",
                             (dir / "r.json").string(), "-q"});
        EXPECT_EQ(r.exitCode, 0) << r.err;
        const Json report = Json::parse(std::ifstream(dir / "r.json"));
        double d = 0;
        for (const Json& a : report["files"][0]["animations"])
            for (const Json& s : a["skins"]) d = std::max(d, s["maxDisplacement"]["diagonal"].get<double>());
        return d;
    };
    const double want = diagonal(plain), got = diagonal(packed);
    EXPECT_NEAR(want, 1.95, 0.05);  // the 1.9 m character, its arms out
    EXPECT_NEAR(got, want, 0.01 * want);
    // A limit the quantized file passed when its size was some 20,000 "units" now catches its error.
    ToolRun r = runTool({"resample", packed.string(), "-o", (dir / "gated.glb").string(), "--fps", "24",
                         "--max-vertex-error", "0.001%"});
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_NE(r.err.find("% of the skin's size"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "gated.glb"));
}

// The compressed file keeps its meshes compressed: every mesh view's compressed bytes are written back as
// they were, the animation views it rewrites are plain, and the extension stays while meshes use it.
TEST(RealFiles, MeshoptMeshesStayCompressedAnimationComesOutPlain) {
    const fs::path input = corpusDir() / "gltfpack_c_arm.glb";
    ASSERT_TRUE(fs::exists(input));
    const fs::path dir = freshDir("real-meshopt");
    ToolRun r = runTool({"resample", input.string(), "-o", (dir / "out.glb").string(), "--fps", "60", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const retime::Asset src = retime::readAsset(input), out = retime::readAsset(dir / "out.glb");
    auto compressed = [](const Json& j) {
        std::size_t n = 0;
        for (const Json& v : j["bufferViews"])
            n += v.contains("extensions") && v["extensions"].contains("EXT_meshopt_compression");
        return n;
    };
    std::set<std::size_t> animationViews;
    for (const Json& a : out.document.json["animations"])
        for (const Json& s : a["samplers"])
            for (const char* k : {"input", "output"}) {
                const Json& acc = out.document.json["accessors"][s[k].get<std::size_t>()];
                animationViews.insert(acc["bufferView"].get<std::size_t>());
            }
    for (std::size_t v : animationViews)
        EXPECT_FALSE(out.document.json["bufferViews"][v].contains("extensions")) << "view " << v;
    EXPECT_GT(compressed(src.document.json), compressed(out.document.json));  // gltfpack -c compresses animation too
    EXPECT_GT(compressed(out.document.json), 0u);
    EXPECT_NE(out.document.json["extensionsRequired"].dump().find("EXT_meshopt_compression"), std::string::npos);
    EXPECT_EQ(fidelityViolations(src, out), std::vector<std::string>{});
    // The same twice gives the same bytes.
    r = runTool({"resample", input.string(), "-o", (dir / "again.glb").string(), "--fps", "60", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(readBytes(dir / "out.glb"), readBytes(dir / "again.glb"));
}

}  // namespace
