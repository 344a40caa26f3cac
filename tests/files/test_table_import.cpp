// `tracks import` end to end: tables that edit some keys of a channel merge into it (or, with --replace,
// become it), and every value is checked before it can reach a file: times and values that float32
// cannot hold, times that collapse once rounded, rotations of no length. Each test crafts its own small
// source file and tables, runs the tool, and checks exit codes, the one-line errors, that a refusal
// writes nothing, and the floats that come out.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "../../samples/builder.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/impl/hemisphere.hpp"
#include "retime/impl/rotation.hpp"
#include "retime/table.hpp"
#include "support.hpp"

using namespace support;
using retime::Json;
using retime::Track;

namespace {

std::uint32_t bits(float f) {
    std::uint32_t b;
    std::memcpy(&b, &f, 4);
    return b;
}

std::size_t lines(const std::string& s) { return std::size_t(std::count(s.begin(), s.end(), '\n')); }

// Shortest text that reads back as the float, as the exporter writes times.
std::string text(float f) {
    char b[32];
    auto [p, ec] = std::to_chars(b, b + sizeof b, f);
    return std::string(b, p);
}

float hipAngle(int k) { return float(k * 9.0 * M_PI / 180.0); }

// walk: hip rotation (LINEAR, 11 keys 0.1 s apart, a turn about Y, hemisphere-aligned), hip translation
// (LINEAR, the same input accessor), knee rotation (STEP, 5 keys), knee scale (CUBICSPLINE, 3 keys);
// idle: knee translation (LINEAR, 3 keys).
void writeSource(const fs::path& path) {
    samples::Builder b;
    b.push("nodes", {{"name", "hip"}, {"children", {1}}});
    b.push("nodes", {{"name", "knee"}});
    b.json["scenes"] = {{{"nodes", {0}}}};
    std::vector<float> t11, hipRot, hipPos, t5, kneeRot, t3 = {0.0f, 0.5f, 1.0f}, kneeScale, kneePos;
    for (int k = 0; k <= 10; ++k) {
        t11.push_back(float(k / 10.0));
        hipRot.insert(hipRot.end(), {0.0f, std::sin(hipAngle(k) / 2), 0.0f, std::cos(hipAngle(k) / 2)});
        hipPos.insert(hipPos.end(), {float(k * 0.1), 0.5f, float(-k * 0.05)});
    }
    for (int k = 0; k < 5; ++k) {
        t5.push_back(float(k * 0.25));
        const float a = float(k * 20.0 * M_PI / 180.0);
        kneeRot.insert(kneeRot.end(), {std::sin(a / 2), 0.0f, 0.0f, std::cos(a / 2)});
    }
    for (float s : {1.0f, 1.2f, 1.0f}) kneeScale.insert(kneeScale.end(), {0, 0, 0, s, 1, 1, 0, 0, 0});
    for (float y : {1.0f, 1.1f, 1.0f}) kneePos.insert(kneePos.end(), {0.0f, y, 0.0f});
    const int in11 = b.floats(t11, "SCALAR", true), in5 = b.floats(t5, "SCALAR", true),
              in3 = b.floats(t3, "SCALAR", true);
    auto sampler = [](int in, int out, const char* interp) {
        return Json{{"input", in}, {"output", out}, {"interpolation", interp}};
    };
    auto channel = [](int s, int node, const char* path) {
        return Json{{"sampler", s}, {"target", {{"node", node}, {"path", path}}}};
    };
    b.push(
        "animations",
        {{"name", "walk"},
         {"samplers",
          {sampler(in11, b.floats(hipRot, "VEC4"), "LINEAR"), sampler(in11, b.floats(hipPos, "VEC3"), "LINEAR"),
           sampler(in5, b.floats(kneeRot, "VEC4"), "STEP"), sampler(in3, b.floats(kneeScale, "VEC3"), "CUBICSPLINE")}},
         {"channels",
          {channel(0, 0, "rotation"), channel(1, 0, "translation"), channel(2, 1, "rotation"),
           channel(3, 1, "scale")}}});
    b.push("animations", {{"name", "idle"},
                          {"samplers", {sampler(in3, b.floats(kneePos, "VEC3"), "LINEAR")}},
                          {"channels", {channel(0, 1, "translation")}}});
    retime::writeDocument(b.finish(""), path, {true});
}

const Track& trackOf(const retime::Asset& a, std::size_t anim, int node, retime::TargetPath path) {
    for (const Track& t : a.clips.at(anim).tracks)
        if (t.node == node && t.path == path) return t;
    throw std::runtime_error("no such track");
}

constexpr int kHip = 0, kKnee = 1;
using P = retime::TargetPath;

struct Fixture {
    fs::path dir, source, out;
    explicit Fixture(const std::string& name) : dir(freshDir(name)), source(dir / "source.glb"), out(dir / "out.glb") {
        writeSource(source);
    }

