// The budget of memory and work (issue 33), end to end: files of a few kilobytes that declare far more
// than they hold (accessors of 2^26 zeros without data that many channels share, two keys days apart
// sampled at 240 fps, thousands of morph targets naming one accessor) are refused before any large
// allocation, with the estimate, the limit and the way out (exit 2, one line, nothing written), or run
// within their budget: each run here is held to an address-space limit (prlimit) it must not need to pass.
// A sampler that many channels share is decoded and retimed once and gives the bytes separate samplers
// give, and `tracks export` writes its CSV as the rows are made, the same bytes as the table held whole.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "retime/gltf_read.hpp"
#include "retime/table.hpp"
#include "support.hpp"

using namespace support;
using retime::Json;

namespace {

constexpr int kFloat = 5126;

std::size_t lines(const std::string& s) { return std::size_t(std::count(s.begin(), s.end(), '\n')); }

// A .gltf of `j`, and its buffer (when `bytes` has any) as "NAME.bin" beside it.
fs::path writeGltf(const fs::path& dir, const std::string& name, Json j, const std::vector<float>& bytes = {}) {
    j["asset"] = {{"version", "2.0"}};
    if (!bytes.empty()) {
        std::ofstream(dir / (name + ".bin"), std::ios::binary)
            .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size() * 4));
        j["buffers"] = {{{"uri", name + ".bin"}, {"byteLength", bytes.size() * 4}}};
    }
    const fs::path path = dir / (name + ".gltf");
    std::ofstream(path) << j.dump();
    return path;
}

// `channels` translation channels sharing one sampler whose input and output are 2^26 zeros without a
// bufferView (a 1 KB file): every key at time 0, which decoding keeps as one.
fs::path sharedZeros(const fs::path& dir, int channels) {
    const std::uint64_t n = std::uint64_t(1) << 26;
    Json j;
    j["scene"] = 0;
    j["scenes"] = {{{"nodes", Json::array()}}};
    j["nodes"] = Json::array();
    j["animations"] = {{{"samplers", {{{"input", 0}, {"output", 1}}}}, {"channels", Json::array()}}};
    for (int i = 0; i < channels; ++i) {
        j["scenes"][0]["nodes"].push_back(i);
        j["nodes"].push_back({{"name", "n" + std::to_string(i)}});
        j["animations"][0]["channels"].push_back({{"sampler", 0}, {"target", {{"node", i}, {"path", "translation"}}}});
    }
    j["accessors"] = {{{"componentType", kFloat}, {"type", "SCALAR"}, {"count", n}, {"min", {0}}, {"max", {0}}},
                      {{"componentType", kFloat}, {"type", "VEC3"}, {"count", n}}};
    return writeGltf(dir, "shared_zeros", j);
}

// One node's rotation: two keys `seconds` apart (a quarter turn about Y).
fs::path longGap(const fs::path& dir, float seconds) {
    const float h = float(std::sqrt(0.5));
    const std::vector<float> bytes = {0, seconds, 0, 0, 0, 1, 0, h, 0, h};
    Json j;
    j["scene"] = 0;
    j["scenes"] = {{{"nodes", {0}}}};
    j["nodes"] = {{{"name", "spinner"}}};
    j["bufferViews"] = {{{"buffer", 0}, {"byteLength", 8}}, {{"buffer", 0}, {"byteOffset", 8}, {"byteLength", 32}}};
    j["accessors"] = {{{"bufferView", 0},
                       {"componentType", kFloat},
                       {"type", "SCALAR"},
                       {"count", 2},
                       {"min", {0}},
                       {"max", {seconds}}},
                      {{"bufferView", 1}, {"componentType", kFloat}, {"type", "VEC4"}, {"count", 2}}};
    j["animations"] = {{{"samplers", {{{"input", 0}, {"output", 1}}}},
                        {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "rotation"}}}}}}}};
    return writeGltf(dir, "long_gap", j, bytes);
}

