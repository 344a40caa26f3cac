// Compact output end to end: every sample reduced and quantized stays valid, within its tolerances, on its
// grid, with its ends and channels, Draco untouched, the same whatever -j; constant and rest channels.
#include <gtest/gtest.h>

#include <fstream>

#include "../../samples/builder.hpp"
#include "retime/impl/deviation.hpp"
#include "retime/format.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/impl/quantize.hpp"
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
    ToolRun r = runTool({"resample", input.string(), "-o", reduced.string(), "--fps", "30", "--reduce",
                         "--quantize-rotations", "16", "--report", "-", "-q", "-j", "1"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    ASSERT_EQ(runTool({"resample", input.string(), "-o", again.string(), "--fps", "30", "--reduce",
                       "--quantize-rotations", "16", "-q", "-j", "2"})
                  .exitCode,
              0);
    EXPECT_EQ(readBytes(reduced), readBytes(again));  // deterministic whatever the thread count

    Json codes = validationCodes({input, reduced});
    EXPECT_EQ(newValidationIssues(codes, input, reduced), std::vector<std::string>{});
    retime::Asset src = retime::readAsset(input), p = retime::readAsset(plain), o = retime::readAsset(reduced);
    EXPECT_EQ(fidelityViolations(src, o), std::vector<std::string>{});  // meshes, Draco, images untouched
    Json report = Json::parse(r.out);
    const Json& file = report["files"][0];
    EXPECT_LE(file["animationBytes"]["out"].get<std::size_t>(),
              retime::readAsset(plain).document.buffers.empty() ? 0u : 1u << 30);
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
            for (float k : t.times)
                EXPECT_TRUE(std::find(full.times.begin(), full.times.end(), k) != full.times.end()) << k;
            // within tolerance (plus quantization for rotations) of the unreduced output
            const double tol = t.rotation ? 0.01 : ch["path"] == "scale" ? 1e-5 : ch["path"] == "weights" ? 1e-4 : 1.0;
            if (ch.contains("reductionDeviation") && ch["path"] != "translation" && ch["path"] != "pointer")
                EXPECT_LE(ch["reductionDeviation"]["value"].get<double>(),
                          tol + (t.rotation ? quantization : 0.0) + 1e-9)
                    << "animation " << a << " channel " << c;
            EXPECT_LE(ch["keys"]["out"].get<std::size_t>(),
                      ch["keys"].value("unreduced", ch["keys"]["out"].get<std::size_t>()));
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Samples, Compact, ::testing::ValuesIn(support::samples()),
                         [](const auto& i) { return i.param.path.stem().string(); });

// Four nodes: a translation channel holding the rest value, a constant rotation off the rest pose, an
// animated rotation, and a constant scale that alone reaches the clip's end. `otherClip`: a second
// animation moves the first node's translation too.
fs::path constantsFile(const fs::path& dir, bool otherClip = false) {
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
        anim["channels"].push_back(
            {{"sampler", anim["samplers"].size() - 1}, {"target", {{"node", node}, {"path", path}}}});
    };
    channel(0, "translation", in, b.floats(tr, "VEC3"));
    channel(1, "rotation", in, b.floats(rh, "VEC4"));
    channel(2, "rotation", in, b.floats(rm, "VEC4"));
    channel(3, "scale", inLong, b.floats(sl, "VEC3"));
    b.push("animations", anim);
    if (otherClip) {
        std::vector<float> moved;
        for (int k = 0; k <= 48; ++k) moved.insert(moved.end(), {1.0f, 2.0f + float(k) / 48, 3.0f});
        Json other = {{"name", "other"},
                      {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}}},
                      {"samplers", {{{"input", in}, {"output", b.floats(moved, "VEC3")}}}}};
        b.push("animations", other);
    }
    const fs::path file = dir / (otherClip ? "constants_two_clips.glb" : "constants.glb");
    retime::writeDocument(b.finish(""), file, {true});
    return file;
}

