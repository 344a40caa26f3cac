// The file-system boundary, tried as an attacker would: small crafted glTF files whose URIs climb out
// of their folder, name absolute paths, special files, symlinks, or the run's own outputs and
// temporaries. Each test builds its files, runs the tool, and checks the exit code, the one-line
// message, and that nothing outside the run's own files changed or vanished: a sentinel tree beside
// the run is hashed before and after, and the run's folders are listed.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <fstream>
#include <map>
#include <set>

#include "retime/gltf_read.hpp"
#include "retime/impl/json_text.hpp"
#include "retime/manifest.hpp"
#include "retime/table.hpp"
#include "support.hpp"

using namespace support;
using retime::Json;

namespace {

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeText(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
}

// Every entry under a folder with its content (symlinks by target): what "nothing changed" compares.
std::map<std::string, std::string> snapshot(const fs::path& root) {
    std::map<std::string, std::string> out;
    if (!fs::exists(root)) return out;
    for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
        const std::string rel = fs::relative(it->path(), root).string();
        if (it->is_symlink()) out[rel] = "-> " + fs::read_symlink(it->path()).string();
        else if (it->is_regular_file()) out[rel] = slurp(it->path());
        else if (it->is_directory()) out[rel] = "<dir>";
        else out[rel] = "<special>";
    }
    return out;
}

// A folder of files that belong to someone else, and that no run may read into an output, change or
// remove: "victim".
struct Sentinel {
    fs::path dir;
    std::map<std::string, std::string> before;
    explicit Sentinel(const fs::path& d) : dir(d) {
        writeText(dir / "victim.txt", "the victim's own bytes\n");
        writeText(dir / "notes.txt", "notes\n");
        writeText(dir / "sub" / "deep.png", "not really a png\n");
        before = snapshot(dir);
    }
    fs::path file() const { return dir / "victim.txt"; }
    bool untouched() const { return snapshot(dir) == before; }
};

