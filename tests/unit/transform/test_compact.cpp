// The compact-output stage on plain tracks and a hand-made rig: no file, no CLI.
#include <gtest/gtest.h>

#include "retime/impl/compact.hpp"
#include "retime/impl/deviation.hpp"
#include "retime/error.hpp"
#include "retime/impl/hemisphere.hpp"
#include "test_util.hpp"
#include "measure/pose_player.hpp"

using namespace retime;
using namespace retime::test;

namespace {

Quat aboutY(double degrees) { return fromAxisAngle({0, 1, 0}, degrees * M_PI / 180); }

// Two nodes at rest: node 0 at the origin, node 1 one unit up, both unrotated and unit-scaled.
Rig twoNodes() {
    Rig rig;
    rig.nodes.resize(2);
    rig.nodes[1].parent = 0;
    rig.nodes[1].translation = {0, 1, 0};
    rig.order = {0, 1};
    return rig;
}

std::vector<float> repeat(std::vector<float> value, int times) {
    std::vector<float> out;
    for (int i = 0; i < times; ++i) out.insert(out.end(), value.begin(), value.end());
    return out;
}

TEST(Compact, ReducesWithinEachTolerance) {
    const Rig rig = twoNodes();
    std::vector<Quat> q;
    for (int k = 0; k <= 60; ++k) q.push_back(aboutY(90 * std::sin(k / 60.0 * M_PI)));
    std::vector<float> tv;
    for (int k = 0; k <= 60; ++k) tv.insert(tv.end(), {float(0.1 * std::sin(k * 0.2)), 1.0f, 0.0f});
    std::vector<Track> unreduced = {rotationTrack(frameTimes(61, 30), q),
                                    vectorTrack(TargetPath::Translation, 3, frameTimes(61, 30), tv)};
    unreduced[1].node = 1;
    ReduceOptions o;
    o.enabled = true;
    o.given.translation = true;
    o.tolerances.translation = 1e-3;
    std::vector<Track> out;
    const std::vector<ChannelCompaction> done =
        compactTracks(unreduced, out, o, CompactScene{&rig, nullptr, 0.0}).channels;
    ASSERT_EQ(out.size(), 2u);
    EXPECT_FALSE(done[0].constant || done[1].constant);
    for (std::size_t i = 0; i < 2; ++i) {
        EXPECT_LT(out[i].keyCount(), unreduced[i].keyCount());
        EXPECT_EQ(out[i].times.front(), unreduced[i].times.front());  // the ends never move
        EXPECT_EQ(out[i].times.back(), unreduced[i].times.back());
        EXPECT_LE(measureDeviation(unreduced[i], out[i], TimeMap{}).max, i ? 1e-3 * 1.0005 : 0.01 * 1.0005);
    }
}

TEST(Compact, ConstantChannelsCollapseAndRestChannelsGo) {
    const Rig rig = twoNodes();
    const std::vector<float> times = frameTimes(31, 30);
    std::vector<Quat> swing;
    for (int k = 0; k <= 30; ++k) swing.push_back(aboutY(k));
    std::vector<Track> unreduced = {
        rotationTrack(times, swing),                                            // moves: kept
        vectorTrack(TargetPath::Translation, 3, times, repeat({0, 1, 0}, 31)),  // node 1 at rest: dropped
        vectorTrack(TargetPath::Scale, 3, times, repeat({2, 2, 2}, 31)),        // constant, not rest: one key
    };
    unreduced[1].node = 1;
    unreduced[2].node = 1;
    // The rest channel goes by default when no other animation of the file moves node 1's translation
    // (the node then shows its rest value whenever this clip does not move it); when another one does, only
    // with dropRest.
    for (const int animations : {1, 2})
        for (const bool dropRest : {false, true}) {
            Rig shared = rig;
            shared.nodes[1].animatedBy[std::size_t(TargetPath::Translation)] = animations;
            ReduceOptions o;
            o.enabled = true;
            o.dropRestChannels = dropRest;
            std::vector<Track> out;
            const std::vector<ChannelCompaction> done =
                compactTracks(unreduced, out, o, CompactScene{&shared, nullptr, 2.0}).channels;
            const bool drops = dropRest || animations == 1;
            EXPECT_FALSE(done[0].constant);
            EXPECT_TRUE(done[1].constant && done[2].constant);
            EXPECT_EQ(done[1].dropped, drops) << animations << " animations, dropRest " << dropRest;
            EXPECT_EQ(out[1].dropped, drops);
            EXPECT_FALSE(done[2].dropped);
            // The clip's range is kept by the moving channel, so the constant ones need one key each.
            EXPECT_EQ(out[2].keyCount(), 1u);
            EXPECT_EQ(out[2].values, (std::vector<float>{2, 2, 2}));
            if (!drops) EXPECT_EQ(out[1].keyCount(), 1u);
        }
    // Of two channels of the clip on one property a player shows one: neither goes by default.
    std::vector<Track> twice = unreduced;
    twice.push_back(vectorTrack(TargetPath::Translation, 3, times, repeat({0, 3, 0}, 31)));
    twice.back().node = 1;
    ReduceOptions byDefault;
    byDefault.enabled = true;
    std::vector<Track> out;
    EXPECT_FALSE(compactTracks(twice, out, byDefault, CompactScene{&rig, nullptr, 2.0}).channels[1].dropped);
    // A constant channel that alone reaches the clip's end keeps its ends: no duration changes.
    std::vector<Track> alone = {vectorTrack(TargetPath::Scale, 3, times, repeat({2, 2, 2}, 31))};
    ReduceOptions o;
    o.enabled = true;
    o.dropRestChannels = true;
    compactTracks(alone, out, o, CompactScene{&rig, nullptr, 2.0});
    EXPECT_EQ(out[0].times, (std::vector<float>{times.front(), times.back()}));
    EXPECT_FALSE(out[0].dropped);  // an animation keeps at least one channel
}

TEST(Compact, DefaultTranslationToleranceScalesWithTheScene) {
    const Rig rig = twoNodes();
    std::vector<float> tv;
    for (int k = 0; k <= 60; ++k) tv.insert(tv.end(), {float(0.001 * std::sin(k * 0.3)), 0.0f, 0.0f});
    const std::vector<Track> unreduced = {vectorTrack(TargetPath::Translation, 3, frameTimes(61, 30), tv)};
    ReduceOptions o;
    o.enabled = true;
    std::vector<Track> small, large;
    compactTracks(unreduced, small, o, CompactScene{&rig, nullptr, 1.0});     // tolerance 1e-5: the wiggle stays
    compactTracks(unreduced, large, o, CompactScene{&rig, nullptr, 1000.0});  // tolerance 1e-2: it is noise
    EXPECT_GT(small[0].keyCount(), 10u);
    EXPECT_LE(large[0].keyCount(), 2u);
}

TEST(Compact, QuantizationIsRoundingWithinItsBound) {
    const Rig rig = twoNodes();
    std::vector<Quat> q;
    for (int k = 0; k <= 20; ++k) q.push_back(aboutY(7.3 * k));
    const std::vector<Track> unreduced = {rotationTrack(frameTimes(21, 30), q)};
    ReduceOptions o;
    o.quantizeBits = 16;
    std::vector<Track> out;
    compactTracks(unreduced, out, o, CompactScene{&rig, nullptr, 1.0});
    EXPECT_EQ(out[0].storage, ValueStorage::Short);
    EXPECT_EQ(out[0].keyCount(), unreduced[0].keyCount());  // quantizing alone drops no key
    EXPECT_LE(measureDeviation(unreduced[0], out[0], TimeMap{}).max, 0.0035);
    // 8 bits cannot honour the default 0.01 degrees: the stage quantizes all the same (no key left to
    // drop), and the figure it leaves is what the tolerance gate (the pipeline's) refuses.
    o.enabled = true;
    o.quantizeBits = 8;
    compactTracks(unreduced, out, o, CompactScene{&rig, nullptr, 1.0});
    EXPECT_EQ(out[0].storage, ValueStorage::Byte);
    EXPECT_EQ(out[0].keyCount(), unreduced[0].keyCount());
    EXPECT_GT(measureDeviation(unreduced[0], out[0], TimeMap{}).max, 0.01);
}

TEST(Compact, ReducedRotationsStayInOneHemisphere) {
    const Rig rig = twoNodes();
    std::vector<Quat> q;
    for (int k = 0; k <= 90; ++k) q.push_back(aboutY(4.0 * k) * (k % 2 ? -1.0 : 1.0));  // sign flips every key
    std::vector<Track> unreduced = {rotationTrack(frameTimes(91, 30), q)};
    alignHemispheres(unreduced[0]);
    ReduceOptions o;
    o.enabled = true;
    std::vector<Track> out;
    compactTracks(unreduced, out, o, CompactScene{&rig, nullptr, 1.0});
    for (std::size_t k = 1; k < out[0].keyCount(); ++k) {
        const float* a = out[0].value(k - 1);
        const float* b = out[0].value(k);
        EXPECT_GE(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3], 0.0f) << k;
    }
}

}  // namespace

