// Meshes without a skin as the pose figures measure them (decodeRigidMesh, PoseDeviation::meshes) and
// morph targets decoded once per accessor (MorphTargetCache).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "../../samples/builder.hpp"

#include "retime/impl/deviation.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/impl/pose.hpp"
#include "retime/impl/skin.hpp"
#include "measure/pose_player.hpp"

namespace {

using retime::Json;
using retime::Track;

// The builder's file as the tool reads it (accessors checked, buffers in place).
retime::Document loaded(samples::Builder b) {
    b.json["scenes"] = {{{"nodes", {0}}}};
    b.json["scene"] = 0;
    return retime::readDocument(retime::writeGlb(b.finish("")));
}

// A mesh of the given positions (one primitive) and, per target, its POSITION displacements.
retime::Document meshDocument(const std::vector<float>& positions,
                              const std::vector<std::vector<float>>& targets = {}) {
    samples::Builder b;
    const int p = b.floats(positions, "VEC3", true);
    Json prim = {{"attributes", {{"POSITION", p}}}};
    if (!targets.empty()) {
        prim["targets"] = Json::array();
        for (const auto& t : targets) prim["targets"].push_back({{"POSITION", b.floats(t, "VEC3")}});
    }
    b.push("meshes", {{"primitives", {prim}}});
    b.push("nodes", {{"mesh", 0}});
    return loaded(std::move(b));
}

TEST(RigidMesh, SmallMeshSampledWhole) {
    // 8 positions, each written 3 times (a cube split per face): 8 samples, the first index of each.
    std::vector<float> p;
    for (int copy = 0; copy < 3; ++copy)
        for (int c = 0; c < 8; ++c) p.insert(p.end(), {float(c & 1), float(c >> 1 & 1), float(c >> 2 & 1)});
    const retime::Document doc = meshDocument(p);
    const retime::RigidMesh m = retime::decodeRigidMesh(doc, 0);
    EXPECT_TRUE(m.everyVertex);
    EXPECT_EQ(m.vertexCount, 24u);
    ASSERT_EQ(m.samples.size(), 8u);
    for (std::size_t k = 0; k < 8; ++k) EXPECT_EQ(m.vertex[k], k);
    EXPECT_EQ(m.lo, glm::dvec3(0.0));
    EXPECT_EQ(m.hi, glm::dvec3(1.0));
}

// Points on an ellipsoid: every one is a convex-hull vertex, so a bounded sample cannot hold them all.
std::vector<float> ellipsoid(std::size_t n, std::mt19937& rng) {
    std::normal_distribution<double> g;
    std::vector<float> p;
    for (std::size_t i = 0; i < n; ++i) {
        glm::dvec3 v(g(rng), g(rng), g(rng));
        v = glm::normalize(v) * glm::dvec3(3.0, 1.0, 0.5) + glm::dvec3(10.0, 0.0, 0.0);
        p.insert(p.end(), {float(v.x), float(v.y), float(v.z)});
    }
    return p;
}

// A large mesh is sampled at its extreme vertices, at most kRigidSampleCap of them: for a rigid motion
// difference A - B (an error of a few degrees about any axis, and a shift) the largest displacement of the
// sample is a real vertex's, and close to the largest over every vertex. How close is what this measures:
// within 0.5 % on every trial (the sample is below by 0.0x % on most).
TEST(RigidMesh, LargeMeshSampledAtExtremes) {
    std::mt19937 rng(7);
    const std::vector<float> p = ellipsoid(20000, rng);
    const retime::Document doc = meshDocument(p);
    const retime::RigidMesh m = retime::decodeRigidMesh(doc, 0);
    EXPECT_FALSE(m.everyVertex);
    EXPECT_EQ(m.vertexCount, 20000u);
    EXPECT_LE(m.samples.size(), retime::kRigidSampleCap);
    EXPECT_GE(m.samples.size(), 64u);
    for (std::size_t k = 0; k < m.samples.size(); ++k) {
        EXPECT_EQ(m.samples[k], glm::dvec3(p[3 * m.vertex[k]], p[3 * m.vertex[k] + 1], p[3 * m.vertex[k] + 2]));
        if (k) EXPECT_LT(m.vertex[k - 1], m.vertex[k]);
    }
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    double worstRatio = 1.0;
    for (int trial = 0; trial < 200; ++trial) {
        const glm::dvec3 axis = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
        const glm::dvec3 pivot(u(rng) * 10, u(rng) * 10, u(rng) * 10);
        glm::dmat4 a = glm::translate(glm::dmat4(1.0), pivot) * glm::rotate(glm::dmat4(1.0), 0.05 * u(rng), axis) *
                       glm::translate(glm::dmat4(1.0), -pivot);
        const glm::dmat4 b = glm::translate(glm::dmat4(1.0), glm::dvec3(u(rng), u(rng), u(rng)) * 0.01);
        double all = 0.0, sampled = 0.0;
        for (std::size_t v = 0; v < 20000; ++v) {
            const glm::dvec4 q(p[3 * v], p[3 * v + 1], p[3 * v + 2], 1.0);
            all = std::max(all, glm::length(glm::dvec3(a * q - b * q)));
        }
        for (const glm::dvec3& s : m.samples)
            sampled = std::max(sampled, glm::length(glm::dvec3(a * glm::dvec4(s, 1.0) - b * glm::dvec4(s, 1.0))));
        EXPECT_LE(sampled, all * (1 + 1e-12));
        worstRatio = std::min(worstRatio, sampled / all);
    }
    std::cout << "sampled / every vertex, worst of 200 trials: " << worstRatio << "\n";
    EXPECT_GT(worstRatio, 0.995);
}

// The figure of a mesh sampled short of its vertices is every vertex's largest displacement at its time,
// and not below the largest over every vertex at any of 201 times.
TEST(RigidMesh, FigureCoversEveryVertexAtItsTime) {
    std::mt19937 rng(11);
    const std::vector<float> p = ellipsoid(5000, rng);
    const retime::Document doc = meshDocument(p);
    const retime::RigidMesh m = retime::decodeRigidMesh(doc, 0);
    ASSERT_FALSE(m.everyVertex);
    retime::Rig rig;
    rig.nodes.resize(1);
    rig.nodes[0].mesh = 0;
    rig.order = {0};
    // The source turns about a tilted axis through (2, 1, 0) by up to 0.3 rad; the output holds still.
    const glm::dvec3 axis = glm::normalize(glm::dvec3(0.3, 1, 0.2));
    Track src, out;
    src.node = 0, src.path = retime::TargetPath::Rotation, src.components = 4, src.rotation = true;
    out = src;
    for (int k = 0; k <= 2; ++k) {
        const double half = 0.15 * (k == 1);
        src.times.push_back(0.5f * float(k));
        src.values.insert(src.values.end(), {float(axis.x * std::sin(half)), float(axis.y * std::sin(half)),
                                             float(axis.z * std::sin(half)), float(std::cos(half))});
    }
    out.times = {0, 1}, out.values = {0, 0, 0, 1, 0, 0, 0, 1};
    retime::RetimePlan plan;
    plan.sourceStart = 0, plan.sourceEnd = 1;
    const retime::PoseDeviation d =
        retime::measurePoseDeviation(rig, retime::Skins{}, {1}, {&src}, {&out}, plan, 1, {}, retime::PoseModel::Played,
                                     [&](int) -> const retime::RigidMesh& { return m; });
    ASSERT_EQ(d.meshes.size(), 1u);
    // Every vertex through the source's rotation at time t (the output stays at rest).
    auto everyVertex = [&](double t, std::size_t* at) {
        retime::PosePlayer player(rig, {&src}, {}, -1e300, 1e300, {}, retime::RotationPlayback::Player);
        player.evaluate(t);
        double best = 0.0;
        for (std::size_t v = 0; v < 5000; ++v) {
            const glm::dvec4 q(p[3 * v], p[3 * v + 1], p[3 * v + 2], 1.0);
            if (const double e = glm::length(glm::dvec3(player.world(0) * q - q)); e > best) best = e, *at = v;
        }
        return best;
    };
    std::size_t vertex = 0;
    EXPECT_NEAR(d.meshes[0].max, everyVertex(d.meshes[0].atTime, &vertex), 1e-12);
    EXPECT_EQ(d.meshes[0].vertex, vertex);
    for (int k = 0; k <= 200; ++k) EXPECT_GE(d.meshes[0].max * (1 + 1e-9), everyVertex(k / 200.0, &vertex)) << k;
}

TEST(RigidMesh, MorphTargetsSampledWhereTheyReach) {
    // 1000 points on a line, three targets each moving one vertex far (and every vertex a little).
    std::vector<float> p;
    std::vector<std::vector<float>> targets(3);
    for (int v = 0; v < 1000; ++v) {
        p.insert(p.end(), {float(v) * 0.001f, 0, 0});
        for (int t = 0; t < 3; ++t) {
            const bool far = v == 100 + 200 * t;
            targets[std::size_t(t)].insert(targets[std::size_t(t)].end(), {0, far ? 1.0f : 0.001f, 0});
        }
    }
    const retime::Document doc = meshDocument(p, targets);
    const retime::RigidMesh m = retime::decodeRigidMesh(doc, 0);
    EXPECT_FALSE(m.everyVertex);
    ASSERT_EQ(m.targets.size(), 3u);
    for (int t = 0; t < 3; ++t) {
        const auto at = std::find(m.vertex.begin(), m.vertex.end(), std::size_t(100 + 200 * t));
        ASSERT_NE(at, m.vertex.end()) << "target " << t;
        EXPECT_EQ(m.targets[std::size_t(t)][std::size_t(at - m.vertex.begin())], glm::dvec3(0, 1, 0));
    }
}

TEST(MorphTargetCache, SharedAccessorDecodedOnce) {
    samples::Builder b;
    const int p = b.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", true);
    const int d = b.floats({0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3"), e = b.floats({1, 0, 0, 1, 0, 0, 1, 0, 0}, "VEC3");
    const int j = b.floats({0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, "VEC4");
    const int w = b.floats({1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, "VEC4");
    b.push("meshes", {{"primitives",
                       {{{"attributes", {{"POSITION", p}, {"JOINTS_0", j}, {"WEIGHTS_0", w}}},
                         {"targets", {{{"POSITION", d}}, {{"POSITION", e}}, {{"POSITION", d}}, {{"POSITION", d}}}}}}}});
    b.push("nodes", {{"mesh", 0}, {"skin", 0}});
    b.push("nodes", Json::object());
    b.push("skins", {{"joints", {1}}});
    const retime::Document doc = loaded(std::move(b));
    const retime::Skins skins = retime::decodeSkins(doc);
    ASSERT_EQ(skins.meshes.size(), 1u);
    const auto& t = skins.meshes[0].targets;
    ASSERT_EQ(t.size(), 4u);
    EXPECT_EQ(t[0].get(), t[2].get());
    EXPECT_EQ(t[0].get(), t[3].get());
    EXPECT_NE(t[0].get(), t[1].get());
    EXPECT_EQ((*t[0])[1], glm::dvec3(0, 0, 1));
    EXPECT_EQ((*t[1])[2], glm::dvec3(1, 0, 0));
}

// In memory: 'Box' animated with no mesh, its child 100 units out carrying a cube. By the report's model
// with the sampled meshes, the cube is measured and no shell is; by the compaction check's, as before.
TEST(RigidMesh, PivotChildMeasuredInsteadOfTheShell) {
    retime::Rig rig;
    rig.nodes.resize(2);
    rig.nodes[1].parent = 0, rig.nodes[1].translation = {100, 0, 0}, rig.nodes[1].mesh = 0;
    rig.order = {0, 1};
    retime::RigidMesh cube;
    cube.mesh = 0, cube.vertexCount = 8, cube.everyVertex = true;
    for (int c = 0; c < 8; ++c) {
        cube.samples.emplace_back(c & 1 ? 0.5 : -0.5, c & 2 ? 0.5 : -0.5, c & 4 ? 0.5 : -0.5);
        cube.vertex.push_back(std::size_t(c));
    }
    cube.lo = glm::dvec3(-0.5), cube.hi = glm::dvec3(0.5);
    Track src, out;
    src.node = 0, src.path = retime::TargetPath::Rotation, src.components = 4, src.rotation = true;
    out = src;
    const float s = float(std::sin(M_PI / 4)), c = float(std::cos(M_PI / 4));
    src.times = {0, 0.5f, 1}, src.values = {0, 0, 0, 1, 0, s, 0, c, 0, 0, 0, 1};
    out.times = {0, 1}, out.values = {0, 0, 0, 1, 0, 0, 0, 1};
    retime::RetimePlan plan;
    plan.sourceStart = 0, plan.sourceEnd = 1;
    const retime::Skins none;
    const retime::PoseDeviation played =
        retime::measurePoseDeviation(rig, none, {1, 1}, {&src}, {&out}, plan, 1, {}, retime::PoseModel::Played,
                                     [&](int) -> const retime::RigidMesh& { return cube; });
    EXPECT_TRUE(played.nodes.empty());
    ASSERT_EQ(played.meshes.size(), 1u);
    const retime::MeshDeviation& m = played.meshes[0];
    EXPECT_EQ(m.node, 1);
    EXPECT_EQ(m.movedBy, 0);
    // (the float32 key of 90 degrees is unit only to float precision, and plays as it is)
    EXPECT_NEAR(m.max, std::sqrt(2.0) * std::hypot(100.5, 0.5), 1e-6 * 142.0);
    EXPECT_NEAR(m.atTime, 0.5, 1e-6);
    EXPECT_NEAR(m.diagonal, std::sqrt(3.0), 1e-12);
    EXPECT_EQ(m.sampledVertices, 8u);
    // Without the meshes (compaction's check): the animated node's shell, played in double precision (the
    // float32 key as it is, as above).
    const retime::PoseDeviation compaction =
        retime::measurePoseDeviation(rig, none, {1, 1}, {&src}, {&out}, plan, 1, {}, retime::PoseModel::Compaction);
    EXPECT_TRUE(compaction.meshes.empty());
    ASSERT_EQ(compaction.nodes.size(), 1u);
    EXPECT_NEAR(compaction.nodes[0].shell, std::sqrt(2.0), 1e-6);
}

}  // namespace