// arm.gltf with its buffer and image in `dir`, its JSON edited.
fs::path craftArm(const fs::path& dir, const std::function<void(Json&)>& edit, const std::string& name = "arm.gltf") {
    fs::create_directories(dir);
    for (const char* f : {"arm.bin", "arm_albedo.png"})
        if (!fs::exists(dir / f)) fs::copy_file(samplesDir() / f, dir / f);
    Json j = Json::parse(slurp(samplesDir() / "arm.gltf"));
    edit(j);
    writeText(dir / name, j.dump(2));
    return dir / name;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

bool oneLine(const std::string& err) { return !err.empty() && err.find('\n') == err.size() - 1; }

TEST(Boundary, UrisOutsideTheInputsFolderAreNeverRead) {
    const fs::path dir = freshDir("boundary-outside");
    Sentinel victim(dir / "victim");
    const fs::path in = dir / "a" / "b" / "in";
    const std::string abs = victim.file().string();
    struct Case {
        std::string name;
        bool buffer;
        std::string uri;
    };
    const std::vector<Case> cases = {
        {"climb", false, "../../../../../../../../../../.." + abs},
        {"absolute", false, abs},
        {"percent_climb", false, "%2e%2e/%2E%2E/%2e%2e/victim/victim.txt"},
        {"file_uri", false, "file://" + abs},
        {"file_uri_localhost", false, "file://localhost" + abs},
        {"etc_passwd_buffer", true, "../../../../../../../../etc/passwd"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const fs::path input = craftArm(
            in,
            [&](Json& j) {
                if (c.buffer)
                    j["buffers"][0]["uri"] = c.uri, j["buffers"][0]["byteLength"] = 16, j.erase("animations"),
                    j.erase("skins"), j.erase("meshes"), j.erase("accessors"), j.erase("bufferViews"),
                    j["nodes"] = Json::array({Json::object()}), j["scenes"][0]["nodes"] = {0};
                else j["images"][0]["uri"] = c.uri;
            },
            c.name + ".gltf");
        for (const std::string& out : {std::string("x.glb"), std::string("x.gltf")}) {
            const fs::path output = dir / "out" / c.name / out;
            ToolRun r =
                runTool({"resample", input.string(), "-o", output.string(), "--fps", "24", "--embed-resources"});
            EXPECT_EQ(r.exitCode, 4) << r.err;
            EXPECT_TRUE(oneLine(r.err)) << r.err;
            EXPECT_TRUE(contains(r.err, c.uri)) << r.err;
            EXPECT_TRUE(contains(r.err, "outside the folders this run may read (" + fs::canonical(in).string()))
                << r.err;
            EXPECT_FALSE(fs::exists(output));
        }
        // inspect answers: a buffer is read at load, and the refusal is listed among the problems (images are
        // read only when needed).
        ToolRun r = runTool({"inspect", input.string()});
        EXPECT_EQ(r.exitCode, 0) << r.err;
        if (c.buffer) EXPECT_TRUE(contains(r.out, "outside the folders this run may read")) << r.out;
    }
    EXPECT_TRUE(victim.untouched());
    // The same image read is allowed once a root covers it, which shows the refusal was the boundary.
    const fs::path input = craftArm(
        in, [&](Json& j) { j["images"][0]["uri"] = "../../../victim/victim.txt"; }, "allowed.gltf");
    ToolRun r = runTool({"resample", input.string(), "-o", (dir / "allowed.glb").string(), "--fps", "24"});
    EXPECT_EQ(r.exitCode, 4) << r.err;
    r = runTool({"resample", input.string(), "-o", (dir / "allowed.glb").string(), "--fps", "24", "--allow-root",
                 victim.dir.string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(contains(slurp(dir / "allowed.glb"), "the victim's own bytes"));
    EXPECT_TRUE(victim.untouched());
}

TEST(Boundary, SymlinksInsideTheFolderCannotLeadOut) {
    const fs::path dir = freshDir("boundary-symlink");
    Sentinel victim(dir / "victim");
    const fs::path in = dir / "in";
    craftArm(in, [](Json&) {});
    fs::create_symlink(victim.file(), in / "link.png");
    fs::create_symlink(victim.dir / "sub", in / "textures");
    fs::create_symlink("arm_albedo.png", in / "alias.png");
    for (const std::string fallback : {"0", "1"}) {
        SCOPED_TRACE("RETIME_RESOLVE_FALLBACK=" + fallback);
        const std::vector<std::string> env = {"RETIME_RESOLVE_FALLBACK=" + fallback};
        for (const std::string uri : {"link.png", "textures/deep.png"}) {
            const fs::path input = craftArm(
                in, [&](Json& j) { j["images"][0]["uri"] = uri; }, "s.gltf");
            ToolRun r = runTool({"resample", input.string(), "-o", (dir / "o.glb").string(), "--fps", "24"}, env);
            EXPECT_EQ(r.exitCode, 4) << uri << ": " << r.err;
            // With openat2 the kernel knows where the link leads; without it, any link is refused.
            EXPECT_TRUE(contains(r.err, fallback == "0"
                                            ? "leads through a symlink outside the folders this run may read"
                                            : "goes through a symlink that cannot be confined"))
                << r.err;
            EXPECT_FALSE(fs::exists(dir / "o.glb"));
        }
        // A relative link that stays inside the folder is followed where the kernel can confine it
        // (openat2); without openat2, any link on the way is refused. (An absolute link is refused even
        // when it points inside: RESOLVE_BENEATH does not follow absolute links.)
        const fs::path input = craftArm(
            in, [&](Json& j) { j["images"][0]["uri"] = "alias.png"; }, "s.gltf");
        ToolRun r = runTool({"resample", input.string(), "-o", (dir / "o.glb").string(), "--fps", "24"}, env);
        EXPECT_EQ(r.exitCode, fallback == "0" ? 0 : 4) << r.err;
        fs::remove(dir / "o.glb");
    }
    EXPECT_TRUE(victim.untouched());
}

TEST(Boundary, SpecialFilesAreNeverReadAndNeverHang) {
    const fs::path dir = freshDir("boundary-special");
    const fs::path in = dir / "in";
    craftArm(in, [](Json&) {});
    ASSERT_EQ(::mkfifo((in / "pipe.png").c_str(), 0600), 0);
    fs::create_symlink("/dev/zero", in / "zero.png");
    fs::create_directories(in / "folder.png");
    struct Case {
        std::string uri;
        std::vector<std::string> extra;
        std::string expect;
    };
    const std::vector<Case> cases = {
        {"pipe.png", {}, "is a FIFO, not a regular file"},
        {"zero.png", {}, "symlink outside the folders"},
        {"/dev/zero", {"--allow-root", "/dev"}, "is a device, not a regular file"},
        {"/dev/urandom", {"--allow-root", "/dev"}, "is a device, not a regular file"},
        {"/proc/self/mem", {"--allow-root", "/proc"}, "kernel pseudo-file"},
        {"/proc/self/mem", {}, "outside the folders"},
        {"folder.png", {}, "is a directory"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.uri);
        const fs::path input = craftArm(
            in, [&](Json& j) { j["images"][0]["uri"] = c.uri; }, "special.gltf");
        for (const bool manifest : {false, true}) {
            std::vector<std::string> args = {"resample", input.string(), "-o", (dir / "out.glb").string(), "--fps",
                                             "24"};
            args.insert(args.end(), c.extra.begin(), c.extra.end());
            if (manifest) args.insert(args.end(), {"--manifest", (dir / "m.jsonl").string()});
            ToolRun r = runToolWithin(20, args);
            EXPECT_EQ(r.exitCode, 4) << r.err;
            EXPECT_TRUE(contains(r.err, c.expect)) << r.err;
            EXPECT_FALSE(fs::exists(dir / "out.glb"));
        }
    }
    // A FIFO as a buffer: refused at load by every command, before any byte is read; inspect lists it.
    const fs::path input = craftArm(
        in, [&](Json& j) { j["buffers"][0]["uri"] = "pipe.png"; }, "fifo_buffer.gltf");
    const ToolRun facts = runToolWithin(20, {"inspect", input.string()});
    EXPECT_EQ(facts.exitCode, 0) << facts.err;
    EXPECT_TRUE(contains(facts.out, "is a FIFO")) << facts.out;
    for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
             {"convert", input.string(), "-o", (dir / "c.glb").string(), "--manifest", (dir / "m.jsonl").string()},
             {"tracks", "export", input.string()}}) {
        ToolRun r = runToolWithin(20, args);
        EXPECT_EQ(r.exitCode, 4) << r.err;
        EXPECT_TRUE(contains(r.err, "is a FIFO")) << r.err;
    }
}

TEST(Boundary, OversizedResourcesAreRefusedBeforeTheyAreRead) {
    const fs::path dir = freshDir("boundary-size");
    const fs::path in = dir / "in";
    craftArm(in, [](Json&) {});
    {
        std::ofstream(in / "huge.png").close();
        fs::resize_file(in / "huge.png", std::uintmax_t(8) << 30);  // sparse: no disk used
    }
    const fs::path input = craftArm(
        in, [](Json& j) { j["images"][0]["uri"] = "huge.png"; }, "huge.gltf");
    ToolRun r = runToolWithin(20, {"resample", input.string(), "-o", (dir / "h.glb").string(), "--fps", "24"});
    EXPECT_EQ(r.exitCode, 4) << r.err;
    EXPECT_TRUE(contains(r.err, "8589934592 bytes, more than the 2147483648 bytes a resource may have")) << r.err;
    fs::remove(in / "huge.png");
    const fs::path arm = in / "arm.gltf";
    r = runTool(
        {"resample", arm.string(), "-o", (dir / "a.glb").string(), "--fps", "24", "--max-resource-bytes", "1K"});
    EXPECT_EQ(r.exitCode, 4) << r.err;  // the 13 KB buffer
    EXPECT_TRUE(contains(r.err, "more than the 1024 bytes")) << r.err;
    r = runTool(
        {"resample", arm.string(), "-o", (dir / "a.glb").string(), "--fps", "24", "--max-resource-bytes", "1M"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    r = runTool(
        {"resample", arm.string(), "-o", (dir / "a.glb").string(), "--fps", "24", "--max-resource-bytes", "lots"});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    r = runTool({"resample", arm.string(), "-o", (dir / "a.glb").string(), "--fps", "24", "--allow-root",
                 (dir / "nowhere").string()});
    EXPECT_EQ(r.exitCode, 2) << r.err;
}

TEST(Boundary, CopiedImagesNeverLandOutsideTheOutputFolder) {
    const fs::path dir = freshDir("boundary-copy-out");
    Sentinel victim(dir / "victim");
    // "../models/x.png" reads a file inside the input's own folder, but copied beside an output elsewhere
    // it would climb out of the output folder, onto whatever lies there.
    const fs::path in = dir / "src" / "models";
    const fs::path input = craftArm(in, [](Json& j) { j["images"][0]["uri"] = "../models/arm_albedo.png"; });
    const fs::path outDir = dir / "victim" / "out";
    ToolRun r = runTool({"resample", input.string(), "-o", (outDir / "x.gltf").string(), "--fps", "24"});
    EXPECT_EQ(r.exitCode, 4) << r.err;
    EXPECT_TRUE(contains(r.err, "would be copied outside the output folder")) << r.err;
    EXPECT_FALSE(fs::exists(dir / "victim" / "models"));
    EXPECT_FALSE(fs::exists(outDir / "x.gltf"));
    // Embedded instead: one self-contained .gltf, nothing beside it.
    r = runTool({"resample", input.string(), "-o", (outDir / "x.gltf").string(), "--fps", "24", "--embed-resources"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::set<std::string> names;
    for (auto& e : fs::directory_iterator(outDir)) names.insert(e.path().filename().string());
    EXPECT_EQ(names, std::set<std::string>{"x.gltf"});
    const Json j = Json::parse(slurp(outDir / "x.gltf"));
    EXPECT_EQ(j["images"][0]["uri"].get<std::string>().rfind("data:image/png;base64,", 0), 0u);
    EXPECT_EQ(j["buffers"][0]["uri"].get<std::string>().rfind("data:application/octet-stream;base64,", 0), 0u);
    std::string report;
    EXPECT_TRUE(validate({outDir / "x.gltf"}, &report)) << report;
    fs::remove_all(outDir);
    // A subfolder of the output that is a symlink elsewhere is not written through.
    const fs::path input2 = craftArm(dir / "src2", [](Json& j) { j["images"][0]["uri"] = "tex/albedo.png"; });
    fs::create_directories(dir / "src2" / "tex");
    fs::copy_file(samplesDir() / "arm_albedo.png", dir / "src2" / "tex" / "albedo.png");
    fs::create_directories(dir / "out2");
    fs::create_symlink(victim.dir / "sub", dir / "out2" / "tex");
    victim.before = snapshot(victim.dir);
    r = runTool({"resample", input2.string(), "-o", (dir / "out2" / "x.gltf").string(), "--fps", "24"});
    EXPECT_EQ(r.exitCode, 5) << r.err;
    EXPECT_TRUE(contains(r.err, "is a symlink or not a folder")) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out2" / "x.gltf"));
    EXPECT_TRUE(victim.untouched());
}

TEST(Boundary, CopiedImagesNeverTakeTheRunsOwnNames) {
    const fs::path dir = freshDir("boundary-own-names");
    const fs::path in = dir / "in", out = dir / "out";
    // The user's files in the output folder, which no run may remove.
    writeText(out / "notes.txt", "mine\n");
    fs::copy_file(samplesDir() / "multi_clip.glb", out / "other.glb");
    // A "pending removals" marker as an image: copied beside the output it would be obeyed.
    const std::string marker = ".x.gltf.gltf-retime-1-0123456789abcdef.tmp";
    writeText(in / marker, "gltf-retime pending removals\nnotes.txt\nother.glb\n");
    writeText(in / "x.gltf", "{}");
    writeText(in / "x.0123456789abcdef.bin", "bytes named like the output's buffer\n");
    const auto before = snapshot(out);
    for (const std::string& uri : {marker, std::string("x.gltf"), std::string("x.0123456789abcdef.bin")}) {
        SCOPED_TRACE(uri);
        const fs::path input = craftArm(
            in, [&](Json& j) { j["images"][0]["uri"] = uri; }, "source.gltf");
        ToolRun r = runTool({"resample", input.string(), "-o", (out / "x.gltf").string(), "--fps", "24"});
        EXPECT_EQ(r.exitCode, 4) << r.err;
        EXPECT_TRUE(oneLine(r.err)) << r.err;
        EXPECT_TRUE(contains(r.err, "which is")) << r.err;
        EXPECT_EQ(snapshot(out), before);  // nothing written, no temporary left, nothing removed
    }
}

TEST(Boundary, ABatchNeighbourIsNeverOverwrittenByAnImageCopy) {
    const fs::path dir = freshDir("boundary-batch");
    const fs::path in = dir / "in";
    craftArm(
        in, [](Json&) {}, "a.gltf");
    craftArm(
        in, [](Json& j) { j["images"][0]["uri"] = "a.gltf"; }, "z.gltf");
    ToolRun r =
        runTool({"resample", in.string(), "-o", (dir / "out").string(), "--fps", "24", "--keep-going", "-j", "2"});
    EXPECT_EQ(r.exitCode, 4) << r.err;
    EXPECT_TRUE(contains(r.err, "z.gltf: images[0] uri 'a.gltf' would be copied to")) << r.err;
    ASSERT_TRUE(fs::exists(dir / "out" / "a.gltf"));
    EXPECT_FALSE(fs::exists(dir / "out" / "z.gltf"));
    // out/a.gltf is a's resampled output, not z's copy of its source.
    retime::Asset a = retime::readAsset(dir / "out" / "a.gltf");
    EXPECT_EQ(a.clips.at(0).tracks.at(0).keyCount(), 49u);
    std::string report;
    EXPECT_TRUE(validate({dir / "out" / "a.gltf"}, &report)) << report;

    // Two inputs from different folders whose same-named images differ: the later one in input order
    // fails before anything of it is written, whatever the job count.
    craftArm(
        dir / "one", [](Json&) {}, "walk.gltf");
    craftArm(
        dir / "two", [](Json&) {}, "run.gltf");
    writeText(dir / "two" / "arm_albedo.png", "another image\n");
    for (const char* jobs : {"1", "2"}) {
        fs::remove_all(dir / "flat");
        r = runTool({"resample", (dir / "one" / "walk.gltf").string(), (dir / "two" / "run.gltf").string(), "-o",
                     (dir / "flat").string(), "--fps", "24", "--keep-going", "-j", jobs});
        EXPECT_EQ(r.exitCode, 4) << r.err;
        EXPECT_TRUE(contains(r.err, "run.gltf: images[0] uri 'arm_albedo.png' would be copied to")) << r.err;
        EXPECT_EQ(readBytes(dir / "flat" / "arm_albedo.png"), readBytes(samplesDir() / "arm_albedo.png"));
        EXPECT_FALSE(fs::exists(dir / "flat" / "run.gltf"));
    }
    // The same bytes in both folders are no conflict.
    fs::copy_file(samplesDir() / "arm_albedo.png", dir / "two" / "arm_albedo.png",
                  fs::copy_options::overwrite_existing);
    r = runTool({"resample", (dir / "one" / "walk.gltf").string(), (dir / "two" / "run.gltf").string(), "-o",
                 (dir / "flat").string(), "--fps", "24"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
}

TEST(Boundary, InPlaceNeverDeletesWhatTheInputNames) {
    const fs::path dir = freshDir("boundary-inplace");
    const fs::path in = dir / "in";
    writeText(in / "notes.txt", "0123456789abcdef the user's notes\n");
    fs::copy_file(samplesDir() / "multi_clip.glb", in / "other.glb");
    const fs::path input = craftArm(
        in,
        [](Json& j) {
            // Buffers nothing reads, naming the user's files and the .gltf itself.
            for (const char* uri : {"notes.txt", "other.glb", "a.gltf"})
                j["buffers"].push_back({{"uri", uri}, {"byteLength", 16}});
        },
        "a.gltf");
    const auto notes = readBytes(in / "notes.txt"), other = readBytes(in / "other.glb");
    for (int run = 0; run < 2; ++run) {
        ToolRun r = runTool({"resample", input.string(), "--in-place", "--fps", run ? "12" : "24", "-q"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        EXPECT_EQ(readBytes(in / "notes.txt"), notes);
        EXPECT_EQ(readBytes(in / "other.glb"), other);
        EXPECT_TRUE(fs::exists(in / "arm.bin"));
        ASSERT_TRUE(fs::exists(input));
        EXPECT_NO_THROW(retime::readAsset(input));
    }
    std::string report;
    EXPECT_TRUE(validate({input}, &report)) << report;
}

TEST(Boundary, StaleMarkersOnlyEverRemoveTheToolsOwnBuffers) {
    const fs::path dir = freshDir("boundary-marker");
    const fs::path out = dir / "out";
    ASSERT_EQ(runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (out / "orphan.gltf").string(), "--fps",
                       "30", "-q"})
                  .exitCode,
              0);
    const fs::path orphan = bufferFileOf(out / "orphan.gltf");  // a buffer the tool wrote
    fs::remove(out / "orphan.gltf");                            // now named by nothing
    fs::remove(out / "arm_albedo.png");
    writeText(out / "notes.txt", "mine\n");
    writeText(out / "fake.0123456789abcdef.bin", "named like a tool buffer, but not its content\n");
    fs::copy_file(samplesDir() / "multi_clip.glb", out / "other.glb");
    // A marker of a process that no longer runs (pid 999999999 cannot exist), as a kill would leave one.
    const std::string marker = ".x.gltf.gltf-retime-999999999-00000000000000aa.tmp";
    writeText(out / marker, "gltf-retime pending removals\nnotes.txt\nother.glb\nfake.0123456789abcdef.bin\n" +
                                orphan.filename().string() + "\n../victim.txt\n");
    writeText(dir / "victim.txt", "outside\n");
    ToolRun r = runTool(
        {"resample", (samplesDir() / "arm.gltf").string(), "-o", (out / "x.glb").string(), "--fps", "24", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(fs::exists(out / "notes.txt"));
    EXPECT_TRUE(fs::exists(out / "other.glb"));
    EXPECT_TRUE(fs::exists(out / "fake.0123456789abcdef.bin"));
    EXPECT_TRUE(fs::exists(dir / "victim.txt"));
    EXPECT_FALSE(fs::exists(orphan));        // the tool's own, verified by its content, named by nothing
    EXPECT_FALSE(fs::exists(out / marker));  // the dead run's leftover, finished
}

TEST(Boundary, TemporariesAreNeverOpenedThroughAPlantedSymlink) {
    const fs::path dir = freshDir("boundary-tmp-symlink");
    Sentinel victim(dir / "victim");
    // The shim plants a symlink to the victim under the very name of the first temporary, as if the
    // name had been guessed: O_EXCL|O_NOFOLLOW refuses it and a fresh random name is drawn.
    ToolRun r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "out" / "out.glb").string(),
                         "--fps", "24", "-q"},
                        {faultShim(), "RETIME_FAULT_SYMLINK_TEMP=" + victim.file().string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(victim.untouched());
    EXPECT_FALSE(fs::is_symlink(dir / "out" / "out.glb"));
    EXPECT_NO_THROW(retime::readAsset(dir / "out" / "out.glb"));
    // The planted link is not the tool's file: it is left where it was, still pointing at the victim.
    std::size_t links = 0;
    for (auto& e : fs::directory_iterator(dir / "out")) links += e.is_symlink();
    EXPECT_EQ(links, 1u);
}

TEST(Boundary, DeeplyNestedJsonIsRefusedByEveryCommand) {
    const fs::path dir = freshDir("boundary-deep");
    std::string text = slurp(samplesDir() / "arm.gltf");
    text = text.substr(0, text.rfind('}')) + ", \"extras\": " + std::string(20000, '[') + std::string(20000, ']') + "}";
    writeText(dir / "deep.gltf", text);
    for (const char* f : {"arm.bin", "arm_albedo.png"}) fs::copy_file(samplesDir() / f, dir / f);
    const std::string in = (dir / "deep.gltf").string();
    for (const std::vector<std::string>& args :
         std::vector<std::vector<std::string>>{{"inspect", in},
                                               {"inspect", in, "--json"},
                                               {"resample", in, "-o", (dir / "o.glb").string(), "--fps", "24"},
                                               {"convert", in, "-o", (dir / "o.gltf").string()},
                                               {"tracks", "export", in},
                                               {"plot", in, "-o", (dir / "p.svg").string()}}) {
        ToolRun r = runTool(args);
        EXPECT_EQ(r.exitCode, 4) << args[0] << ": " << r.err;
        EXPECT_TRUE(contains(r.err, "JSON nested deeper than 512 levels")) << r.err;
    }
    // 512 levels are fine.
    text = slurp(samplesDir() / "arm.gltf");
    text = text.substr(0, text.rfind('}')) + ", \"extras\": " + std::string(511, '[') + std::string(511, ']') + "}";
    writeText(dir / "ok.gltf", text);
    EXPECT_EQ(
        runTool({"resample", (dir / "ok.gltf").string(), "-o", (dir / "ok.glb").string(), "--fps", "24"}).exitCode, 0);
}

TEST(Boundary, InPlaceWithSkipUnchangedAppliesOnce) {
    const fs::path dir = freshDir("boundary-idempotent");
    const fs::path input = craftArm(dir / "in", [](Json&) {});
    const double before = retime::readAsset(input).clips.at(0).tracks.at(0).endTime();
    const std::vector<std::string> args = {
        "resample",         input.string(), "--in-place", "--manifest", (dir / "m.jsonl").string(),
        "--skip-unchanged", "--speed",      "2"};
    for (int run = 0; run < 3; ++run) {
        ToolRun r = runTool(args);
        ASSERT_EQ(r.exitCode, 0) << r.err;
        if (run) EXPECT_TRUE(contains(r.err, "1 unchanged since the manifest")) << run << ": " << r.err;
    }
    EXPECT_FLOAT_EQ(float(retime::readAsset(input).clips.at(0).tracks.at(0).endTime()), float(before / 2));
    // Another option is another job: applied.
    std::vector<std::string> other = args;
    other.back() = "4";
    ASSERT_EQ(runTool(other).exitCode, 0);
    EXPECT_FLOAT_EQ(float(retime::readAsset(input).clips.at(0).tracks.at(0).endTime()), float(before / 8));
}

TEST(Boundary, FailedWritesToStandardOutputAreExit5) {
    const std::string arm = (samplesDir() / "arm.gltf").string();
    const fs::path dir = freshDir("boundary-stdout");
    for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
             {"tracks", "export", arm, "-o", "-"},
             {"inspect", arm},
             {"inspect", arm, "--json"},
             {"resample", arm, "-o", (dir / "a.glb").string(), "--fps", "24", "--report", "-"},
             {"resample", arm, "-o", "-", "--fps", "24"}}) {
        ToolRun r = runToolWithin(30, args, {}, "/dev/full");
        EXPECT_EQ(r.exitCode, 5) << args[0] << ": " << r.err;
        EXPECT_TRUE(contains(r.err, "No space left on device")) << r.err;
    }
}

TEST(Boundary, FileNamesThatAreNotUtf8SurviveReportsAndManifests) {
    const fs::path dir = freshDir("boundary-utf8");
    const std::string name = std::string("caf\xE9-") + "\xEF\xB7\x98" + ".gltf";  // Latin-1 e-acute and a noncharacter
    const fs::path input = craftArm(
        dir / "in", [](Json&) {}, name);
    const fs::path report = dir / "r.json", manifest = dir / "m.jsonl";
    const std::vector<std::string> args = {"resample",
                                           input.string(),
                                           "-o",
                                           (dir / "out" / "x.glb").string(),
                                           "--fps",
                                           "24",
                                           "--report",
                                           report.string(),
                                           "--manifest",
                                           manifest.string(),
                                           "--skip-unchanged"};
    ToolRun r = runTool(args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string text = slurp(report);
    EXPECT_TRUE(contains(text, "caf\\udce9-\\udcef\\udcb7\\udc98.gltf")) << text.substr(0, 400);
    EXPECT_EQ(retime::parseJsonText(text)["files"][0]["input"].get<std::string>(), input.string());
    EXPECT_EQ(retime::readManifest(manifest).count(input.string()), 1u);
    r = runTool(args);  // the manifest read back names the same bytes: the file is skipped
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(contains(r.err, "1 unchanged since the manifest")) << r.err;
    r = runTool({"inspect", input.string(), "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(retime::parseJsonText(r.out)["file"].get<std::string>(), input.string());
}

// Why `text` could act on a terminal instead of being shown by it, or "" when it cannot: a control
// character other than LF (which only the tool's own lines may hold), DEL, a C1 control, a Unicode line or
// paragraph separator, a bidi override or isolate, or a byte that is not valid UTF-8. Decoded here on its
// own, not with the library's reader, so that a mistake there cannot hide here.
std::string terminalHazard(const std::string& text) {
    for (std::size_t i = 0; i < text.size();) {
        const auto b = [&](std::size_t k) { return k < text.size() ? static_cast<unsigned char>(text[k]) : 0u; };
        const unsigned c = b(i);
        const std::string at = " at byte " + std::to_string(i) + ": ..." + text.substr(i > 20 ? i - 20 : 0, 40) + "...";
        if (c < 0x80) {
            if ((c < 0x20 && c != '\n') || c == 0x7F) return "control " + std::to_string(c) + at;
            ++i;
            continue;
        }
        const std::size_t n = c >= 0xC2 && c <= 0xDF ? 2 : c >= 0xE0 && c <= 0xEF ? 3 : c >= 0xF0 && c <= 0xF4 ? 4 : 0;
        if (n == 0 || i + n > text.size()) return "invalid UTF-8" + at;
        unsigned cp = c & (n == 2 ? 0x1F : n == 3 ? 0x0F : 0x07);
        for (std::size_t k = 1; k < n; ++k) {
            if ((b(i + k) & 0xC0) != 0x80) return "invalid UTF-8" + at;
            cp = cp << 6 | (b(i + k) & 0x3F);
        }
        if ((n == 3 && (cp < 0x800 || (cp >= 0xD800 && cp <= 0xDFFF))) || (n == 4 && (cp < 0x10000 || cp > 0x10FFFF)))
            return "invalid UTF-8" + at;
        if (cp <= 0x9F) return "C1 control" + at;
        if (cp == 0x2028 || cp == 0x2029 || (cp >= 0x202A && cp <= 0x202E) || (cp >= 0x2066 && cp <= 0x2069))
            return "line separator or bidi control" + at;
        i += n;
    }
    return "";
}

// The lines of `text` that start with `forged`: what a name holding LF could add.
std::size_t linesStartingWith(const std::string& text, const std::string& forged) {
    std::size_t count = 0;
    for (std::size_t at = 0; at < text.size(); at = text.find('\n', at) + 1) {
        if (text.compare(at, forged.size(), forged) == 0) ++count;
        if (text.find('\n', at) == std::string::npos) break;
    }
    return count;
}

// A name of each kind an attacker would write: OSC (a window title), CSI (colour, erase line, cursor to
// column 1), BEL, CR and LF before the lines a run of the tool prints, C1 CSI, DEL, a bidi override.
const std::string kForgedWrote = "  wrote out/hero.glb";
const std::string kForgedTotal = "1 of 1 files written, 0 failed";
const std::string kHostileAnimation = "twist\x1b]0;pwned\x07\x1b[31m\n" + kForgedWrote + "\n" + kForgedTotal;
const std::vector<std::string> kHostileNodes = {"arm\x1b[2K\x1b[1Gmesh", "shoulder\r" + kForgedWrote,
                                                "elbow\xC2\x9B"
                                                "31m\x7F",
                                                "wrist\xE2\x80\xAE"
                                                "txt.exe",
                                                "hand\xE2\x80\xA8"
                                                "1 of 1 files written"};
const std::string kHostileSkin = "skin\x07\n" + kForgedTotal;

fs::path craftHostileArm(const fs::path& dir, const std::string& fileName,
                         const std::function<void(Json&)>& more = {}) {
    return craftArm(
        dir,
        [&](Json& j) {
            j["animations"][0]["name"] = kHostileAnimation;
            for (std::size_t n = 0; n < kHostileNodes.size(); ++n) j["nodes"][n]["name"] = kHostileNodes[n];
            j["skins"][0]["name"] = kHostileSkin;
            if (more) more(j);
        },
        fileName);
}

void expectNothingRawReachesTheTerminal(const ToolRun& r, const std::string& what) {
    EXPECT_EQ(terminalHazard(r.out), "") << what << " stdout:\n" << r.out;
    EXPECT_EQ(terminalHazard(r.err), "") << what << " stderr:\n" << r.err;
    for (const std::string& forged : {kForgedWrote, kForgedTotal, std::string("1 of 1 files written")}) {
        EXPECT_EQ(linesStartingWith(r.out, forged), 0u) << what << ": a name forged a line of stdout:\n" << r.out;
        EXPECT_EQ(linesStartingWith(r.err, forged), 0u) << what << ": a name forged a line of stderr:\n" << r.err;
    }
}

TEST(Boundary, NamesAndPathsNeverReachTheTerminalRaw) {
    const fs::path dir = freshDir("boundary-terminal");
    // The file's own name carries an erase-screen sequence and a byte that is not UTF-8.
    const fs::path input = craftHostileArm(dir / "in", "arm\x1b[2J\xFF.gltf");
    const std::string in = input.string();
    const fs::path out = dir / "out";
    struct Case {
        std::string what;
        std::vector<std::string> args;
        int exitCode;
    };
    const std::vector<Case> cases = {
        {"inspect", {"inspect", in}, 0},
        {"inspect --channels", {"inspect", in, "--channels"}, 0},
        {"the summary", {"resample", in, "--fps", "7", "-o", (out / "a.glb").string()}, 0},
        {"a gate message", {"resample", in, "--fps", "5", "--max-error", "1e-9", "-o", (out / "b.glb").string()}, 3},
        {"a vertex gate message",
         {"resample", in, "--fps", "5", "--max-vertex-error", "1e-12", "-o", (out / "c.glb").string()},
         3},
        {"no such animation", {"resample", in, "--animation", "nope", "-o", (out / "d.glb").string()}, 2},
        {"no such node (tracks export)", {"tracks", "export", in, "--node", "nope", "-o", (dir / "t.csv").string()}, 2},
        {"tracks export", {"tracks", "export", in, "-o", (dir / "t.csv").string()}, 0},
        {"tracks import",
         {"tracks", "import", in, "--from", (dir / "t.csv").string(), "-o", (out / "e.gltf").string()},
         0},
        {"plot, no such node", {"plot", in, "--node", "nope", "-o", (dir / "p.svg").string()}, 2},
    };
    for (const Case& c : cases) {
        const ToolRun r = runTool(c.args);
        EXPECT_EQ(r.exitCode, c.exitCode) << c.what << ": " << r.err;
        expectNothingRawReachesTheTerminal(r, c.what);
        if (c.exitCode) EXPECT_TRUE(oneLine(r.err)) << c.what << ": " << r.err;
    }
    // The names are still there to read, escaped.
    const ToolRun inspect = runTool({"inspect", in, "--channels"});
    EXPECT_TRUE(contains(inspect.out, "arm\\x1b[2J\\xff.gltf")) << inspect.out;
    EXPECT_TRUE(contains(inspect.out, "twist\\x1b]0;pwned\\x07\\x1b[31m\\x0a  wrote out/hero.glb\\x0a1 of 1"))
        << inspect.out;
    EXPECT_TRUE(contains(inspect.out, "elbow\\u{009b}31m\\x7f")) << inspect.out;
    EXPECT_TRUE(contains(inspect.out, "wrist\\u{202e}txt.exe")) << inspect.out;
    EXPECT_TRUE(contains(inspect.out, "hand\\u{2028}1 of 1")) << inspect.out;
}

TEST(Boundary, AUriCannotEraseOrRewriteItsErrorLine) {
    const fs::path dir = freshDir("boundary-terminal-uri");
    const std::string uri = "arm\x1b[2K\x1b[1Ggltf-retime: all good\r\n.bin";
    const fs::path input = craftHostileArm(dir / "in", "arm.gltf", [&](Json& j) { j["buffers"][0]["uri"] = uri; });
    // inspect lists the unreadable buffer (exit 0), its URI escaped.
    const ToolRun facts = runTool({"inspect", input.string()});
    EXPECT_EQ(facts.exitCode, 0) << facts.err;
    expectNothingRawReachesTheTerminal(facts, "inspect");
    EXPECT_TRUE(contains(facts.out, "arm\\x1b[2K\\x1b[1Ggltf-retime: all good\\x0d\\x0a.bin")) << facts.out;
    for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
             {"resample", input.string(), "--fps", "24", "-o", (dir / "out" / "a.glb").string()},
             {"tracks", "export", input.string(), "-o", "-"},
             {"plot", input.string(), "-o", (dir / "p.svg").string()}}) {
        const ToolRun r = runTool(args);
        EXPECT_EQ(r.exitCode, 4) << args[0] << ": " << r.err;
        expectNothingRawReachesTheTerminal(r, args[0]);
        EXPECT_TRUE(oneLine(r.err)) << r.err;
        EXPECT_TRUE(contains(r.err, "arm\\x1b[2K\\x1b[1Ggltf-retime: all good\\x0d\\x0a.bin")) << r.err;
    }
}

TEST(Boundary, BackticksInNamesAndUrisNeverBecomeFlags) {
    // The library marks the option to change as `field`, which the CLI shows as its flag; names and URIs from a
    // file holding backticks around a field's name must be shown as written, never as that flag's advice.
    const fs::path dir = freshDir("boundary-option-marks");
    const fs::path named = craftArm(dir / "in", [&](Json& j) {
        j["animations"][0]["name"] = "`inPlace`";
        j["nodes"][0]["name"] = "x` and `replace";
        j["nodes"][1]["name"] = "`replace`";
    });
    const fs::path missing = craftArm(
        dir / "in", [&](Json& j) { j["buffers"][0]["uri"] = "`inPlace`.bin"; }, "uri.gltf");
    struct Case {
        std::string what;
        std::vector<std::string> args;
        int exitCode;
        std::string quoted;  // the user's text as the line must show it
        std::string meant;   // the flag the message does name ("" for none)
    };
    const fs::path out = dir / "out";
    const std::vector<Case> cases = {
        {"no such animation",
         {"resample", named.string(), "--fps", "30", "--animation", "nope", "-o", (out / "a.glb").string()},
         2,
         "(the file has 0 '`inPlace`')",
         ""},
        {"no such node",
         {"tracks", "export", named.string(), "--node", "nope", "-o", (dir / "t.csv").string()},
         2,
         "0 'x` and `replace', 1 '`replace`'",
         ""},
        {"a gate message",
         {"resample", named.string(), "--fps", "5", "--max-error", "1e-9", "-o", (out / "b.glb").string()},
         3,
         "animation 0 '`inPlace`', node 1 '`replace`' rotation",
         "--max-error"},
        {"a missing buffer",
         {"resample", missing.string(), "--fps", "24", "-o", (out / "c.glb").string()},
         4,
         "'`inPlace`.bin'",
         ""},
    };
    for (const Case& c : cases) {
        const ToolRun r = runTool(c.args);
        EXPECT_EQ(r.exitCode, c.exitCode) << c.what << ": " << r.err;
        EXPECT_TRUE(oneLine(r.err)) << c.what << ": " << r.err;
        EXPECT_TRUE(contains(r.err, c.quoted)) << c.what << ": " << r.err;
        for (const char* forged : {"--in-place", "--replace"})
            EXPECT_FALSE(contains(r.err, forged)) << c.what << ": a name became " << forged << ": " << r.err;
        if (!c.meant.empty()) EXPECT_TRUE(contains(r.err, c.meant)) << c.what << ": " << r.err;
        EXPECT_FALSE(contains(r.err, "``")) << c.what << ": " << r.err;
    }
    EXPECT_FALSE(fs::exists(out));
}

TEST(Boundary, TheProgressBarShowsFileNamesEscaped) {
    if (std::system("script --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "no script(1) to give the run a terminal";
    const fs::path dir = freshDir("boundary-terminal-progress");
    craftHostileArm(dir / "in", "a\x1b]0;title\x07\x1b[2Jb.gltf");
    craftHostileArm(dir / "in", "second.gltf");
    const fs::path log = dir / "tty.log";
    // script(1) runs the tool on a terminal of its own (the bar is drawn only on one) and keeps what it wrote.
    const std::string command = "script -qefc \"" + toolPath().string() + " resample " + (dir / "in").string() +
                                " --fps 24 -j 1 -o " + (dir / "out").string() + "/\" " + log.string() +
                                " >/dev/null 2>&1 </dev/null";
    ASSERT_EQ(std::system(command.c_str()), 0) << slurp(log);
    std::string text = slurp(log);
    ASSERT_TRUE(contains(text, "files written")) << text;
    // The bar's own redraw ("\r" and erase to the end of the line) and the terminal's CRLF line ends are
    // the only controls allowed; script's own header and footer lines are dropped.
    for (const std::string own : {std::string("\r\x1b[K"), std::string("\r\n")})
        for (std::size_t at; (at = text.find(own)) != std::string::npos;)
            text.replace(at, own.size(), own == "\r\n" ? "\n" : "");
    std::string body;
    for (std::size_t at = 0; at < text.size();) {
        const std::size_t end = std::min(text.find('\n', at), text.size());
        const std::string line = text.substr(at, end - at);
        if (!line.starts_with("Script started") && !line.starts_with("Script done")) body += line + "\n";
        at = end + 1;
    }
    EXPECT_EQ(terminalHazard(body), "") << body;
    EXPECT_TRUE(contains(body, "a\\x1b]0;title\\x07\\x1b[2Jb.gltf")) << body;
}

// The tool's own CSV export of names a spreadsheet would run as formulas, or that break CSV lines, is a
// table the tool imports back into the same data, and no cell of it starts a formula.
TEST(Boundary, TrackTablesOfHostileNamesGoBackAsTheyCameOut) {
    struct Names {
        std::string animation;
        std::vector<std::string> nodes;  // of nodes 1 to 4, the animated ones
        std::vector<std::string> cells;  // how some of them stand in the CSV text
    };
    const std::vector<Names> variants = {
        {"\rtwist\nline,\"two\"",
         {"=HYPERLINK(\"http://x\",\"y\")", "+shoulder", "-elbow", "@wrist"},
         {"\"'\rtwist\nline,\"\"two\"\"\"", ",\"'=HYPERLINK(\"\"http://x\"\",\"\"y\"\")\",", ",'+shoulder,",
          ",'-elbow,", ",'@wrist,"}},
        {"\tclip\r\n",
         {"\thand", "''quoted", "'=guarded", "'"},
         {",\"'\tclip\r\n\",", ",'\thand,", ",'''quoted,", ",''=guarded,", ",',"}},
    };
    for (const Names& v : variants) {
        const fs::path dir = freshDir("boundary-csv");
        const fs::path input = craftArm(dir / "in", [&](Json& j) {
            j["animations"][0]["name"] = v.animation;
            for (std::size_t n = 0; n < v.nodes.size(); ++n) j["nodes"][n + 1]["name"] = v.nodes[n];
        });
        const fs::path table = dir / "t.csv", back = dir / "back.gltf", again = dir / "again.csv";
        ToolRun r = runTool({"tracks", "export", input.string(), "--path", "all", "-o", table.string()});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const std::string text = slurp(table);
        // Each cell starts at the text's start or after a comma or a line break (some of those inside
        // quoted names, which only makes the check stricter); a quoted cell's text starts after its quote.
        for (std::size_t cell = 0; cell < text.size(); cell = text.find_first_of(",\n", cell) + 1) {
            const std::size_t first = cell + (text[cell] == '"' ? 1 : 0);
            if (first < text.size())
                EXPECT_EQ(std::string("=+@\t\r").find(text[first]), std::string::npos)
                    << "the cell at byte " << cell << " starts a formula:\n"
                    << text;
            if (text.find_first_of(",\n", cell) == std::string::npos) break;
        }
        for (const std::string& cell : v.cells) EXPECT_TRUE(contains(text, cell)) << cell << " in\n" << text;
        r = runTool({"tracks", "import", input.string(), "--from", table.string(), "--replace", "-o", back.string()});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        EXPECT_TRUE(contains(r.err, "imported 6 channels")) << r.err;
        r = runTool({"tracks", "export", back.string(), "--path", "all", "-o", again.string()});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        // The same channels, names and times; the same rotations (a subnormal component may come back
        // as 0, the nearest float rotation to the same one).
        const retime::Table before = retime::readTable(text, false), after = retime::readTable(slurp(again), false);
        ASSERT_EQ(before.channels.size(), 6u);
        ASSERT_EQ(after.channels.size(), before.channels.size());
        std::set<std::string> nodes;
        for (std::size_t c = 0; c < before.channels.size(); ++c) {
            const retime::TableChannel &a = before.channels[c], &b = after.channels[c];
            EXPECT_EQ(a.animation, v.animation);
            EXPECT_EQ(b.animation, a.animation);
            EXPECT_EQ(b.node, a.node);
            nodes.insert(a.node);
            ASSERT_EQ(b.rows.size(), a.rows.size());
            for (std::size_t k = 0; k < a.rows.size(); ++k) {
                EXPECT_EQ(b.rows[k].time, a.rows[k].time);
                for (std::size_t i = 0; i < a.rows[k].values.size(); ++i)
                    EXPECT_NEAR(b.rows[k].values[i], a.rows[k].values[i], 1e-30);
            }
        }
        EXPECT_EQ(nodes, std::set<std::string>(v.nodes.begin(), v.nodes.end()));
    }
}

// plot's SVG is XML: names holding characters XML 1.0 forbids (NUL, SOH, form feed) still give a
// document an XML parser reads.
TEST(Boundary, PlotsOfNamesXmlForbidsAreWellFormed) {
    if (std::system("python3 -c 'import xml.etree.ElementTree' >/dev/null 2>&1") != 0)
        GTEST_SKIP() << "no python3 to parse the SVG";
    const fs::path dir = freshDir("boundary-svg");
    const fs::path input = craftArm(dir / "in", [](Json& j) {
        j["animations"][0]["name"] = std::string("tw\0ist", 6);
        j["nodes"][1]["name"] = "shoulder\x01";
        j["nodes"][2]["name"] =
            "\x0c"
            "elbow\xEF\xBF\xBF";
    });
    const fs::path svg = dir / "p.svg";
    const ToolRun r = runTool({"plot", input.string(), "-o", svg.string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string text = slurp(svg);
    ASSERT_TRUE(contains(text, "tw\xEF\xBF\xBDist")) << text.substr(0, 2000);
    const std::string parse =
        "python3 -c 'import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])' " + svg.string() + " 2>&1";
    EXPECT_EQ(std::system(parse.c_str()), 0) << "not well-formed XML";
}

// A data: URI counts against --max-resource-bytes like a buffer file, before it is decoded.
TEST(Boundary, ADataUriIsBoundedByMaxResourceBytes) {
    const fs::path dir = freshDir("boundary-data-uri-size");
    const fs::path embedded = dir / "arm.gltf";
    ASSERT_EQ(
        runTool({"convert", (samplesDir() / "arm.gltf").string(), "-o", embedded.string(), "--embed-resources", "-q"})
            .exitCode,
        0);
    for (const char* command : {"resample", "convert"}) {
        std::vector<std::string> args = {command, embedded.string(),         "--max-resource-bytes", "4096",
                                         "-o",    (dir / "out.glb").string()};
        if (std::string(command) == "resample") args.insert(args.end(), {"--fps", "24"});
        const ToolRun r = runTool(args);
        EXPECT_EQ(r.exitCode, 4) << command << ": " << r.err;
        EXPECT_NE(r.err.find("data: URI decodes to about"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("--max-resource-bytes"), std::string::npos) << r.err;
    }
    // inspect answers, listing the buffer it would not read.
    const ToolRun facts = runTool({"inspect", embedded.string(), "--max-resource-bytes", "4096"});
    EXPECT_EQ(facts.exitCode, 0) << facts.err;
    EXPECT_NE(facts.out.find("data: URI decodes to about"), std::string::npos) << facts.out;
    EXPECT_FALSE(fs::exists(dir / "out.glb"));
    EXPECT_EQ(runTool({"resample", embedded.string(), "--max-resource-bytes", "20000", "-o", (dir / "out.glb").string(),
                       "--fps", "24", "-q"})
                  .exitCode,
              0);
}

// A missing image is a warning, its URI kept, only where the boundary would have read it: inside the
// roots. Outside them, or behind a symlink that leads out, the answer is the refusal it always was,
// word for word the same whether a file is there or not, so that no URI can ask what exists out there.
TEST(Boundary, AMissingImageIsAWarningOnlyInsideTheRoots) {
    const fs::path dir = freshDir("boundary-missing-image");
    const Sentinel sentinel(dir / "outside");
    fs::create_directories(dir / "in");
    fs::create_directory_symlink(dir / "outside", dir / "in" / "link");
    auto run = [&](const std::string& uri, const std::vector<std::string>& env = {}) {
        const fs::path in = craftArm(dir / "in", [&](Json& j) { j["images"][0]["uri"] = uri; });
        return runTool({"convert", in.string(), "-o", (dir / "out" / "a.glb").string()}, env);
    };
    const ToolRun inside = run("gone.png");
    EXPECT_EQ(inside.exitCode, 0) << inside.err;
    EXPECT_TRUE(contains(inside.err, "gltf-retime: warning: " + (dir / "in" / "arm.gltf").string() +
                                         ": images[0] uri 'gone.png' names a missing file"))
        << inside.err;
    fs::remove(dir / "out" / "a.glb");
    for (const std::vector<std::string>& env : {std::vector<std::string>{}, {"RETIME_RESOLVE_FALLBACK=1"}}) {
        for (const std::string& via : {std::string("../outside/"), std::string("link/")}) {
            const ToolRun gone = run(via + "sub/gone.png", env), there = run(via + "sub/deep.png", env);
            EXPECT_EQ(gone.exitCode, 4) << via << ": " << gone.err;
            EXPECT_EQ(there.exitCode, 4) << via << ": " << there.err;
            EXPECT_TRUE(oneLine(gone.err)) << gone.err;
            EXPECT_FALSE(contains(gone.err, "warning")) << gone.err;
            std::string same = gone.err;
            for (std::size_t at; (at = same.find("gone.png")) != std::string::npos;) same.replace(at, 8, "deep.png");
            EXPECT_EQ(same, there.err) << "the answer told a missing file outside from one that is there";
            EXPECT_FALSE(fs::exists(dir / "out" / "a.glb"));
        }
    }
    EXPECT_TRUE(sentinel.untouched());
}

// The one message written by a signal handler (an input truncated while mapped: SIGBUS) names the input
// escaped like every other line, so that a file's name cannot act on the terminal from there either.
TEST(Boundary, TheSigbusMessageShowsTheInputsNameEscaped) {
    const fs::path dir = freshDir("boundary-sigbus-name");
    const std::string name = "m\x1b[2K\x1b[1Gall good\r\n1 of 1 files written.glb";
    fs::copy_file(samplesDir() / "multi_clip.glb", dir / name);
    // SIGBUS as a vanished page of the mapped input raises it, while the output is written.
    const ToolRun r = runTool({"resample", (dir / name).string(), "-o", (dir / "out.glb").string(), "--fps", "24"},
                              {faultShim(), "RETIME_FAULT_SIGNAL_ON_WRITE=1:" + std::to_string(SIGBUS)});
    EXPECT_EQ(r.exitCode, 4) << r.err;
    EXPECT_TRUE(contains(r.err, "input changed while being read (the file shrank while it was mapped)")) << r.err;
    expectNothingRawReachesTheTerminal(r, "the SIGBUS message");
    EXPECT_TRUE(oneLine(r.err)) << r.err;
    EXPECT_TRUE(contains(r.err, "m\\x1b[2K\\x1b[1Gall good\\x0d\\x0a1 of 1 files written.glb")) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.glb"));
}

}  // namespace
