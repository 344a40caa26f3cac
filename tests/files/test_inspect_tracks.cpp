// Looking inside files and moving curves in and out: inspect, tracks export/import, plot, and the HTML
// page checked as a person sees it (headless Chromium).
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <tuple>

#include "../../samples/builder.hpp"

#include "retime/error.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/inspect.hpp"
#include "retime/plot.hpp"
#include "retime/table.hpp"
#include "support.hpp"

using namespace support;
using retime::Json;
using retime::Track;

namespace {

std::size_t lines(const std::string& s) { return std::size_t(std::count(s.begin(), s.end(), '\n')); }

// A small XML well-formedness check for the SVGs we write: every tag closed in order, attributes quoted,
// no stray '&' or '<' in text.
bool wellFormedXml(const std::string& x, std::string* why) {
    std::vector<std::string> open;
    std::size_t i = 0;
    while (i < x.size()) {
        if (x[i] == '&') {
            const std::size_t semi = x.find(';', i);
            if (semi == std::string::npos || semi - i > 8) return *why = "a bare & at " + std::to_string(i), false;
            i = semi + 1;
            continue;
        }
        if (x[i] != '<') {
            ++i;
            continue;
        }
        const std::size_t end = x.find('>', i);
        if (end == std::string::npos) return *why = "an unclosed tag", false;
        std::string tag = x.substr(i + 1, end - i - 1);
        i = end + 1;
        if (tag.rfind("?", 0) == 0 || tag.rfind("!", 0) == 0) continue;
        if (std::count(tag.begin(), tag.end(), '"') % 2) return *why = "unbalanced quotes in <" + tag + ">", false;
        if (tag[0] == '/') {
            const std::string name = tag.substr(1);
            if (open.empty() || open.back() != name)
                return *why = "</" + name + "> closes " + (open.empty() ? "nothing" : open.back()), false;
            open.pop_back();
        } else if (tag.back() != '/') {
            open.push_back(tag.substr(0, tag.find_first_of(" \n")));
        }
    }
    if (!open.empty()) return *why = "<" + open.back() + "> never closed", false;
    return true;
}

TEST(Inspect, EverySampleAsTableAndJson) {
    for (const Sample& s : support::samples()) {
        ToolRun t = runTool({"inspect", s.path.string(), "--channels"});
        EXPECT_EQ(t.exitCode, 0) << s.path << t.err;
        EXPECT_NE(t.out.find("animations"), std::string::npos) << t.out;
        EXPECT_EQ(t.out.find('\033'), std::string::npos) << "no colour when stdout is not a terminal";
        ToolRun j = runTool({"inspect", s.path.string(), "--json", "--channels"});
        ASSERT_EQ(j.exitCode, 0) << j.err;
        Json facts = Json::parse(j.out);
        EXPECT_EQ(facts["file"], s.path.string());
        EXPECT_FALSE(facts["animations"].empty());
        EXPECT_TRUE(facts["animations"][0].contains("channelList"));
    }
}

TEST(Inspect, RatesRangesSkinsAndWarnings) {
    auto facts = [](const char* sample) {
        return Json::parse(runTool({"inspect", (samplesDir() / sample).string(), "--json", "--channels"}).out);
    };
    Json arm = facts("arm.gltf");
    EXPECT_EQ(arm["animations"][0]["rate"]["fps"], "60");
    EXPECT_EQ(arm["animations"][0]["duration"], 2.0);
    EXPECT_EQ(arm["skins"][0]["name"], "arm_skin");
    EXPECT_EQ(arm["skins"][0]["joints"], 4);
    EXPECT_EQ(arm["skins"][0]["animations"], Json::array({0}));
    EXPECT_EQ(arm["animations"][0]["channelList"][1]["hemisphereFlips"], 120);
    EXPECT_NEAR(arm["animations"][0]["channelList"][1]["peakDegreesPerSecond"].get<double>(), 135.0,
                0.5);  // 270 degrees in 2 s
    Json multi = facts("multi_clip.glb");
    EXPECT_EQ(multi["animations"][0]["rate"]["fps"], "30");
    EXPECT_EQ(multi["animations"][1]["rate"]["fps"], "60");
    std::string warnings = multi["warnings"].dump();
    EXPECT_NE(warnings.find("its channels cover different ranges"), std::string::npos) << warnings;
    EXPECT_NE(warnings.find("'late_start' starts at 1.25 s, not 0"), std::string::npos) << warnings;
    EXPECT_NE(facts("strided.glb")["warnings"].dump().find("byteStride"), std::string::npos);
    EXPECT_NE(facts("quantized.gltf")["warnings"].dump().find("not of unit length"), std::string::npos);
    Json interp = facts("interpolation.gltf");
    EXPECT_EQ(interp["animations"][0]["rate"]["fps"], "20");  // 0, 0.25, 0.6, 1, 1.5 s: every one on the 1/20 s grid
    EXPECT_NEAR(interp["animations"][0]["rate"]["medianStep"].get<double>(), 0.4, 1e-6);
    EXPECT_NE(interp["warnings"].dump().find("CUBICSPLINE rotation"), std::string::npos);
    // Gimbal lock in the chosen order: the arm's elbow turns about Y through 90 degrees.
    Json zyx = Json::parse(runTool({"inspect", (samplesDir() / "arm.gltf").string(), "--json", "--euler", "ZYX"}).out);
    EXPECT_NE(zyx["warnings"].dump().find("gimbal lock in ZYX"), std::string::npos) << zyx["warnings"].dump();
    ToolRun bad = runTool({"inspect", "/no/such.glb"});
    EXPECT_EQ(bad.exitCode, 4);
    EXPECT_EQ(lines(bad.err), 1u);
}

TEST(Inspect, EstimatedRates) {
    auto grid = [](int n, double fps, double start = 0) {
        std::vector<float> t;
        for (int k = 0; k < n; ++k) t.push_back(float(start + k / fps));
        return t;
    };
    EXPECT_EQ(retime::estimateRate(grid(100, 24)).rate->toString(), "24");
    EXPECT_EQ(retime::estimateRate(grid(100, 30000.0 / 1001)).rate->toString(), "30000/1001");
    EXPECT_EQ(retime::estimateRate(grid(100, 60, 1.25)).rate->toString(), "60");
    EXPECT_EQ(retime::estimateRate(grid(3600, 30)).rate->toString(),
              "30");  // two minutes: float32 times still on the grid
    std::vector<float> odd = {0.0f, 0.1234567f, 0.33f, 0.4f};
    EXPECT_FALSE(retime::estimateRate(odd).rate);
}

// --- conversions -------------------------------------------------------------------------------------------

Track single(const retime::Quat& q) {
    Track t;
    t.node = 0, t.path = retime::TargetPath::Rotation, t.components = 4, t.rotation = true;
    t.times = {0.0f};
    float v[4];
    retime::toXYZW(q, v);
    t.values.assign(v, v + 4);
    return t;
}

TEST(Tables, QuarterTurnsAboutEachAxisInEveryOrder) {
    using retime::EulerOrder;
    for (EulerOrder order :
         {EulerOrder::XYZ, EulerOrder::XZY, EulerOrder::YXZ, EulerOrder::YZX, EulerOrder::ZXY, EulerOrder::ZYX}) {
        const std::string axes = retime::toString(order);
        for (int axis = 0; axis < 3; ++axis) {
            glm::dvec3 a(0.0);
            a[axis] = 1.0;
            const retime::Quat q = retime::fromAxisAngle(a, M_PI / 2);
            retime::ExportOptions o;
            o.format = {retime::Representation::Euler, order, true};
            const retime::TableChannel ch = retime::exportTrack(single(q), o);
            // the angle sits in the column of that axis
            const std::size_t column = axes.find(char('X' + axis));
            for (std::size_t c = 0; c < 3; ++c)
                EXPECT_NEAR(ch.rows[0].values[c], c == column ? 90.0 : 0.0, 1e-9) << axes << " axis " << axis;
            // a quarter turn about the middle axis is gimbal lock
            EXPECT_EQ(ch.rows[0].gimbal, column == 1) << axes << " axis " << axis;
            const Track back = retime::importChannel(ch, o.format, single(q));
            EXPECT_LT(retime::angleBetween(retime::fromXYZW(back.value(0)), q) * 180 / M_PI, 1e-9);
        }
    }
}

TEST(Tables, HalfTurnsAndGimbalLockSurviveEveryRepresentation) {
    std::vector<retime::Quat> poses = {retime::fromAxisAngle({1, 0, 0}, M_PI), retime::fromAxisAngle({0, 1, 0}, M_PI),
                                       retime::fromAxisAngle({1, 1, 0}, M_PI),
                                       retime::fromEuler({0.3, M_PI / 2, -0.7}, retime::EulerOrder::XYZ),
                                       retime::fromEuler({1.0, -M_PI / 2, 0.2}, retime::EulerOrder::ZXY)};
    for (const char* rep : {"quat", "euler:XYZ", "euler:ZXY", "euler:YZX", "axis-angle", "matrix"})
        for (bool degrees : {true, false})
            for (const retime::Quat& q : poses) {
                retime::ExportOptions o;
                o.format = *retime::parseRepresentation(rep);
                o.format.degrees = degrees;
                retime::Table table{o.format, {retime::exportTrack(single(q), o)}};
                table.channels[0].node = "0", table.channels[0].animation = "0";
                for (bool json : {false, true}) {
                    const retime::Table read =
                        retime::readTable(json ? retime::writeJson(table) : retime::writeCsv(table), json);
                    const Track back = retime::importChannel(read.channels[0], read.format, single(q));
                    EXPECT_LT(retime::angleBetween(retime::fromXYZW(back.value(0)), q) * 180 / M_PI, 1e-6) << rep;
                }
            }
}

TEST(Tables, EulerCurvesAreUnwrapped) {
    // A steady turn about Z through 700 degrees: the exported angle keeps climbing, never jumps by 360.
    std::vector<retime::Quat> q;
    Track t;
    t.node = 0, t.path = retime::TargetPath::Rotation, t.components = 4, t.rotation = true;
    for (int k = 0; k <= 70; ++k) {
        t.times.push_back(float(k / 10.0));
        float v[4];
        retime::toXYZW(retime::fromAxisAngle({0, 0, 1}, k * 10.0 * M_PI / 180), v);
        t.values.insert(t.values.end(), v, v + 4);
    }
    retime::ExportOptions o;
    o.format = {retime::Representation::Euler, retime::EulerOrder::XYZ, true};
    const retime::TableChannel ch = retime::exportTrack(t, o);
    for (std::size_t k = 1; k < ch.rows.size(); ++k)
        EXPECT_NEAR(ch.rows[k].values[2] - ch.rows[k - 1].values[2], 10.0, 1e-5) << k;  // float32 keys
    EXPECT_NEAR(ch.rows.back().values[2], 700.0, 1e-4);
}

// --- export then import, on the samples ---------------------------------------------------------------------

const char* const kRoundTripSamples[] = {"arm.gltf",     "multi_clip.glb", "quantized.gltf", "strided.glb",
                                         "pointer.gltf", "splines.gltf",   "draco_arm.glb"};
const char* const kRepresentations[] = {"quat",      "euler:XYZ", "euler:XZY",  "euler:YXZ", "euler:YZX",
                                        "euler:ZXY", "euler:ZYX", "axis-angle", "matrix"};

// Each sample's rotations exported in one representation and format, then imported back into the sample:
// what `tracks export` and `tracks import` do (their defaults: rotations only, angles in degrees), called
// in the test's process. splines.gltf's rotations are CUBICSPLINE: a table (no tangents) goes back in only
// as their replacement.
struct RoundTrip {
    fs::path in;
    bool json, replace;
    std::string table;     // the exported text
    retime::Document out;  // the sample with the table imported
};

RoundTrip exportAndImport(const std::string& sample, const std::string& rep, const std::string& ext) {
    RoundTrip r{samplesDir() / sample, ext == "json", sample == "splines.gltf", {}, {}};
    retime::ExportOptions options;
    options.format = *retime::parseRepresentation(rep);
    const retime::Table exported = retime::exportTable(retime::readDocument(r.in), retime::TableSelection{}, options);
    r.table = r.json ? retime::writeJson(exported) : retime::writeCsv(exported);
    r.out = retime::readDocument(r.in);
    retime::applyTable(r.out, retime::readTable(r.table, r.json),
                       r.replace ? retime::ImportMode::Replace : retime::ImportMode::Merge);
    return r;
}

// The rotations of `back` are those of `src` to 1e-6 degrees, at the same times; every other channel holds
// the very values.
void expectSameRotations(const retime::Asset& src, const retime::Asset& back, const std::string& what) {
    ASSERT_EQ(src.clips.size(), back.clips.size()) << what;
    for (std::size_t a = 0; a < src.clips.size(); ++a)
        for (std::size_t c = 0; c < src.clips[a].tracks.size(); ++c) {
            const Track &s = src.clips[a].tracks[c], &b = back.clips[a].tracks[c];
            if (!s.rotation) {
                EXPECT_EQ(s.values, b.values) << what << ": channels not in the table are unchanged";
                continue;
            }
            ASSERT_EQ(s.times, b.times) << what;
            for (std::size_t k = 0; k < s.keyCount(); ++k)
                EXPECT_LT(retime::angleBetween(retime::fromXYZW(s.value(k)), retime::fromXYZW(b.value(k))) * 180 / M_PI,
                          1e-6)
                    << what << " channel " << c << " key " << k;
        }
}

class TableRoundTrip : public ::testing::TestWithParam<std::tuple<const char*, const char*, const char*>> {};

TEST_P(TableRoundTrip, GivesBackTheRotations) {
    const auto [sample, rep, ext] = GetParam();
    const std::string what = std::string(sample) + " " + rep + " " + ext;
    const RoundTrip r = exportAndImport(sample, rep, ext);
    // written as the tool writes it, and read back as a file (a folder of its own: ctest runs the cases in
    // parallel)
    std::string folder = "tables-roundtrip-" + what;
    for (char& c : folder)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-') c = '_';
    const fs::path dir = freshDir(folder);
    const fs::path out = dir / (std::string("back.") + (std::string(sample).ends_with(".glb") ? "glb" : "gltf"));
    retime::writeDocument(r.out, out);
    expectSameRotations(retime::readAsset(r.in), retime::readAsset(out), what);
    // the last representation of each sample is also checked by the Khronos validator
    if (std::string(rep) == "matrix" && std::string(ext) == "json") {
        std::string report;
        EXPECT_TRUE(validate({out}, &report,
                             std::string(sample) == "strided.glb"
                                 ? std::vector<std::string>{"ANIMATION_SAMPLER_ACCESSOR_WITH_BYTESTRIDE"}
                                 : std::vector<std::string>{}))
            << report;
    }
}

std::string roundTripName(const ::testing::TestParamInfo<TableRoundTrip::ParamType>& info) {
    std::string name =
        std::string(std::get<0>(info.param)) + "_" + std::get<1>(info.param) + "_" + std::get<2>(info.param);
    for (char& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return name;
}

INSTANTIATE_TEST_SUITE_P(Samples, TableRoundTrip,
                         ::testing::Combine(::testing::ValuesIn(kRoundTripSamples),
                                            ::testing::ValuesIn(kRepresentations), ::testing::Values("csv", "json")),
                         roundTripName);

// The same through the tool, end to end, for a few: its table is the very text the library makes, and
// the file it writes holds the source's rotations and the very floats of the library's import.
TEST(Tables, ExportThenImportThroughTheToolGivesBackTheRotations) {
    const fs::path dir = freshDir("tables-roundtrip-tool");
    for (const auto& [sample, rep, ext] :
         {std::tuple{"arm.gltf", "quat", "csv"}, std::tuple{"splines.gltf", "euler:ZXY", "json"},
          std::tuple{"draco_arm.glb", "axis-angle", "csv"}}) {
        const std::string what = std::string(sample) + " " + rep + " " + ext;
        const RoundTrip expected = exportAndImport(sample, rep, ext);
        const fs::path table = dir / (std::string(sample) + ".table." + ext);
        ToolRun r = runTool({"tracks", "export", expected.in.string(), "--as", rep, "-o", table.string()});
        ASSERT_EQ(r.exitCode, 0) << what << r.err;
        EXPECT_EQ(slurp(table), expected.table) << what;
        const fs::path out = dir / (std::string("back.") + (std::string(sample).ends_with(".glb") ? "glb" : "gltf"));
        std::vector<std::string> args = {"tracks",       "import", expected.in.string(), "--from",
                                         table.string(), "-o",     out.string()};
        if (expected.replace) args.push_back("--replace");
        r = runTool(args);
        ASSERT_EQ(r.exitCode, 0) << what << r.err;
        const retime::Asset back = retime::readAsset(out);
        expectSameRotations(retime::readAsset(expected.in), back, what);
        const fs::path inProcess = dir / (std::string("in_process.") + out.extension().string().substr(1));
        retime::writeDocument(expected.out, inProcess);
        const retime::Asset library = retime::readAsset(inProcess);
        ASSERT_EQ(library.clips.size(), back.clips.size()) << what;
        for (std::size_t a = 0; a < back.clips.size(); ++a)
            for (std::size_t c = 0; c < back.clips[a].tracks.size(); ++c) {
                EXPECT_EQ(library.clips[a].tracks[c].times, back.clips[a].tracks[c].times) << what << " channel " << c;
                EXPECT_EQ(library.clips[a].tracks[c].values, back.clips[a].tracks[c].values)
                    << what << " channel " << c << ": the tool's file holds the library's floats";
            }
    }
}

TEST(Tables, ChannelsNotInTheTableStayByteForByte) {
    fs::path dir = freshDir("tables-untouched");
    const fs::path in = samplesDir() / "quantized.gltf", table = dir / "t.csv", out = dir / "q.gltf";
    ASSERT_EQ(runTool({"tracks", "export", in.string(), "--node", "short_rotation", "-o", table.string()}).exitCode, 0);
    ASSERT_EQ(runTool({"tracks", "import", in.string(), "--from", table.string(), "-o", out.string()}).exitCode, 0);
    retime::Asset a = retime::readAsset(in), b = retime::readAsset(out);
    // the int8 rotation channel and the sparse translation keep their stored accessors exactly
    for (int c : {1, 2}) {
        const Json& sa = a.document.json["animations"][0]["samplers"][std::size_t(c)];
        const Json& sb = b.document.json["animations"][0]["samplers"][std::size_t(c)];
        const Json& oa = a.document.json["accessors"][sa["output"].get<std::size_t>()];
        const Json& ob = b.document.json["accessors"][sb["output"].get<std::size_t>()];
        EXPECT_EQ(oa, ob) << c;
        EXPECT_EQ(viewBytes(a.document, oa["bufferView"]), viewBytes(b.document, ob["bufferView"])) << c;
    }
}

// Found by the fuzzer: sampling a clip of absurd length at a rate ran into frameGrid's refusal as an
// uncaught std::invalid_argument; a long enough clip would instead have filled memory with rows.
TEST(Tables, SamplingAnAbsurdClipIsRefusedUpFront) {
    auto attempt = [](std::vector<float> times, const std::string& expect) {
        Track t;
        t.path = retime::TargetPath::Rotation, t.rotation = true, t.components = 4, t.node = 0;
        t.times = times;
        for (std::size_t k = 0; k < times.size(); ++k) t.values.insert(t.values.end(), {0.0f, 0.0f, 0.0f, 1.0f});
        retime::ExportOptions o;
        o.at = retime::FrameRate{25, 1};
        try {
            retime::exportTrack(t, o);
            ADD_FAILURE() << "no error for " << expect;
        } catch (const retime::Error& e) {
            EXPECT_EQ(e.code, retime::ExitCode::Usage);
            EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
        }
    };
    attempt({0.0f, 1e9f}, "sampling at 25 fps would make about 2.5e+10 rows, more than the limit of 50000000");
    attempt({1e15f, 1e15f + 128.0f}, "sampling at 25 fps: output times reach frame numbers beyond 2^52");
}

TEST(Tables, BadTablesAreRefusedAndNothingIsWritten) {
    fs::path dir = freshDir("tables-bad");
    const std::string arm = (samplesDir() / "arm.gltf").string();
    auto attempt = [&](const std::string& text, const std::string& expect, int code = 4, const char* name = "t.csv") {
        std::ofstream(dir / name) << text;
        ToolRun r =
            runTool({"tracks", "import", arm, "--from", (dir / name).string(), "-o", (dir / "out.glb").string()});
        EXPECT_EQ(r.exitCode, code) << r.err;
        EXPECT_EQ(lines(r.err), 1u) << r.err;
        EXPECT_NE(r.err.find(expect), std::string::npos) << "expected: " << expect << "\ngot: " << r.err;
        EXPECT_FALSE(fs::exists(dir / "out.glb"));
    };
    attempt("time,animation,node,path,qx,qy,qz,qw\n0,twist,nobody,rotation,0,0,0,1\n",
            "line 2: no node named or numbered 'nobody' (the file has 0 'arm_mesh', 1 'shoulder', 2 'elbow', 3 "
            "'wrist', 4 'hand')");
    attempt("time,animation,node,path,qx,qy,qz,qw\n0,dance,elbow,rotation,0,0,0,1\n",
            "line 2: no animation named or numbered 'dance' (the file has 0 'twist')");
    attempt("time,animation,node,path,qx,qy,qz,qw\n0,twist,Elbow,rotation,0,0,0,1\n",
            "line 2: no node named or numbered 'Elbow'; did you mean 'elbow'? (the file has 0 'arm_mesh', 1 "
            "'shoulder', 2 'elbow', 3 'wrist', 4 'hand')");
    attempt("time,animation,node,path,qx,qy,qz,qw\n0,twist,elbow,rotation,0,0,1\n",
            "line 2: 7 fields, the header has 8");
    attempt("time,animation,node,path,qx,qy,qw\n0,twist,elbow,rotation,0,0,1\n", "are not those of quat");
    attempt("time,animation,node,path,qx,qy,qz,qw\nsoon,twist,elbow,rotation,0,0,0,1\n",
            "'soon' is not a finite number");
    attempt("time,animation,node,path,qx,qy,qz,qw\n1,twist,elbow,rotation,0,0,0,1\n0.5,twist,elbow,rotation,0,0,0,1\n",
            "does not increase");
    attempt("time,animation,node,path,qx,qy,qz,qw\n0,twist,elbow,rotation,0,0,0,0\n", "not a rotation");
    attempt("time,animation,node,path,x,y,z\n0,twist,elbow,scale,1,1,1\n", "has no scale channel for node 'elbow'");
    // found by fuzz_table: a number too large for a double was an uncaught parser exception (exit 1)
    attempt(R"({"format": "quat", "channels": [{"animation": "twist", "node": "elbow", "path": "rotation",
                "times": [1e999], "values": [[0, 0, 0, 1]]}]})",
            "malformed JSON: ", 4, "t.json");
    ToolRun r = runTool({"tracks", "export", arm, "--node", "nobody"});
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("no node named or numbered 'nobody' (the file has 0 'arm_mesh', 1 'shoulder', 2 'elbow', 3 "
                         "'wrist', 4 'hand')"),
              std::string::npos)
        << r.err;
}

