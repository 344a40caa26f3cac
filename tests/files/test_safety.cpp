// Files on disk: nothing lost, ever. Kills at every rename, concurrent writers, symlinks, shared buffer
// files, signals, full disks and inputs that change while read, with the fault-injection shim
// (tests/fault/fault_shim.c) preloaded into the tool.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <set>

#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "support.hpp"

using namespace support;

namespace {

std::set<std::string> namesIn(const fs::path& dir) {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    return names;
}

bool hasTemporaries(const fs::path& dir) {
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.path().filename().string().find(".gltf-retime-") != std::string::npos) return true;
    return false;
}

fs::path copyArm(const fs::path& dir) {
    fs::create_directories(dir);
    for (const char* f : {"arm.gltf", "arm.bin", "arm_albedo.png"}) fs::copy_file(samplesDir() / f, dir / f);
    return dir / "arm.gltf";
}

std::size_t keysOf(const fs::path& file) {
    retime::Asset a = retime::readAsset(file);
    return a.clips.at(0).tracks.at(0).keyCount();
}

// The arm has 121 keys per channel at 60 fps; resampled to 24 fps, 49.
constexpr std::size_t kOldKeys = 121, kNewKeys = 49;

TEST(Safety, KillAtAnyRenameLeavesTheOldOrTheNewSet) {
    // An in-place rewrite of a .gltf writes its new buffer file and renames the .gltf last; a SIGKILL
    // before or after any rename must leave a loadable, valid file set.
    for (const char* when : {"RETIME_FAULT_KILL_BEFORE_RENAME", "RETIME_FAULT_KILL_AFTER_RENAME"}) {
        for (int n = 1; n <= 3; ++n) {
            fs::path dir = freshDir("kill-rename");
            fs::path arm = copyArm(dir);
            ToolRun r = runTool({"resample", arm.string(), "--in-place", "--fps", "24", "-q"},
                                {faultShim(), std::string(when) + "=" + std::to_string(n)});
            SCOPED_TRACE(std::string(when) + "=" + std::to_string(n));
            std::size_t keys = 0;
            ASSERT_NO_THROW(keys = keysOf(arm)) << r.err;
            EXPECT_TRUE(keys == kOldKeys || keys == kNewKeys) << keys;
            std::string report;
            EXPECT_TRUE(validate({arm}, &report)) << report;
            // The next run in that folder finishes the job and leaves nothing of the killed one behind.
            r = runTool({"resample", arm.string(), "--in-place", "--fps", "24", "-q"});
            ASSERT_EQ(r.exitCode, 0) << r.err;
            EXPECT_FALSE(hasTemporaries(dir));
            EXPECT_EQ(keysOf(arm), kNewKeys);
            // The exporter's arm.bin is not the tool's: it stays; a buffer file of the killed run's goes.
            EXPECT_EQ(namesIn(dir), (std::set<std::string>{"arm.gltf", "arm.bin", bufferFileOf(arm).filename().string(),
                                                           "arm_albedo.png"}));
        }
    }
}

TEST(Safety, ConcurrentWritersNeverMix) {
    fs::path dir = freshDir("concurrent");
    fs::path arm = copyArm(dir / "in");
    fs::path out = dir / "out" / "arm.gltf";
    // Eight writers of one output, half at 24 fps and half at 30, all at once.
    std::string cmd = "cd " + dir.string() + " && (";
    for (int i = 0; i < 8; ++i)
        cmd += toolPath().string() + " resample " + arm.string() + " -o " + out.string() + " --fps " +
               (i % 2 ? "24" : "30") + " -q & ";
    cmd += "wait)";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const std::size_t keys = keysOf(out);
    EXPECT_TRUE(keys == kNewKeys || keys == 61) << keys;
    std::string report;
    EXPECT_TRUE(validate({out}, &report)) << report;
    EXPECT_FALSE(hasTemporaries(dir));
    // One .gltf, the one buffer file it names, the image: no other writer's buffer survives.
    EXPECT_EQ(namesIn(dir / "out"),
              (std::set<std::string>{"arm.gltf", bufferFileOf(out).filename().string(), "arm_albedo.png"}));
}