// Reducing drops a constant channel holding its node's rest value when no other animation of the file moves
// that property (a player then shows the rest value whenever the clip does not move it); where another does,
// only --drop-rest-channels drops it.
TEST(Compact, RestChannelsGoByDefaultWhereNoOtherAnimationMovesTheProperty) {
    fs::path dir = freshDir("compact-rest-default");
    const fs::path in = constantsFile(dir);
    ToolRun r = runTool({"convert", in.string(), "-o", (dir / "a.glb").string(), "--reduce", "--report", "-", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    retime::Asset a = retime::readAsset(dir / "a.glb");
    ASSERT_EQ(a.clips[0].tracks.size(), 3u);  // the rest translation is gone
    EXPECT_EQ(a.clips[0].tracks[0].path, retime::TargetPath::Rotation);
    EXPECT_EQ(a.clips[0].endTime(), 2.5);  // the scale that alone holds the end stays
    EXPECT_TRUE(Json::parse(r.out)["files"][0]["animations"][0]["channels"][0]["dropped"].get<bool>());
    std::string report;
    EXPECT_TRUE(validate({dir / "a.glb"}, &report)) << report;
}

TEST(Compact, ConstantChannelsCollapseAndRestChannelsAnotherAnimationMovesGoOnlyWhenAsked) {
    fs::path dir = freshDir("compact-constants");
    const fs::path in = constantsFile(dir, true);
    ToolRun r = runTool({"convert", in.string(), "-o", (dir / "kept.glb").string(), "--reduce", "--report", "-", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    retime::Asset a = retime::readAsset(dir / "kept.glb");
    ASSERT_EQ(a.clips[0].tracks.size(), 4u);
    EXPECT_EQ(a.clips[0].tracks[0].keyCount(), 1u);  // constant: one key
    EXPECT_EQ(a.clips[0].tracks[1].keyCount(), 1u);
    EXPECT_GT(a.clips[0].tracks[2].keyCount(), 2u);
    EXPECT_EQ(a.clips[0].tracks[3].times, (std::vector<float>{2.5f}));  // alone it holds the clip's end
    EXPECT_TRUE(Json::parse(r.out)["files"][0]["animations"][0]["channels"][0]["constant"].get<bool>());

    r = runTool(
        {"convert", in.string(), "-o", (dir / "dropped.glb").string(), "--drop-rest-channels", "--report", "-", "-q"});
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

// Rebuilt samplers say only what differs from glTF's defaults, and channels whose keys come out equal
// share one sampler: three nodes hold the same constant scale, a fourth a STEP rotation.
TEST(Compact, RebuiltSamplersAreSharedAndOmitTheDefaultInterpolation) {
    fs::path dir = freshDir("compact-samplers");
    samples::Builder b;
    for (const char* name : {"a", "b", "c", "d"}) b.push("nodes", {{"name", name}});
    b.json["scenes"] = {{{"nodes", {0, 1, 2, 3}}}};
    b.json["scene"] = 0;
    std::vector<float> t, scale, turn;
    for (int k = 0; k <= 24; ++k) {
        t.push_back(float(k / 24.0));
        scale.insert(scale.end(), {2.0f, 2.0f, 2.0f});
        const double a = 0.5 * std::sin(k / 24.0 * 3);
        turn.insert(turn.end(), {float(std::sin(a / 2)), 0.0f, 0.0f, float(std::cos(a / 2))});
    }
    const int in = b.floats(t, "SCALAR", true);
    Json anim = {{"name", "clip"}, {"channels", Json::array()}, {"samplers", Json::array()}};
    auto channel = [&](int node, const char* path, int output, const char* interpolation) {
        anim["samplers"].push_back({{"input", in}, {"output", output}, {"interpolation", interpolation}});
        anim["channels"].push_back(
            {{"sampler", anim["samplers"].size() - 1}, {"target", {{"node", node}, {"path", path}}}});
    };
    for (int node = 0; node < 3; ++node) channel(node, "scale", b.floats(scale, "VEC3"), "LINEAR");
    channel(3, "rotation", b.floats(turn, "VEC4"), "STEP");
    b.push("animations", anim);
    const fs::path in_ = dir / "in.glb";
    retime::writeDocument(b.finish(""), in_, {true});
    for (const std::vector<std::string>& how :
         {std::vector<std::string>{"--reduce"}, std::vector<std::string>{"--reduce", "--compress", "meshopt"}}) {
        const fs::path out = dir / (how.size() > 1 ? "compressed.glb" : "reduced.glb");
        std::vector<std::string> args{"convert", in_.string(), "-o", out.string(), "-q"};
        args.insert(args.end(), how.begin(), how.end());
        ToolRun r = runTool(args);
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const Json j = retime::readDocument(out).json;
        const Json& samplers = j["animations"][0]["samplers"];
        ASSERT_EQ(samplers.size(), 2u) << samplers.dump();  // the three scales share one
        EXPECT_FALSE(samplers[0].contains("interpolation")) << samplers[0].dump();
        EXPECT_EQ(samplers[1]["interpolation"], "STEP");
        const Json& channels = j["animations"][0]["channels"];
        ASSERT_EQ(channels.size(), 4u);
        for (int c = 0; c < 3; ++c) EXPECT_EQ(channels[std::size_t(c)]["sampler"], 0);
        std::string report;
        EXPECT_TRUE(validate({out}, &report)) << report;
    }
}

TEST(Compact, EightBitsNeedARoomyTolerance) {
    fs::path dir = freshDir("compact-8bit");
    ToolRun r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "a.glb").string(), "--fps",
                         "30", "--reduce", "--quantize-rotations", "8"});
    // checked on the final output: a gate (exit 3) naming the bound, and no output. The arm is skinned, so
    // plain --reduce is bound by its vertices, which 8-bit rotations move too far.
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_NE(r.err.find("exceeds the default vertex bound of --reduce"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("quantized to 8 bits"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "a.glb"));
    r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "a.glb").string(), "--fps", "30",
                 "--rotation-tolerance", "1", "--quantize-rotations", "8", "-q"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    std::string report;
    EXPECT_TRUE(validate({dir / "a.glb"}, &report)) << report;
    retime::Asset a = retime::readAsset(dir / "a.glb");
    EXPECT_EQ(a.document.json["accessors"][a.document.json["animations"][0]["samplers"][0]["output"].get<std::size_t>()]
                             ["componentType"],
              5120);
}

// A centimetre scene brought to metres the other way round: the root scaled 200, the hips translating by
// local amounts that are centimetres in the world.
fs::path scaledRootFile(const fs::path& dir) {
    samples::Builder b;
    b.push("nodes", {{"name", "root"}, {"scale", {200.0, 200.0, 200.0}}, {"children", {1}}});
    b.push("nodes", {{"name", "hips"}});
    b.json["scenes"] = {{{"nodes", {0}}}};
    b.json["scene"] = 0;
    std::vector<float> t, tv;
    for (int k = 0; k <= 48; ++k) {
        t.push_back(float(k / 24.0));
        tv.insert(tv.end(), {float(1e-4 * std::sin(k * 0.7)), float(5e-3 + 2e-5 * std::cos(k * 0.3)), 0.0f});
    }
    Json anim = {{"name", "sway"}, {"channels", Json::array()}, {"samplers", Json::array()}};
    anim["samplers"].push_back({{"input", b.floats(t, "SCALAR", true)}, {"output", b.floats(tv, "VEC3")}});
    anim["channels"].push_back({{"sampler", 0}, {"target", {{"node", 1}, {"path", "translation"}}}});
    b.push("animations", anim);
    retime::writeDocument(b.finish(""), dir / "scaled_root.glb", {true});
    return dir / "scaled_root.glb";
}

TEST(Compact, TranslationTolerancesAreInWorldUnits) {
    fs::path dir = freshDir("compact-world");
    const fs::path in = scaledRootFile(dir);
    // 0.001 world units is 5e-6 local: the 1e-4 local sway (0.02 in the world) must stay
    ToolRun r = runTool({"convert", in.string(), "-o", (dir / "a.glb").string(), "--reduce", "--translation-tolerance",
                         "0.001", "--report", "-", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json ch = Json::parse(r.out)["files"][0]["animations"][0]["channels"][0];
    EXPECT_GT(retime::readAsset(dir / "a.glb").clips[0].tracks[0].keyCount(), 10u);
    const double world = ch["reductionDeviation"]["value"].get<double>();
    EXPECT_LE(world, 0.001 * (1 + 1e-9)) << ch.dump();
    EXPECT_GT(world, 0.0);
    // the figure is in world units, the local one beside it
    EXPECT_EQ(ch["reductionDeviation"]["worldScale"].get<double>(), 200.0);
    EXPECT_NEAR(ch["reductionDeviation"]["localValue"].get<double>() * 200.0, world, world * 1e-6);
    // checked independently: the output's local translation within 0.001 / 200 of the source's
    retime::Asset src = retime::readAsset(in), out = retime::readAsset(dir / "a.glb");
    EXPECT_LE(retime::measureDeviation(src.clips[0].tracks[0], out.clips[0].tracks[0], retime::TimeMap{}).max * 200.0,
              0.001 * (1 + 1e-6));
    // a tolerance of 0.05 world units lets the 0.02 sway go: the channel holds still
    r = runTool(
        {"convert", in.string(), "-o", (dir / "b.glb").string(), "--reduce", "--translation-tolerance", "0.05", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_LE(retime::readAsset(dir / "b.glb").clips[0].tracks[0].keyCount(), 2u);
    std::string report;
    EXPECT_TRUE(validate({dir / "a.glb", dir / "b.glb"}, &report)) << report;
}

TEST(Compact, AGivenToleranceIsAGateOnTheFinalOutput) {
    fs::path dir = freshDir("compact-gate");
    // 16-bit rotations alone round by up to quantizationBound(16) degrees: a tolerance below that fails
    const std::string tight = retime::formatNumber(retime::quantizationBound(16) / 20);
    ToolRun r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "a.glb").string(), "--fps",
                         "30", "--reduce", "--rotation-tolerance", tight, "--quantize-rotations", "16"});
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_NE(r.err.find("past --rotation-tolerance"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "a.glb"));
    // a vertex tolerance far below what 16 bits give, the same: exit 3, no output
    r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "b.glb").string(), "--fps", "30",
                 "--vertex-tolerance", "1e-9", "--quantize-rotations", "16"});
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_NE(r.err.find("exceeds --vertex-tolerance"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "b.glb"));
}