namespace {

// A mesh stored as KHR_mesh_quantization does: normalized SHORT positions, min and max the stored integers.
TEST(Compact, SceneDiagonalReadsQuantizedPositionsAsTheirValues) {
    Document doc;
    doc.json = Json::parse(R"({
        "asset": {"version": "2.0"},
        "nodes": [{"mesh": 0, "scale": [2, 2, 2]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"componentType": 5122, "normalized": true, "count": 2, "type": "VEC3",
                       "min": [-32767, -32767, -32767], "max": [32767, 32767, 32767]}]
    })");
    const Rig rig = rigOf(doc);
    // the box is [-1, 1] on each axis in the mesh's units, scaled 2 by its node: 4 a side
    EXPECT_NEAR(sceneDiagonal(doc, rig), 4.0 * std::sqrt(3.0), 1e-12);
    doc.json["accessors"][0].erase("normalized");  // plain integers are what they say
    EXPECT_NEAR(sceneDiagonal(doc, rig), 4.0 * 32767 * std::sqrt(3.0), 1e-6);
}

}  // namespace

// A deep chain (80 joints, a vertex at each) swinging a little at every joint: 16-bit rounding alone moves
// the tip past 1e-4 of the diagonal, so the default bound comes on top of what that rounding costs (16 bits
// fit the default rotation tolerance); 8 bits, which fit no default, must fit the bound itself.
TEST(Compact, TheDefaultVertexBoundComesOnTopOfSixteenBitRounding) {
    constexpr int kJoints = 80;
    Rig rig;
    rig.nodes.resize(kJoints);
    Skins skins;
    skins.skins.resize(1);
    SkinnedMesh mesh;
    mesh.node = 0, mesh.skin = 0, mesh.mesh = 0;
    std::vector<Track> unreduced;
    for (int i = 0; i < kJoints; ++i) {
        rig.nodes[std::size_t(i)].parent = i - 1;
        rig.nodes[std::size_t(i)].translation = {0, i ? 0.1 : 0.0, 0};
        rig.order.push_back(i);
        skins.skins[0].joints.push_back(i);
        skins.skins[0].inverseBind.push_back(glm::translate(glm::dmat4(1.0), glm::dvec3(0, -0.1 * i, 0)));
        mesh.positions.push_back({0.05, 0.1 * i, 0});
        mesh.joints.push_back({std::uint16_t(i), 0, 0, 0, 0, 0, 0, 0});
        mesh.weights.push_back({1, 0, 0, 0, 0, 0, 0, 0});
        std::vector<Quat> q;
        for (int k = 0; k <= 60; ++k) q.push_back(fromAxisAngle({0, 0, 1}, 0.035 * std::sin(k / 30.0 + i)));
        unreduced.push_back(rotationTrack(frameTimes(61, 30), q));
        unreduced.back().node = i;
    }
    mesh.diagonal = glm::length(mesh.positions.back() - mesh.positions.front());
    skins.meshes.push_back(mesh);
    const double bound = kDefaultVertexTolerance * mesh.diagonal;
    for (const int bits : {16, 8}) {
        ReduceOptions o;
        o.enabled = true;
        o.quantizeBits = bits;
        std::vector<Track> out;
        const CompactResult done = compactTracks(unreduced, out, o, CompactScene{&rig, &skins, mesh.diagonal});
        ASSERT_EQ(done.skins.size(), 1u);
        const CompactResult::Skin& s = done.skins[0];
        if (bits == 16) {
            // the limit is the bound plus what the rounding alone moves, which here passes the bound
            EXPECT_GT(s.limit - bound, bound);
            EXPECT_LE(s.deviation.max, s.limit);
            EXPECT_LT(out[0].keyCount(), unreduced[0].keyCount()) << "reduction still gets the bound";
        } else {
            EXPECT_DOUBLE_EQ(s.limit, bound);
            EXPECT_GT(s.deviation.max, s.limit);  // the gate refuses it (exit 3 in the CLI)
        }
    }
}