TEST(Safety, SymlinkedInputsNeverWriteOutsideTheOutput) {
    fs::path dir = freshDir("symlink-out");
    fs::create_directories(dir / "in");
    fs::create_directories(dir / "victim");
    fs::copy_file(samplesDir() / "multi_clip.glb", dir / "victim" / "precious.glb");
    const auto before = readBytes(dir / "victim" / "precious.glb");
    fs::create_symlink("../victim/precious.glb", dir / "in" / "link.glb");
    fs::copy_file(samplesDir() / "draco_arm.glb", dir / "in" / "plain.glb");
    ToolRun r = runTool({"resample", (dir / "in").string(), "-o", (dir / "out").string(), "--fps", "30", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(readBytes(dir / "victim" / "precious.glb"), before);
    EXPECT_TRUE(fs::is_regular_file(dir / "out" / "link.glb"));
    EXPECT_TRUE(fs::is_regular_file(dir / "out" / "plain.glb"));
    EXPECT_EQ(namesIn(dir / "victim"), std::set<std::string>{"precious.glb"});

    // A folder inside -o that links elsewhere is refused before anything is written.
    fs::create_directories(dir / "out2");
    fs::create_directories(dir / "in2" / "sub");
    fs::copy_file(samplesDir() / "draco_arm.glb", dir / "in2" / "sub" / "a.glb");
    fs::copy_file(samplesDir() / "draco_arm.glb", dir / "in2" / "b.glb");
    fs::create_symlink("../victim", dir / "out2" / "sub");
    r = runTool({"resample", (dir / "in2").string(), "-o", (dir / "out2").string(), "--fps", "30"});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("outside"), std::string::npos) << r.err;
    EXPECT_EQ(namesIn(dir / "victim"), std::set<std::string>{"precious.glb"});
}

TEST(Safety, InPlaceOnASymlinkRewritesItsTarget) {
    fs::path dir = freshDir("symlink-inplace");
    fs::copy_file(samplesDir() / "multi_clip.glb", dir / "real.glb");
    const auto before = readBytes(dir / "real.glb");
    fs::create_symlink("real.glb", dir / "link.glb");
    ToolRun r = runTool({"resample", (dir / "link.glb").string(), "--in-place", "--fps", "24", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(fs::is_symlink(dir / "link.glb"));
    EXPECT_NE(readBytes(dir / "real.glb"), before);
    std::string report;
    EXPECT_TRUE(validate({dir / "real.glb"}, &report)) << report;
}

TEST(Safety, InPlaceNeverBreaksAnotherFileSharingTheBuffer) {
    fs::path dir = freshDir("shared-bin");
    for (const char* f : {"quantized.gltf", "quantized.bin"}) fs::copy_file(samplesDir() / f, dir / f);
    fs::copy_file(dir / "quantized.gltf", dir / "other.gltf");
    const auto bin = readBytes(dir / "quantized.bin");
    std::string before, after;
    validate({dir / "other.gltf"}, &before);
    ToolRun r = runTool({"resample", (dir / "quantized.gltf").string(), "--in-place", "--fps", "24", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(readBytes(dir / "quantized.bin"), bin);  // other.gltf still reads it
    EXPECT_TRUE(validate({dir / "other.gltf", dir / "quantized.gltf"}, &after)) << after;
    EXPECT_NE(bufferFileOf(dir / "quantized.gltf"), dir / "quantized.bin");
}

TEST(Safety, SignalsRemoveTemporaries) {
    for (int sig : {SIGTERM, SIGINT}) {
        fs::path dir = freshDir("signal");
        fs::path arm = copyArm(dir / "in");
        ToolRun r = runTool({"resample", arm.string(), "-o", (dir / "out" / "a.gltf").string(), "--fps", "24"},
                            {faultShim(), "RETIME_FAULT_SIGNAL_ON_WRITE=1:" + std::to_string(sig)});
        EXPECT_NE(r.exitCode, 0);
        EXPECT_TRUE(!fs::exists(dir / "out") || fs::is_empty(dir / "out")) << "left: " << *namesIn(dir / "out").begin();
    }
}

TEST(Safety, LeftoversOfAKilledRunAreCleanedByTheNext) {
    fs::path dir = freshDir("stale");
    fs::path arm = copyArm(dir / "in");
    // Killed at the first rename: its temporaries stay behind, recognisably named.
    ToolRun r = runTool({"resample", arm.string(), "-o", (dir / "out" / "a.gltf").string(), "--fps", "24"},
                        {faultShim(), "RETIME_FAULT_KILL_BEFORE_RENAME=1"});
    EXPECT_EQ(r.exitCode, kKilledBySignal);
    EXPECT_TRUE(hasTemporaries(dir / "out"));
    EXPECT_FALSE(fs::exists(dir / "out" / "a.gltf"));
    r = runTool({"resample", arm.string(), "-o", (dir / "out" / "a.gltf").string(), "--fps", "24", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_FALSE(hasTemporaries(dir / "out"));
}

// Writes cut short (a signal, a nearly full disk) are resumed where they stopped: the same files, byte
// for byte, whether a write takes everything or 777 bytes at a time (the GLB's pieces go by writev, the
// .gltf's JSON and its buffer file by write and writev).
TEST(Safety, ShortWritesGiveTheSameFiles) {
    const fs::path dir = freshDir("short-writes");
    for (const char* input : {"multi_clip.glb", "arm.gltf", "quantized.gltf"})
        for (const char* ext : {"glb", "gltf"}) {
            const std::string name = std::string("out.") + ext;
            const fs::path whole = dir / "whole" / input, cut = dir / "cut" / input;
            fs::create_directories(whole), fs::create_directories(cut);
            ToolRun r = runTool(
                {"resample", (samplesDir() / input).string(), "-o", (whole / name).string(), "--fps", "24", "-q"});
            ASSERT_EQ(r.exitCode, 0) << r.err;
            r = runTool({"resample", (samplesDir() / input).string(), "-o", (cut / name).string(), "--fps", "24", "-q"},
                        {faultShim(), "RETIME_FAULT_SHORT_WRITES=777"});
            ASSERT_EQ(r.exitCode, 0) << r.err;
            std::size_t files = 0;
            for (const fs::directory_entry& e : fs::directory_iterator(whole)) {
                ++files;
                ASSERT_TRUE(fs::exists(cut / e.path().filename())) << input << " " << e.path().filename();
                EXPECT_EQ(readBytes(e.path()), readBytes(cut / e.path().filename()))
                    << input << " " << e.path().filename();
            }
            EXPECT_EQ(files, std::size_t(std::distance(fs::directory_iterator(cut), fs::directory_iterator())));
            fs::remove_all(whole), fs::remove_all(cut);
        }
}

TEST(Safety, FullDiskLeavesNothingBehind) {
    fs::path dir = freshDir("full-disk");
    fs::path arm = copyArm(dir / "in");
    fs::create_directories(dir / "out");
    // The output itself.
    ToolRun r = runTool({"resample", arm.string(), "-o", (dir / "out" / "a.glb").string(), "--fps", "24"},
                        {faultShim(), "RETIME_FAULT_ENOSPC_PATH=/out/", "RETIME_FAULT_ENOSPC_AFTER=1000"});
    EXPECT_EQ(r.exitCode, 5) << r.err;
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_empty(dir / "out"));
    // The JSON report: no truncated report under its final name.
    r = runTool({"resample", arm.string(), "-o", (dir / "a.glb").string(), "--fps", "24", "--report",
                 (dir / "out" / "r.json").string()},
                {faultShim(), "RETIME_FAULT_ENOSPC_PATH=r.json", "RETIME_FAULT_ENOSPC_AFTER=1000"});
    EXPECT_EQ(r.exitCode, 5) << r.err;
    EXPECT_NE(r.err.find("cannot write the report"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_empty(dir / "out"));
}

TEST(Safety, InputTruncatedWhileReadIsReported) {
    fs::path dir = freshDir("truncated-while-read");
    fs::copy_file(samplesDir() / "multi_clip.glb", dir / "m.glb");
    ToolRun r = runTool({"resample", (dir / "m.glb").string(), "-o", (dir / "out.glb").string(), "--fps", "24"},
                        {faultShim(), "RETIME_FAULT_TRUNCATE_ON_READ=m.glb"});
    EXPECT_EQ(r.exitCode, 4) << r.err;
    EXPECT_NE(r.err.find("input changed while being read"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.glb"));
}

// A 20,000-key rotation in dir/long.glb resampled to dir/out.glb at 24 fps, the fault shim cutting the
// input to half its size before its `preadNumber`-th pread.
ToolRun resampleCutBeforePread(const fs::path& dir, int preadNumber, const std::vector<std::string>& extra = {}) {
    writeLongRotation(dir / "long.glb", 20000);
    std::vector<std::string> args = {"resample", (dir / "long.glb").string(), "-o", (dir / "out.glb").string(), "--fps",
                                     "24"};
    args.insert(args.end(), extra.begin(), extra.end());
    return runTool(args, {faultShim(), "RETIME_FAULT_TRUNCATE_ON_PREAD=long.glb",
                          "RETIME_FAULT_PREAD_NUMBER=" + std::to_string(preadNumber)});
}

void expectInputChangedReported(const ToolRun& r, const fs::path& dir) {
    EXPECT_EQ(r.exitCode, 4) << r.err;
    EXPECT_NE(r.err.find("input changed while being read"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("long.glb"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.glb"));
}

TEST(Safety, InputTruncatedBeforeItsKeysAreReadIsReported) {
    // Animation data is read with pread (not through the mapping): cut short, it is the same error.
    const fs::path dir = freshDir("truncated-before-pread");
    expectInputChangedReported(resampleCutBeforePread(dir, 1), dir);
}

TEST(Safety, InputTruncatedBeforeThePosePassReadsItAgainIsReported) {
    // Measuring plays the sources again from the file, a window of keys at a time: cut short after
    // decoding (the channel's two reads), that is the same error, and nothing is written.
    const fs::path dir = freshDir("truncated-before-pose");
    expectInputChangedReported(resampleCutBeforePread(dir, 3), dir);
    // Without measuring nothing reads it a third time.
    const ToolRun r = resampleCutBeforePread(dir, 3, {"--no-measure"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
}

TEST(Safety, InputShrinkingWhileMappedIsReported) {
    // The input is mapped; truncated under the run while the output is written from it, the pages vanish
    // (SIGBUS): still a one-line error, exit 4, and no temporaries left.
    fs::path dir = freshDir("shrunk-while-mapped");
    // draco_arm.glb with 4 MB more in its BIN chunk (an unused bufferView), so the writer reads the mapping
    // long after it starts writing.
    {
        retime::Document doc = retime::readDocument(samplesDir() / "draco_arm.glb");
        std::vector<std::uint8_t> bin(doc.buffers[0].begin(), doc.buffers[0].end());
        const std::size_t extra = 4u << 20;
        doc.json["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", extra}});
        for (std::size_t i = 0; i < extra; ++i) bin.push_back(std::uint8_t(i * 7));
        doc.json["buffers"][0]["byteLength"] = bin.size();
        doc.buffers[0] = retime::Bytes(bin);
        retime::writeDocument(doc, dir / "d.glb", {true});
    }
    fs::create_directories(dir / "out");
    ToolRun r = runTool({"convert", (dir / "d.glb").string(), "-o", (dir / "out" / "o.glb").string()},
                        {faultShim(), "RETIME_FAULT_TRUNCATE_ON_WRITE=" + (dir / "d.glb").string()});
    EXPECT_EQ(r.exitCode, 4) << r.err;
    EXPECT_NE(r.err.find("input changed while being read"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("d.glb"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_empty(dir / "out"));
}

}  // namespace