// --- plots -----------------------------------------------------------------------------------------------

TEST(Plot, EverySampleDrawsWellFormedSvg) {
    fs::path dir = freshDir("plot-svg");
    for (const Sample& s : support::samples()) {
        const fs::path svg = dir / (s.path.stem().string() + ".svg");
        ToolRun r = runTool({"plot", s.path.string(), "-o", svg.string()});
        ASSERT_EQ(r.exitCode, 0) << s.path << r.err;
        std::string why;
        EXPECT_TRUE(wellFormedXml(slurp(svg), &why)) << svg << ": " << why;
        r = runTool(
            {"plot", s.path.string(), "--compare", s.path.string(), "--as", "quat", "-o", (dir / "c.svg").string()});
        ASSERT_EQ(r.exitCode, 0) << s.path << r.err;
        EXPECT_TRUE(wellFormedXml(slurp(dir / "c.svg"), &why)) << why;
    }
}

// Headless Chromium (Debian's package, installed by the dependency script with --tests) renders the page.
std::string chromium(const std::vector<std::string>& args, const fs::path& page) {
    std::string cmd =
        "chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking "
        "--disable-component-update --disable-sync --user-data-dir='" +
        (page.parent_path() / "chromium-profile").string() + "'";
    for (const std::string& a : args) cmd += " " + a;
    cmd += " 'file://" + page.string() + "' 2>/dev/null";
    FILE* p = ::popen(cmd.c_str(), "r");
    std::string out;
    char buf[4096];
    while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
    ::pclose(p);
    return out;
}