// Compaction's check of a trial that kept every channel as it was hands measurePoseDeviation the same
// tracks on both sides, which it knows deviate by nothing without playing them: its figures (0, and where
// they are named: time, vertex, joint, sample) are those of playing a copy, on a skin, a mesh without a
// skin below an animated node and a prop.
TEST(Compact, AKeptTrialMeasuresAsACopyWould) {
    Rig rig;
    rig.nodes.resize(4);
    rig.nodes[1].parent = 0, rig.nodes[1].translation = {0, 1, 0};
    rig.nodes[2].parent = 0, rig.nodes[2].translation = {5, 0, 0}, rig.nodes[2].mesh = 1;  // a mesh on a child
    rig.order = {0, 1, 2, 3};
    Skins skins;
    skins.skins.push_back({"arm", {0, 1}, {glm::dmat4(1.0), glm::translate(glm::dmat4(1.0), glm::dvec3(0, -1, 0))}});
    SkinnedMesh arm;
    arm.node = 3, arm.skin = 0, arm.mesh = 0;
    arm.positions = {{0.1, 0, 0}, {0.1, 1, 0}, {0.1, 2, 0}};
    arm.joints = {{0, 0, 0, 0, 0, 0, 0, 0}, {0, 1, 0, 0, 0, 0, 0, 0}, {1, 0, 0, 0, 0, 0, 0, 0}};
    arm.weights = {{1, 0, 0, 0, 0, 0, 0, 0}, {0.5f, 0.5f, 0, 0, 0, 0, 0, 0}, {1, 0, 0, 0, 0, 0, 0, 0}};
    arm.diagonal = 2.0;
    skins.meshes.push_back(arm);
    RigidMesh cube;
    cube.mesh = 1, cube.vertexCount = 8, cube.everyVertex = true;
    for (int c = 0; c < 8; ++c) {
        cube.samples.emplace_back(c & 1 ? 0.5 : -0.5, c & 2 ? 0.5 : -0.5, c & 4 ? 0.5 : -0.5);
        cube.vertex.push_back(std::size_t(c));
    }
    cube.lo = glm::dvec3(-0.5), cube.hi = glm::dvec3(0.5);
    std::vector<Quat> q0, q1;
    for (int k = 0; k <= 30; ++k) q0.push_back(aboutY(20 * std::sin(k / 10.0))), q1.push_back(aboutY(5.0 * k / 30));
    std::vector<Track> tracks{rotationTrack(frameTimes(31, 30), q0), rotationTrack(frameTimes(31, 30), q1)};
    tracks[0].node = 0, tracks[1].node = 1;
    Track prop = tracks[1];
    prop.node = 3;  // the skinned mesh's node: animated, a prop (no mesh without a skin below it)
    tracks.push_back(prop);
    const std::vector<Track> copy = tracks;
    std::vector<const Track*> same, other;
    for (const Track& t : tracks) same.push_back(&t);
    for (const Track& t : copy) other.push_back(&t);
    RetimePlan identity;
    identity.sourceStart = -1e300, identity.sourceEnd = 1e300;
    auto meshes = [&](int) -> const RigidMesh& { return cube; };
    const PoseDeviation kept = measurePoseDeviation(rig, skins, {1, 1, 1, 1}, same, same, identity, 1, {}, meshes);
    const PoseDeviation played = measurePoseDeviation(rig, skins, {1, 1, 1, 1}, same, other, identity, 1, {}, meshes);
    ASSERT_EQ(kept.skins.size(), 1u);
    ASSERT_EQ(kept.meshes.size(), 1u);
    ASSERT_EQ(kept.nodes.size(), 1u);
    ASSERT_EQ(played.skins.size(), 1u);
    ASSERT_EQ(played.meshes.size(), 1u);
    ASSERT_EQ(played.nodes.size(), 1u);
    EXPECT_EQ(played.skins[0].max, 0.0);
    EXPECT_EQ(kept.skins[0].max, played.skins[0].max);
    EXPECT_EQ(kept.skins[0].atTime, played.skins[0].atTime);
    EXPECT_EQ(kept.skins[0].vertex, played.skins[0].vertex);
    EXPECT_EQ(kept.skins[0].joint, played.skins[0].joint);
    EXPECT_EQ(played.meshes[0].max, 0.0);
    EXPECT_EQ(kept.meshes[0].max, played.meshes[0].max);
    EXPECT_EQ(kept.meshes[0].atTime, played.meshes[0].atTime);
    EXPECT_EQ(kept.meshes[0].vertex, played.meshes[0].vertex);
    EXPECT_EQ(kept.nodes[0].shell, played.nodes[0].shell);
    EXPECT_EQ(kept.nodes[0].origin, played.nodes[0].origin);
    EXPECT_EQ(kept.nodes[0].atTime, played.nodes[0].atTime);
}
