// What converters write and validators refuse, through the built tool: a node hierarchy with a cycle (or a
// node with two parents) refused by every command before it writes anything and listed by inspect; clips
// whose key times start before 0 or are not finite refused with every broken clip named and both ways out,
// and with --repair moved to start at 0 or rid of the channels whose times say nothing, or with --repair-times
// given times k / FPS; skin weights that do not sum to 1, inverse bind matrices off the affine row and
// animated nodes with a matrix listed by inspect, passed through untouched, and with --repair mended.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "../../samples/builder.hpp"

#include "retime/impl/decode.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "support.hpp"

using namespace support;
using retime::Json;

namespace {

std::size_t lines(const std::string& s) { return std::size_t(std::count(s.begin(), s.end(), '\n')); }

bool has(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

// One clip: a translation of node 0 ('hips') at `hipsTimes` and a rotation of node 1 ('arm') at `armTimes`.
struct ClipSpec {
    std::string name;
    std::vector<float> hipsTimes, armTimes;
};

// The values clipsFile gives a clip's channels: the hips move along X, the arm turns about X.
std::vector<float> moves(std::size_t keys) {
    std::vector<float> v;
    for (std::size_t k = 0; k < keys; ++k) v.insert(v.end(), {0.1f * float(k), 0, 0});
    return v;
}
std::vector<float> turns(std::size_t keys) {
    std::vector<float> v;
    for (std::size_t k = 0; k < keys; ++k) {
        const float half = 0.2f * float(k);
        v.insert(v.end(), {std::sin(half), 0, 0, std::cos(half)});
    }
    return v;
}

// A file of two nodes, 'hips' with child 'arm', and the clips; times that are not all finite get no
// min/max (JSON has no NaN), as a converter that computed none would write them.
samples::Builder clipsFile(const std::vector<ClipSpec>& clips) {
    samples::Builder b;
    b.push("nodes", {{"name", "hips"}, {"children", {1}}});
    b.push("nodes", {{"name", "arm"}, {"translation", {0, 1, 0}}});
    b.json["scenes"] = {{{"nodes", {0}}}};
    b.json["scene"] = 0;
    auto times = [&](const std::vector<float>& t) {
        const bool finite = std::all_of(t.begin(), t.end(), [](float s) { return std::isfinite(s); });
        return b.floats(t, "SCALAR", finite);
    };
    for (const ClipSpec& c : clips) {
        const int hi = times(c.hipsTimes), ho = b.floats(moves(c.hipsTimes.size()), "VEC3");
        const int ai = times(c.armTimes), ao = b.floats(turns(c.armTimes.size()), "VEC4");
        b.push("animations", {{"name", c.name},
                              {"samplers", {{{"input", hi}, {"output", ho}}, {{"input", ai}, {"output", ao}}}},
                              {"channels",
                               {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
                                {{"sampler", 1}, {"target", {{"node", 1}, {"path", "rotation"}}}}}}});
    }
    return b;
}

fs::path write(samples::Builder b, const fs::path& path) {
    retime::writeDocument(b.finish(""), path, {true});
    return path;
}

const float kNaN = std::numeric_limits<float>::quiet_NaN(), kInf = std::numeric_limits<float>::infinity();

// Every command that reads a file, each with its own output path under `dir`.
std::vector<std::pair<std::vector<std::string>, fs::path>> everyCommand(const fs::path& in, const fs::path& dir) {
    const std::string i = in.string();
    return {{{"convert", i, "-o", (dir / "c.glb").string()}, dir / "c.glb"},
            {{"resample", i, "--fps", "30", "-o", (dir / "r.glb").string()}, dir / "r.glb"},
            {{"resample", i, "--fps", "30", "-o", (dir / "p.glb").string(), "--report-html", (dir / "p.html").string()},
             dir / "p.glb"},
            {{"tracks", "export", i, "-o", (dir / "t.csv").string()}, dir / "t.csv"},
            {{"plot", i, "-o", (dir / "plot.svg").string()}, dir / "plot.svg"},
            {{"preview", i, "-o", (dir / "view.html").string()}, dir / "view.html"}};
}

TEST(BrokenHierarchy, ACycleIsOneRefusalFromEveryCommandBeforeAnythingIsWritten) {
    const fs::path dir = freshDir("repair-cycle");
    samples::Builder b = clipsFile({{"walk", {0, 0.5f, 1}, {0, 0.5f, 1}}});
    b.json["nodes"][0].erase("children");
    b.json["nodes"][1]["children"] = {2};
    b.push("nodes", {{"name", "hand"}, {"children", {1}}});  // arm -> hand -> arm, under nothing
    const fs::path in = write(b, dir / "cycle.glb");
    for (const auto& [args, output] : everyCommand(in, dir)) {
        const ToolRun r = runTool(args);
        EXPECT_EQ(r.exitCode, 4) << args[0] << ": " << r.err;
        EXPECT_EQ(lines(r.err), 1u) << r.err;
        EXPECT_TRUE(has(r.err, "error: " + in.string() +
                                   ": the node hierarchy has a cycle (node 1 'arm' -> node 2 'hand' -> node 1 'arm')"))
            << r.err;
        EXPECT_TRUE(has(r.err, "the file's node hierarchy must be fixed")) << r.err;
        EXPECT_FALSE(fs::exists(output)) << output;
        EXPECT_FALSE(fs::exists(dir / "p.html"));
    }
    // inspect lists it and answers the rest
    ToolRun r = runTool({"inspect", in.string()});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(
        has(r.out, "    - error: the node hierarchy has a cycle (node 1 'arm' -> node 2 'hand' -> node 1 'arm')"))
        << r.out;
    EXPECT_TRUE(has(r.out, "walk")) << r.out;
    r = runTool({"inspect", in.string(), "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json facts = Json::parse(r.out);
    ASSERT_EQ(facts["problems"].size(), 1u) << r.out;
    const Json& p = facts["problems"][0];
    EXPECT_EQ(p["severity"], "error");
    EXPECT_EQ(p["code"], "NODE_LOOP");
    EXPECT_EQ(p["pointer"], "/nodes/1/children");
    EXPECT_TRUE(p["fix"].is_null());
    EXPECT_EQ(facts["warnings"], Json::array());
    EXPECT_EQ(facts["animations"][0]["channels"], 2);
}

TEST(BrokenHierarchy, ANodeWithTwoParentsIsRefusedAndListed) {
    const fs::path dir = freshDir("repair-two-parents");
    samples::Builder b = clipsFile({{"walk", {0, 0.5f, 1}, {0, 0.5f, 1}}});
    b.push("nodes", {{"name", "spare"}, {"children", {1}}});
    b.json["scenes"][0]["nodes"] = {0, 2};
    const fs::path in = write(b, dir / "two.glb");
    const std::string why = "node 1 'arm' is a child of both node 0 'hips' and node 2 'spare'";
    for (const auto& [args, output] : everyCommand(in, dir)) {
        const ToolRun r = runTool(args);
        EXPECT_EQ(r.exitCode, 4) << args[0] << ": " << r.err;
        EXPECT_TRUE(has(r.err, why)) << r.err;
        EXPECT_FALSE(fs::exists(output)) << output;
    }
    const ToolRun r = runTool({"inspect", in.string(), "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json facts = Json::parse(r.out);
    ASSERT_EQ(facts["problems"].size(), 1u) << r.out;
    EXPECT_EQ(facts["problems"][0]["code"], "NODE_PARENT_OVERRIDE");
    EXPECT_TRUE(has(facts["problems"][0]["message"].get<std::string>(), why));
}

// Clip 0 starts before 0 (as assimp writes an FBX take), clip 1 has a translation whose times are not
// numbers (a DirectX .x file without ticks per second), clip 2 is fine.
samples::Builder brokenClips() {
    return clipsFile({{"take", {-0.5f, 0, 0.5f}, {-0.25f, 0.25f, 0.75f}},
                      {"ticks", {kNaN, kInf, kInf}, {0, 0.5f, 1}},
                      {"walk", {0, 0.5f, 1}, {0, 0.5f, 1}}});
}

TEST(BrokenKeyTimes, TheRefusalNamesEveryBrokenClipAndBothWaysOut) {
    const fs::path dir = freshDir("repair-times-refused");
    const fs::path in = write(brokenClips(), dir / "in.glb");
    for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
             {"convert", in.string(), "-o", (dir / "c.glb").string()},
             {"resample", in.string(), "--fps", "30", "-o", (dir / "c.glb").string()}}) {
        const ToolRun r = runTool(args);
        EXPECT_EQ(r.exitCode, 4) << r.err;
        EXPECT_EQ(lines(r.err), 1u) << r.err;
        EXPECT_TRUE(has(
            r.err, "error: " + in.string() +
                       ": animation 0 'take' starts at -0.5 s; animation 1 'ticks': 1 of its 2 channels have key times "
                       "that are not finite (3 keys)"))
            << r.err;
        EXPECT_TRUE(has(
            r.err,
            "--repair moves a clip that starts before 0 to start at 0 and drops channels whose times are not finite"))
            << r.err;
        // convert plays every clip as stored: it has no --animation to offer
        EXPECT_EQ(has(r.err, "or select only the other clips with --animation: walk"), args[0] == "resample") << r.err;
        EXPECT_FALSE(fs::exists(dir / "c.glb"));
    }
    // the other way out works as it says
    const ToolRun r = runTool(
        {"resample", in.string(), "--fps", "30", "--animation", "walk", "-o", (dir / "walk.glb").string(), "-q"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
}

TEST(BrokenKeyTimes, InspectListsThemAndAnswers) {
    const fs::path dir = freshDir("repair-times-inspect");
    const fs::path in = write(brokenClips(), dir / "in.glb");
    ToolRun r = runTool({"inspect", in.string()});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(has(r.out,
                    "    - error: animation 0 'take' starts at -0.5 s; glTF key times are never negative (--repair "
                    "moves the clip to start at 0)"))
        << r.out;
    EXPECT_TRUE(has(r.out,
                    "    - error: animation 1 'ticks': 1 of its 2 channels have key times that are not finite (3 keys; "
                    "channels 0); --repair drops those channels"))
        << r.out;
    r = runTool({"inspect", in.string(), "--json", "--channels"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json facts = Json::parse(r.out);
    std::vector<std::string> codes;
    for (const Json& p : facts["problems"]) codes.push_back(p["code"]);
    EXPECT_NE(std::find(codes.begin(), codes.end(), "ACCESSOR_ANIMATION_INPUT_NEGATIVE"), codes.end()) << r.out;
    EXPECT_NE(std::find(codes.begin(), codes.end(), "ACCESSOR_INVALID_FLOAT"), codes.end()) << r.out;
    for (const Json& p : facts["problems"])
        if (p["severity"] == "error") EXPECT_EQ(p["fix"], "--repair") << p.dump();
    EXPECT_DOUBLE_EQ(facts["animations"][0]["start"].get<double>(), -0.5);  // as stored
    EXPECT_EQ(facts["animations"][1]["channelList"].size(), 1u);            // the arm; the hips' times say nothing
    EXPECT_TRUE(facts["warnings"].is_array());
}

TEST(BrokenKeyTimes, RepairMovesTheClipToZeroAndDropsChannelsWithoutTimes) {
    const fs::path dir = freshDir("repair-times-repaired");
    const fs::path in = write(brokenClips(), dir / "in.glb");
    ToolRun r = runTool(
        {"convert", in.string(), "--repair", "-o", (dir / "c.glb").string(), "--report", (dir / "c.json").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(has(r.err,
                    "repaired: 1 channel dropped: 3 key times not finite, key times moved 0.5 s later so that the clip "
                    "starts at 0"))
        << r.err;
    const retime::Asset out = retime::readAsset(dir / "c.glb");
    ASSERT_EQ(out.clips.size(), 3u);
    // every channel of the clip by the same amount, values untouched
    EXPECT_EQ(out.clips[0].tracks[0].times, (std::vector<float>{0, 0.5f, 1}));
    EXPECT_EQ(out.clips[0].tracks[1].times, (std::vector<float>{0.25f, 0.75f, 1.25f}));
    EXPECT_EQ(out.clips[0].tracks[0].values, moves(3));
    EXPECT_EQ(out.clips[0].tracks[1].values, turns(3));
    ASSERT_EQ(out.clips[1].tracks.size(), 1u);  // the hips channel is gone, the arm's kept
    EXPECT_EQ(out.clips[1].tracks[0].node, 1);
    EXPECT_EQ(out.clips[2].tracks[0].times, (std::vector<float>{0, 0.5f, 1}));
    const Json report = Json::parse(slurp(dir / "c.json"));
    const Json& take = report["files"][0]["animations"][0]["channels"];
    EXPECT_DOUBLE_EQ(take[1]["repairs"]["timeShift"].get<double>(), 0.5);
    const Json& hips = report["files"][0]["animations"][1]["channels"][0];
    EXPECT_EQ(hips["repairs"]["nonFiniteTimes"], 3);
    EXPECT_EQ(hips["repairs"]["dropped"], true);
    EXPECT_EQ(hips["keys"]["out"], 0);
    std::string validation;
    EXPECT_TRUE(validate({dir / "c.glb"}, &validation)) << validation;

    // resampled, reduced and with the page: the same repairs, the page saying so
    r = runTool({"resample", in.string(), "--repair", "--fps", "30", "--reduce", "-o", (dir / "r.glb").string(),
                 "--report-html", (dir / "r.html").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const retime::Asset resampled = retime::readAsset(dir / "r.glb");
    EXPECT_EQ(resampled.clips[0].startTime(), 0.0);
    EXPECT_FLOAT_EQ(float(resampled.clips[0].endTime()), 1.25f);
    EXPECT_EQ(resampled.clips[1].tracks.size(), 1u);
    EXPECT_TRUE(has(slurp(dir / "r.html"), "key times moved 0.5 s later so that the clip starts at 0")) << r.err;
    EXPECT_TRUE(validate({dir / "r.glb"}, &validation)) << validation;

    // a clip whose every channel has times that say nothing leaves nothing to repair
    const fs::path hopeless =
        write(clipsFile({{"ticks", {kNaN, kInf}, {kNaN, kInf}}, {"walk", {0, 1}, {0, 1}}}), dir / "hopeless.glb");
    r = runTool({"resample", hopeless.string(), "--fps", "30", "--repair", "-o", (dir / "h.glb").string()});
    EXPECT_EQ(r.exitCode, 4) << r.err;
    EXPECT_TRUE(has(r.err,
                    "animation 0 'ticks': the key times of every channel are not finite, so --repair leaves nothing of "
                    "it; --repair-times FPS rebuilds them as k / FPS, or select the other clips with --animation"))
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "h.glb"));
}

}  // namespace

namespace {

TEST(InspectAnswers, EveryFileItCanParseIsListedNotRefused) {
    const fs::path dir = freshDir("inspect-answers");
    auto problemsOf = [](const fs::path& in) {
        const ToolRun r = runTool({"inspect", in.string(), "--json"});
        EXPECT_EQ(r.exitCode, 0) << r.err;
        return r.exitCode == 0 ? Json::parse(r.out)["problems"] : Json::array();
    };
    // a buffer file that is not there: the channels reading it say so
    {
        samples::Builder b = clipsFile({{"walk", {0, 0.5f, 1}, {0, 0.5f, 1}}});
        const retime::Document doc = b.finish("gone.bin");
        std::ofstream(dir / "gone.gltf") << doc.json.dump();
        const Json problems = problemsOf(dir / "gone.gltf");
        ASSERT_FALSE(problems.empty());
        EXPECT_EQ(problems[0]["code"], "BUFFER_UNREADABLE") << problems.dump();
        EXPECT_EQ(problems[0]["pointer"], "/buffers/0");
        EXPECT_EQ(runTool({"convert", (dir / "gone.gltf").string(), "-o", (dir / "gone.glb").string()}).exitCode, 4);
    }
    // a rotation key that is not a number: --repair is the way out, and says so
    {
        samples::Builder b = clipsFile({{"walk", {0, 0.5f, 1}, {0, 0.5f, 1}}});
        const std::size_t at =
            b.json["bufferViews"][3]["byteOffset"].get<std::size_t>() + 16;  // key 1 of the arm's rotation
        std::memcpy(b.buffers[0].data() + at, &kNaN, 4);
        const Json problems = problemsOf(write(b, dir / "nan.glb"));
        ASSERT_EQ(problems.size(), 1u) << problems.dump();
        EXPECT_EQ(problems[0]["code"], "ANIMATION_CHANNEL_INVALID");
        EXPECT_EQ(problems[0]["pointer"], "/animations/0/channels/1");
        EXPECT_EQ(problems[0]["fix"], "--repair");
        EXPECT_TRUE(has(problems[0]["message"].get<std::string>(), "has a non-finite value (--repair replaces"))
            << problems.dump();
    }
    // JSON of the wrong shape: named by its pointer, nothing read past it
    {
        samples::Builder b = clipsFile({{"walk", {0, 0.5f, 1}, {0, 0.5f, 1}}});
        b.json["animations"][0]["channels"][0]["target"]["node"] = "0";
        const Json problems = problemsOf(write(b, dir / "shape.glb"));
        ASSERT_EQ(problems.size(), 1u) << problems.dump();
        EXPECT_EQ(problems[0]["code"], "GLTF_STRUCTURE");
        EXPECT_EQ(problems[0]["pointer"], "/animations/0/channels/0/target/node");
    }
    // bytes that are not glTF at all are still refused, in one line
    std::ofstream(dir / "cut.gltf") << R"({"asset": {"version": "2.0"}, "nodes": [)";
    const ToolRun r = runTool({"inspect", (dir / "cut.gltf").string()});
    EXPECT_EQ(r.exitCode, 4);
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_TRUE(has(r.err, "JSON syntax error")) << r.err;
}

}  // namespace

namespace {

// --repair-times FPS: a channel whose times are not finite gets k / FPS, the other repairs unchanged.
TEST(RepairTimes, ChannelsWithoutTimesGetKOverTheRateGiven) {
    const fs::path dir = freshDir("repair-times-rate");
    const fs::path in = write(clipsFile({{"ticks", {kNaN, kInf, kInf}, {0, 0.5f, 1}}}), dir / "ticks.glb");
    // the refusal names the way out for users who know the rate
    ToolRun r = runTool({"convert", in.string(), "-o", (dir / "refused.glb").string()});
    EXPECT_EQ(r.exitCode, 4) << r.err;
    EXPECT_TRUE(has(r.err, "--repair-times FPS rebuilds their times as k / FPS")) << r.err;
    r = runTool({"inspect", in.string()});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(has(r.out, "--repair-times FPS rebuilds their times as k / FPS")) << r.out;

    r = runTool({"convert", in.string(), "--repair-times", "24", "-o", (dir / "c.glb").string(), "--report",
                 (dir / "c.json").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(has(r.err, "repaired: 1 channel of key times that were not finite retimed k / 24 s")) << r.err;
    const retime::Asset out = retime::readAsset(dir / "c.glb");
    ASSERT_EQ(out.clips[0].tracks.size(), 2u);
    EXPECT_EQ(out.clips[0].tracks[0].times, (std::vector<float>{0.0f, float(1.0 / 24), float(2.0 / 24)}));
    EXPECT_EQ(out.clips[0].tracks[0].values, moves(3));
    EXPECT_EQ(out.clips[0].tracks[1].times, (std::vector<float>{0, 0.5f, 1}));  // had times: kept
    const Json report = Json::parse(slurp(dir / "c.json"));
    EXPECT_EQ(report["files"][0]["animations"][0]["channels"][0]["repairs"]["rebuiltTimesFps"], "24");
    std::string validation;
    EXPECT_TRUE(validate({dir / "c.glb"}, &validation)) << validation;

    // an NTSC rate as its exact ratio; with --repair too the channel is rebuilt, not dropped
    r = runTool({"resample", in.string(), "--repair", "--repair-times", "30000/1001", "--fps", "30", "-o",
                 (dir / "r.glb").string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const retime::Asset resampled = retime::readAsset(dir / "r.glb");
    ASSERT_EQ(resampled.clips[0].tracks.size(), 2u);
    EXPECT_EQ(resampled.clips[0].tracks[0].node, 0);
    EXPECT_FLOAT_EQ(resampled.clips[0].tracks[0].times.back(), float(2 * 1001.0 / 30000));
    EXPECT_TRUE(validate({dir / "r.glb"}, &validation)) << validation;

    // resampled without --repair: the plan and the budget see the rebuilt times, as convert does
    r = runTool(
        {"resample", in.string(), "--repair-times", "24", "--fps", "30", "-o", (dir / "r24.glb").string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const retime::Asset rebuilt = retime::readAsset(dir / "r24.glb");
    ASSERT_EQ(rebuilt.clips[0].tracks.size(), 2u);
    EXPECT_FLOAT_EQ(rebuilt.clips[0].tracks[0].times.back(), float(2.0 / 24));
    EXPECT_TRUE(validate({dir / "r24.glb"}, &validation)) << validation;

    r = runTool({"convert", in.string(), "--repair-times", "0", "-o", (dir / "bad.glb").string()});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(has(r.err, "--repair-times '0' is not a positive rate")) << r.err;
}

// A skinned file as converters write them: weights that do not sum to 1 (float in one primitive,
// normalized bytes in the other), an inverse bind matrix whose last row ends 1.0000001, and the arm
// node, which a rotation channel animates, given by a matrix (translate (0, 1, 0), 90 degrees about Z,
// scale 2).
const std::vector<float> kFloatWeights = {0.5f, 0.4f, 0, 0, 1, 0, 0, 0, 0.6f, 0.6f, 0, 0};
const std::vector<std::uint8_t> kByteWeights = {100, 100, 0, 0, 255, 0, 0, 0, 200, 100, 0, 0};

samples::Builder converterSkin() {
    samples::Builder b = clipsFile({{"wave", {0, 0.5f, 1}, {0, 0.5f, 1}}});
    b.json["nodes"][1].erase("translation");
    b.json["nodes"][1]["matrix"] = {0, 2, 0, 0, -2, 0, 0, 0, 0, 0, 2, 0, 0, 1, 0, 1};
    const std::vector<float> ibm = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0,  0, 1,
                                    1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1.0000001f};
    const int ibmAccessor = b.floats(ibm, "MAT4");
    b.push("skins", {{"joints", {0, 1}}, {"inverseBindMatrices", ibmAccessor}});
    const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const std::vector<std::uint8_t> joints = {0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0};
    Json primitives = Json::array();
    for (int p = 0; p < 2; ++p) {
        const int pos = b.floats(positions, "VEC3", true, 34962);
        const int j = b.accessor(b.view(joints.data(), joints.size(), 34962), 0, 5121, 3, "VEC4");
        const int w =
            p == 0 ? b.floats(kFloatWeights, "VEC4", false, 34962)
                   : b.accessor(b.view(kByteWeights.data(), kByteWeights.size(), 34962), 0, 5121, 3, "VEC4", true);
        primitives.push_back({{"attributes", {{"POSITION", pos}, {"JOINTS_0", j}, {"WEIGHTS_0", w}}}});
    }
    b.push("meshes", {{"primitives", primitives}});
    b.push("nodes", {{"name", "body"}, {"mesh", 0}, {"skin", 0}});
    b.json["scenes"][0]["nodes"] = {0, 2};
    return b;
}

std::vector<float> accessorValues(const fs::path& file, const char* pointer) {
    const retime::Document doc = retime::readDocument(file);
    return retime::readAccessor(doc, doc.json[Json::json_pointer(pointer)].get<int>());
}

TEST(RepairDocument, InspectListsWeightsBindRowsAndAnimatedMatrices) {
    const fs::path dir = freshDir("repair-document-inspect");
    const fs::path in = write(converterSkin(), dir / "skin.glb");
    const Json codes = validationCodes({in});
    // Without the validator (tests/validator/node_modules) there is no result to index: fail, not crash.
    ASSERT_TRUE(codes.contains(in.string())) << "the validator did not run: " << codes.dump();
    const Json& errors = codes[in.string()]["errors"];
    for (const char* code :
         {"ACCESSOR_WEIGHTS_NON_NORMALIZED", "ACCESSOR_INVALID_IBM", "ANIMATION_CHANNEL_TARGET_NODE_MATRIX"})
        EXPECT_TRUE(errors.contains(code)) << codes.dump();
    const ToolRun r = runTool({"inspect", in.string(), "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json problems = Json::parse(r.out)["problems"];
    std::map<std::string, Json> byPointer;
    for (const Json& p : problems) byPointer[p["pointer"]] = p;
    const Json& floats = byPointer["/meshes/0/primitives/0/attributes/WEIGHTS_0"];
    EXPECT_EQ(floats["code"], "ACCESSOR_WEIGHTS_NON_NORMALIZED") << problems.dump();
    EXPECT_EQ(floats["severity"], "warning");
    EXPECT_EQ(floats["fix"], "--repair");
    EXPECT_TRUE(has(floats["message"].get<std::string>(),
                    "mesh 0 primitive 0: 2 of its 3 vertices have skin weights that do not sum to 1 (vertex 0 the "
                    "first); players normalize them on load, --repair writes them normalized"))
        << floats.dump();
    EXPECT_TRUE(has(byPointer["/meshes/0/primitives/1/attributes/WEIGHTS_0"]["message"].get<std::string>(),
                    "2 of its 3 vertices"));
    const Json& ibm = byPointer["/skins/0/inverseBindMatrices"];
    EXPECT_EQ(ibm["code"], "ACCESSOR_INVALID_IBM");
    EXPECT_TRUE(has(ibm["message"].get<std::string>(),
                    "skin 0: 1 inverse bind matrices have a last row that is not exactly (0, 0, 0, 1); --repair "
                    "writes the exact row"))
        << ibm.dump();
    const Json& matrix = byPointer["/nodes/1/matrix"];
    EXPECT_EQ(matrix["code"], "ANIMATION_CHANNEL_TARGET_NODE_MATRIX");
    EXPECT_TRUE(has(matrix["message"].get<std::string>(), "node 1 'arm' is animated but has a matrix")) << matrix;
    EXPECT_EQ(matrix["fix"], "--repair");
}

TEST(RepairDocument, WithoutRepairMeshDataPassesThroughUntouched) {
    const fs::path dir = freshDir("repair-document-untouched");
    const fs::path in = write(converterSkin(), dir / "skin.glb");
    const ToolRun r = runTool({"convert", in.string(), "-o", (dir / "c.glb").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_FALSE(has(r.err, "repaired")) << r.err;
    for (const char* p : {"/meshes/0/primitives/0/attributes/WEIGHTS_0", "/meshes/0/primitives/1/attributes/WEIGHTS_0",
                          "/skins/0/inverseBindMatrices"})
        EXPECT_EQ(accessorValues(dir / "c.glb", p), accessorValues(in, p)) << p;
    EXPECT_TRUE(retime::readDocument(dir / "c.glb").json["nodes"][1].contains("matrix"));
    EXPECT_EQ(newValidationIssues(validationCodes({in, dir / "c.glb"}), in, dir / "c.glb"), std::vector<std::string>{});
}

TEST(RepairDocument, RepairNormalizesWeightsFixesBindRowsAndTakesMatricesApart) {
    const fs::path dir = freshDir("repair-document-repaired");
    const fs::path in = write(converterSkin(), dir / "skin.glb");
    for (const char* command : {"convert", "resample"}) {
        const fs::path out = dir / (std::string(command) + ".glb"), json = dir / (std::string(command) + ".json");
        std::vector<std::string> args = {command,      in.string(), "--repair",   "-o",
                                         out.string(), "--report",  json.string()};
        if (std::string(command) == "resample")
            args.insert(args.end(), {"--fps", "30", "--report-html", (dir / "page.html").string()});
        const ToolRun r = runTool(args);
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const std::string repaired =
            "repaired: 4 vertices' skin weights normalized to sum to 1, 1 inverse bind matrices given the exact last "
            "row (0, 0, 0, 1), 1 animated node's matrix replaced by its translation, rotation and scale";
        EXPECT_TRUE(has(r.err, repaired)) << r.err;
        std::string validation;
        EXPECT_TRUE(validate({out}, &validation)) << validation;
        // float weights scaled by 1 / sum (as GLTFLoader does), the bytes to exactly 255 units
        const std::vector<float> w0 = accessorValues(out, "/meshes/0/primitives/0/attributes/WEIGHTS_0");
        const double scale = 1.0 / (0.5 + double(0.4f));
        EXPECT_EQ(w0, (std::vector<float>{float(0.5 * scale), float(double(0.4f) * scale), 0, 0, 1, 0, 0, 0, 0.5f, 0.5f,
                                          0, 0}));
        const retime::Document doc = retime::readDocument(out);
        const std::vector<float> w1 = accessorValues(out, "/meshes/0/primitives/1/attributes/WEIGHTS_0");
        ASSERT_EQ(w1.size(), 12u);
        for (std::size_t v = 0; v < 3; ++v) {
            long units = 0;
            for (std::size_t c = 0; c < 4; ++c) units += std::lround(w1[4 * v + c] * 255.0);
            EXPECT_EQ(units, 255) << v;
        }
        EXPECT_EQ(std::lround(w1[8] * 255.0), 170);  // 200 / 300 of 255
        EXPECT_EQ(std::lround(w1[9] * 255.0), 85);
        const std::vector<float> ibm = accessorValues(out, "/skins/0/inverseBindMatrices");
        ASSERT_EQ(ibm.size(), 32u);
        EXPECT_EQ(ibm[31], 1.0f);
        EXPECT_EQ(ibm[29], -1.0f);
        const Json& arm = doc.json["nodes"][1];
        EXPECT_FALSE(arm.contains("matrix")) << arm.dump();
        EXPECT_EQ(arm["translation"], (Json{0, 1, 0}));
        EXPECT_NEAR(arm["rotation"][2].get<double>(), std::sqrt(0.5), 1e-12);
        EXPECT_NEAR(arm["rotation"][3].get<double>(), std::sqrt(0.5), 1e-12);
        EXPECT_EQ(arm["scale"], (Json{2, 2, 2}));
        const Json report = Json::parse(slurp(json));
        EXPECT_EQ(report["files"][0]["repairs"]["normalizedWeights"], 4) << report.dump();
        EXPECT_EQ(report["files"][0]["repairs"]["inverseBindRows"], 1);
        EXPECT_EQ(report["files"][0]["repairs"]["matrixNodes"], 1);
    }
    EXPECT_TRUE(has(slurp(dir / "page.html"), "4 vertices&#39; skin weights normalized") ||
                has(slurp(dir / "page.html"), "4 vertices' skin weights normalized"));
}

}  // namespace