TEST(Plot, TheHtmlPageLooksRightInABrowser) {
    if (std::system("command -v chromium >/dev/null 2>&1") != 0)
        GTEST_FAIL() << "chromium is not installed (scripts/install-deps.sh --tests)";
    fs::path dir = freshDir("plot-browser");
    const fs::path page = dir / "report.html";
    ToolRun r = runTool({"resample", (samplesDir() / "arm.gltf").string(), (samplesDir() / "multi_clip.glb").string(),
                         "-o", (dir / "out").string(), "--fps", "10", "--report-html", page.string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string dom = chromium({"--dump-dom"}, page);
    std::size_t plots = 0;
    for (std::size_t at = dom.find("class=\"plot\""); at != std::string::npos; at = dom.find("class=\"plot\"", at + 1))
        ++plots;
    EXPECT_EQ(plots, 12u)
        << "every channel: the arm's 6 (4 rotations, a translation, a scale), and 2 in each of the three clips";
    EXPECT_NE(dom.find("data-plots=\"12\""), std::string::npos);
    EXPECT_EQ(dom.find("parsererror"), std::string::npos);
    chromium({"--screenshot='" + (dir / "shot.png").string() + "'", "--window-size=1000,1600"}, page);
    ASSERT_TRUE(fs::exists(dir / "shot.png"));
    FILE* p = ::popen(("node '" + (fs::path(RETIME_SAMPLES_DIR).parent_path() / "tests/browser/png_stats.js").string() +
                       "' '" + (dir / "shot.png").string() + "'")
                          .c_str(),
                      "r");
    char buf[256] = {};
    std::fread(buf, 1, sizeof buf - 1, p);
    ::pclose(p);
    std::size_t pixels = 0, nonWhite = 0, colours = 0;
    ASSERT_EQ(std::sscanf(buf, "pixels=%zu nonWhite=%zu distinctColours=%zu", &pixels, &nonWhite, &colours), 3) << buf;
    EXPECT_GT(nonWhite, pixels / 50) << "the screenshot is (nearly) blank";
    EXPECT_GT(colours, 20u) << "curves in several colours, text, axes";
}

TEST(Plot, UnknownSelectionsAreErrors) {
    ToolRun r = runTool({"plot", (samplesDir() / "arm.gltf").string(), "--node", "tail", "-o", "/tmp/never.svg"});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("no node named or numbered 'tail' (the file has 0 'arm_mesh', 1 'shoulder', 2 'elbow', 3 "
                         "'wrist', 4 'hand')"),
              std::string::npos)
        << r.err;
    r = runTool({"plot", (samplesDir() / "multi_clip.glb").string(), "--animation", "idel", "-o", "/tmp/never.svg"});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("no animation named or numbered 'idel'; did you mean 'idle'?"), std::string::npos) << r.err;
    r = runTool({"plot", (samplesDir() / "arm.gltf").string(), "-o", "/tmp/never.png"});
    EXPECT_EQ(r.exitCode, 2);
}