    fs::path table(const std::string& body, const std::string& ext) const {
        const fs::path p = dir / ("table." + ext);
        std::ofstream(p, std::ios::binary) << body;
        return p;
    }
    ToolRun import(const fs::path& table, std::vector<std::string> extra = {}) const {
        std::vector<std::string> args = {"tracks",       "import", source.string(), "--from",
                                         table.string(), "-o",     out.string()};
        args.insert(args.end(), extra.begin(), extra.end());
        return runTool(args);
    }
    // Refused: exit 4, one line "gltf-retime: error: TABLE: WHERE...", containing `message`, no output,
    // and no other file left in the folder.
    void refused(const std::string& body, const std::string& ext, const std::string& where, const std::string& message,
                 std::vector<std::string> extra = {}) const {
        const fs::path t = table(body, ext);
        const ToolRun r = import(t, extra);
        EXPECT_EQ(r.exitCode, 4) << body << "\n" << r.err;
        EXPECT_EQ(lines(r.err), 1u) << r.err;
        const std::string prefix = "gltf-retime: error: " + t.string() + ": " + where;
        EXPECT_EQ(r.err.rfind(prefix, 0), 0u) << "expected the start: " << prefix << "\ngot: " << r.err;
        EXPECT_NE(r.err.find(message), std::string::npos) << "expected: " << message << "\ngot: " << r.err;
        EXPECT_FALSE(fs::exists(out));
        std::size_t files = 0;
        for (const auto& e : fs::directory_iterator(dir)) files += e.path() != source && e.path() != t;
        EXPECT_EQ(files, 0u) << "a refused import leaves nothing behind";
        fs::remove(t);
    }
    void validated() const {
        std::string report;
        EXPECT_TRUE(validate({out}, &report)) << report;
    }
};

// Every sampler of the source but those of the channels listed keeps its accessors and bytes exactly.
void expectOthersUntouched(const fs::path& source, const fs::path& out,
                           const std::vector<std::pair<std::size_t, std::size_t>>& changed) {
    const retime::Asset a = retime::readAsset(source), b = retime::readAsset(out);
    for (std::size_t an = 0; an < a.document.json["animations"].size(); ++an)
        for (std::size_t c = 0; c < a.document.json["animations"][an]["channels"].size(); ++c) {
            if (std::find(changed.begin(), changed.end(), std::make_pair(an, c)) != changed.end()) continue;
            const Json& sa =
                a.document.json["animations"][an]["samplers"]
                               [a.document.json["animations"][an]["channels"][c]["sampler"].get<std::size_t>()];
            const Json& sb =
                b.document.json["animations"][an]["samplers"]
                               [b.document.json["animations"][an]["channels"][c]["sampler"].get<std::size_t>()];
            EXPECT_EQ(sa.value("interpolation", "LINEAR"), sb.value("interpolation", "LINEAR")) << an << "/" << c;
            for (const char* io : {"input", "output"}) {
                const Json& xa = a.document.json["accessors"][sa[io].get<std::size_t>()];
                const Json& xb = b.document.json["accessors"][sb[io].get<std::size_t>()];
                Json ja = xa, jb = xb;
                ja.erase("bufferView"), ja.erase("byteOffset"), jb.erase("bufferView"), jb.erase("byteOffset");
                EXPECT_EQ(ja, jb) << an << "/" << c << " " << io;
                EXPECT_EQ(viewBytes(a.document, xa["bufferView"]), viewBytes(b.document, xb["bufferView"]))
                    << an << "/" << c << " " << io;
            }
        }
}

const char* kQuatHeader = "time,animation,node,path,interpolation,qx,qy,qz,qw\n";

// --- merging -----------------------------------------------------------------------------------------------

TEST(TableImport, OneEditedRowReplacesItsKeyAndEveryOtherKeyStays) {
    Fixture f("table-import-one-row");
    // 0.30000001 is not the text the exporter writes, but the same float32 time as the key at 0.3
    const ToolRun r =
        f.import(f.table(std::string(kQuatHeader) + "0.30000001,walk,hip,rotation,LINEAR,0.5,0.5,0.5,0.5\n", "csv"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "imported 1 channel: 1 key replaced, 0 added, 10 kept\n");
    f.validated();
    const retime::Asset src = retime::readAsset(f.source), out = retime::readAsset(f.out);
    const Track &s = trackOf(src, 0, kHip, P::Rotation), &o = trackOf(out, 0, kHip, P::Rotation);
    ASSERT_EQ(o.keyCount(), 11u);
    for (std::size_t k = 0; k < 11; ++k) {
        EXPECT_EQ(bits(o.times[k]), bits(s.times[k])) << k;
        for (int c = 0; c < 4; ++c) {
            const float expect = k == 3 ? 0.5f : s.value(k)[c];
            EXPECT_EQ(bits(o.value(k)[c]), bits(expect)) << "key " << k << " component " << c;
        }
    }
    EXPECT_EQ(o.interpolation, retime::Interpolation::Linear);
    expectOthersUntouched(f.source, f.out, {{0, 0}});
}

TEST(TableImport, RowsAtNewTimesAreInsertedInOrderJson) {
    Fixture f("table-import-insert");
    const std::string json = R"({"format": "quat", "units": "degrees", "channels": [
        {"animation": "walk", "node": "hip", "path": "translation", "interpolation": "LINEAR",
         "times": [0.35, 1, 1.5], "values": [[1.25, -2.5, 3], [7, 8, 9], [-0.125, 0, 1048576.25]]},
        {"animation": "idle", "node": "knee", "path": "translation", "times": [0], "values": [[0, 2, 0]]}]})";
    const ToolRun r = f.import(f.table(json, "json"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "imported 2 channels: 2 keys replaced, 2 added, 12 kept\n");
    f.validated();
    const retime::Asset src = retime::readAsset(f.source), out = retime::readAsset(f.out);
    const Track &s = trackOf(src, 0, kHip, P::Translation), &o = trackOf(out, 0, kHip, P::Translation);
    // keys 0..3, the row at 0.35, keys 4..9, the row replacing key 10 (time 1), the row at 1.5
    ASSERT_EQ(o.keyCount(), 13u);
    auto expectKey = [&](std::size_t k, float time, std::array<float, 3> v) {
        EXPECT_EQ(bits(o.times[k]), bits(time)) << k;
        for (int c = 0; c < 3; ++c)
            EXPECT_EQ(bits(o.value(k)[c]), bits(v[std::size_t(c)])) << "key " << k << " component " << c;
    };
    for (std::size_t k = 0; k < 10; ++k)
        expectKey(k < 4 ? k : k + 1, s.times[k], {s.value(k)[0], s.value(k)[1], s.value(k)[2]});
    expectKey(4, 0.35f, {1.25f, -2.5f, 3.0f});
    expectKey(11, 1.0f, {7.0f, 8.0f, 9.0f});
    expectKey(12, 1.5f, {-0.125f, 0.0f, 1048576.25f});
    // the JSON channel states no interpolation: the channel's own stays
    const Track& idle = trackOf(out, 1, kKnee, P::Translation);
    EXPECT_EQ(idle.interpolation, retime::Interpolation::Linear);
    ASSERT_EQ(idle.keyCount(), 3u);
    EXPECT_EQ(idle.value(0)[1], 2.0f);
    EXPECT_EQ(bits(idle.value(1)[1]), bits(1.1f));
    // the hip rotation shares the translation's input accessor: still the source's bytes
    expectOthersUntouched(f.source, f.out, {{0, 1}, {1, 0}});
}

