// Meshes without a skin and morph targets in the pose figures, through the built tool (issue 31, causes 4
// and 5; issue 33's shared morph targets):
// - a mesh on a "-Pivot" child 100 units from the animated node that carries no mesh, as assimp writes FBX
//   and Collada clips: the figure is its vertices' displacement (the lever arm), not a 1-unit shell's;
// - morph weights played wrong move the morphed vertices: the figure, the summary and the gates see it,
//   and --max-weight-error gates the weights themselves;
// - 2,000 morph targets naming one accessor of 65,536 vertices are decoded once, in a bounded memory.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "../../samples/builder.hpp"

#include "retime/gltf_write.hpp"
#include "support.hpp"

using namespace support;
using retime::Json;

namespace {

bool has(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

fs::path write(samples::Builder b, const fs::path& path) {
    retime::writeDocument(b.finish(""), path, {true});
    return path;
}

Json reportOf(const fs::path& path) {
    std::ifstream in(path);
    return Json::parse(in).at("files").at(0);
}

// A cube of side 1 about the origin as converters write it: 24 vertices, 4 per face (8 positions).
int cubeMesh(samples::Builder& b) {
    std::vector<float> p;
    for (int axis = 0; axis < 3; ++axis)
        for (int side : {-1, 1})
            for (int corner = 0; corner < 4; ++corner) {
                float v[3];
                v[axis] = 0.5f * float(side);
                v[(axis + 1) % 3] = corner & 1 ? 0.5f : -0.5f;
                v[(axis + 2) % 3] = corner & 2 ? 0.5f : -0.5f;
                p.insert(p.end(), v, v + 3);
            }
    const int position = b.floats(p, "VEC3", true);
    return b.push("meshes", {{"name", "cube"}, {"primitives", {{{"attributes", {{"POSITION", position}}}}}}});
}

// One LINEAR channel of node `node`: keys at 0, 0.5 and 1 s.
void addChannel(samples::Builder& b, int node, const char* path, const std::vector<float>& values, const char* type) {
    const int in = b.floats({0.0f, 0.5f, 1.0f}, "SCALAR", true), out = b.floats(values, type);
    b.push("animations", {{"name", "clip"},
                          {"samplers", {{{"input", in}, {"output", out}}}},
                          {"channels", {{{"sampler", 0}, {"target", {{"node", node}, {"path", path}}}}}}});
}

// assimp's layout: 'Box' is animated and has no mesh, its child 'Box-Pivot' 100 units out carries the cube.
// The clip turns Box about Y by 90 degrees at 0.5 s and back at 1 s: resampled at 1 fps, the output holds
// still, so at 0.5 s the cube's far corners, hypot(100.5, 0.5) from the axis, move by the chord of 90
// degrees on that radius.
fs::path pivotFile(const fs::path& dir) {
    samples::Builder b;
    const int mesh = cubeMesh(b);
    b.push("nodes", {{"name", "Box"}, {"children", {1}}});
    b.push("nodes", {{"name", "Box-Pivot"}, {"translation", {100, 0, 0}}, {"mesh", mesh}});
    b.json["scenes"] = {{{"nodes", {0}}}};
    b.json["scene"] = 0;
    const float s = float(std::sin(M_PI / 4)), c = float(std::cos(M_PI / 4));
    addChannel(b, 0, "rotation", {0, 0, 0, 1, 0, s, 0, c, 0, 0, 0, 1}, "VEC4");
    return write(std::move(b), dir / "pivot.glb");
}

const double kPivotFigure = std::sqrt(2.0) * std::hypot(100.5, 0.5);

TEST(MeshFigures, PivotChildMeasuredAtItsVertices) {
    const fs::path dir = freshDir("mesh_pivot");
    const fs::path in = pivotFile(dir);
    const ToolRun r = runTool({"resample", in.string(), "-o", (dir / "out.glb").string(), "--fps", "1", "--report",
                               (dir / "r.json").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json f = reportOf(dir / "r.json");
    const Json& a = f.at("animations").at(0);
    ASSERT_EQ(a.at("meshes").size(), 1u) << a.dump();
    const Json& m = a.at("meshes").at(0);
    EXPECT_EQ(m.at("node"), 1);
    EXPECT_EQ(m.at("nodeName"), "Box-Pivot");
    EXPECT_EQ(m.at("movedBy"), 0);
    const Json& d = m.at("maxDisplacement");
    EXPECT_NEAR(d.at("value").get<double>(), kPivotFigure, 1e-6 * kPivotFigure);
    EXPECT_NEAR(d.at("atTime").get<double>(), 0.5, 1e-3);
    EXPECT_NEAR(d.at("diagonal").get<double>(), std::sqrt(3.0), 1e-9);
    EXPECT_EQ(d.at("vertices"), 24);
    EXPECT_EQ(d.at("sampledVertices"), 8);  // every distinct position
    // The animated node has a measured mesh below it: no shell stands in for it.
    EXPECT_TRUE(a.at("props").empty()) << a.at("props").dump();
    EXPECT_NEAR(f.at("totals").at("maxMeshVertexDeviation").at("value").get<double>(), kPivotFigure,
                1e-6 * kPivotFigure);
    EXPECT_TRUE(has(r.err, "max vertex deviation 142 units (")) << r.err;
    EXPECT_TRUE(has(r.err, "of mesh 0 on 'Box-Pivot', 'clip')")) << r.err;
}

TEST(MeshFigures, VertexGateSeesTheLeverArm) {
    const fs::path dir = freshDir("mesh_pivot_gate");
    const fs::path in = pivotFile(dir);
    // The shell would have moved sqrt(2) units: 2 passes it, and the mesh's 142 does not.
    const ToolRun r = runTool({"resample", in.string(), "-o", (dir / "out.glb").string(), "--fps", "1",
                               "--max-vertex-error", "2", "--report", (dir / "r.json").string(), "-q"});
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.glb"));
    EXPECT_TRUE(has(r.err, "% of the mesh's size) exceeds --max-vertex-error 2: animation 0 'clip', ")) << r.err;
    EXPECT_TRUE(has(r.err, "mesh 0 on node 1 'Box-Pivot', vertex 4 at 0.5 s")) << r.err;
    const Json f = reportOf(dir / "r.json");
    EXPECT_EQ(f.at("status"), "max-vertex-error-exceeded");
    EXPECT_EQ(f.at("animations").at(0).at("meshes").at(0).at("exceedsMaxVertexError"), true);
    // A percentage is of the mesh's diagonal: 142 units is 8200 % of sqrt(3).
    EXPECT_EQ(runTool({"resample", in.string(), "-o", (dir / "out.glb").string(), "--fps", "1", "--max-vertex-error",
                       "9000%", "-q"})
                  .exitCode,
              0);
}

// A MorphStressTest-like mesh: a triangle with two targets (vertex 2 rises 2 along Y with target 0, vertices
// 1 and 2 move 1 along Z with target 1); the clip weighs them (1, 0.5) at 0.5 s, (0, 0) at 0 and 1 s.
// Resampled at 1 fps the output stays at (0, 0): at 0.5 s the weights are off by 1 and vertex 2 by
// |(0, 2, 0.5)|.
fs::path morphFile(const fs::path& dir) {
    samples::Builder b;
    const int position = b.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", true);
    const int t0 = b.floats({0, 0, 0, 0, 0, 0, 0, 2, 0}, "VEC3", true);
    const int t1 = b.floats({0, 0, 0, 0, 0, 1, 0, 0, 1}, "VEC3", true);
    b.push("meshes",
           {{"name", "face"},
            {"primitives",
             {{{"attributes", {{"POSITION", position}}}, {"targets", {{{"POSITION", t0}}, {{"POSITION", t1}}}}}}},
            {"weights", {0, 0}}});
    b.push("nodes", {{"name", "Face"}, {"mesh", 0}});
    b.json["scenes"] = {{{"nodes", {0}}}};
    b.json["scene"] = 0;
    addChannel(b, 0, "weights", {0, 0, 1, 0.5f, 0, 0}, "SCALAR");
    return write(std::move(b), dir / "morph.glb");
}

const double kMorphFigure = std::sqrt(4.25);

TEST(MorphFigures, WeightErrorMovesTheMorphedVertices) {
    const fs::path dir = freshDir("morph_figures");
    const fs::path in = morphFile(dir);
    const ToolRun r = runTool({"resample", in.string(), "-o", (dir / "out.glb").string(), "--fps", "1", "--report",
                               (dir / "r.json").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json f = reportOf(dir / "r.json");
    const Json& m = f.at("animations").at(0).at("meshes").at(0);
    EXPECT_EQ(m.at("morphed"), true);
    EXPECT_NEAR(m.at("maxDisplacement").at("value").get<double>(), kMorphFigure, 1e-9);
    EXPECT_EQ(m.at("maxDisplacement").at("vertex"), 2);
    EXPECT_NEAR(f.at("totals").at("maxMorphedVertexDeviation").at("value").get<double>(), kMorphFigure, 1e-9);
    EXPECT_TRUE(has(r.err, "max weight deviation 1, morphed vertices 2.06 units")) << r.err;
    EXPECT_FALSE(has(r.err, "max node displacement")) << r.err;
}

TEST(MorphFigures, VertexGateCoversMorphedMeshes) {
    const fs::path dir = freshDir("morph_vertex_gate");
    const fs::path in = morphFile(dir);
    const ToolRun r = runTool(
        {"resample", in.string(), "-o", (dir / "out.glb").string(), "--fps", "1", "--max-vertex-error", "1e-9", "-q"});
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_TRUE(has(r.err, "vertex deviation 2.06")) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.glb"));
}

TEST(MorphFigures, MaxWeightErrorGatesTheWeights) {
    const fs::path dir = freshDir("morph_weight_gate");
    const fs::path in = morphFile(dir);
    const ToolRun over = runTool({"resample", in.string(), "-o", (dir / "out.glb").string(), "--fps", "1",
                                  "--max-weight-error", "0.5", "--report", (dir / "r.json").string(), "-q"});
    EXPECT_EQ(over.exitCode, 3) << over.err;
    EXPECT_TRUE(has(over.err,
                    "morph weight deviation 1 exceeds --max-weight-error 0.5: animation 0 'clip', "
                    "node 0 'Face' weights at 0.5 s"))
        << over.err;
    EXPECT_FALSE(fs::exists(dir / "out.glb"));
    const Json f = reportOf(dir / "r.json");
    EXPECT_EQ(f.at("status"), "max-weight-error-exceeded");
    EXPECT_EQ(f.at("animations").at(0).at("channels").at(0).at("exceedsMaxWeightError"), true);
    // At the limit it passes; a bad limit is a usage error, and so is a gate with nothing measured.
    EXPECT_EQ(runTool({"resample", in.string(), "-o", (dir / "out.glb").string(), "--fps", "1", "--max-weight-error",
                       "1", "-q"})
                  .exitCode,
              0);
    EXPECT_EQ(runTool({"resample", in.string(), "-o", (dir / "bad.glb").string(), "--fps", "1", "--max-weight-error",
                       "-1", "-q"})
                  .exitCode,
              2);
    const ToolRun unmeasured = runTool({"resample", in.string(), "-o", (dir / "bad.glb").string(), "--fps", "1",
                                        "--max-weight-error", "0.5", "--no-measure", "-q"});
    EXPECT_EQ(unmeasured.exitCode, 2);
    EXPECT_TRUE(has(unmeasured.err, "--no-measure leaves --max-weight-error nothing to check")) << unmeasured.err;
    EXPECT_FALSE(fs::exists(dir / "bad.glb"));
}

// Issue 33: a skinned mesh and a mesh without a skin of 65,536 vertices each, with 2,000 morph targets all
// naming one accessor. Held once per target it would take 3 GB; the run gets 1.5 GB of address space. Target
// 0 moves vertex v by v / 65535 along Z, and the clip weighs it 1 at 0.5 s (the output, at 1 fps, 0).
TEST(MorphFigures, SharedTargetsAreDecodedOnce) {
    const fs::path dir = freshDir("morph_shared_targets");
    constexpr std::size_t kVertices = 65536, kTargets = 2000;
    samples::Builder b;
    std::vector<float> p, d, w;
    std::vector<std::uint8_t> j(4 * kVertices, 0);
    for (std::size_t v = 0; v < kVertices; ++v) {
        p.insert(p.end(), {0.01f * float(v % 256), 0.01f * float(v / 256), 0});
        d.insert(d.end(), {0, 0, float(double(v) / double(kVertices - 1))});
        w.insert(w.end(), {1, 0, 0, 0});
    }
    const int position = b.floats(p, "VEC3", true), delta = b.floats(d, "VEC3", true);
    const int joints = b.accessor(b.view(j.data(), j.size()), 0, samples::kUByte, kVertices, "VEC4");
    const int weights = b.floats(w, "VEC4");
    Json targets = Json::array();
    for (std::size_t t = 0; t < kTargets; ++t) targets.push_back({{"POSITION", delta}});
    const Json rest(std::vector<double>(kTargets, 0.0));
    b.push("meshes", {{"primitives",
                       {{{"attributes", {{"POSITION", position}, {"JOINTS_0", joints}, {"WEIGHTS_0", weights}}},
                         {"targets", targets}}}},
                      {"weights", rest}});
    b.push("meshes",
           {{"primitives", {{{"attributes", {{"POSITION", position}}}, {"targets", targets}}}}, {"weights", rest}});
    b.push("nodes", {{"name", "skinned"}, {"mesh", 0}, {"skin", 0}});
    b.push("nodes", {{"name", "joint"}});
    b.push("nodes", {{"name", "rigid"}, {"mesh", 1}});
    b.push("skins", {{"joints", {1}}});
    b.json["scenes"] = {{{"nodes", {0, 1, 2}}}};
    b.json["scene"] = 0;
    std::vector<float> keys(3 * kTargets, 0.0f);
    keys[kTargets] = 1.0f;  // target 0 at 0.5 s
    const int in = b.floats({0.0f, 0.5f, 1.0f}, "SCALAR", true), out = b.floats(keys, "SCALAR");
    b.push("animations", {{"name", "clip"},
                          {"samplers", {{{"input", in}, {"output", out}}}},
                          {"channels",
                           {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}},
                            {{"sampler", 0}, {"target", {{"node", 2}, {"path", "weights"}}}}}}});
    const fs::path file = write(std::move(b), dir / "shared.glb");
    const ToolRun r =
        runToolUnder(addressSpaceLimit(1500000000, 120), {"resample", file.string(), "-o", (dir / "out.glb").string(),
                                                          "--fps", "1", "--report", (dir / "r.json").string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json a = reportOf(dir / "r.json").at("animations").at(0);
    ASSERT_EQ(a.at("skins").size(), 1u);
    EXPECT_NEAR(a.at("skins").at(0).at("maxDisplacement").at("value").get<double>(), 1.0, 1e-6);
    EXPECT_EQ(a.at("skins").at(0).at("maxDisplacement").at("vertex"), kVertices - 1);
    ASSERT_EQ(a.at("meshes").size(), 1u);
    EXPECT_NEAR(a.at("meshes").at(0).at("maxDisplacement").at("value").get<double>(), 1.0, 1e-6);
    EXPECT_EQ(a.at("meshes").at(0).at("maxDisplacement").at("vertex"), kVertices - 1);
}

// --vertex-tolerance bounds the meshes without a skin too (issue 31: one model for compaction's bound and
// the report): assimp's layout, 'Box' animated with no mesh, the cube on 'Box-Pivot' 100 units out. The
// clip swings Box about Y by up to 2 degrees over 2 s at 30 fps, with a wiggle that reduction may
// flatten. `convert` keeps the source's keys, so the report's mesh figure (source against output, as
// three.js plays them) is what reduction cost: within the bound, while the channels' default 0.01 degrees
// alone would let the cube move 0.0175 units at that lever arm. Compaction's own check reports the mesh
// in `compactionMeshDeviation`, within its limit and using at least 80% of it or at its floor.
TEST(MeshFigures, VertexToleranceBoundsAMeshWithoutASkin) {
    const fs::path dir = freshDir("mesh_pivot_reduce");
    samples::Builder b;
    const int mesh = cubeMesh(b);
    b.push("nodes", {{"name", "Box"}, {"children", {1}}});
    b.push("nodes", {{"name", "Box-Pivot"}, {"translation", {100, 0, 0}}, {"mesh", mesh}});
    b.json["scenes"] = {{{"nodes", {0}}}};
    b.json["scene"] = 0;
    std::vector<float> times, values;
    for (int k = 0; k <= 60; ++k) {
        const double t = k / 30.0, degrees = 2.0 * std::sin(M_PI * t / 2.0) + 0.002 * std::sin(7.0 * t);
        const double half = degrees * M_PI / 360.0;
        times.push_back(float(t));
        values.insert(values.end(), {0.0f, float(std::sin(half)), 0.0f, float(std::cos(half))});
    }
    const int in = b.floats(times, "SCALAR", true), out = b.floats(values, "VEC4");
    b.push("animations", {{"name", "swing"},
                          {"samplers", {{{"input", in}, {"output", out}}}},
                          {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "rotation"}}}}}}});
    const fs::path file = write(std::move(b), dir / "swing.glb");
    constexpr double kBound = 0.01;
    const ToolRun r = runTool({"convert", file.string(), "-o", (dir / "out.glb").string(), "--reduce",
                               "--vertex-tolerance", "0.01", "--report", (dir / "r.json").string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json f = reportOf(dir / "r.json");
    const Json& a = f.at("animations").at(0);
    ASSERT_EQ(a.at("meshes").size(), 1u);
    const double played = a.at("meshes").at(0).at("maxDisplacement").at("value").get<double>();
    EXPECT_LE(played, kBound * (1 + 1e-6)) << a.at("meshes").dump();
    EXPECT_GT(played, 0.0);
    ASSERT_TRUE(a.contains("compactionMeshDeviation")) << a.dump();
    ASSERT_EQ(a.at("compactionMeshDeviation").size(), 1u);
    const Json& bound = a.at("compactionMeshDeviation").at(0);
    EXPECT_EQ(bound.at("node"), 1);
    EXPECT_NEAR(bound.at("limit").get<double>(), kBound, 1e-12);
    EXPECT_LE(bound.at("fraction").get<double>(), 1.0 + 1e-9);
    if (!bound.at("atFloor").get<bool>()) EXPECT_GE(bound.at("fraction").get<double>(), 0.8) << bound.dump();
    EXPECT_LT(f.at("totals").at("keysOut").get<std::size_t>(), f.at("totals").at("keysIn").get<std::size_t>());
}

}  // namespace