// A .gltf beside its .bin: `channels` nodes, each with a rotation channel, all sharing one two-key
// sampler (a few KB of JSON per hundred channels); with `nan`, its values are not numbers, which
// decoding refuses.
fs::path writeManyRotations(const fs::path& dir, int channels, bool nan = false) {
    samples::Builder b;
    Json scene = Json::array(), chans = Json::array();
    for (int n = 0; n < channels; ++n) {
        b.push("nodes", {{"name", "bone" + std::to_string(n)}});
        scene.push_back(n);
        chans.push_back({{"sampler", 0}, {"target", {{"node", n}, {"path", "rotation"}}}});
    }
    b.json["scenes"] = {{{"nodes", scene}}};
    const float h = float(std::sqrt(0.5));
    const int in = b.floats({0.0f, 1.0f}, "SCALAR", true),
              out = b.floats({0, 0, 0, 1, nan ? std::nanf("") : h, 0, 0, h}, "VEC4");
    b.push("animations", {{"name", "crowd"}, {"samplers", {{{"input", in}, {"output", out}}}}, {"channels", chans}});
    const fs::path gltf = dir / "many.gltf";
    retime::Document doc = b.finish("many.bin");
    std::ofstream(gltf) << doc.json.dump();
    std::ofstream(dir / "many.bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(doc.buffers[0].data()), std::streamsize(doc.buffers[0].size()));
    return gltf;
}

std::size_t occurrences(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
}

TEST(Plot, MorePanelsThanTheCapAreRefusedBeforeAnyIsDrawn) {
    fs::path dir = freshDir("plot-many");
    const fs::path many = writeManyRotations(dir, 300);
    EXPECT_LT(fs::file_size(many), 40000u);
    for (const char* name : {"p.svg", "p.html"}) {
        ToolRun r = runTool({"plot", many.string(), "-o", (dir / name).string()});
        EXPECT_EQ(r.exitCode, 2) << r.err;
        EXPECT_NE(r.err.find("error: " + many.string() +
                             ": the selection has 300 panels, more than --max-panels 200; narrow it with "
                             "--animation/--node or raise --max-panels"),
                  std::string::npos)
            << r.err;
        EXPECT_EQ(lines(r.err), 1u) << r.err;
        EXPECT_FALSE(fs::exists(dir / name));
    }
    ToolRun r = runTool({"plot", many.string(), "--max-panels", "299", "-o", (dir / "p.svg").string()});
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("has 300 panels, more than --max-panels 299"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "p.svg"));
    r = runTool({"plot", many.string(), "--max-panels", "0", "-o", (dir / "p.svg").string()});
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("--max-panels must be at least 1"), std::string::npos) << r.err;

    r = runTool({"plot", many.string(), "--max-panels", "300", "-o", (dir / "p.svg").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string svg = slurp(dir / "p.svg");
    EXPECT_EQ(occurrences(svg, "<g transform="), 300u);
    std::string why;
    EXPECT_TRUE(wellFormedXml(svg, &why)) << why;
    // narrowed instead of raised
    r = runTool({"plot", many.string(), "--node", "bone7", "--node", "12", "-o", (dir / "two.svg").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(occurrences(slurp(dir / "two.svg"), "<g transform="), 2u);

    // The library draws what it is asked for unless told a cap; resample's report page has its own
    // (--max-panels, 200 by default, tested in tests/unit/report/test_report_page.cpp).
    const retime::Document doc = retime::readDocument(many);
    retime::PlotOptions capped;
    capped.maxPanels = 10;
    try {
        retime::plotPanels(doc, nullptr, nullptr, capped);
        ADD_FAILURE() << "10 panels allowed, 300 drawn";
    } catch (const retime::Error& e) {
        EXPECT_EQ(e.code, retime::ExitCode::Usage);
        EXPECT_NE(std::string(e.what()).find("300 panels, more than `maxPanels` 10"), std::string::npos) << e.what();
    }
    EXPECT_EQ(retime::selectPlot(doc, {}).panels, 300u);
    EXPECT_EQ(retime::plotPanels(doc, nullptr, nullptr, {}).size(), 300u);
    r = runTool({"resample", many.string(), "--fps", "10", "-o", (dir / "out.gltf").string(), "--report-html",
                 (dir / "report.html").string(), "--max-panels", "300", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(slurp(dir / "report.html").find("data-plots=\"300\""), std::string::npos);

    // Counted from the channel list: the refusal comes before any key is decoded, so a file whose keys
    // decoding refuses is still refused for its size (a plot that decoded first would say exit 4).
    fs::path bad = freshDir("plot-many-nan");
    const fs::path undecodable = writeManyRotations(bad, 300, true);
    r = runTool({"plot", undecodable.string(), "-o", (bad / "p.svg").string()});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("the selection has 300 panels"), std::string::npos) << r.err;
    r = runTool({"plot", undecodable.string(), "--node", "3", "-o", (bad / "p.svg").string()});
    EXPECT_EQ(r.exitCode, 4) << r.err;
    EXPECT_NE(r.err.find("non-finite"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(bad / "p.svg"));
}

// One node swinging gently about X at 120 keys a second, and at `spikeKey` (if any) turned `spikeDeg`
// further: the one key the picture must not lose among a million.
fs::path writeSwing(const fs::path& path, int keys, int spikeKey, double spikeDeg, std::vector<float>* quats) {
    samples::Builder b;
    b.push("nodes", {{"name", "joint"}});
    b.json["scenes"] = {{{"nodes", {0}}}};
    std::vector<float> times;
    quats->clear();
    for (int k = 0; k < keys; ++k) {
        times.push_back(float(k / 120.0));
        const double a = 0.1 * std::sin(k * 0.001) + (k == spikeKey ? spikeDeg * M_PI / 180 : 0.0);
        quats->insert(quats->end(), {float(std::sin(a / 2)), 0.0f, 0.0f, float(std::cos(a / 2))});
    }
    const int in = b.floats(times, "SCALAR", true), out = b.floats(*quats, "VEC4");
    b.push("animations", {{"samplers", {{{"input", in}, {"output", out}}}},
                          {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "rotation"}}}}}}});
    retime::writeDocument(b.finish(""), path, {true});
    return path;
}