TEST(TableImport, ReplaceMakesTheChannelExactlyTheRows) {
    Fixture f("table-import-replace");
    const fs::path t =
        f.table(std::string(kQuatHeader) +
                    "0.3,walk,hip,rotation,LINEAR,0.5,0.5,0.5,0.5\n0.35,walk,hip,rotation,LINEAR,0,0,0,1\n",
                "csv");
    ToolRun r = f.import(t, {"--replace"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "imported 1 channel: 1 key replaced, 1 added, 0 kept, 10 removed\n");
    f.validated();
    const Track o = trackOf(retime::readAsset(f.out), 0, kHip, P::Rotation);
    ASSERT_EQ(o.keyCount(), 2u);
    EXPECT_EQ(o.times, (std::vector<float>{0.3f, 0.35f}));
    EXPECT_EQ(o.values, (std::vector<float>{0.5f, 0.5f, 0.5f, 0.5f, 0.0f, 0.0f, 0.0f, 1.0f}));
    expectOthersUntouched(f.source, f.out, {{0, 0}});
    // the same table merged keeps the other ten
    fs::remove(f.out);
    r = f.import(t);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "imported 1 channel: 1 key replaced, 1 added, 10 kept\n");
    f.validated();
    EXPECT_EQ(trackOf(retime::readAsset(f.out), 0, kHip, P::Rotation).keyCount(), 12u);
}

