// Every hostile input (hostile.hpp) gives its documented outcome: bad input is one line naming the file
// and exit 4, absurd requests exit 2 with the estimate, nothing is written on failure, and files the
// validator accepts come out valid.
#include <gtest/gtest.h>

#include <fstream>

#include "hostile.hpp"
#include "retime/gltf_read.hpp"
#include "support.hpp"

using namespace support;

namespace {

std::size_t lines(const std::string& s) { return std::size_t(std::count(s.begin(), s.end(), '\n')); }

class Hostile : public ::testing::TestWithParam<HostileCase> {};

TEST_P(Hostile, GivesItsDocumentedOutcome) {
    const HostileCase& c = GetParam();
    fs::path dir = freshDir("hostile-" + c.name);
    fs::path input = c.make(dir / "in");
    std::string report;
    if (c.inputValid)
        ASSERT_TRUE(validate({input}, &report)) << "the case's premise: the validator accepts the input\n" << report;
    fs::path outDir = dir / "out";
    fs::create_directories(outDir);
    std::vector<std::string> args = {c.command[0], input.string(), "-o", (outDir / "result.glb").string()};
    args.insert(args.end(), c.command.begin() + 1, c.command.end());
    ToolRun r = runTool(args);
    ASSERT_EQ(r.exitCode, c.exitCode) << r.err;
    EXPECT_EQ(r.out, "");
    if (c.exitCode != 0) {
        EXPECT_EQ(lines(r.err), 1u) << r.err;
        EXPECT_NE(r.err.find(input.string()), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(c.message), std::string::npos) << "expected: " << c.message << "\ngot: " << r.err;
        EXPECT_TRUE(fs::is_empty(outDir)) << "something was written";
        return;
    }
    ASSERT_TRUE(fs::exists(outDir / "result.glb"));
    EXPECT_TRUE(validate({outDir / "result.glb"}, &report)) << report;
    // What was written loads back cleanly (finite, increasing, unit).
    EXPECT_NO_THROW(retime::readAsset(outDir / "result.glb"));
}

INSTANTIATE_TEST_SUITE_P(Cases, Hostile, ::testing::ValuesIn(hostileCases()),
                         [](const auto& i) { return i.param.name; });

HostileCase byName(const std::string& name) {
    for (const HostileCase& c : hostileCases())
        if (c.name == name) return c;
    ADD_FAILURE() << "no case " << name;
    return {};
}

retime::Asset convertCase(const std::string& name, std::vector<std::string> extra = {}) {
    fs::path dir = freshDir("hostile-detail-" + name);
    fs::path input = byName(name).make(dir / "in");
    std::vector<std::string> args = {"convert", input.string(), "-o", (dir / "out.glb").string(), "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    ToolRun r = runTool(args);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return retime::readAsset(dir / "out.glb");
}

TEST(HostileDetail, DuplicateTimesKeepTheLaterKey) {
    retime::Asset a = convertCase("duplicate_time_repaired");
    const retime::Track& t = a.clips[0].tracks[0];
    EXPECT_EQ(t.times, (std::vector<float>{0.0f, 1.0f, 2.0f}));
}

TEST(HostileDetail, AllZeroTimesBecomeTheLastKey) {
    retime::Asset a = convertCase("input_without_bufferview");
    const retime::Track& t = a.clips[0].tracks[0];
    ASSERT_EQ(t.keyCount(), 1u);
    EXPECT_EQ(t.times[0], 0.0f);
    EXPECT_NEAR(t.values[1], std::sin(1.0), 1e-6);  // the key at t = 2 s: 0.5 * 2 rad about Y
}

TEST(HostileDetail, RepairCopiesTheNeighbourAndIsReported) {
    fs::path dir = freshDir("hostile-repair-report");
    fs::path input = byName("nan_key_repaired").make(dir / "in");
    ToolRun r = runTool({"convert", input.string(), "-o", (dir / "out.glb").string(), "--repair", "--report", "-"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    retime::Json report = retime::Json::parse(r.out);
    EXPECT_EQ(report["files"][0]["animations"][0]["channels"][0]["repairs"]["invalidValues"], 1);
    retime::Asset a = retime::readAsset(dir / "out.glb");
    const retime::Track& t = a.clips[0].tracks[0];
    for (int c = 0; c < 4; ++c) EXPECT_EQ(t.values[4 + std::size_t(c)], t.values[std::size_t(c)]);  // key 1 = key 0
}

TEST(HostileDetail, NonUnitRotationsAreNormalizedByConvert) {
    retime::Asset a = convertCase("non_unit_rotation_normalized");
    const float* q = a.clips[0].tracks[0].value(1);
    EXPECT_NEAR(q[1], std::sqrt(0.5), 1e-7);
    EXPECT_NEAR(q[3], std::sqrt(0.5), 1e-7);
}

TEST(HostileDetail, MaxKeysIsAdjustable) {
    fs::path dir = freshDir("hostile-maxkeys");
    fs::path input = byName("fps_1e6_exponent").make(dir / "in");
    ToolRun r =
        runTool({"resample", input.string(), "-o", (dir / "out.glb").string(), "--fps", "1000", "--max-keys", "1000"});
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("about 6e+04 keys, more than --max-keys 1000"), std::string::npos) << r.err;
    r = runTool(
        {"resample", input.string(), "-o", (dir / "out.glb").string(), "--fps", "1000", "--max-keys", "100000", "-q"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
}

}  // namespace