struct Polyline {
    std::vector<std::pair<double, double>> points;
    std::pair<double, double> highest() const {  // the smallest y: the top of the picture
        return *std::min_element(points.begin(), points.end(),
                                 [](const auto& a, const auto& b) { return a.second < b.second; });
    }
};

// The paths whose class starts with `cls`, as the panel renderer writes them ("M x y l dx dy dx dy ...",
// a sign standing for a separator), as absolute points.
std::vector<Polyline> polylines(const std::string& svg, const std::string& cls) {
    std::vector<Polyline> all;
    const std::regex line("<path class=\"" + cls + "[^\"]*\"[^>]* d=\"([^\"]*)\"");
    const std::regex number("-?(?:[0-9]+\\.?[0-9]*|\\.[0-9]+)");
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), line); it != std::sregex_iterator(); ++it) {
        const std::string d = (*it)[1].str();
        std::vector<double> n;
        for (auto k = std::sregex_iterator(d.begin(), d.end(), number); k != std::sregex_iterator(); ++k)
            n.push_back(std::stod(k->str()));
        Polyline p;
        if (n.size() >= 2) p.points.push_back({n[0], n[1]});
        for (std::size_t i = 2; i + 1 < n.size(); i += 2)
            p.points.push_back({p.points.back().first + n[i], p.points.back().second + n[i + 1]});
        all.push_back(std::move(p));
    }
    return all;
}