TEST(TableImport, MergedRotationsStayInOneHemisphere) {
    Fixture f("table-import-hemisphere");
    // The row is given in the opposite hemisphere to its neighbours: it is flipped, the others stay.
    ToolRun r =
        f.import(f.table(std::string(kQuatHeader) + "0.5,walk,hip,rotation,LINEAR,-0.5,-0.5,-0.5,-0.5\n", "csv"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    f.validated();
    const retime::Asset src = retime::readAsset(f.source);
    Track o = trackOf(retime::readAsset(f.out), 0, kHip, P::Rotation);
    EXPECT_EQ(retime::countHemisphereFlips(o), 0);
    for (int c = 0; c < 4; ++c) EXPECT_EQ(o.value(5)[c], 0.5f);
    for (std::size_t k : {4u, 6u}) EXPECT_EQ(bits(o.value(k)[1]), bits(trackOf(src, 0, kHip, P::Rotation).value(k)[1]));
    // A source that flips hemisphere 120 times (the arm's twist): after merging one row into it, none.
    fs::remove(f.out);
    const fs::path arm = samplesDir() / "arm.gltf";
    const retime::Asset a = retime::readAsset(arm);
    const Track* flipping = nullptr;
    for (const Track& t : a.clips[0].tracks)
        if (t.rotation && retime::countHemisphereFlips(t) > 0) flipping = &t;
    ASSERT_NE(flipping, nullptr);
    const std::string node = a.document.json["nodes"][std::size_t(flipping->node)]["name"].get<std::string>();
    const std::string anim = a.document.json["animations"][0]["name"].get<std::string>();
    const fs::path t = f.table(
        std::string(kQuatHeader) + text(flipping->times[7]) + "," + anim + "," + node + ",rotation,LINEAR,0,0,0,1\n",
        "csv");
    r = runTool({"tracks", "import", arm.string(), "--from", t.string(), "-o", f.out.string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err,
              "imported 1 channel: 1 key replaced, 0 added, " + std::to_string(flipping->keyCount() - 1) + " kept\n");
    f.validated();
    const retime::Asset back = retime::readAsset(f.out);
    const Track& m = trackOf(back, 0, flipping->node, P::Rotation);
    ASSERT_EQ(m.keyCount(), flipping->keyCount());
    EXPECT_EQ(retime::countHemisphereFlips(m), 0);
    for (std::size_t k = 0; k < m.keyCount(); ++k) {
        if (k == 7) continue;
        // kept: the very floats, or all four negated (the same rotation in the other hemisphere)
        bool same = true, negated = true;
        for (int c = 0; c < 4; ++c)
            same &= bits(m.value(k)[c]) == bits(flipping->value(k)[c]),
                negated &= bits(m.value(k)[c]) == bits(-flipping->value(k)[c]);
        EXPECT_TRUE(same || negated) << "key " << k;
    }
}

TEST(TableImport, InterpolationsWhenMergingAndReplacing) {
    Fixture f("table-import-interpolation");
    // A STEP row for the LINEAR hip: merging would make the kept keys step too.
    const std::string step = std::string(kQuatHeader) + "0.3,walk,hip,rotation,STEP,0,0,0,1\n";
    f.refused(step, "csv", "line 2: channel walk/hip/rotation", "is LINEAR in the file but STEP in the table");
    f.refused(
        R"({"format": "quat", "channels": [{"animation": "walk", "node": "hip", "path": "rotation", "interpolation": "STEP",
                 "times": [0.3], "values": [[0, 0, 0, 1]]}]})",
        "json", "/channels/0: channel walk/hip/rotation", "is LINEAR in the file but STEP");
    ToolRun r = f.import(f.table(step, "csv"), {"--replace"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    f.validated();
    EXPECT_EQ(trackOf(retime::readAsset(f.out), 0, kHip, P::Rotation).interpolation, retime::Interpolation::Step);
    fs::remove(f.out);
    // No interpolation column: a row merged into the STEP knee leaves it STEP.
    r = f.import(f.table("time,animation,node,path,qx,qy,qz,qw\n0.5,walk,knee,rotation,0,0,0,1\n", "csv"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "imported 1 channel: 1 key replaced, 0 added, 4 kept\n");
    f.validated();
    const Track knee = trackOf(retime::readAsset(f.out), 0, kKnee, P::Rotation);
    EXPECT_EQ(knee.interpolation, retime::Interpolation::Step);
    EXPECT_EQ(knee.keyCount(), 5u);
    expectOthersUntouched(f.source, f.out, {{0, 2}});
}

TEST(TableImport, CubicSplineChannelsTakeRowsOnlyWithReplace) {
    Fixture f("table-import-cubic");
    const std::string rows = "time,animation,node,path,interpolation,x,y,z\n0.5,walk,knee,scale,LINEAR,2,2,2\n";
    f.refused(rows, "csv", "line 2: channel walk/knee/scale",
              "is CUBICSPLINE in the file, and a table has no tangents");
    f.refused(R"({"format": "quat", "channels": [{"animation": "walk", "node": "knee", "path": "scale",
                 "times": [0.5], "values": [[2, 2, 2]]}]})",
              "json", "/channels/0: channel walk/knee/scale", "is CUBICSPLINE");
    const ToolRun r = f.import(f.table(rows, "csv"), {"--replace"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "imported 1 channel: 1 key replaced, 0 added, 0 kept, 2 removed\n");
    f.validated();
    const Track o = trackOf(retime::readAsset(f.out), 0, kKnee, P::Scale);
    EXPECT_EQ(o.interpolation, retime::Interpolation::Linear);
    EXPECT_EQ(o.times, std::vector<float>{0.5f});
    EXPECT_EQ(o.values, (std::vector<float>{2, 2, 2}));
    expectOthersUntouched(f.source, f.out, {{0, 3}});
}

