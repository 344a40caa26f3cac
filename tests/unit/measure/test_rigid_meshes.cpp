// Meshes without a skin as the pose figures measure them (decodeRigidMesh, PoseDeviation::meshes) and
// morph targets decoded once per accessor (MorphTargetCache).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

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
    const retime::PoseDeviation d = retime::measurePoseDeviation(rig, retime::Skins{}, {1}, {&src}, {&out}, plan, 1, {},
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

// In memory: 'Box' animated with no mesh, its child 100 units out carrying a cube. With the sampled
// meshes, the cube is measured and no shell is; without them, the shell.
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
    const retime::PoseDeviation played = retime::measurePoseDeviation(
        rig, none, {1, 1}, {&src}, {&out}, plan, 1, {}, [&](int) -> const retime::RigidMesh& { return cube; });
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
    // Without a mesh source: the animated node's shell (the float32 key, unit to float precision, plays
    // as it is).
    const retime::PoseDeviation shellOnly =
        retime::measurePoseDeviation(rig, none, {1, 1}, {&src}, {&out}, plan, 1, {});
    EXPECT_TRUE(shellOnly.meshes.empty());
    ASSERT_EQ(shellOnly.nodes.size(), 1u);
    EXPECT_NEAR(shellOnly.nodes[0].shell, std::sqrt(2.0), 1e-6);
}

// Every vertex of a mesh on node `node` through both players at time t (morph targets applied with each
// side's weights), the largest displacement and where: what the figure must not be below at any time it
// looks at.
struct BruteForce {
    const retime::Rig& rig;
    const std::vector<glm::dvec3>& positions;
    const std::vector<std::vector<glm::dvec3>>& targets;
    int node;
    const Track* const* source;
    std::size_t sourceCount;
    const Track* const* output;
    std::size_t outputCount;

    double at(double t, std::size_t* vertex) const {
        retime::PosePlayer s(rig, std::vector<const Track*>(source, source + sourceCount), {}, -1e300, 1e300, {},
                             retime::RotationPlayback::Player);
        retime::PosePlayer o(rig, std::vector<const Track*>(output, output + outputCount), {}, -1e300, 1e300, {},
                             retime::RotationPlayback::Player);
        s.evaluate(t), o.evaluate(t);
        const std::vector<double>& ws = s.weights(node);
        const std::vector<double>& wo = o.weights(node);
        double best = -1.0;
        for (std::size_t v = 0; v < positions.size(); ++v) {
            glm::dvec3 ps = positions[v], po = positions[v];
            for (std::size_t k = 0; k < targets.size(); ++k) {
                if (k < ws.size()) ps += ws[k] * targets[k][v];
                if (k < wo.size()) po += wo[k] * targets[k][v];
            }
            const double d = glm::length(glm::dvec3(s.world(node) * glm::dvec4(ps, 1.0)) -
                                         glm::dvec3(o.world(node) * glm::dvec4(po, 1.0)));
            if (d > best) best = d, *vertex = v;
        }
        return best;
    }
};

std::vector<glm::dvec3> asPoints(const std::vector<float>& p) {
    std::vector<glm::dvec3> out;
    for (std::size_t i = 0; i + 2 < p.size(); i += 3) out.emplace_back(p[i], p[i + 1], p[i + 2]);
    return out;
}