TEST(Plot, AMillionKeysAreDrawnAtThePanelsResolution) {
    fs::path dir = freshDir("plot-million");
    constexpr int kKeys = 1000000, kSpike = 654321;
    constexpr double kSpikeDeg = 12.5;  // above the swing's whole range (2 x 5.73 degrees)
    std::vector<float> plain, spiked;
    const fs::path source = writeSwing(dir / "swing.glb", kKeys, -1, 0, &plain);
    const fs::path output = writeSwing(dir / "spiked.glb", kKeys, kSpike, kSpikeDeg, &spiked);
    // The panel spans the keys' times over 916 pixel columns from x = 66.
    const double end = double(float((kKeys - 1) / 120.0)), spikeTime = double(float(kSpike / 120.0));
    const double spikeX = 66 + spikeTime / end * 916;
    // Budget: a panel, whatever its keys, at most 1 MB; a drawn curve at most three points per column.
    constexpr std::size_t kPanelBudget = 1 << 20, kPointsPerCurve = 3 * 916;

    ToolRun r = runTool({"plot", output.string(), "-o", (dir / "alone.svg").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string alone = slurp(dir / "alone.svg");
    EXPECT_LT(alone.size(), kPanelBudget);
    std::string why;
    EXPECT_TRUE(wellFormedXml(alone, &why)) << why;
    const std::vector<Polyline> curves = polylines(alone, "curve");
    ASSERT_EQ(curves.size(), 3u);
    for (const Polyline& c : curves) EXPECT_LE(c.points.size(), kPointsPerCurve);
    // the X angle's highest point is the spike's key, which evenly spaced samples would step over (the
    // path's coordinates are in tenths of a unit)
    EXPECT_NEAR(curves[0].highest().first, spikeX, 0.051);
    const std::vector<Polyline> keyMarks = polylines(alone, "source-keys");
    ASSERT_EQ(keyMarks.size(), 1u);
    EXPECT_LE(occurrences(alone, "v-5"), 916u) << "a key mark per pixel column at most";
    EXPECT_NE(alone.find("1000000 keys, a mark per pixel column"), std::string::npos);

    r = runTool({"plot", source.string(), "--compare", output.string(), "-o", (dir / "compare.svg").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string compare = slurp(dir / "compare.svg");
    EXPECT_LT(compare.size(), kPanelBudget);
    EXPECT_TRUE(wellFormedXml(compare, &why)) << why;
    // The true maximum: the angle between the two files' quaternions at the spike, as stored (floats).
    const float* a = &plain[std::size_t(kSpike) * 4];
    const float* b = &spiked[std::size_t(kSpike) * 4];
    const double dot = double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2] + double(a[3]) * b[3];
    const double norms =
        std::sqrt((double(a[0]) * a[0] + double(a[3]) * a[3]) * (double(b[0]) * b[0] + double(b[3]) * b[3]));
    const double trueMax = 2 * std::acos(std::min(1.0, std::abs(dot) / norms)) * 180 / M_PI;
    ASSERT_NEAR(trueMax, kSpikeDeg, 1e-3);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(compare, m, std::regex("max ([0-9.e+-]+) deg at ([0-9.e+-]+) s")));
    EXPECT_NEAR(std::stod(m[1]), trueMax, 1e-3);
    EXPECT_NEAR(std::stod(m[2]), spikeTime, 0.5);
    // the strip's drawn curve peaks exactly at its marker, the marker at the spike
    const std::vector<Polyline> strip = polylines(compare, "difference");
    ASSERT_EQ(strip.size(), 1u);
    EXPECT_LE(strip[0].points.size(), kPointsPerCurve);
    ASSERT_TRUE(std::regex_search(compare, m, std::regex("class=\"worst\" cx=\"([0-9.]+)\" cy=\"([0-9.]+)\"")));
    EXPECT_NEAR(strip[0].highest().first, std::stod(m[1]), 1e-6);
    EXPECT_NEAR(strip[0].highest().second, std::stod(m[2]), 1e-6);
    EXPECT_NEAR(std::stod(m[1]), spikeX, 0.051);
    EXPECT_EQ(polylines(compare, "curve").size(), 6u);
}

TEST(Plot, NothingToDrawIsRefusedAndNothingWritten) {
    fs::path dir = freshDir("plot-nothing");
    samples::Builder b;
    b.push("meshes", {{"primitives", Json::array()}, {"weights", {0.0, 0.0}}});
    b.push("nodes", {{"name", "face"}, {"mesh", 0}});
    b.json["scenes"] = {{{"nodes", {0}}}};
    const int in = b.floats({0.0f, 1.0f}, "SCALAR", true), out = b.floats({0, 0, 1, 0.5f}, "SCALAR");
    b.push("animations", {{"name", "morph"},
                          {"samplers", {{{"input", in}, {"output", out}}}},
                          {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}}}});
    const fs::path morph = dir / "morph.gltf";
    retime::writeDocument(b.finish("morph.bin"), morph, {true});
    for (const char* name : {"p.svg", "p.html"}) {
        ToolRun r = runTool({"plot", morph.string(), "-o", (dir / name).string()});
        EXPECT_EQ(r.exitCode, 2) << r.err;
        EXPECT_NE(r.err.find("error: " + morph.string() +
                             ": nothing to plot: animation 0 'morph' has 1 channel (weights); plot draws rotation "
                             "channels"),
                  std::string::npos)
            << r.err;
        EXPECT_EQ(lines(r.err), 1u) << r.err;
        EXPECT_FALSE(fs::exists(dir / name));
    }
    // a file without animations, and a node selection that misses every rotation
    samples::Builder still;
    still.push("nodes", {{"name", "rock"}});
    still.json["scenes"] = {{{"nodes", {0}}}};
    const fs::path rock = dir / "rock.glb";
    retime::writeDocument(still.finish(""), rock, {true});
    ToolRun r = runTool({"plot", rock.string(), "-o", (dir / "p.svg").string()});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("nothing to plot: the file has no animations; plot draws rotation channels"),
              std::string::npos)
        << r.err;
    r = runTool({"plot", (samplesDir() / "arm.gltf").string(), "--node", "arm_mesh", "-o", (dir / "p.svg").string()});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("nothing to plot: animation 0 'twist' has 6 channels (4 rotation, 1 translation, 1 scale), "
                         "none of them on node 0 "
                         "'arm_mesh'; plot draws rotation channels of the selected nodes"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "p.svg"));
}

}  // namespace

