// Using the tool from scripts and pipelines: clear answers to mistakes, pipes, shards, manifests.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <map>
#include <set>

#include "retime/document.hpp"
#include "retime/manifest.hpp"
#include "support.hpp"

using namespace support;
using retime::Json;

namespace {

std::size_t lines(const std::string& s) { return std::size_t(std::count(s.begin(), s.end(), '\n')); }

void expectUsage(const std::vector<std::string>& args, const std::string& message) {
    ToolRun r = runTool(args);
    std::string shown;
    for (const auto& a : args) shown += a + " ";
    EXPECT_EQ(r.exitCode, 2) << shown << "\n" << r.err;
    EXPECT_EQ(lines(r.err), 1u) << shown << "\n" << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << shown << "\nexpected: " << message << "\ngot: " << r.err;
}

TEST(Scripting, MistakesGetSuggestions) {
    const std::string arm = (samplesDir() / "arm.gltf").string();
    expectUsage({"resampel", arm}, "unknown command 'resampel'; did you mean 'resample'?");
    expectUsage({"-v"}, "unknown option '-v'; did you mean '--version'?");
    expectUsage({"resample", arm, "-o", "/tmp/x.glb", "--fsp", "30"},
                "unknown option '--fsp' for resample; did you mean '--fps'?");
    expectUsage({"help", "resampl"}, "unknown command 'resampl'; did you mean 'resample'?");
    expectUsage({"resample", arm, "-o", "/tmp/x.glb", "--fps", "30", "-j", "0"}, "-j must be 1 or more");
    ToolRun r = runTool({"help", "resample"});
    EXPECT_EQ(r.exitCode, 0);
    EXPECT_NE(r.out.find("--fps"), std::string::npos);
    EXPECT_NE(r.out.find("Examples:"), std::string::npos);
}

TEST(Scripting, RepeatableOptionsTakeOneValueEach) {
    fs::path dir = freshDir("scripting-animation");
    ToolRun r =
        runTool({"resample", "--animation", "wave", "--animation", "0", (samplesDir() / "multi_clip.glb").string(),
                 "-o", (dir / "m.glb").string(), "--fps", "60", "--report", "-", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    Json j = Json::parse(r.out);
    EXPECT_TRUE(j["files"][0]["animations"][0]["selected"].get<bool>());
    EXPECT_TRUE(j["files"][0]["animations"][1]["selected"].get<bool>());
    EXPECT_FALSE(j["files"][0]["animations"][2]["selected"].get<bool>());
}

TEST(Scripting, AnimationAndTrimMistakesNameWhatIsThere) {
    const std::string m = (samplesDir() / "multi_clip.glb").string();
    expectUsage({"resample", m, "-o", "/tmp/x.glb", "--fps", "30", "--animation", "WAVE"},
                "no animation named or numbered 'WAVE'; did you mean 'wave'? (the file has 0 'idle', 1 'wave', 2 "
                "'late_start')");
    expectUsage({"resample", m, "-o", "/tmp/x.glb", "--trim", "2.9:"},
                "--trim 2.9: leaves nothing of animation 0 'idle' (0 to 2 s), 2 'late_start' (1.25 to 2.75 s); to "
                "retime only the "
                "others, select them in --animation: wave");
}

TEST(Scripting, OptionsThatWouldBeIgnoredAreRefused) {
    fs::path dir = freshDir("scripting-refused");
    const std::string arm = (samplesDir() / "arm.gltf").string(), m = (samplesDir() / "multi_clip.glb").string();
    expectUsage({"resample", arm, "-o", (dir / "a.glb").string(), "--fps", "30", "--format", "gltf"},
                "--format chooses the format");
    expectUsage({"resample", arm, "-o", (dir / "a.glb").string(), "--fps", "30", "--keep-trim-times"},
                "--keep-trim-times only applies with --trim");
    expectUsage({"resample", arm, m, "-o", (dir / "one.glb").string(), "--fps", "30"},
                "with several inputs -o names a folder, not a .glb file");
    EXPECT_TRUE(fs::is_empty(dir));
    // A trailing slash names a folder, even for one input.
    ToolRun r = runTool({"resample", m, "-o", (dir / "newdir").string() + "/", "--fps", "30", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(fs::is_regular_file(dir / "newdir" / "multi_clip.glb"));
}

TEST(Scripting, StandardInputAndOutput) {
    fs::path dir = freshDir("scripting-pipes");
    const std::string cmd = "'" + toolPath().string() + "' resample - -o - --fps 24 < '" +
                            (samplesDir() / "multi_clip.glb").string() + "' > '" + (dir / "piped.glb").string() +
                            "' 2> '" + (dir / "err.txt").string() + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::ifstream err(dir / "err.txt");
    std::string summary((std::istreambuf_iterator<char>(err)), {});
    EXPECT_NE(summary.find("wrote <stdout>"), std::string::npos) << summary;
    // The same bytes as a run between files.
    ToolRun r = runTool({"resample", (samplesDir() / "multi_clip.glb").string(), "-o", (dir / "file.glb").string(),
                         "--fps", "24", "-q"});
    ASSERT_EQ(r.exitCode, 0);
    EXPECT_EQ(readBytes(dir / "piped.glb"), readBytes(dir / "file.glb"));
    // A .gltf on stdout holds its buffer and images: one self-contained file.
    r = runTool({"convert", (samplesDir() / "arm.gltf").string(), "-o", "-", "--format", "gltf"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    Json j = Json::parse(r.out);
    EXPECT_EQ(j["buffers"][0]["uri"].get<std::string>().rfind("data:", 0), 0u);
    EXPECT_EQ(j["images"][0]["uri"].get<std::string>().rfind("data:image/png;base64,", 0), 0u);
    std::ofstream(dir / "self.gltf") << r.out;
    std::string report;
    EXPECT_TRUE(validate({dir / "piped.glb", dir / "self.gltf"}, &report)) << report;
    expectUsage({"resample", (samplesDir() / "arm.gltf").string(), (samplesDir() / "multi_clip.glb").string(), "-o",
                 "-", "--fps", "30"},
                "takes exactly one input file");
    expectUsage({"resample", (samplesDir() / "arm.gltf").string(), "-o", "-", "--fps", "30", "--report", "-"},
                "cannot both use standard output");
}

std::map<std::string, std::vector<std::uint8_t>> filesUnder(const fs::path& root) {
    std::map<std::string, std::vector<std::uint8_t>> files;
    for (const auto& e : fs::recursive_directory_iterator(root))
        if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = readBytes(e.path());
    return files;
}

fs::path makeInputs(const fs::path& dir) {
    fs::create_directories(dir / "sub");
    for (const char* f : {"arm.gltf", "arm.bin", "arm_albedo.png"}) fs::copy_file(samplesDir() / f, dir / "sub" / f);
    for (const char* f : {"multi_clip.glb", "draco_arm.glb", "strided.glb", "pointer.gltf", "pointer.bin"})
        fs::copy_file(samplesDir() / f, dir / f);
    return dir;
}

TEST(Scripting, ShardsCoverTheListAndMatchOneRun) {
    fs::path dir = freshDir("scripting-shards");
    fs::path in = makeInputs(dir / "in");
    ASSERT_EQ(runTool({"resample", in.string(), "-o", (dir / "whole").string(), "--fps", "30", "-q"}).exitCode, 0);
    std::set<std::string> reported;
    std::size_t total = 0;
    for (int i = 0; i < 3; ++i) {
        ToolRun r = runTool({"resample", in.string(), "-o", (dir / "sharded").string(), "--fps", "30", "--shard",
                             std::to_string(i) + "/3", "--report", "-", "-q"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        Json j = Json::parse(r.out);
        total += j["files"].size();
        for (const Json& f : j["files"])
            EXPECT_TRUE(reported.insert(f["input"].get<std::string>()).second) << "in two shards";
    }
    EXPECT_EQ(total, 5u);
    EXPECT_EQ(filesUnder(dir / "sharded"), filesUnder(dir / "whole"));
    expectUsage({"resample", in.string(), "-o", (dir / "x").string(), "--fps", "30", "--shard", "3/3"}, "is not I/N");
}

// Every variable --shard auto reads, empty (which counts as unset), so that a scheduler running this
// suite leaves its own shard out of these runs; `set` then gives some of them values.
std::vector<std::string> schedulerEnvironment(const std::map<std::string, std::string>& set) {
    std::vector<std::string> env;
    for (const char* name :
         {"SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_MAX", "SLURM_ARRAY_TASK_COUNT",
          "SLURM_ARRAY_TASK_STEP", "CI_NODE_INDEX", "CI_NODE_TOTAL", "CIRCLE_NODE_INDEX", "CIRCLE_NODE_TOTAL",
          "BUILDKITE_PARALLEL_JOB", "BUILDKITE_PARALLEL_JOB_COUNT", "JOB_COMPLETION_INDEX", "RETIME_SHARD_COUNT"})
        env.push_back(std::string(name) + "=" + (set.count(name) ? set.at(name) : ""));
    return env;
}

TEST(Scripting, ShardAutoTakesEachSchedulersShardAndTheirUnionIsOneRun) {
    fs::path dir = freshDir("scripting-shard-auto");
    fs::path in = makeInputs(dir / "in");
    ASSERT_EQ(runTool({"resample", in.string(), "-o", (dir / "whole").string(), "--fps", "30", "-q"}).exitCode, 0);
    const std::map<std::string, std::function<std::map<std::string, std::string>(int)>> schedulers = {
        {"slurm",
         [](int t) {
             return std::map<std::string, std::string>{{"SLURM_ARRAY_TASK_ID", std::to_string(t)},
                                                       {"SLURM_ARRAY_TASK_MIN", "0"},
                                                       {"SLURM_ARRAY_TASK_MAX", "2"},
                                                       {"SLURM_ARRAY_TASK_COUNT", "3"}};
         }},
        {"gitlab",
         [](int t) {
             return std::map<std::string, std::string>{{"CI_NODE_INDEX", std::to_string(t + 1)},
                                                       {"CI_NODE_TOTAL", "3"}};
         }},
        {"circleci",
         [](int t) {
             return std::map<std::string, std::string>{{"CIRCLE_NODE_INDEX", std::to_string(t)},
                                                       {"CIRCLE_NODE_TOTAL", "3"}};
         }},
        {"buildkite",
         [](int t) {
             return std::map<std::string, std::string>{{"BUILDKITE_PARALLEL_JOB", std::to_string(t)},
                                                       {"BUILDKITE_PARALLEL_JOB_COUNT", "3"}};
         }},
        {"kubernetes",
         [](int t) {
             return std::map<std::string, std::string>{{"JOB_COMPLETION_INDEX", std::to_string(t)},
                                                       {"RETIME_SHARD_COUNT", "3"}};
         }},
    };
    for (const auto& [name, vars] : schedulers) {
        const fs::path out = dir / name;
        std::set<std::string> reported;
        for (int t = 0; t < 3; ++t) {
            ToolRun r = runTool(
                {"resample", in.string(), "-o", out.string(), "--fps", "30", "--shard", "auto", "--report", "-", "-q"},
                schedulerEnvironment(vars(t)));
            ASSERT_EQ(r.exitCode, 0) << name << " task " << t << ": " << r.err;
            const Json j = Json::parse(r.out);
            EXPECT_EQ(j["options"]["shard"], std::to_string(t) + "/3") << name;
            EXPECT_FALSE(j["options"]["shardFrom"].get<std::string>().empty()) << name;
            for (const Json& f : j["files"])
                EXPECT_TRUE(reported.insert(f["input"].get<std::string>()).second) << name << ": in two shards";
        }
        EXPECT_EQ(reported.size(), 5u) << name;
        EXPECT_EQ(filesUnder(out), filesUnder(dir / "whole")) << name;
    }
    // None set, or two that disagree: a usage error naming the way out, and nothing written.
    ToolRun none = runTool({"resample", in.string(), "-o", (dir / "none").string(), "--fps", "30", "--shard", "auto"},
                           schedulerEnvironment({}));
    EXPECT_EQ(none.exitCode, 2);
    EXPECT_NE(none.err.find("no scheduler's shard variables"), std::string::npos) << none.err;
    EXPECT_NE(none.err.find("--shard I/N"), std::string::npos) << none.err;
    ToolRun two = runTool(
        {"resample", in.string(), "-o", (dir / "two").string(), "--fps", "30", "--shard", "auto"},
        schedulerEnvironment(
            {{"CI_NODE_INDEX", "1"}, {"CI_NODE_TOTAL", "3"}, {"CIRCLE_NODE_INDEX", "2"}, {"CIRCLE_NODE_TOTAL", "3"}}));
    EXPECT_EQ(two.exitCode, 2);
    EXPECT_NE(two.err.find("schedulers disagree"), std::string::npos) << two.err;
    EXPECT_FALSE(fs::exists(dir / "none"));
    EXPECT_FALSE(fs::exists(dir / "two"));
}

TEST(Scripting, ManifestRecordsAndSkipsWhatIsUnchanged) {
    fs::path dir = freshDir("scripting-manifest");
    fs::path in = makeInputs(dir / "in");
    const fs::path manifest = dir / "m.jsonl";
    std::vector<std::string> args = {"resample", in.string(), "-o",         (dir / "out").string(),
                                     "--fps",    "30",        "--manifest", manifest.string()};
    ToolRun r = runTool(args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::map<std::string, retime::ManifestEntry> m = retime::readManifest(manifest);
    ASSERT_EQ(m.size(), 5u);
    const retime::ManifestEntry& arm = m[(in / "sub" / "arm.gltf").string()];
    EXPECT_EQ(arm.status, "written");
    EXPECT_EQ(arm.inputSha256, *retime::inputHash(in / "sub" / "arm.gltf"));
    ASSERT_EQ(arm.outputs.size(), 3u);  // the .gltf, its buffer, the copied image
    EXPECT_EQ(arm.outputs[0].second, *retime::sha256File(dir / "out" / "sub" / "arm.gltf"));
    EXPECT_EQ(arm.options["options"]["fps"], "30");

    args.push_back("--skip-unchanged");
    r = runTool(args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("0 of 5 files written, 0 failed, 5 unchanged since the manifest"), std::string::npos) << r.err;
    // A file an input reads changes, an output is removed, the options change: those run again.
    std::ofstream(in / "sub" / "arm_albedo.png", std::ios::app | std::ios::binary) << '\0';
    fs::remove(dir / "out" / "multi_clip.glb");
    r = runTool(args);
    EXPECT_NE(r.err.find("2 of 5 files written"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::exists(dir / "out" / "multi_clip.glb"));
    args[5] = "24";
    r = runTool(args);
    EXPECT_NE(r.err.find("5 of 5 files written"), std::string::npos) << r.err;
    expectUsage({"resample", in.string(), "-o", (dir / "out").string(), "--fps", "30", "--skip-unchanged"},
                "--skip-unchanged needs --manifest");
}

TEST(Scripting, Sha256MatchesTheStandardsVectors) {
    EXPECT_EQ(retime::sha256Hex("", 0), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(retime::sha256Hex("abc", 3), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    const std::string two = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
    EXPECT_EQ(retime::sha256Hex(two.data(), two.size()),
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    const std::string million(1000000, 'a');
    EXPECT_EQ(retime::sha256Hex(million.data(), million.size()),
              "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

}  // namespace