TEST(TableImport, NonUnitQuaternionRowsAreNormalizedAndCounted) {
    Fixture f("table-import-normalize");
    // (0, 0, 0, 2) is repaired; a length off 1 by float32 rounding alone is not counted.
    const ToolRun r = f.import(f.table(std::string(kQuatHeader) + "0.2,walk,hip,rotation,LINEAR,0,0,0,2\n"
                                                                  "0.4,walk,hip,rotation,LINEAR,0,0,0,1.0000001\n"
                                                                  "0.6,walk,hip,rotation,LINEAR,0.5,0.5,0.5,0.5\n",
                                       "csv"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "imported 1 channel: 3 keys replaced, 0 added, 8 kept; 1 quaternion row normalized\n");
    f.validated();
    const Track o = trackOf(retime::readAsset(f.out), 0, kHip, P::Rotation);
    EXPECT_EQ(std::vector<float>(o.value(2), o.value(2) + 4), (std::vector<float>{0, 0, 0, 1}));
    EXPECT_EQ(std::vector<float>(o.value(4), o.value(4) + 4), (std::vector<float>{0, 0, 0, 1}));
}

// --- values no file can hold --------------------------------------------------------------------------------

TEST(TableImport, BadValuesAreRefusedNamingTheLineOrPath) {
    Fixture f("table-import-bad-values");
    const std::string header = "time,animation,node,path,interpolation,qx,qy,qz,qw,x,y,z\n";
    const std::string good = "0,walk,hip,rotation,LINEAR,0,0,0,1,,,\n";
    auto csvRot = [&](const std::string& time, const std::string& q) {
        return header + good + time + ",walk,hip,rotation,LINEAR," + q + ",,,\n";
    };
    auto csvPos = [&](const std::string& time, const std::string& v) {
        return header + "0,walk,hip,translation,LINEAR,,,,,0,0,0\n" + time + ",walk,hip,translation,LINEAR,,,,," + v +
               "\n";
    };
    auto json = [](const char* path, const std::string& times, const std::string& values) {
        return std::string(R"({"format": "quat", "channels": [{"animation": "walk", "node": "hip", "path": ")") + path +
               R"(", "interpolation": "LINEAR", "times": )" + times + R"(, "values": )" + values + "}]}";
    };
    // a time that is infinite in float32, just beyond its range, at the very edge of it
    f.refused(csvRot("1e39", "0,0,0,1"), "csv", "line 3: ", "time 1e+39 is beyond float32's range");
    f.refused(json("rotation", "[0, 1e39]", "[[0,0,0,1],[0,0,0,1]]"), "json",
              "/channels/0/times/1: ", "time 1e+39 is beyond float32's range");
    f.refused(csvRot("3.41e38", "0,0,0,1"), "csv", "line 3: ", "time 3.41e+38 is beyond float32's range");
    f.refused(json("rotation", "[0, 3.41e38]", "[[0,0,0,1],[0,0,0,1]]"), "json",
              "/channels/0/times/1: ", "time 3.41e+38 is beyond");
    f.refused(csvRot("3.4028236e38", "0,0,0,1"), "csv", "line 3: ", "is beyond float32's range");  // rounds to 2^128
    // a translation beyond float32
    f.refused(csvPos("1", "0,1e308,0"), "csv", "line 3 y: ", "1e+308 is beyond float32's range");
    f.refused(json("translation", "[1]", "[[0,1e308,0]]"), "json",
              "/channels/0/values/0/1 (y): ", "1e+308 is beyond float32's range");
    // a quaternion beyond float32 (its length overflowed to infinity and the row became a zero rotation)
    f.refused(csvRot("1", "1e200,0,0,1"), "csv", "line 3 qx: ", "1e+200 is beyond float32's range");
    f.refused(json("rotation", "[1]", "[[1e200,0,0,1]]"), "json",
              "/channels/0/values/0/0 (qx): ", "1e+200 is beyond float32's range");
    // a zero-length quaternion
    f.refused(csvRot("1", "0,0,0,0"), "csv", "line 3: ", "not a rotation (length 0)");
    f.refused(json("rotation", "[0, 1]", "[[0,0,0,1],[0,0,0,0]]"), "json",
              "/channels/0/values/1: ", "not a rotation (length 0)");
    // NaN: a CSV field, and JSON, which has no NaN at all
    f.refused(csvRot("nan", "0,0,0,1"), "csv", "line 3 time: ", "'nan' is not a finite number");
    f.refused(csvRot("1", "0,0,NaN,1"), "csv", "line 3 qz: ", "'NaN' is not a finite number");
    f.refused(json("rotation", "[1]", "[[0,0,NaN,1]]"), "json", "malformed JSON: ", "parse error");
    f.refused(json("rotation", "[1]", R"([[0,0,"NaN",1]])"), "json", "/channels/0/values/0/2: ", "not a number");
    // times that float32 cannot tell apart, out of order, negative
    f.refused(header + "1,walk,hip,rotation,LINEAR,0,0,0,1,,,\n1.00000001,walk,hip,rotation,LINEAR,0,0,0,1,,,\n", "csv",
              "line 3: ", "time 1.00000001 is the same float32 time as the row before's 1");
    f.refused(json("rotation", "[0.1, 0.100000001]", "[[0,0,0,1],[0,0,0,1]]"), "json",
              "/channels/0/times/1: ", "the same float32 time");
    f.refused(json("rotation", "[0.5, 0.25]", "[[0,0,0,1],[0,0,0,1]]"), "json",
              "/channels/0/times/1: ", "does not increase");
    f.refused(csvRot("-1", "0,0,0,1"), "csv", "line 3: ", "time -1 is negative");
    f.refused(csvRot("0", "0,0,0,1"), "csv", "line 3: ", "time 0 does not increase (the row before is at 0)");
    f.refused(json("rotation", "[-0.5]", "[[0,0,0,1]]"), "json", "/channels/0/times/0: ", "time -0.5 is negative");
}