// 4000 points on a sphere of radius 1 centred 3 out along w, w the direction of the point farthest from
// every sampled one (so not sampled itself), on a child turned so that w is its parent's x axis. From 0 to
// 0.5 s the parent is shifted by `shift` (every vertex moves alike); from 0.5 s to 1 s it is scaled along x
// by up to 10 % (a vertex moves by 0.1 (x . w), most at w, 4 x 0.1). The sample reaches its largest at
// 0.25 s, the shift, just above its best at 0.75 s (3 + c) x 0.1, c < 1 the sample's nearest to w; every
// vertex at 0.25 s moves by the shift alone. The figure is the 0.4 of vertex w at 0.75 s.
TEST(RigidMesh, FigureFindsTheVertexTheSampleMissesAtItsOwnTime) {
    std::mt19937 rng(5);
    std::normal_distribution<double> g;
    std::vector<glm::dvec3> unit;
    for (int i = 0; i < 4000; ++i) unit.push_back(glm::normalize(glm::dvec3(g(rng), g(rng), g(rng))));
    std::vector<float> flat;
    for (const glm::dvec3& u : unit) flat.insert(flat.end(), {float(u.x), float(u.y), float(u.z)});
    // the point farthest from the sample (sampling looks at directions only: a shift keeps it)
    const retime::RigidMesh onOrigin = retime::decodeRigidMesh(meshDocument(flat), 0);
    ASSERT_FALSE(onOrigin.everyVertex);
    std::size_t far = 0;
    double farthest = -1.0;
    for (std::size_t v = 0; v < unit.size(); ++v) {
        double nearest = 1e300;
        for (const glm::dvec3& s : onOrigin.samples) nearest = std::min(nearest, glm::length(s - unit[v]));
        if (nearest > farthest) farthest = nearest, far = v;
    }
    const glm::dvec3 w = glm::dvec3(flat[3 * far], flat[3 * far + 1], flat[3 * far + 2]);
    for (std::size_t v = 0; v < unit.size(); ++v)
        for (int c = 0; c < 3; ++c) flat[3 * v + std::size_t(c)] += float(3.0 * w[c]);
    const retime::RigidMesh m = retime::decodeRigidMesh(meshDocument(flat), 0);
    ASSERT_EQ(std::find(m.vertex.begin(), m.vertex.end(), far), m.vertex.end()) << "w is not sampled";
    const std::vector<glm::dvec3> positions = asPoints(flat);
    double sampleBest = 0.0;  // the sample's largest x . w (after the shift 3 w)
    for (const glm::dvec3& s : m.samples) sampleBest = std::max(sampleBest, glm::dot(s, glm::normalize(w)));
    const double full = glm::dot(positions[far], glm::normalize(w));
    ASSERT_LT(sampleBest, full - 1e-3);

    retime::Rig rig;
    rig.nodes.resize(2);
    rig.nodes[1].parent = 0, rig.nodes[1].mesh = 0;
    const glm::dvec3 axis = glm::cross(glm::normalize(w), glm::dvec3(1, 0, 0));
    const glm::dquat turn = glm::angleAxis(std::atan2(glm::length(axis), glm::normalize(w).x), glm::normalize(axis));
    rig.nodes[1].rotation = turn;
    rig.order = {0, 1};
    const double shift = 0.1 * (sampleBest + full) / 2;  // between the sample's best and w's
    Track move, scale, still, unscaled;
    move.node = 0, move.path = retime::TargetPath::Translation, move.components = 3;
    move.times = {0, 0.25f, 0.5f, 1}, move.values = {0, 0, 0, 0, float(shift), 0, 0, 0, 0, 0, 0, 0};
    scale.node = 0, scale.path = retime::TargetPath::Scale, scale.components = 3;
    scale.times = {0, 0.5f, 0.75f, 1}, scale.values = {1, 1, 1, 1, 1, 1, 1.1f, 1, 1, 1, 1, 1};
    still = move, still.times = {0, 1}, still.values = {0, 0, 0, 0, 0, 0};
    unscaled = scale, unscaled.times = {0, 1}, unscaled.values = {1, 1, 1, 1, 1, 1};
    retime::RetimePlan plan;
    plan.sourceStart = 0, plan.sourceEnd = 1;
    const retime::PoseDeviation d =
        retime::measurePoseDeviation(rig, retime::Skins{}, {1, 1}, {&move, &scale}, {&still, &unscaled}, plan, 1, {},
                                     [&](int) -> const retime::RigidMesh& { return m; });
    ASSERT_EQ(d.meshes.size(), 1u);
    const std::vector<std::vector<glm::dvec3>> none;
    const Track* sources[] = {&move, &scale};
    const Track* outputs[] = {&still, &unscaled};
    const BruteForce brute{rig, positions, none, 1, sources, 2, outputs, 2};
    std::size_t vertex = 0;
    const double worst = brute.at(0.75, &vertex);
    EXPECT_EQ(vertex, far);
    EXPECT_NEAR(worst, 0.1f * full, 1e-6);
    EXPECT_GE(d.meshes[0].max, worst * (1 - 1e-12))
        << "the sample's worst time is 0.25 s, where every vertex moves " << shift;
    EXPECT_NEAR(d.meshes[0].atTime, 0.75, 1e-9);
    EXPECT_EQ(d.meshes[0].vertex, far);
}