// A skinned mesh of `vertices` vertices with `targets` morph targets that all name one accessor (zeros
// without a bufferView, as its positions), its weights animated over `keys` keys at 30 fps (a 38 KB file).
// Without `skinned`, the mesh is on the node alone (measured at its own vertices, as a rigid mesh is).
fs::path sharedMorphTargets(const fs::path& dir, int targets, int vertices, int keys, bool skinned = true) {
    std::vector<float> times;
    for (int k = 0; k < keys; ++k) times.push_back(float(k / 30.0));
    Json j;
    j["scene"] = 0;
    j["scenes"] = {{{"nodes", {0, 1}}}};
    j["nodes"] = {{{"name", "face"}, {"mesh", 0}, {"skin", 0}}, {{"name", "root"}}};
    j["skins"] = {{{"joints", {1}}}};
    if (!skinned) j["nodes"][0].erase("skin"), j.erase("skins");
    j["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"targets", Json::array()}}}}}};
    for (int t = 0; t < targets; ++t) j["meshes"][0]["primitives"][0]["targets"].push_back({{"POSITION", 1}});
    const Json zeros = {
        {"componentType", kFloat}, {"type", "VEC3"}, {"count", vertices}, {"min", {0, 0, 0}}, {"max", {0, 0, 0}}};
    j["bufferViews"] = {{{"buffer", 0}, {"byteLength", keys * 4}}};
    j["accessors"] = {zeros,
                      zeros,
                      {{"bufferView", 0},
                       {"componentType", kFloat},
                       {"type", "SCALAR"},
                       {"count", keys},
                       {"min", {0}},
                       {"max", {times.back()}}},
                      {{"componentType", kFloat}, {"type", "SCALAR"}, {"count", keys * targets}}};
    j["animations"] = {{{"samplers", {{{"input", 2}, {"output", 3}}}},
                        {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}}}}};
    return writeGltf(dir, "morph_targets", j, times);
}

// `channels` nodes' rotations all played by one sampler of `keys` keys at 240 fps (8,000 channels of
// 20,000 keys: a 1 MB file).
fs::path sharedRotationSampler(const fs::path& dir, int channels, int keys) {
    std::vector<float> bytes;
    for (int k = 0; k < keys; ++k) bytes.push_back(float(k / 240.0));
    for (int k = 0; k < keys; ++k) {
        const double a = 0.15 * k;
        bytes.insert(bytes.end(), {float(std::sin(a) * 0.5), 0.0f, 0.0f, float(std::cos(a) * 0.5 + 0.5)});
    }
    Json j;
    j["scene"] = 0;
    j["scenes"] = {{{"nodes", Json::array()}}};
    j["nodes"] = Json::array();
    Json anim = {{"samplers", Json::array({{{"input", 0}, {"output", 1}}})}, {"channels", Json::array()}};
    for (int i = 0; i < channels; ++i) {
        j["scenes"][0]["nodes"].push_back(i);
        j["nodes"].push_back({{"name", "n" + std::to_string(i)}});
        anim["channels"].push_back({{"sampler", 0}, {"target", {{"node", i}, {"path", "rotation"}}}});
    }
    j["animations"] = Json::array({anim});
    j["bufferViews"] = {{{"buffer", 0}, {"byteLength", keys * 4}},
                        {{"buffer", 0}, {"byteOffset", keys * 4}, {"byteLength", keys * 16}}};
    j["accessors"] = {{{"bufferView", 0},
                       {"componentType", kFloat},
                       {"type", "SCALAR"},
                       {"count", keys},
                       {"min", {0}},
                       {"max", {bytes[std::size_t(keys) - 1]}}},
                      {{"bufferView", 1}, {"componentType", kFloat}, {"type", "VEC4"}, {"count", keys}}};
    return writeGltf(dir, "shared_rotations", j, bytes);
}