// Reduction never makes the output bigger, and a larger tolerance never makes it bigger either.
TEST_P(Compact, BytesNeverGrowWithTheTolerance) {
    const fs::path input = GetParam().path;
    fs::path dir = freshDir("compact-ladder-" + input.stem().string());
    auto bytes = [&](std::vector<std::string> options) {
        std::vector<std::string> args = {
            "resample", input.string(), "-o", (dir / "o.glb").string(), "--fps", "30", "--report", "-", "-q"};
        args.insert(args.end(), options.begin(), options.end());
        ToolRun r = runTool(args);
        EXPECT_EQ(r.exitCode, 0) << r.err;
        return r.exitCode ? std::size_t(0) : Json::parse(r.out)["files"][0]["animationBytes"]["out"].get<std::size_t>();
    };
    const std::size_t plain = bytes({});
    std::size_t last = plain;
    for (const char* degrees : {"0.001", "0.01", "0.1", "1", "10"}) {
        const std::size_t b = bytes({"--reduce", "--rotation-tolerance", degrees, "--translation-tolerance", degrees,
                                     "--scale-tolerance", degrees, "--weights-tolerance", degrees});
        EXPECT_LE(b, last) << "tolerance " << degrees;
        last = b;
    }
    std::size_t lastQuantized = bytes({"--quantize-rotations", "16"});
    EXPECT_LE(lastQuantized, plain);
    for (const char* degrees : {"0.01", "0.1", "1", "10"}) {
        const std::size_t b = bytes({"--reduce", "--quantize-rotations", "16", "--rotation-tolerance", degrees});
        EXPECT_LE(b, lastQuantized) << "16 bits, rotation tolerance " << degrees;
        lastQuantized = b;
    }
}