// Random meshes (ellipsoid shells, solid boxes, with and without morph targets) on a child of a node whose
// rotation, translation and scale the output follows with other keys and small errors: at every key time
// of both sides (all looked at) the figure is at least every vertex's largest displacement, and at its own
// time it is that of the vertex it names.
TEST(RigidMesh, FigureIsAtLeastEveryVertexAtEveryKeyTime) {
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int morphed = 0;
    for (int trial = 0; trial < 24; ++trial) {
        const std::size_t n = 300 + std::size_t(rng() % 2500);
        std::vector<float> flat;
        std::normal_distribution<double> g;
        for (std::size_t v = 0; v < n; ++v) {
            glm::dvec3 p = trial % 2 ? glm::dvec3(u(rng), u(rng), u(rng)) * glm::dvec3(2, 0.5, 1)
                                     : glm::normalize(glm::dvec3(g(rng), g(rng), g(rng))) * glm::dvec3(3, 1, 0.4);
            p += glm::dvec3(u(rng), u(rng), u(rng)) * 0.3 + glm::dvec3(1.5, 0, 0);
            flat.insert(flat.end(), {float(p.x), float(p.y), float(p.z)});
        }
        const std::size_t targetCount = trial % 3 == 2 ? 2 : 0;
        std::vector<std::vector<float>> targetFloats(targetCount);
        for (auto& t : targetFloats)
            for (std::size_t v = 0; v < n; ++v)
                for (int c = 0; c < 3; ++c) t.push_back(float(0.2 * u(rng) * (v % 7 == 0 ? 3 : 1)));
        const retime::RigidMesh m = retime::decodeRigidMesh(meshDocument(flat, targetFloats), 0);
        ASSERT_FALSE(m.everyVertex);
        std::vector<std::vector<glm::dvec3>> targets;
        for (const auto& t : targetFloats) targets.push_back(asPoints(t));
        retime::Rig rig;
        rig.nodes.resize(2);
        rig.nodes[1].parent = 0, rig.nodes[1].mesh = 0, rig.nodes[1].translation = {u(rng), u(rng), u(rng)};
        rig.nodes[1].rotation = glm::normalize(glm::dquat(u(rng), u(rng), u(rng), u(rng)));
        rig.order = {0, 1};
        // The source at 9 keys, the output at 4 (other times), each a few degrees and 1-2 % off the other.
        auto keyed = [&](retime::TargetPath path, int components, const std::vector<float>& times, double error) {
            Track t;
            t.node = path == retime::TargetPath::Weights ? 1 : 0, t.path = path, t.components = components;
            t.rotation = path == retime::TargetPath::Rotation;
            t.times = times;
            for (std::size_t k = 0; k < times.size(); ++k) {
                const double phase = 6.0 * times[k];
                if (path == retime::TargetPath::Rotation) {
                    const glm::dquat q = glm::angleAxis(0.8 * std::sin(phase) + error * u(rng),
                                                        glm::normalize(glm::dvec3(0.2, 1, 0.3 * std::cos(phase))));
                    t.values.insert(t.values.end(), {float(q.x), float(q.y), float(q.z), float(q.w)});
                } else {
                    for (int c = 0; c < components; ++c)
                        t.values.push_back(float((path == retime::TargetPath::Scale ? 1.0 : 0.0) +
                                                 0.5 * std::sin(phase + c) + error * u(rng)));
                }
            }
            return t;
        };
        const std::vector<float> sourceTimes = {0, 0.125f, 0.25f, 0.375f, 0.5f, 0.625f, 0.75f, 0.875f, 1};
        const std::vector<float> outputTimes = {0, 0.3f, 0.7f, 1};
        std::vector<Track> src, out;
        for (auto path : {retime::TargetPath::Rotation, retime::TargetPath::Translation, retime::TargetPath::Scale}) {
            const int components = path == retime::TargetPath::Rotation ? 4 : 3;
            src.push_back(keyed(path, components, sourceTimes, 0.0));
            out.push_back(keyed(path, components, outputTimes, 0.03));
        }
        if (targetCount) {
            src.push_back(keyed(retime::TargetPath::Weights, int(targetCount), sourceTimes, 0.0));
            out.push_back(keyed(retime::TargetPath::Weights, int(targetCount), outputTimes, 0.05));
            ++morphed;
        }
        std::vector<const Track*> sources, outputs;
        for (const Track& t : src) sources.push_back(&t);
        for (const Track& t : out) outputs.push_back(&t);
        retime::RetimePlan plan;
        plan.sourceStart = 0, plan.sourceEnd = 1;
        const retime::PoseDeviation d =
            retime::measurePoseDeviation(rig, retime::Skins{}, {1, 1}, sources, outputs, plan, 2, {},
                                         [&](int) -> const retime::RigidMesh& { return m; });
        ASSERT_EQ(d.meshes.size(), 1u);
        const retime::MeshDeviation& figure = d.meshes[0];
        const std::vector<glm::dvec3> positions = asPoints(flat);
        const BruteForce brute{rig,           positions, targets, 1, sources.data(), sources.size(), outputs.data(),
                               outputs.size()};
        std::size_t vertex = 0;
        EXPECT_NEAR(brute.at(figure.atTime, &vertex), figure.max, 1e-12 * figure.max) << "trial " << trial;
        EXPECT_EQ(vertex, figure.vertex) << "trial " << trial;
        std::vector<float> keyTimes = sourceTimes;
        keyTimes.insert(keyTimes.end(), outputTimes.begin(), outputTimes.end());
        for (float t : keyTimes)
            EXPECT_GE(figure.max * (1 + 1e-12), brute.at(t, &vertex)) << "trial " << trial << " at " << t;
    }
    EXPECT_EQ(morphed, 8);
}

