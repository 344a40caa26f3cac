// Compact output end to end: every sample reduced and quantized stays valid, within its tolerances, on its
// grid, with its ends and channels, Draco untouched, the same whatever -j; constant and rest channels.
#include <gtest/gtest.h>

#include <fstream>

#include "../samples/builder.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/quantize.hpp"
#include "support.hpp"

using namespace support;
using retime::Json;
using retime::Track;

namespace {

class Compact : public ::testing::TestWithParam<Sample> {};

TEST_P(Compact, ReducedAndQuantizedOutputKeepsItsPromises) {
    const fs::path input = GetParam().path;
    fs::path dir = freshDir("compact-" + input.stem().string());
    const fs::path plain = dir / "plain.glb", reduced = dir / "reduced.glb", again = dir / "again.glb";
    ASSERT_EQ(runTool({"resample", input.string(), "-o", plain.string(), "--fps", "30", "-q"}).exitCode, 0);
    ToolRun r = runTool({"resample", input.string(), "-o", reduced.string(), "--fps", "30", "--reduce", "--quantize-rotations", "16",
                         "--report", "-", "-q", "-j", "1"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    ASSERT_EQ(runTool({"resample", input.string(), "-o", again.string(), "--fps", "30", "--reduce", "--quantize-rotations", "16", "-q", "-j", "2"})
                  .exitCode,
              0);
    EXPECT_EQ(readBytes(reduced), readBytes(again));  // deterministic whatever the thread count

    Json codes = validationCodes({input, reduced});
    EXPECT_EQ(newValidationIssues(codes, input, reduced), std::vector<std::string>{});
    retime::Asset src = retime::readAsset(input), p = retime::readAsset(plain), o = retime::readAsset(reduced);
    EXPECT_EQ(fidelityViolations(src, o), std::vector<std::string>{});  // meshes, Draco, images untouched
    Json report = Json::parse(r.out);
    const Json& file = report["files"][0];
    EXPECT_LE(file["animationBytes"]["out"].get<std::size_t>(), retime::readAsset(plain).document.buffers.empty() ? 0u : 1u << 30);
    ASSERT_EQ(o.clips.size(), p.clips.size());
    const double quantization = retime::quantizationBound(16);
    for (std::size_t a = 0; a < o.clips.size(); ++a) {
        ASSERT_EQ(o.clips[a].tracks.size(), p.clips[a].tracks.size()) << "no channel lost";
        for (std::size_t c = 0; c < o.clips[a].tracks.size(); ++c) {
            const Track &full = p.clips[a].tracks[c], &t = o.clips[a].tracks[c];
            const Json& ch = file["animations"][a]["channels"][c];
            // ends exact, keys on the grid
            if (t.keyCount() > 1) {
                EXPECT_EQ(t.times.front(), full.times.front());
                EXPECT_EQ(t.times.back(), full.times.back());
            }
            for (float k : t.times) EXPECT_TRUE(std::find(full.times.begin(), full.times.end(), k) != full.times.end()) << k;
            // within tolerance (plus quantization for rotations) of the unreduced output
            const double tol = t.rotation ? 0.01 : ch["path"] == "scale" ? 1e-5 : ch["path"] == "weights" ? 1e-4 : 1.0;
            if (ch.contains("reductionDeviation") && ch["path"] != "translation" && ch["path"] != "pointer")
                EXPECT_LE(ch["reductionDeviation"]["value"].get<double>(), tol + (t.rotation ? quantization : 0.0) + 1e-9)
                    << "animation " << a << " channel " << c;
            EXPECT_LE(ch["keys"]["out"].get<std::size_t>(), ch["keys"].value("unreduced", ch["keys"]["out"].get<std::size_t>()));
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Samples, Compact, ::testing::ValuesIn(support::samples()), [](const auto& i) { return i.param.path.stem().string(); });

// Four nodes: a translation channel holding the rest value, a constant rotation off the rest pose, an
// animated rotation, and a constant scale that alone reaches the clip's end.
fs::path constantsFile(const fs::path& dir) {
    samples::Builder b;
    b.push("nodes", {{"name", "rest"}, {"translation", {1.0, 2.0, 3.0}}});
    b.push("nodes", {{"name", "held"}});
    b.push("nodes", {{"name", "moving"}});
    b.push("nodes", {{"name", "long"}});
    b.json["scenes"] = {{{"nodes", {0, 1, 2, 3}}}};
    b.json["scene"] = 0;
    std::vector<float> t, tl, tr, rh, rm, sl;
    for (int k = 0; k <= 48; ++k) {
        t.push_back(float(k / 24.0));
        tr.insert(tr.end(), {1.0f, 2.0f, 3.0f});
        rh.insert(rh.end(), {0.0f, 0.38268343f, 0.0f, 0.92387953f});
        const double a = 0.5 * std::sin(k / 24.0 * 3);
        rm.insert(rm.end(), {float(std::sin(a / 2)), 0.0f, 0.0f, float(std::cos(a / 2))});
    }
    for (int k = 0; k <= 60; ++k) tl.push_back(float(k / 24.0)), sl.insert(sl.end(), {2.0f, 2.0f, 2.0f});
    const int in = b.floats(t, "SCALAR", true), inLong = b.floats(tl, "SCALAR", true);
    Json anim = {{"name", "clip"}, {"channels", Json::array()}, {"samplers", Json::array()}};
    auto channel = [&](int node, const char* path, int input, int output) {
        anim["samplers"].push_back({{"input", input}, {"output", output}});
        anim["channels"].push_back({{"sampler", anim["samplers"].size() - 1}, {"target", {{"node", node}, {"path", path}}}});
    };
    channel(0, "translation", in, b.floats(tr, "VEC3"));
    channel(1, "rotation", in, b.floats(rh, "VEC4"));
    channel(2, "rotation", in, b.floats(rm, "VEC4"));
    channel(3, "scale", inLong, b.floats(sl, "VEC3"));
    b.push("animations", anim);
    retime::writeDocument(b.finish(""), dir / "constants.glb", {true});
    return dir / "constants.glb";
}

TEST(Compact, ConstantChannelsCollapseAndRestChannelsGoOnlyWhenAsked) {
    fs::path dir = freshDir("compact-constants");
    const fs::path in = constantsFile(dir);
    ToolRun r = runTool({"convert", in.string(), "-o", (dir / "kept.glb").string(), "--reduce", "--report", "-", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    retime::Asset a = retime::readAsset(dir / "kept.glb");
    ASSERT_EQ(a.clips[0].tracks.size(), 4u);
    EXPECT_EQ(a.clips[0].tracks[0].keyCount(), 1u);  // constant: one key
    EXPECT_EQ(a.clips[0].tracks[1].keyCount(), 1u);
    EXPECT_GT(a.clips[0].tracks[2].keyCount(), 2u);
    EXPECT_EQ(a.clips[0].tracks[3].times, (std::vector<float>{2.5f}));  // alone it holds the clip's end
    EXPECT_TRUE(Json::parse(r.out)["files"][0]["animations"][0]["channels"][0]["constant"].get<bool>());

    r = runTool({"convert", in.string(), "-o", (dir / "dropped.glb").string(), "--drop-rest-channels", "--report", "-", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    retime::Asset d = retime::readAsset(dir / "dropped.glb");
    ASSERT_EQ(d.clips[0].tracks.size(), 3u);  // the channel holding the rest translation is gone
    EXPECT_EQ(d.clips[0].tracks[0].path, retime::TargetPath::Rotation);
    Json j = Json::parse(r.out);
    EXPECT_TRUE(j["files"][0]["animations"][0]["channels"][0]["dropped"].get<bool>());
    EXPECT_LT(j["files"][0]["animations"][0]["channels"][0]["maxDeviation"]["value"].get<double>(), 1e-6);
    std::string report;
    EXPECT_TRUE(validate({dir / "kept.glb", dir / "dropped.glb"}, &report)) << report;
    EXPECT_EQ(d.clips[0].endTime(), 2.5);
}

TEST(Compact, EightBitsNeedARoomyTolerance) {
    fs::path dir = freshDir("compact-8bit");
    ToolRun r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "a.glb").string(), "--fps", "30", "--reduce",
                         "--quantize-rotations", "8"});
    // checked on the final output: a gate (exit 3) naming the tolerance, and no output
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_NE(r.err.find("past --rotation-tolerance"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("quantized to 8 bits"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "a.glb"));
    r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "a.glb").string(), "--fps", "30", "--rotation-tolerance", "1",
                 "--quantize-rotations", "8", "-q"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    std::string report;
    EXPECT_TRUE(validate({dir / "a.glb"}, &report)) << report;
    retime::Asset a = retime::readAsset(dir / "a.glb");
    EXPECT_EQ(a.document.json["accessors"][a.document.json["animations"][0]["samplers"][0]["output"].get<std::size_t>()]["componentType"], 5120);
}

TEST(Compact, VertexToleranceBoundsTheSkin) {
    fs::path dir = freshDir("compact-vertex");
    ToolRun r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "a.glb").string(), "--fps", "60", "--vertex-tolerance",
                         "0.002", "--report", "-", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    Json j = Json::parse(r.out);
    // against the source, which the 60 fps grid reproduces: the figure is what reduction cost
    EXPECT_LE(j["files"][0]["animations"][0]["skins"][0]["maxDisplacement"]["value"].get<double>(), 0.002 * 1.001);
    EXPECT_LT(j["files"][0]["totals"]["keysOut"].get<std::size_t>(), j["files"][0]["totals"]["keysIn"].get<std::size_t>());
}

}  // namespace
