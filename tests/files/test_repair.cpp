// What converters write and validators refuse, through the built tool: a node hierarchy with a cycle (or a
// node with two parents) refused by every command before it writes anything and listed by inspect; clips
// whose key times start before 0 or are not finite refused with every broken clip named and both ways out,
// and with --repair moved to start at 0 or rid of the channels whose times say nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "../../samples/builder.hpp"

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
                    "it; select the other clips with --animation"))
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