TEST(TableImport, AnglesWhoseRotationIsNotFiniteAreRefused) {
    Fixture f("table-import-bad-angles");
    f.refused("time,animation,node,path,X_deg,Y_deg,Z_deg\n0,walk,hip,rotation,1e200,0,0\n", "csv",
              "line 2 X_deg: ", "1e+200 is beyond float32's range");
    f.refused(R"({"format": "euler:ZXY", "channels": [{"animation": "walk", "node": "hip", "path": "rotation",
                 "times": [0], "values": [[0, 1e200, 0]]}]})",
              "json", "/channels/0/values/0/1 (X_deg): ", "beyond float32's range");
    f.refused("time,animation,node,path,ax,ay,az,angle_deg\n0,walk,hip,rotation,1e-300,0,0,90\n", "csv",
              "line 2: ", "an axis of length 0");
    f.refused("time,animation,node,path,m00,m01,m02,m10,m11,m12,m20,m21,m22\n0,walk,hip,rotation,0,0,0,0,0,0,0,0,0\n",
              "csv", "line 2: ", "");
    // angles far beyond a turn are still a rotation: accepted
    const ToolRun r =
        f.import(f.table("time,animation,node,path,X_deg,Y_deg,Z_deg\n0,walk,hip,rotation,3e38,-3e38,1e30\n", "csv"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    f.validated();
    const Track o = trackOf(retime::readAsset(f.out), 0, kHip, P::Rotation);
    double n2 = 0;
    for (int c = 0; c < 4; ++c) n2 += double(o.value(0)[c]) * o.value(0)[c];
    EXPECT_NEAR(n2, 1.0, 1e-6);
}

// --- round trips --------------------------------------------------------------------------------------------

TEST(TableImport, ExportedTablesComeBackAsTheVeryFloats) {
    Fixture f("table-import-roundtrip");
    const retime::Asset src = retime::readAsset(f.source);
    for (const char* rep : {"quat", "euler:ZXY", "euler:XYZ", "axis-angle", "matrix"})
        for (const char* ext : {"csv", "json"}) {
            const fs::path t = f.dir / (std::string("export.") + ext);
            ToolRun r = runTool({"tracks", "export", f.source.string(), "--animation", "walk", "--node", "hip",
                                 "--node", "knee", "--path", "all", "--as", rep, "-o", t.string()});
            ASSERT_EQ(r.exitCode, 0) << r.err;
            // the knee's scale is CUBICSPLINE: exported as its key values, it only goes back with --replace
            r = f.import(t);
            EXPECT_EQ(r.exitCode, 4) << rep << " " << ext << r.err;
            EXPECT_NE(r.err.find("channel walk/knee/scale is CUBICSPLINE"), std::string::npos) << r.err;
            r = f.import(t, {"--replace"});
            ASSERT_EQ(r.exitCode, 0) << rep << " " << ext << r.err;
            EXPECT_EQ(r.err, "imported 4 channels: 30 keys replaced, 0 added, 0 kept\n") << rep << " " << ext;
            f.validated();
            const retime::Asset back = retime::readAsset(f.out);
            for (std::size_t c = 0; c < src.clips[0].tracks.size(); ++c) {
                const Track &s = src.clips[0].tracks[c], &b = back.clips[0].tracks[c];
                ASSERT_EQ(s.times, b.times) << rep << " channel " << c;
                for (std::size_t k = 0; k < s.keyCount(); ++k)
                    for (int i = 0; i < s.components; ++i)
                        EXPECT_EQ(bits(b.value(k)[i]), bits(s.value(k)[i]))
                            << rep << " " << ext << " channel " << c << " key " << k << " component " << i;
            }
            fs::remove(f.out);
            // merged without the spline channel, the same floats again
            r = runTool({"tracks", "export", f.source.string(), "--animation", "walk", "--node", "hip", "--path", "all",
                         "--as", rep, "-o", t.string()});
            ASSERT_EQ(r.exitCode, 0) << r.err;
            r = f.import(t);
            ASSERT_EQ(r.exitCode, 0) << r.err;
            EXPECT_EQ(r.err, "imported 2 channels: 22 keys replaced, 0 added, 0 kept\n");
            f.validated();
            const retime::Asset merged = retime::readAsset(f.out);
            for (P path : {P::Rotation, P::Translation}) {
                const Track &s = trackOf(src, 0, kHip, path), &m = trackOf(merged, 0, kHip, path);
                EXPECT_EQ(s.times, m.times);
                ASSERT_EQ(s.values.size(), m.values.size());
                for (std::size_t i = 0; i < s.values.size(); ++i)
                    EXPECT_EQ(bits(m.values[i]), bits(s.values[i])) << rep << " " << ext << " value " << i;
            }
            fs::remove(f.out);
        }
}

// --- streamed export -----------------------------------------------------------------------------------------

// `tracks export` writes its CSV as the rows are made: the bytes are those of the table held whole
// (writeCsv of exportTable), names a spreadsheet would run as formulas guarded and names holding a
// comma, a quote, CR or LF quoted, for every representation, path selection and sampling; to a file and
// to standard output alike. And every such export imports back.
TEST(TableImport, StreamedExportIsTheTableHeldWhole) {
    Fixture f("table-import-streamed");
    retime::Document doc = retime::readDocument(f.source);
    doc.json["nodes"][0]["name"] = "=HYPERLINK(\"x\")";
    doc.json["nodes"][1]["name"] = "knee,\r\nleft";
    doc.json["animations"][0]["name"] = "+walk";
    const fs::path source = f.dir / "named.glb";
    retime::writeDocument(doc, source);
    doc = retime::readDocument(source);
    for (const char* rep : {"quat", "euler:ZXY", "axis-angle", "matrix"})
        for (const char* path : {"rotation", "all"})
            for (const char* at : {"keys", "30", "7"}) {
                retime::ExportOptions options;
                options.format = *retime::parseRepresentation(rep);
                if (std::string(at) != "keys") options.at = retime::parseFrameRate(at);
                retime::TableSelection sel;
                if (std::string(path) == "all") sel.paths = {P::Rotation, P::Translation, P::Scale};
                const std::string whole = retime::writeCsv(retime::exportTable(doc, sel, options));
                const fs::path t = f.dir / "streamed.csv";
                ToolRun r = runTool(
                    {"tracks", "export", source.string(), "--as", rep, "--path", path, "--at", at, "-o", t.string()});
                ASSERT_EQ(r.exitCode, 0) << r.err;
                EXPECT_EQ(slurp(t), whole) << rep << " " << path << " " << at;
                r = runTool({"tracks", "export", source.string(), "--as", rep, "--path", path, "--at", at});
                ASSERT_EQ(r.exitCode, 0) << r.err;
                EXPECT_EQ(r.out, whole) << rep << " " << path << " " << at;
                EXPECT_NE(whole.find("'=HYPERLINK"), std::string::npos);
                EXPECT_NE(whole.find("\"knee,\r\nleft\""), std::string::npos);
                const retime::Table back = retime::readTable(whole, false);
                ASSERT_FALSE(back.channels.empty());
                EXPECT_EQ(back.channels[0].animation, "+walk");
                EXPECT_EQ(back.channels[0].node, "=HYPERLINK(\"x\")");
            }
}

}  // namespace