// The CPU seconds (user and system) of the children waited for so far: the tool's, through the shell and
// timeout that run it.
double childrenCpuSeconds() {
    rusage u{};
    ::getrusage(RUSAGE_CHILDREN, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The tool under an address-space limit of `bytes` (and a time limit): a run that needs more fails to
// allocate instead of growing (addressSpaceLimit says how an AddressSanitizer build runs instead).
ToolRun runWithin(std::uint64_t bytes, int seconds, const std::vector<std::string>& args) {
    return runToolUnder(addressSpaceLimit(bytes, seconds), args);
}

constexpr std::uint64_t kMiB = std::uint64_t(1) << 20;

// Refused up front: exit 2, one line naming the file and holding each of `parts`, and no output.
void expectRefused(const ToolRun& r, const fs::path& input, const fs::path& out,
                   const std::vector<std::string>& parts) {
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(input.string() + ": "), std::string::npos) << r.err;
    for (const std::string& p : parts)
        EXPECT_NE(r.err.find(p), std::string::npos) << "expected: " << p << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out));
}

}  // namespace

// Today's 8.2 GB: every channel decoded the 2^26 zeros for itself (and kept their capacity). Read once,
// the run fits in a quarter of that.
TEST(Budget, ZerosSharedByEightChannelsAreDecodedOnce) {
    const fs::path dir = freshDir("budget-shared-zeros");
    const fs::path input = sharedZeros(dir, 8), out = dir / "out.glb";
    const ToolRun r =
        runWithin(2560 * kMiB, 300, {"resample", input.string(), "--fps", "30", "-o", out.string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const retime::Asset a = retime::readAsset(out);
    ASSERT_EQ(a.clips.at(0).tracks.size(), 8u);
    for (const retime::Track& t : a.clips[0].tracks) {
        EXPECT_EQ(t.times, std::vector<float>{0.0f});
        EXPECT_EQ(t.values, (std::vector<float>{0, 0, 0}));
    }
}

TEST(Budget, ZerosOverTheMemoryLimitAreRefusedWithTheEstimate) {
    const fs::path dir = freshDir("budget-shared-zeros-limit");
    const fs::path input = sharedZeros(dir, 32), out = dir / "out.glb";
    const ToolRun r = runWithin(
        1024 * kMiB, 60, {"resample", input.string(), "--fps", "30", "-o", out.string(), "--max-memory", "256M"});
    expectRefused(r, input, out,
                  {"this run needs about 1 GB of memory", "2^26 keys decoded", "the limit is 256 MB", "(--max-memory)",
                   "--animation"});
}

// Two keys 200,000 s apart at 240 fps: 48 million output keys (today 2.6 GB and a 571 MB file). Over a
// limit of 1 GiB it is refused at once; the estimate names the keys written.
TEST(Budget, LongGapAtAHighRateIsRefusedOverTheLimit) {
    const fs::path dir = freshDir("budget-long-gap");
    const fs::path input = longGap(dir, 200000.0f), out = dir / "out.glb";
    const ToolRun r = runWithin(512 * kMiB, 60,
                                {"resample", input.string(), "--fps", "240", "-o", out.string(), "--max-memory", "1G"});
    expectRefused(r, input, out,
                  {"this run needs about", "1 channel x 48000003 keys written", "the limit is 1 GB (--max-memory)",
                   "--trim", "--fps"});
}

// Under the default limit the same clip a tenth as long runs, and within the memory it was estimated at.
TEST(Budget, LongGapWithinTheLimitRunsWithinIt) {
    const fs::path dir = freshDir("budget-long-gap-runs");
    const fs::path input = longGap(dir, 20000.0f), out = dir / "out.glb";
    // 4.8 million keys of 20 bytes, estimated at three copies: about 275 MB
    const ToolRun refused = runWithin(
        512 * kMiB, 60, {"resample", input.string(), "--fps", "240", "-o", out.string(), "--max-memory", "200M"});
    expectRefused(refused, input, out, {"this run needs about", "MB of memory", "the limit is 200 MB"});
    const ToolRun r =
        runWithin(1024 * kMiB, 300,
                  {"resample", input.string(), "--fps", "240", "-o", out.string(), "-q", "--max-memory", "400M"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(retime::readAsset(out).clips.at(0).tracks.at(0).keyCount(), 4800001u);
    fs::remove(out);  // (96 MB)
}

// 2,000 morph targets naming one accessor of 65,536 vertices, 600 keys: measuring would play 2,000 x
// 65,536 offsets at some 1,200 times (today over 180 s). Refused at once, naming --no-measure; without
// measuring it runs, and never decodes a target.
TEST(Budget, MorphTargetsPastTheWorkLimitAreRefusedAndRunWithoutMeasuring) {
    const fs::path dir = freshDir("budget-morph");
    const fs::path input = sharedMorphTargets(dir, 2000, 65536, 600), out = dir / "out.glb";
    const ToolRun r = runWithin(2048 * kMiB, 60, {"resample", input.string(), "--fps", "30", "-o", out.string()});
    expectRefused(r, input, out,
                  {"measuring this run takes about", "2000 morph targets x 2^16 vertices x 1202 times",
                   "more than --max-work 2e+10", "--no-measure"});
    const ToolRun plain = runWithin(
        1024 * kMiB, 120, {"resample", input.string(), "--fps", "30", "-o", out.string(), "--no-measure", "-q"});
    ASSERT_EQ(plain.exitCode, 0) << plain.err;
    EXPECT_EQ(retime::readAsset(out).clips.at(0).tracks.at(0).components, 2000);
}

// The same targets on a mesh without a skin: measured at its own vertices, its search held to the pose
// pass's cap per time, which the estimate counts too.
TEST(Budget, MorphTargetsOfAMeshWithoutASkinAreInTheWork) {
    const fs::path dir = freshDir("budget-morph-rigid");
    const fs::path input = sharedMorphTargets(dir, 2000, 65536, 600, false), out = dir / "out.glb";
    const ToolRun r = runWithin(2048 * kMiB, 60, {"resample", input.string(), "--fps", "30", "-o", out.string()});
    expectRefused(r, input, out,
                  {"measuring this run takes about", "2000 morph targets x 2^16 vertices x 1202 times",
                   "more than --max-work 2e+10", "--no-measure"});
    const ToolRun few = runWithin(
        1024 * kMiB, 120,
        {"resample", input.string(), "--fps", "30", "-o", out.string(), "-q", "--max-work", "1e12", "--trim", "0:1"});
    EXPECT_EQ(few.exitCode, 0) << few.err;
}

TEST(Budget, MaxMemoryMustBeAByteCount) {
    const fs::path dir = freshDir("budget-option");
    const fs::path input = longGap(dir, 1.0f);
    for (const char* bad : {"12Q", "0", "-5", "99999999999G"}) {
        const ToolRun r =
            runTool({"resample", input.string(), "--fps", "30", "-o", (dir / "out.glb").string(), "--max-memory", bad});
        EXPECT_EQ(r.exitCode, 2) << bad;
        EXPECT_NE(r.err.find("--max-memory '" + std::string(bad) + "' is not a positive byte count"), std::string::npos)
            << r.err;
    }
}

// Channels that share a sampler get what separate copies of it give, byte for byte, report included.
TEST(Budget, ASharedSamplerGivesWhatSeparateSamplersGive) {
    const fs::path dir = freshDir("budget-shared-sampler");
    std::vector<float> bytes;
    for (int k = 0; k < 40; ++k) bytes.push_back(float(k / 24.0));
    for (int k = 0; k < 40; ++k) {
        const double a = 0.15 * k;
        bytes.insert(bytes.end(), {float(std::sin(a) * 0.5), 0.0f, 0.0f, float(std::cos(a) * 0.5 + 0.5)});
    }
    auto file = [&](const std::string& name, bool shared) {
        Json j;
        j["scene"] = 0;
        j["scenes"] = {{{"nodes", {0, 1, 2}}}};
        j["nodes"] = {{{"name", "a"}}, {{"name", "b"}}, {{"name", "c"}}};
        j["bufferViews"] = {{{"buffer", 0}, {"byteLength", 160}},
                            {{"buffer", 0}, {"byteOffset", 160}, {"byteLength", 640}}};
        j["accessors"] = {{{"bufferView", 0},
                           {"componentType", kFloat},
                           {"type", "SCALAR"},
                           {"count", 40},
                           {"min", {0}},
                           {"max", {39 / 24.0}}},
                          {{"bufferView", 1}, {"componentType", kFloat}, {"type", "VEC4"}, {"count", 40}}};
        Json anim = {{"samplers", Json::array()}, {"channels", Json::array()}};
        for (int n = 0; n < 3; ++n) {
            if (shared ? n == 0 : true) anim["samplers"].push_back({{"input", 0}, {"output", 1}});
            anim["channels"].push_back({{"sampler", shared ? 0 : n}, {"target", {{"node", n}, {"path", "rotation"}}}});
        }
        j["animations"] = Json::array({anim});  // (not {anim}: clang takes a one-element brace list as a copy)
        return writeGltf(dir, name, j, bytes);
    };
    const fs::path sharedIn = file("shared", true), separateIn = file("separate", false);
    for (const std::vector<std::string>& options : std::vector<std::vector<std::string>>{
             {"resample", "--fps", "30"}, {"resample", "--fps", "60", "--reduce"}, {"convert"}}) {
        std::vector<std::string> a = options, b = options;
        a.insert(a.begin() + 1, {sharedIn.string(), "-o", (dir / "shared.glb").string(), "--report",
                                 (dir / "shared.json").string(), "-q", "-j", "2"});
        b.insert(b.begin() + 1, {separateIn.string(), "-o", (dir / "separate.glb").string(), "--report",
                                 (dir / "separate.json").string(), "-q", "-j", "2"});
        const ToolRun ra = runTool(a), rb = runTool(b);
        ASSERT_EQ(ra.exitCode, 0) << ra.err;
        ASSERT_EQ(rb.exitCode, 0) << rb.err;
        const retime::Asset x = retime::readAsset(dir / "shared.glb"), y = retime::readAsset(dir / "separate.glb");
        ASSERT_EQ(x.clips.at(0).tracks.size(), 3u) << options[0];
        for (std::size_t c = 0; c < 3; ++c) {
            EXPECT_EQ(x.clips[0].tracks[c].node, int(c));
            EXPECT_EQ(x.clips[0].tracks[c].times, y.clips[0].tracks[c].times) << c;
            EXPECT_EQ(x.clips[0].tracks[c].values, y.clips[0].tracks[c].values) << c;
        }
        Json rx = Json::parse(slurp(dir / "shared.json")), ry = Json::parse(slurp(dir / "separate.json"));
        const Json& cx = rx["files"][0]["animations"][0]["channels"];
        const Json& cy = ry["files"][0]["animations"][0]["channels"];
        ASSERT_EQ(cx.size(), 3u) << rx.dump();
        for (std::size_t c = 0; c < 3; ++c) {
            Json one = cx[c], other = cy[c];
            EXPECT_EQ(one, other) << options[0] << " channel " << c;
        }
    }
}

// `tracks export --at 240` of two keys 20,000 s apart: 4.8 million rows, 260 MB of CSV, which the table
// held whole took over a gigabyte for (today's 200,000 s: 5.3 GB). Written as they are made, the rows
// need no more than the frame grid's times.
TEST(Budget, TracksExportWritesItsRowsAsTheyAreMade) {
    const fs::path dir = freshDir("budget-tracks-export");
    const fs::path input = longGap(dir, 20000.0f), csv = dir / "long.csv";
    const ToolRun r =
        runWithin(640 * kMiB, 300, {"tracks", "export", input.string(), "--at", "240", "-o", csv.string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::ifstream in(csv, std::ios::binary);
    std::string line, last;
    std::getline(in, line);
    EXPECT_EQ(line, "time,animation,node,path,interpolation,qx,qy,qz,qw");
    std::size_t rows = 0;
    while (std::getline(in, line)) last = line, ++rows;
    EXPECT_EQ(rows, 4800001u);
    EXPECT_EQ(last.rfind("20000,0,spinner,rotation,LINEAR,0,0.7071067", 0), 0u) << last;
    in.close();
    fs::remove(csv);  // (370 MB)
    // JSON is one document, made whole: past the limit it is refused, naming CSV as the way
    const fs::path json = dir / "long.json";
    const ToolRun j =
        runWithin(1024 * kMiB, 60,
                  {"tracks", "export", input.string(), "--at", "240", "-o", json.string(), "--max-memory", "256M"});
    expectRefused(j, input, json, {"a table of about 4.8e+06 rows needs about", "256 MB --max-memory allows", "CSV"});
}

// The report page of 8,000 channels that one 20,000-key sampler plays (a 1 MB file): inspecting the source
// for the page's notes decoded and measured the sampler once per channel (26 s of CPU, 1.5 GB; 234 s
// measured), and the budget counted every unmeasured channel's decoded keys as held at once (4.1 GB,
// refused at the default limit). The sampler decoded once, the run fits in 768 MB of address space and a
// few seconds of CPU, under the default limit.
TEST(Budget, TheReportPageOfChannelsSharingASamplerDecodesItOnce) {
    const fs::path dir = freshDir("budget-shared-page");
    const fs::path input = sharedRotationSampler(dir, 8000, 20000), out = dir / "out.glb", page = dir / "page.html";
    constexpr int kCpuSeconds = 20;
    // (an AddressSanitizer build runs without the address-space limit and with ten times the time)
    const std::string limit = addressSpaceLimit(768 * kMiB, 120);
    const double cpu = childrenCpuSeconds();
    const ToolRun r = runToolUnder(limit, {"resample", input.string(), "--fps", "30", "-o", out.string(),
                                           "--no-measure", "--report-html", page.string(), "-q", "-j", "2"});
    const double used = childrenCpuSeconds() - cpu;
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_LT(used, limit.find("prlimit") == std::string::npos ? 10 * kCpuSeconds : kCpuSeconds);
    const std::string html = slurp(page);
    EXPECT_NE(html.find("data-plots=\"200\" data-max-panels=\"200\" data-channels=\"8000\""), std::string::npos);
    EXPECT_EQ(retime::readAsset(out).clips.at(0).tracks.size(), 8000u);
}

// The page's panels and rows count in the budget: a run that fits without the page is refused with it
// over the limit, the estimate naming the page and --max-panels; with fewer panels it fits again.
TEST(Budget, AReportPageOverTheMemoryLimitIsRefusedWithItsPanels) {
    const fs::path dir = freshDir("budget-page-limit");
    const fs::path input = sharedRotationSampler(dir, 400, 2000), out = dir / "out.glb", page = dir / "page.html";
    const std::vector<std::string> run = {"resample", input.string(), "--fps",        "30",  "-o", out.string(),
                                          "-q",       "--no-measure", "--max-memory", "64M", "-j", "2"};
    const ToolRun plain = runWithin(1024 * kMiB, 60, run);
    ASSERT_EQ(plain.exitCode, 0) << plain.err;
    fs::remove(out);
    std::vector<std::string> paged = run;
    paged.insert(paged.end(), {"--report-html", page.string()});
    const ToolRun refused = runWithin(1024 * kMiB, 60, paged);
    expectRefused(refused, input, out,
                  {"this run needs about", "the report page's 200 panels and 200 rows",
                   "the limit is 64 MB (--max-memory)", "a lower --max-panels"});
    EXPECT_FALSE(fs::exists(page));
    paged.insert(paged.end(), {"--max-panels", "20"});
    const ToolRun fewer = runWithin(1024 * kMiB, 60, paged);
    ASSERT_EQ(fewer.exitCode, 0) << fewer.err;
    EXPECT_NE(slurp(page).find("data-plots=\"20\""), std::string::npos);
}
