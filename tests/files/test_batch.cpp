// Several files at once: directory recursion, mirrored layout, parallel jobs, --keep-going, reports,
// determinism whatever -j is, and the progress bar only on a terminal; the library's batch options.
#include <gtest/gtest.h>

#include <fstream>
#include <map>

#include "retime/batch.hpp"
#include "retime/document.hpp"
#include "retime/gltf_read.hpp"
#include "retime/manifest.hpp"
#include "support.hpp"

using namespace support;
using retime::Json;

namespace {

// A tree of inputs: sub/arm.gltf (+ .bin, .png), sub/deeper/draco_arm.glb, multi_clip.glb, pointer.gltf.
fs::path makeTree(const fs::path& root) {
    fs::create_directories(root / "sub" / "deeper");
    for (const char* f : {"arm.gltf", "arm.bin", "arm_albedo.png"}) fs::copy_file(samplesDir() / f, root / "sub" / f);
    fs::copy_file(samplesDir() / "draco_arm.glb", root / "sub" / "deeper" / "draco_arm.glb");
    fs::copy_file(samplesDir() / "multi_clip.glb", root / "multi_clip.glb");
    for (const char* f : {"pointer.gltf", "pointer.bin"}) fs::copy_file(samplesDir() / f, root / f);
    std::ofstream(root / "notes.txt") << "not a model";
    return root;
}

std::map<std::string, std::vector<std::uint8_t>> filesUnder(const fs::path& root) {
    std::map<std::string, std::vector<std::uint8_t>> files;
    for (const auto& e : fs::recursive_directory_iterator(root))
        if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = readBytes(e.path());
    return files;
}

TEST(Batch, DirectoriesAreMirroredAndEveryOutputValidates) {
    fs::path dir = freshDir("batch-tree");
    fs::path in = makeTree(dir / "in");
    ToolRun r = runTool({"resample", in.string(), "-o", (dir / "out").string(), "--fps", "30", "-j", "2"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err.find('\r'), std::string::npos);  // not a terminal: no progress bar
    EXPECT_NE(r.err.find("4 of 4 files written"), std::string::npos) << r.err;
    std::vector<fs::path> outs = {dir / "out/sub/arm.gltf", dir / "out/sub/deeper/draco_arm.glb",
                                  dir / "out/multi_clip.glb", dir / "out/pointer.gltf"};
    for (const fs::path& p : outs) EXPECT_TRUE(fs::exists(p)) << p;
    EXPECT_TRUE(fs::exists(dir / "out/sub/arm_albedo.png"));  // image copied beside the .gltf
    EXPECT_FALSE(fs::exists(dir / "out/notes.txt"));
    std::string report;
    EXPECT_TRUE(validate(outs, &report)) << report;

    r = runTool({"convert", in.string(), "-o", (dir / "glb").string(), "--format", "glb", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "");
    std::vector<fs::path> glbs;
    for (const char* p : {"glb/sub/arm.glb", "glb/sub/deeper/draco_arm.glb", "glb/multi_clip.glb", "glb/pointer.glb"}) {
        EXPECT_TRUE(fs::exists(dir / p)) << p;
        glbs.push_back(dir / p);
    }
    EXPECT_TRUE(validate(glbs, &report)) << report;
}

TEST(Batch, OutputsAreIdenticalWhateverTheJobCount) {
    fs::path dir = freshDir("batch-determinism");
    fs::path in = makeTree(dir / "in");
    std::vector<std::map<std::string, std::vector<std::uint8_t>>> results;
    std::vector<std::string> reports;
    for (const char* jobs : {"1", "2", "2", "1"}) {
        fs::path out = dir / ("out" + std::to_string(results.size()));
        fs::path rep = dir / ("report" + std::to_string(results.size()) + ".json");
        ToolRun r =
            runTool({"resample", in.string(), "-o", out.string(), "--fps", "24", "-j", jobs, "--report", rep.string()});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        results.push_back(filesUnder(out));
        Json j = Json::parse(std::ifstream(rep));
        for (Json& f : j["files"]) f.erase("output");  // the only thing that names the output folder
        reports.push_back(j.dump());
    }
    for (std::size_t i = 1; i < results.size(); ++i) {
        EXPECT_EQ(results[i], results[0]) << "run " << i;
        EXPECT_EQ(reports[i], reports[0]) << "run " << i;
    }
    EXPECT_EQ(results[0].size(), 7u);  // 4 models + 2 .bin + 1 image
    std::string report;
    EXPECT_TRUE(validate({dir / "out0/sub/arm.gltf", dir / "out0/sub/deeper/draco_arm.glb", dir / "out0/multi_clip.glb",
                          dir / "out0/pointer.gltf"},
                         &report))
        << report;
}

TEST(Batch, KeepGoingAndStopOnFirstFailure) {
    fs::path dir = freshDir("batch-failures");
    fs::path in = makeTree(dir / "in");
    std::ofstream(in / "a_broken.glb") << "glTF but not really";  // sorts first
    fs::path rep = dir / "report.json";
    ToolRun r = runTool({"resample", in.string(), "-o", (dir / "kept").string(), "--fps", "30", "--keep-going", "-j",
                         "2", "--report", rep.string()});
    EXPECT_EQ(r.exitCode, 4);
    std::size_t errorLines = 0;
    for (std::size_t at = r.err.find("error:"); at != std::string::npos; at = r.err.find("error:", at + 1))
        ++errorLines;
    EXPECT_EQ(errorLines, 1u) << r.err;  // one error line; the summaries stay with --report
    EXPECT_NE(r.err.find("written, 1 failed"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("a_broken.glb"), std::string::npos);
    EXPECT_TRUE(fs::exists(dir / "kept/multi_clip.glb"));
    EXPECT_TRUE(fs::exists(dir / "kept/sub/arm.gltf"));
    EXPECT_FALSE(fs::exists(dir / "kept/a_broken.glb"));
    Json j = Json::parse(std::ifstream(rep));
    ASSERT_EQ(j["files"].size(), 5u);
    EXPECT_EQ(j["files"][0]["status"], "failed");
    EXPECT_NE(j["files"][0]["error"].get<std::string>().find("GLB"), std::string::npos);
    for (std::size_t i = 1; i < 5; ++i) EXPECT_EQ(j["files"][i]["status"], "written") << i;
    std::string validation;
    EXPECT_TRUE(validate({dir / "kept/sub/arm.gltf", dir / "kept/sub/deeper/draco_arm.glb", dir / "kept/multi_clip.glb",
                          dir / "kept/pointer.gltf"},
                         &validation))
        << validation;

    // Without --keep-going (one job, so the order is fixed) the failure stops the rest.
    r = runTool({"resample", in.string(), "-o", (dir / "stopped").string(), "--fps", "30", "-j", "1", "--report",
                 rep.string()});
    EXPECT_EQ(r.exitCode, 4);
    EXPECT_FALSE(fs::exists(dir / "stopped/multi_clip.glb"));
    j = Json::parse(std::ifstream(rep));
    EXPECT_EQ(j["files"][0]["status"], "failed");
    for (std::size_t i = 1; i < 5; ++i) EXPECT_EQ(j["files"][i]["status"], "skipped") << i;
}

TEST(Batch, InPlaceRewritesEveryInput) {
    fs::path dir = freshDir("batch-inplace");
    fs::path in = makeTree(dir / "in");
    auto before = filesUnder(in);
    ToolRun r = runTool({"resample", in.string(), "--in-place", "--fps", "20", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    auto after = filesUnder(in);
    // Each .gltf gained its content-named buffer file; nothing was lost and no temporary is left.
    EXPECT_EQ(after.size(), before.size() + 2);
    for (const char* f : {"multi_clip.glb", "sub/arm.gltf", "sub/deeper/draco_arm.glb", "pointer.gltf"})
        EXPECT_NE(before[f], after[f]) << f;
    EXPECT_EQ(before["sub/arm_albedo.png"], after["sub/arm_albedo.png"]);
    // The exporter's buffer files are not the tool's own: they stay as they were.
    EXPECT_EQ(before["sub/arm.bin"], after["sub/arm.bin"]);
    EXPECT_EQ(before["pointer.bin"], after["pointer.bin"]);
    std::string report;
    EXPECT_TRUE(validate(
        {in / "multi_clip.glb", in / "sub/arm.gltf", in / "sub/deeper/draco_arm.glb", in / "pointer.gltf"}, &report))
        << report;
    // Rewritten again, each .gltf's buffer from the first run (the tool's own, named by nothing now) goes.
    const fs::path firstBuffer = bufferFileOf(in / "sub/arm.gltf");
    r = runTool({"resample", in.string(), "--in-place", "--fps", "15", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(filesUnder(in).size(), before.size() + 2);
    EXPECT_FALSE(fs::exists(firstBuffer));
    EXPECT_TRUE(validate({in / "sub/arm.gltf", in / "pointer.gltf"}, &report)) << report;
}

TEST(Batch, OneFileIntoAnExistingDirectory) {
    fs::path dir = freshDir("batch-onefile");
    fs::create_directories(dir / "out");
    ToolRun r = runTool({"convert", (samplesDir() / "multi_clip.glb").string(), "-o", (dir / "out").string(),
                         "--format", "gltf", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir / "out/multi_clip.gltf"));
    EXPECT_TRUE(fs::exists(bufferFileOf(dir / "out/multi_clip.gltf")));
    EXPECT_EQ(bufferFileOf(dir / "out/multi_clip.gltf").parent_path(), dir / "out");
    std::string report;
    EXPECT_TRUE(validate({dir / "out/multi_clip.gltf"}, &report)) << report;
}

TEST(Batch, CollidingOutputsAndFileOutputAreRefused) {
    fs::path dir = freshDir("batch-collide");
    fs::create_directories(dir / "a");
    fs::create_directories(dir / "b");
    fs::copy_file(samplesDir() / "multi_clip.glb", dir / "a/m.glb");
    fs::copy_file(samplesDir() / "multi_clip.glb", dir / "b/m.glb");
    ToolRun r =
        runTool({"convert", (dir / "a/m.glb").string(), (dir / "b/m.glb").string(), "-o", (dir / "out").string()});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out"));
    std::ofstream(dir / "file.glb") << "x";
    r = runTool({"convert", (dir / "a").string(), "-o", (dir / "file.glb").string()});
    EXPECT_EQ(r.exitCode, 2) << r.err;
}

TEST(Batch, ProgressBarOnlyOnATerminal) {
    if (std::system("command -v script >/dev/null 2>&1") != 0) GTEST_SKIP() << "script(1) not available";
    fs::path dir = freshDir("batch-tty");
    fs::path in = makeTree(dir / "in");
    fs::path log = dir / "tty.log";
    std::string cmd = "script -qec \"'" + toolPath().string() + "' resample '" + in.string() + "' -o '" +
                      (dir / "out").string() + "' --fps 30 -j 1\" '" + log.string() + "' </dev/null >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::string text;
    {
        auto bytes = readBytes(log);
        text.assign(bytes.begin(), bytes.end());
    }
    EXPECT_NE(text.find("ETA"), std::string::npos) << text;
    EXPECT_NE(text.find("4/4"), std::string::npos) << text;
    // --quiet silences it even on a terminal.
    cmd = "script -qec \"'" + toolPath().string() + "' resample '" + in.string() + "' -o '" + (dir / "out2").string() +
          "' --fps 30 -q\" '" + log.string() + "' </dev/null >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    auto quiet = readBytes(log);
    std::string q(quiet.begin(), quiet.end());
    EXPECT_EQ(q.find("ETA"), std::string::npos) << q;
    std::string report;
    EXPECT_TRUE(validate({dir / "out/multi_clip.glb", dir / "out/sub/arm.gltf", dir / "out2/pointer.gltf",
                          dir / "out2/sub/deeper/draco_arm.glb"},
                         &report))
        << report;
}

// What a gate kept from being written comes back only when the batch asks for it (a report page does);
// the job itself has no say, so its key stays the same either way.
TEST(Batch, OutputKeptOnAGateIsABatchOption) {
    fs::path dir = freshDir("batch-gate-output");
    const std::vector<retime::BatchItem> items =
        retime::planBatch({samplesDir() / "arm.gltf"}, dir / "out.glb", false, std::nullopt);
    retime::JobOptions job;
    job.retime = true;
    job.timing.rate = retime::parseFrameRate("5");
    job.maxErrorDegrees = 1e-6;
    for (bool keep : {false, true}) {
        retime::BatchOptions batch;
        batch.jobs = 1;
        batch.keepOutputOnGate = keep;
        const std::vector<retime::ItemResult> results = retime::runBatch(items, job, batch);
        ASSERT_EQ(results.size(), 1u);
        ASSERT_TRUE(results[0].error.has_value());
        EXPECT_EQ(results[0].error->code, retime::ExitCode::ErrorGate) << results[0].error->what();
        ASSERT_TRUE(results[0].report.has_value());
        EXPECT_EQ(results[0].report->gateOutput != nullptr, keep);
        EXPECT_FALSE(fs::exists(dir / "out.glb"));
    }
}

// JobOptions::write is how processFile writes: a .gltf with its resources embedded is one file.
TEST(Batch, TheJobWritesThroughItsWriteOptions) {
    fs::path dir = freshDir("batch-write-options");
    retime::JobOptions job;
    job.write.embedResources = true;
    const retime::FileReport report = retime::processFile(samplesDir() / "arm.gltf", dir / "arm.gltf", job);
    ASSERT_EQ(report.writtenFiles.size(), 1u);
    EXPECT_EQ(report.writtenFiles[0], dir / "arm.gltf");
    const retime::Document out = retime::readDocumentJson(dir / "arm.gltf");
    for (const Json& b : out.json.at("buffers")) EXPECT_EQ(b.at("uri").get<std::string>().rfind("data:", 0), 0u);
    for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().filename(), "arm.gltf");
}

// A message names an animation, node or skin with its name cut at 40 characters (as the lists of what a file
// has do), so that names of 300 characters cannot stretch a gate's line to hundreds of characters.
TEST(Batch, GateMessagesCutLongNames) {
    fs::path dir = freshDir("batch-long-names");
    Json j = Json::parse(slurp(samplesDir() / "arm.gltf"));
    const std::string name(300, 'n');
    j["animations"][0]["name"] = name;
    for (Json& n : j["nodes"]) n["name"] = name;
    j["skins"][0]["name"] = name;
    std::ofstream(dir / "arm.gltf") << j.dump();
    fs::copy_file(samplesDir() / "arm.bin", dir / "arm.bin");
    fs::copy_file(samplesDir() / "arm_albedo.png", dir / "arm_albedo.png");
    const std::string cut = "'" + name.substr(0, 40) + "...'";
    for (const bool vertex : {false, true}) {
        retime::JobOptions job;
        job.retime = true;
        job.timing.rate = retime::parseFrameRate("5");
        if (vertex) job.maxVertexError = 1e-9;
        else job.maxErrorDegrees = 1e-6;
        try {
            retime::processFile(dir / "arm.gltf", dir / "out.glb", job);
            ADD_FAILURE() << "the gate did not stop the file";
        } catch (const retime::GateError& e) {
            const std::string message = e.what();
            EXPECT_NE(message.find("animation 0 " + cut), std::string::npos) << message;
            const std::size_t second = message.find(vertex ? "skin 0 " : "node ");
            ASSERT_NE(second, std::string::npos) << message;
            EXPECT_NE(message.find(cut, second), std::string::npos) << message;
            EXPECT_EQ(message.find(name), std::string::npos) << message;
            EXPECT_LT(message.size(), 300u) << message;
        }
    }
}

// The library's batch gives the manifest the command line writes: the same entries, byte for byte, from
// planManifest, runBatch and manifestEntry; a second run with the first's manifest skips every file.
TEST(Batch, TheLibrarysManifestIsTheCommandLines) {
    fs::path dir = freshDir("batch-manifest");
    fs::path in = makeTree(dir / "in");
    const fs::path manifest = dir / "cli.jsonl";
    ToolRun r = runTool({"resample", in.string(), "-o", (dir / "out").string(), "--fps", "30", "-j", "1", "-q",
                         "--manifest", manifest.string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string cli = slurp(manifest);
    const Json options = Json::parse(cli.substr(0, cli.find('\n'))).at("options");
    fs::rename(dir / "out", dir / "cli_out");  // the library writes the same files afresh (images copied again)

    retime::JobOptions job;
    job.retime = true;
    job.timing.rate = retime::parseFrameRate("30");
    const std::vector<retime::BatchItem> items = retime::planBatch({in}, dir / "out", false, std::nullopt);
    const retime::ManifestPlan plan = retime::planManifest(items, job, options);
    EXPECT_EQ(plan.unchanged, std::vector<bool>(items.size(), false));
    const std::vector<retime::ItemResult> results = retime::runBatch(items, job, {.jobs = 1});
    std::vector<retime::ManifestEntry> entries;
    for (std::size_t i = 0; i < items.size(); ++i)
        entries.push_back(retime::manifestEntry(plan, i, items[i], results[i]));
    retime::writeManifest(dir / "lib.jsonl", entries);
    EXPECT_EQ(slurp(dir / "lib.jsonl"), cli);

    const retime::ManifestPlan again = retime::planManifest(items, job, options, manifest);
    EXPECT_EQ(again.unchanged, std::vector<bool>(items.size(), true));
    for (std::size_t i = 0; i < items.size(); ++i)
        EXPECT_EQ(retime::manifestEntry(again, i, items[i], {}).status, "unchanged");
}

// A file a gate stopped is recorded as the report names it, whether or not a report is asked for.
TEST(Batch, AManifestRecordsWhyAGateStoppedAFile) {
    fs::path dir = freshDir("batch-manifest-gate");
    for (const bool report : {false, true}) {
        std::vector<std::string> args = {"resample",
                                         (samplesDir() / "arm.gltf").string(),
                                         "-o",
                                         (dir / "out.glb").string(),
                                         "--fps",
                                         "5",
                                         "--max-error",
                                         "0.000001",
                                         "-q",
                                         "--manifest",
                                         (dir / "m.jsonl").string()};
        if (report) args.insert(args.end(), {"--report", (dir / "report.json").string()});
        ToolRun r = runTool(args);
        EXPECT_EQ(r.exitCode, 3) << r.err;
        EXPECT_EQ(Json::parse(slurp(dir / "m.jsonl")).at("status"), "max-error-exceeded") << report;
    }
}

}  // namespace