namespace {

// Two clips joined end to end: a rotation about Z at 24 fps that snaps from 0 to 84 degrees between the
// keys at 1 s and 1 + 1/24 s; a 30 fps grid would spread that over a frame. Turns as fast but over keys
// further apart, and a STEP channel that snaps as far, are no jump.
TEST(Inspect, WarnsAtTheTimeOfARotationJump) {
    const fs::path dir = freshDir("inspect-jump");
    samples::Builder b;
    b.push("nodes", {{"name", "spine"}});
    b.push("nodes", {{"name", "tail"}});
    b.json["scenes"] = {{{"nodes", {0, 1}}}};
    auto aboutZ = [](const std::vector<double>& degrees) {
        std::vector<float> v;
        for (double d : degrees) {
            const double half = d * M_PI / 360.0;
            v.insert(v.end(), {0, 0, float(std::sin(half)), float(std::cos(half))});
        }
        return v;
    };
    std::vector<float> times;
    for (int k = 0; k < 48; ++k) times.push_back(float(k / 24.0));
    std::vector<double> snapping, steady;
    for (int k = 0; k < 48; ++k) snapping.push_back(k <= 24 ? 0.0 : 84.0), steady.push_back(k * 40.0);
    const int in = b.floats(times, "SCALAR", true);
    const int snap = b.floats(aboutZ(snapping), "VEC4"), slow = b.floats(aboutZ(steady), "VEC4");
    b.push("animations", {{"name", "joined"},
                          {"samplers",
                           {{{"input", in}, {"output", snap}},
                            {{"input", in}, {"output", slow}},
                            {{"input", in}, {"output", snap}, {"interpolation", "STEP"}}}},
                          {"channels",
                           {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "rotation"}}}},
                            {{"sampler", 1}, {"target", {{"node", 1}, {"path", "rotation"}}}}}}});
    // (the STEP sampler on a node of its own, so the targets do not repeat)
    b.push("nodes", {{"name", "stepped"}});
    b.json["scenes"][0]["nodes"].push_back(2);
    b.json["animations"][0]["channels"].push_back({{"sampler", 2}, {"target", {{"node", 2}, {"path", "rotation"}}}});
    const fs::path file = dir / "joined.glb";
    retime::writeDocument(b.finish(""), file, {true});
    const ToolRun r = runTool({"inspect", file.string(), "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::vector<Json> jumps;
    const Json facts = Json::parse(r.out);
    for (const Json& p : facts["problems"])
        if (p["code"] == "ROTATION_JUMP") jumps.push_back(p);
    ASSERT_EQ(jumps.size(), 1u) << r.out;
    EXPECT_EQ(jumps[0]["severity"], "warning");
    EXPECT_EQ(jumps[0]["pointer"], "/animations/0/channels/0");
    EXPECT_EQ(jumps[0]["message"],
              "animation 0 'joined': 1 rotation jumps of more than 45 degrees between keys less than 0.05 s apart "
              "(spine turns 84 degrees in 0.0417 s at 1.04167 s); resampling spreads each over a frame interval")
        << jumps[0].dump();
    const ToolRun table = runTool({"inspect", file.string()});
    EXPECT_TRUE(table.out.find("spine turns 84 degrees in 0.0417 s at 1.04167 s") != std::string::npos) << table.out;
}

}  // namespace