// 20000 vertices with 64 morph targets of noise (no shape: neighbours move apart), their weights played
// with errors: every vertex could beat the sample, so the tree's work cap is reached and the figure is the
// bound there: an upper bound on every vertex at every time looked at (here 4.5 times the largest, the
// triangle inequality over 64 targets of noise).
TEST(RigidMesh, NoiseMorphTargetsPastTheWorkCapGiveAnUpperBound) {
    std::mt19937 rng(31);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const std::size_t n = 20000, targetCount = 64;
    std::vector<float> flat;
    std::normal_distribution<double> g;
    for (std::size_t v = 0; v < n; ++v) {
        const glm::dvec3 p = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng))) * glm::dvec3(3, 1, 0.5);
        flat.insert(flat.end(), {float(p.x), float(p.y), float(p.z)});
    }
    std::vector<std::vector<float>> targetFloats(targetCount);
    for (auto& t : targetFloats)
        for (std::size_t c = 0; c < 3 * n; ++c) t.push_back(float(0.05 * u(rng)));
    const retime::RigidMesh m = retime::decodeRigidMesh(meshDocument(flat, targetFloats), 0);
    ASSERT_FALSE(m.everyVertex);
    std::vector<std::vector<glm::dvec3>> targets;
    for (const auto& t : targetFloats) targets.push_back(asPoints(t));
    retime::Rig rig;
    rig.nodes.resize(1);
    rig.nodes[0].mesh = 0;
    rig.order = {0};
    Track src, out;
    src.node = 0, src.path = retime::TargetPath::Weights, src.components = int(targetCount);
    out = src;
    src.times = {0, 0.25f, 0.5f, 0.75f, 1}, out.times = {0, 0.5f, 1};
    for (std::size_t k = 0; k < src.times.size(); ++k)
        for (std::size_t t = 0; t < targetCount; ++t) src.values.push_back(float(0.5 + 0.5 * std::sin(3.0 * k + t)));
    for (std::size_t k = 0; k < out.times.size(); ++k)
        for (std::size_t t = 0; t < targetCount; ++t) out.values.push_back(src.values[2 * k * targetCount + t]);
    retime::RetimePlan plan;
    plan.sourceStart = 0, plan.sourceEnd = 1;
    const retime::PoseDeviation d = retime::measurePoseDeviation(rig, retime::Skins{}, {1}, {&src}, {&out}, plan, 1, {},
                                                                 [&](int) -> const retime::RigidMesh& { return m; });
    ASSERT_EQ(d.meshes.size(), 1u);
    const std::vector<glm::dvec3> positions = asPoints(flat);
    const Track* sources[] = {&src};
    const Track* outputs[] = {&out};
    const BruteForce brute{rig, positions, targets, 0, sources, 1, outputs, 1};
    std::size_t vertex = 0;
    double largest = 0.0;
    for (float t : {0.0f, 0.25f, 0.5f, 0.75f, 1.0f}) largest = std::max(largest, brute.at(t, &vertex));
    largest = std::max(largest, brute.at(d.meshes[0].atTime, &vertex));
    EXPECT_GE(d.meshes[0].max, largest);
    EXPECT_GT(d.meshes[0].max, 1.2 * largest) << "the cap's bound, not a vertex's displacement";
    std::cout << "bound / every vertex's largest: " << d.meshes[0].max / largest << "\n";
}

}  // namespace