// A vertex tolerance means what it says: on every skinned sample, at three tolerances, plain and
// compressed, the compacted pose strays between half the bound and the bound (the search goes on to 80%
// where it can), or the report says the output is at its floor (more tolerance would save nothing).
TEST(Compact, AVertexToleranceIsUsedAndNeverPassed) {
    int measured = 0, used = 0;
    for (const Sample& sample : support::samples()) {
        for (const char* tolerance : {"0.05%", "0.2%", "1%"})
            for (bool compress : {false, true}) {
                const fs::path dir = freshDir("compact-used-" + sample.path.stem().string());
                std::vector<std::string> args{"convert",  sample.path.string(),
                                              "-o",       (dir / "out.glb").string(),
                                              "--reduce", "--vertex-tolerance",
                                              tolerance,  "--report",
                                              "-",        "-q"};
                if (compress) args.insert(args.end(), {"--compress", "meshopt"});
                const std::string what =
                    sample.path.filename().string() + " at " + tolerance + (compress ? " compressed" : "");
                ToolRun r = runTool(args);
                ASSERT_EQ(r.exitCode, 0) << what << ": " << r.err;
                const Json report = Json::parse(r.out);
                for (const Json& a : report["files"][0]["animations"]) {
                    if (!a.contains("compactionVertexDeviation")) continue;
                    for (const Json& skin : a["compactionVertexDeviation"]) {
                        const double fraction = skin["fraction"].get<double>();
                        ++measured;
                        EXPECT_LE(fraction, 1.0 + 1e-9) << what << ": " << skin.dump();
                        EXPECT_NEAR(fraction, skin["value"].get<double>() / skin["limit"].get<double>(), 1e-9) << what;
                        if (!skin["atFloor"].get<bool>()) {
                            EXPECT_GE(fraction, 0.5) << what << ": " << skin.dump();
                            ++used;
                        }
                    }
                }
            }
    }
    EXPECT_GT(measured, 0);
    EXPECT_GT(used, 0);  // not every output at its floor
}

TEST(Compact, VertexToleranceBoundsTheSkin) {
    fs::path dir = freshDir("compact-vertex");
    ToolRun r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "a.glb").string(), "--fps",
                         "60", "--vertex-tolerance", "0.002", "--report", "-", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    Json j = Json::parse(r.out);
    // against the source, which the 60 fps grid reproduces: the figure is what reduction cost
    EXPECT_LE(j["files"][0]["animations"][0]["skins"][0]["maxDisplacement"]["value"].get<double>(), 0.002 * 1.001);
    EXPECT_LT(j["files"][0]["totals"]["keysOut"].get<std::size_t>(),
              j["files"][0]["totals"]["keysIn"].get<std::size_t>());
}

}  // namespace
