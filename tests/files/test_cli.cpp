// The executable: bad input and bad options give one line on stderr, a documented exit code, no output.
#include <gtest/gtest.h>

#include <set>

#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

#include "retime/document.hpp"
#include "support.hpp"

using namespace support;
using retime::Json;

namespace {

void writeText(const fs::path& p, const std::string& s) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << s;
}

void writeBytesTo(const fs::path& p, const std::vector<std::uint8_t>& b) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

Json readJson(const fs::path& p) { return Json::parse(std::ifstream(p)); }

std::size_t lines(const std::string& s) { return std::size_t(std::count(s.begin(), s.end(), '\n')); }

// arm.gltf with a change to its JSON, written beside a copy of its .bin and image.
fs::path brokenArm(const fs::path& dir, const std::function<void(Json&)>& edit, bool withBin = true) {
    fs::create_directories(dir);
    if (withBin) fs::copy_file(samplesDir() / "arm.bin", dir / "arm.bin", fs::copy_options::overwrite_existing);
    fs::copy_file(samplesDir() / "arm_albedo.png", dir / "arm_albedo.png", fs::copy_options::overwrite_existing);
    Json j = readJson(samplesDir() / "arm.gltf");
    edit(j);
    writeText(dir / "arm.gltf", j.dump(2));
    return dir / "arm.gltf";
}

// draco_arm.glb as .gltf + .bin, with a change to its JSON.
fs::path brokenDraco(const fs::path& dir, const std::function<void(Json&)>& edit) {
    fs::create_directories(dir);
    EXPECT_EQ(
        runTool({"convert", (samplesDir() / "draco_arm.glb").string(), "-o", (dir / "d.gltf").string(), "-q"}).exitCode,
        0);
    Json j = readJson(dir / "d.gltf");
    edit(j);
    writeText(dir / "d.gltf", j.dump(2));
    return dir / "d.gltf";
}

// arm.gltf's POSITION view made an EXT_meshopt_compression view: its view moves into a fallback buffer
// without data and the extension points at the plain floats in arm.bin, which are no meshopt stream.
Json& makeMeshopt(Json& j) {
    j["extensionsUsed"] = {"EXT_meshopt_compression"};
    j["extensionsRequired"] = {"EXT_meshopt_compression"};
    j["buffers"].push_back({{"byteLength", 432}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
    Json& v = j["bufferViews"][0];
    v["buffer"] = 1;
    v["byteStride"] = 12;
    v["extensions"]["EXT_meshopt_compression"] = {{"buffer", 0},      {"byteOffset", 0},      {"byteLength", 432},
                                                  {"byteStride", 12}, {"mode", "ATTRIBUTES"}, {"count", 36}};
    return v["extensions"]["EXT_meshopt_compression"];
}

fs::path meshoptArm(const fs::path& dir, const std::function<void(Json&)>& edit) {
    return brokenArm(dir, [&](Json& j) { edit(makeMeshopt(j)); });
}

Json& dracoExtension(Json& j) { return j["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]; }

struct BadCase {
    std::string name;
    std::function<fs::path(const fs::path&)> make;  // returns the input path
    std::string expect;                             // a word the message must contain
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

std::vector<BadCase> badCases() {
    return {
        {"missing_file", [](const fs::path& d) { return d / "nope.glb"; }, "no such file"},
        {"directory",
         [](const fs::path& d) {
             fs::create_directories(d / "dir.gltf");
             return d / "dir.gltf";
         },
         "directory"},
        {"fifo",
         [](const fs::path& d) {
             fs::create_directories(d);
             ::mkfifo((d / "pipe.glb").c_str(), 0600);
             return d / "pipe.glb";
         },
         "not a regular file"},
        {"not_gltf",
         [](const fs::path& d) {
             writeText(d / "x.gltf", "hello, not a model\n");
             return d / "x.gltf";
         },
         "not a glTF"},
        {"png_renamed",
         [](const fs::path& d) {
             writeBytesTo(d / "x.glb", readBytes(samplesDir() / "arm_albedo.png"));
             return d / "x.glb";
         },
         "not a glTF"},
        {"json_syntax",
         [](const fs::path& d) {
             writeText(d / "x.gltf", "{\"asset\": {\"version\": \"2.0\"},");
             return d / "x.gltf";
         },
         "JSON syntax error"},
        {"no_asset",
         [](const fs::path& d) {
             writeText(d / "x.gltf", "{\"nodes\": []}");
             return d / "x.gltf";
         },
         "asset.version"},
        {"truncated_glb",
         [](const fs::path& d) {
             auto b = readBytes(samplesDir() / "multi_clip.glb");
             b.resize(b.size() / 2);
             writeBytesTo(d / "x.glb", b);
             return d / "x.glb";
         },
         "truncated GLB"},
        {"corrupt_glb_chunk",
         [](const fs::path& d) {
             auto b = readBytes(samplesDir() / "multi_clip.glb");
             b[16] = 'X';
             writeBytesTo(d / "x.glb", b);
             return d / "x.glb";
         },
         "corrupt GLB"},
        {"missing_bin",
         [](const fs::path& d) {
             return brokenArm(
                 d, [](Json&) {}, false);
         },
         "missing buffer file 'arm.bin'"},
        {"accessor_out_of_bounds",
         [](const fs::path& d) { return brokenArm(d, [](Json& j) { j["accessors"][0]["count"] = 100000; }); },
         "accessor 0 reads past the end of bufferView"},
        {"bufferview_out_of_bounds",
         [](const fs::path& d) { return brokenArm(d, [](Json& j) { j["bufferViews"][2]["byteLength"] = 1000000; }); },
         "bufferView 2"},
        {"sampler_count_mismatch",
         [](const fs::path& d) {
             return brokenArm(d, [](Json& j) {
                 std::size_t out = j["animations"][0]["samplers"][0]["output"];
                 j["accessors"][out]["count"] = 100;
             });
         },
         "elements for 121 keys"},
        {"draco_bufferview_missing",
         [](const fs::path& d) { return brokenDraco(d, [](Json& j) { dracoExtension(j)["bufferView"] = 99; }); },
         "KHR_draco_mesh_compression/bufferView: refers to bufferViews[99]"},
        {"draco_attribute_missing",
         [](const fs::path& d) {
             return brokenDraco(d, [](Json& j) { dracoExtension(j)["attributes"]["POSITION"] = 42; });
         },
         "Draco attribute 42"},
        {"draco_data_corrupt",
         [](const fs::path& d) {
             fs::path p = brokenDraco(d, [](Json&) {});
             auto bin = readBytes(bufferFileOf(p));
             for (std::size_t i = 0; i < 64 && i < bin.size(); ++i) bin[i] ^= 0x5A;
             writeBytesTo(bufferFileOf(p), bin);
             return p;
         },
         "cannot decode the compressed mesh"},
        {"primitive_accessor_missing",
         [](const fs::path& d) {
             return brokenArm(d, [](Json& j) { j["meshes"][0]["primitives"][0]["indices"] = 500; });
         },
         "/meshes/0/primitives/0/indices: refers to accessors[500]"},
        {"meshopt_corrupt", [](const fs::path& d) { return meshoptArm(d, [](Json&) {}); },
         "cannot decode its ATTRIBUTES data"},
        {"meshopt_mode", [](const fs::path& d) { return meshoptArm(d, [](Json& m) { m["mode"] = "STRIPS"; }); },
         "unknown mode 'STRIPS'"},
        {"meshopt_stride",
         [](const fs::path& d) { return meshoptArm(d, [](Json& m) { m["byteStride"] = 6, m["count"] = 72; }); },
         "byteStride that is a multiple of 4"},
        {"meshopt_filter", [](const fs::path& d) { return meshoptArm(d, [](Json& m) { m["filter"] = "QUATERNION"; }); },
         "filter QUATERNION with byteStride 12"},
        {"meshopt_count", [](const fs::path& d) { return meshoptArm(d, [](Json& m) { m["count"] = 1u << 30; }); },
         "is more than the view's byteLength"},
        {"meshopt_source_outside",
         [](const fs::path& d) { return meshoptArm(d, [](Json& m) { m["byteOffset"] = 13000; }); },
         "runs past the end of buffer 0"},
        {"meshopt_fallback_huge",
         [](const fs::path& d) {
             return brokenArm(d, [](Json& j) {
                 makeMeshopt(j);
                 j["buffers"][1]["byteLength"] = std::uint64_t(1) << 50;
             });
         },
         "cannot be decoded from the 432 compressed bytes"},
    };
}

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, OneLineExitFourNoOutput) {
    const BadCase& c = GetParam();
    fs::path dir = freshDir("bad-" + c.name);
    fs::path input = c.make(dir / "in");
    for (const std::vector<std::string>& extra :
         std::vector<std::vector<std::string>>{{"convert"}, {"resample", "--fps", "30"}}) {
        fs::path outDir = dir / "out";
        fs::create_directories(outDir);
        std::vector<std::string> args = extra;
        args.insert(args.end(), {input.string(), "-o", (outDir / "result.glb").string()});
        ToolRun r = runTool(args);
        EXPECT_EQ(r.exitCode, 4) << r.err;
        EXPECT_EQ(lines(r.err), 1u) << r.err;
        EXPECT_NE(r.err.find(input.string()), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
        EXPECT_EQ(r.out, "");
        EXPECT_TRUE(fs::is_empty(outDir)) << "something was written for " << c.name;
    }
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInput, ::testing::ValuesIn(badCases()), [](const auto& i) { return i.param.name; });

TEST(Cli, UnreadableFile) {
    fs::path dir = freshDir("unreadable");
    fs::copy_file(samplesDir() / "multi_clip.glb", dir / "m.glb");
    fs::permissions(dir / "m.glb", fs::perms::none);
    // Root reads files whatever their mode (CI runs as root): the tool runs as the unprivileged user
    // nobody then, through setpriv (util-linux).
    const std::string as = ::geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups" : "";
    if (!as.empty() &&
        std::system((as + " test -x '" + toolPath().string() + "' -a -x '" + dir.string() + "'").c_str()) != 0)
        GTEST_SKIP()
            << "running as root, and nobody cannot run the tool in its test folder here (setpriv, folder modes)";
    ToolRun r = runToolUnder(as, {"convert", (dir / "m.glb").string(), "-o", (dir / "out.glb").string()});
    EXPECT_EQ(r.exitCode, 4);
    EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.glb"));
}

TEST(Cli, NeverOverwritesTheInputUnlessAsked) {
    fs::path dir = freshDir("inplace");
    fs::copy_file(samplesDir() / "multi_clip.glb", dir / "m.glb");
    auto before = readBytes(dir / "m.glb");
    ToolRun r = runTool({"resample", (dir / "m.glb").string(), "-o", (dir / "m.glb").string(), "--fps", "30"});
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_EQ(lines(r.err), 1u);
    EXPECT_EQ(readBytes(dir / "m.glb"), before);
    r = runTool({"resample", (dir / "m.glb").string(), "--in-place", "--fps", "30", "-q"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(readBytes(dir / "m.glb"), before);
    std::size_t files = 0;
    for (auto& e : fs::directory_iterator(dir)) ++files, (void)e;
    EXPECT_EQ(files, 1u);  // no temporary left behind
    std::string report;
    EXPECT_TRUE(validate({dir / "m.glb"}, &report)) << report;
}

TEST(Cli, NeverOverwritesTheInputsBufferFile) {
    // quantized.gltf reads quantized.bin. Writing another "quantized.gltf" beside it leaves that .bin
    // alone: the new file's buffer is named after its content.
    fs::path dir = freshDir("sidecar");
    for (const char* f : {"quantized.gltf", "quantized.bin"}) fs::copy_file(samplesDir() / f, dir / f);
    fs::rename(dir / "quantized.gltf", dir / "source.gltf");
    auto before = readBytes(dir / "quantized.bin");
    ToolRun r = runTool({"convert", (dir / "source.gltf").string(), "-o", (dir / "quantized.gltf").string(), "-q"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(readBytes(dir / "quantized.bin"), before);
    EXPECT_NE(bufferFileOf(dir / "quantized.gltf"), dir / "quantized.bin");
    std::string report;
    EXPECT_TRUE(validate({dir / "quantized.gltf", dir / "source.gltf"}, &report)) << report;
    // Rewriting that output again does not remove the .bin the source still reads.
    r = runTool(
        {"resample", (dir / "source.gltf").string(), "-o", (dir / "quantized.gltf").string(), "--fps", "24", "-q"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(readBytes(dir / "quantized.bin"), before);
    EXPECT_TRUE(validate({dir / "quantized.gltf", dir / "source.gltf"}, &report)) << report;
}

TEST(Cli, InPlaceGltfKeepsForeignBuffersAndReplacesItsOwn) {
    fs::path dir = freshDir("inplace-gltf");
    for (const char* f : {"quantized.gltf", "quantized.bin"}) fs::copy_file(samplesDir() / f, dir / f);
    fs::rename(dir / "quantized.gltf", dir / "scene.gltf");  // still reads quantized.bin
    const std::vector<std::uint8_t> exporters = readBytes(dir / "quantized.bin");
    ToolRun r = runTool({"resample", (dir / "scene.gltf").string(), "--in-place", "--fps", "24", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    auto names = [&] {
        std::set<std::string> files;
        for (auto& e : fs::directory_iterator(dir)) files.insert(e.path().filename().string());
        return files;
    };
    // The exporter's buffer is not a file the tool wrote: it stays, byte for byte, beside the new one.
    const fs::path first = bufferFileOf(dir / "scene.gltf");
    EXPECT_EQ(names(), (std::set<std::string>{"scene.gltf", "quantized.bin", first.filename().string()}));
    EXPECT_EQ(readBytes(dir / "quantized.bin"), exporters);
    // Rewritten again, the tool's own buffer from the first run, which nothing names now, is replaced.
    r = runTool({"resample", (dir / "scene.gltf").string(), "--in-place", "--fps", "12", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const fs::path second = bufferFileOf(dir / "scene.gltf");
    EXPECT_NE(first, second);
    EXPECT_EQ(names(), (std::set<std::string>{"scene.gltf", "quantized.bin", second.filename().string()}));
    std::string report;
    EXPECT_TRUE(validate({dir / "scene.gltf"}, &report)) << report;
}

TEST(Cli, BadOptionsExitTwoAndWriteNothing) {
    fs::path dir = freshDir("badopts");
    std::string in = (samplesDir() / "arm.gltf").string(), out = (dir / "o.glb").string();
    std::vector<std::vector<std::string>> cases = {
        {"resample", in, "-o", out},  // nothing to do
        {"resample", in, "-o", out, "--fps", "0"},
        {"resample", in, "-o", out, "--fps", "-24"},
        {"resample", in, "-o", out, "--fps", "fast"},
        {"resample", in, "-o", out, "--speed", "0"},
        {"resample", in, "-o", out, "--speed", "-1"},
        {"resample", in, "-o", out, "--speed", "2", "--duration", "3"},
        {"resample", in, "-o", out, "--trim", "5:9"},  // outside the 2 s clip
        {"resample", in, "-o", out, "--trim", "1:1"},
        {"resample", in, "-o", out, "--trim", "nonsense"},
        {"resample", in, "-o", out, "--fps", "30", "--animation", "nope"},
        {"resample", in, "-o", out, "--fps", "30", "--animation", "7"},
        {"resample", in, "-o", (dir / "o.txt").string(), "--fps", "30"},
        {"resample", in, "--fps", "30"},  // no output
        {"convert", in, "-o", out, "--bogus"},
        {"frobnicate"},
    };
    for (const auto& args : cases) {
        ToolRun r = runTool(args);
        std::string shown;
        for (const auto& a : args) shown += a + " ";
        EXPECT_EQ(r.exitCode, 2) << shown << "\n" << r.err;
        EXPECT_EQ(lines(r.err), 1u) << shown << "\n" << r.err;
        EXPECT_TRUE(fs::is_empty(dir)) << shown;
    }
}

TEST(Cli, HelpAndVersion) {
    ToolRun r = runTool({"--version"});
    EXPECT_EQ(r.exitCode, 0);
    EXPECT_NE(r.out.find("gltf-retime"), std::string::npos);
    for (auto args : std::vector<std::vector<std::string>>{{"--help"}, {"resample", "--help"}, {"convert", "--help"}}) {
        r = runTool(args);
        EXPECT_EQ(r.exitCode, 0);
        EXPECT_NE(r.out.find("Usage"), std::string::npos) << r.out;
    }
    EXPECT_NE(runTool({"resample", "--help"}).out.find("--max-error"), std::string::npos);
}

TEST(Cli, SummaryOnStderrNothingOnStdout) {
    fs::path dir = freshDir("summary");
    ToolRun r =
        runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "a.glb").string(), "--fps", "30"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find("wrote"), std::string::npos);
    EXPECT_NE(r.err.find((dir / "a.glb").string()), std::string::npos);
    std::string report;
    EXPECT_TRUE(validate({dir / "a.glb"}, &report)) << report;
}

}  // namespace
