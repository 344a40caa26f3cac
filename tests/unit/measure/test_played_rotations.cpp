// The report's model of a web player's rotations (kernels::slerpFlat, RotationPlayback::Player,
// PoseModel::Played): three.js's Quaternion.slerpFlat against the exact slerp, on unit and non-unit keys,
// and what the pose figures make of it, on both sides.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "retime/impl/deviation.hpp"
#include "retime/impl/pose.hpp"
#include "retime/impl/rotation.hpp"
#include "core/kernels.hpp"
#include "measure/pose_player.hpp"
#include "core/slerp_inline.hpp"

namespace {

using retime::Track;

// A rotation about Y by `degrees`, scaled to length `scale`, as float32 (x, y, z, w).
std::array<float, 4> aboutY(double degrees, double scale = 1.0) {
    const double h = degrees * M_PI / 360.0;
    return {0.0f, float(std::sin(h) * scale), 0.0f, float(std::cos(h) * scale)};
}

double length4(const double* q) { return std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]); }

// The exact slerp of the two keys' rotations (normalized, short arc), as the source plays.
retime::Quat exact(const std::array<float, 4>& a, const std::array<float, 4>& b, double u) {
    return retime::slerp_inline::slerpAt(
        retime::slerp_inline::arcBetween(retime::fromXYZW(a.data()), retime::fromXYZW(b.data())), u);
}

// Values three.js 0.187's Quaternion.slerpFlat returns for these float32 keys (computed in Node.js):
// the model must give them to rounding.
TEST(SlerpFlat, GivesWhatThreeJsGives) {
    struct Case {
        std::array<float, 4> a, b;
        double u, y, w;
    };
    const Case cases[] = {
        {aboutY(0), aboutY(5), 0.3, 0.013089595371750881, 0.99991432860483775},                  // dot < 0.9995: slerp
        {aboutY(0), aboutY(2), 0.3, 0.0052358891736248633, 0.99998629263833494},                 // dot >= 0.9995: lerp
        {aboutY(10, 0.999), aboutY(40, 1.002), 0.7, 0.26764548414156686, 0.96445148896658095},   // non-unit, slerp
        {aboutY(10, 0.999), aboutY(12, 1.002), 0.7, 0.099330754880276442, 0.99505447144109382},  // non-unit, lerp
        {aboutY(10, 0.999), aboutY(12, 1.002), 0.0, 0.087155744598196999, 0.99619469792984439},  // u = 0: a normalized
    };
    for (const Case& c : cases) {
        double q[4];
        retime::kernels::slerpFlat(c.a.data(), c.b.data(), c.u, q);
        EXPECT_EQ(q[0], 0.0);
        EXPECT_EQ(q[2], 0.0);
        EXPECT_NEAR(q[1], c.y, 1e-15);
        EXPECT_NEAR(q[3], c.w, 1e-15);
    }
}

TEST(SlerpFlat, LerpsAndNormalizesFromDot09995AndSlerpsBelow) {
    // 2 acos(0.9995) is 3.624 degrees of rotation: keys 3.5 degrees apart lerp, 3.75 degrees apart slerp.
    const auto a = aboutY(0), near = aboutY(3.5), far = aboutY(3.75);
    double q[4];
    for (double u : {0.25, 0.5, 0.75}) {
        retime::kernels::slerpFlat(a.data(), near.data(), u, q);
        const double lerp[4] = {0.0, (1 - u) * a[1] + u * near[1], 0.0, (1 - u) * a[3] + u * near[3]};
        EXPECT_NEAR(q[1], lerp[1] / length4(lerp), 1e-16);
        EXPECT_NEAR(q[3], lerp[3] / length4(lerp), 1e-16);
        // a lerp is not the exact slerp: off by a little (third order in the angle), but not by nothing
        const retime::Quat e = exact(a, near, u);
        const double off = std::abs(q[1] - e.y) + std::abs(q[3] - e.w);
        if (u != 0.5) {
            EXPECT_GT(off, 1e-9);
            EXPECT_LT(off, 1e-6);
        }
        retime::kernels::slerpFlat(a.data(), far.data(), u, q);
        const retime::Quat s = exact(a, far, u);
        EXPECT_NEAR(q[1], s.y, 1e-7);  // the keys are float32: unit to 1e-7
        EXPECT_NEAR(q[3], s.w, 1e-7);
    }
}

TEST(SlerpFlat, KeepsTheLengthOfNonUnitKeysWhereItSlerps) {
    // Quantized keys are not unit length: a slerp keeps about their length, a lerp normalizes. (The dot
    // of keys of length L is L^2 cos: 0.9998 cos(1 degree) still lerps, 0.9998 cos(15 degrees) slerps.)
    const double L = 0.9999;
    const auto a = aboutY(0, L), b = aboutY(30, L), c = aboutY(2, L);
    double q[4];
    retime::kernels::slerpFlat(a.data(), b.data(), 0.5, q);
    EXPECT_NEAR(length4(q), L, 1e-4);
    EXPECT_LT(length4(q), 1 - 2e-5);
    retime::kernels::slerpFlat(a.data(), c.data(), 0.5, q);
    EXPECT_NEAR(length4(q), 1.0, 1e-15);
    // At u = 0 a slerp gives the key as it is, a lerp the key normalized.
    retime::kernels::slerpFlat(a.data(), b.data(), 0.0, q);
    EXPECT_EQ(q[3], double(a[3]));
    retime::kernels::slerpFlat(a.data(), c.data(), 0.0, q);
    EXPECT_NEAR(q[3], 1.0, 1e-15);
    EXPECT_TRUE(retime::kernels::slerpFlatKeepsKeys(a.data(), b.data()));
    EXPECT_FALSE(retime::kernels::slerpFlatKeepsKeys(a.data(), c.data()));
    // Bitwise-equal keys: the key as stored, even where the two would lerp.
    EXPECT_TRUE(retime::kernels::slerpFlatKeepsKeys(a.data(), a.data()));
    retime::kernels::slerpFlat(a.data(), a.data(), 0.4, q);
    EXPECT_EQ(q[3], double(a[3]));
}

TEST(SlerpFlat, TakesTheShortArc) {
    const auto a = aboutY(10), b = aboutY(50);
    const std::array<float, 4> minusB = {-b[0], -b[1], -b[2], -b[3]};
    double p[4], q[4];
    retime::kernels::slerpFlat(a.data(), b.data(), 0.3, p);
    retime::kernels::slerpFlat(a.data(), minusB.data(), 0.3, q);
    for (int c = 0; c < 4; ++c) EXPECT_EQ(p[c], q[c]);
}

Track rotationTrack(int node, std::vector<float> times, const std::vector<std::array<float, 4>>& keys) {
    Track t;
    t.node = node, t.path = retime::TargetPath::Rotation, t.components = 4, t.rotation = true;
    t.times = std::move(times);
    for (const auto& k : keys) t.values.insert(t.values.end(), k.begin(), k.end());
    return t;
}

// One node, no parent.
retime::Rig oneNode() {
    retime::Rig rig;
    rig.nodes.resize(1);
    rig.order = {0};
    return rig;
}

// The matrix three.js draws for quaternion q (x, y, z, w) as it is: for q of length L, (1 - L^2) I + L^2 R.
glm::dmat3 drawn(const double* q) {
    return retime::slerp_inline::rotationMatrixAsStored(retime::fromXYZW(q[0], q[1], q[2], q[3]));
}
glm::dmat3 drawn(const std::array<float, 4>& k) {
    const double q[4] = {k[0], k[1], k[2], k[3]};
    return drawn(q);
}
glm::dmat3 drawnNormalized(const std::array<float, 4>& k) {
    double q[4] = {k[0], k[1], k[2], k[3]};
    const double n = length4(q);
    for (double& c : q) c /= n;
    return drawn(q);
}
double largestDifference(const glm::dmat3& a, const glm::dmat3& b) {
    double d = 0.0;
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) d = std::max(d, std::abs(a[c][r] - b[c][r]));
    return d;
}

TEST(PlayerPlayback, DrawsTheQuaternionAsItIsAndHoldsEndKeysAsStored) {
    // Keys of length L: three draws them as they are where it slerps and outside the keys, normalized
    // where it lerps (the interval [1, 2], whose keys are 1 degree apart), even at its first key.
    const double L = 0.9999;
    const std::array<float, 4> k0 = aboutY(0, L), k1 = aboutY(60, L), k2 = aboutY(61, L);
    const retime::Rig rig = oneNode();
    const Track t = rotationTrack(0, {0, 1, 2}, {k0, k1, k2});
    retime::PosePlayer player(rig, {&t}, {}, -1e300, 1e300, {}, retime::RotationPlayback::Player);
    retime::PosePlayer authored(rig, {&t}, {}, -1e300, 1e300, {}, retime::RotationPlayback::Authored);
    auto at = [&](retime::PosePlayer& p, double time) {
        p.evaluate(time);
        return glm::dmat3(p.world(0));
    };
    double mid[4];
    retime::kernels::slerpFlat(k1.data(), k2.data(), 0.5, mid);
    EXPECT_LT(largestDifference(at(player, 1.0), drawnNormalized(k1)), 1e-15);  // a lerped interval's first key
    EXPECT_GT(largestDifference(drawnNormalized(k1), drawn(k1)), 5e-5);         // (which is not the key as stored)
    EXPECT_LT(largestDifference(at(player, std::nextafter(1.0, 0.0)), drawn(k1)), 1e-15);  // just before: slerped
    EXPECT_LT(largestDifference(at(player, 1.5), drawn(mid)), 1e-15);
    EXPECT_LT(largestDifference(at(player, 2.0), drawn(k2)), 1e-15);  // the last key and after: as stored
    EXPECT_LT(largestDifference(at(player, 3.0), drawn(k2)), 1e-15);
    EXPECT_LT(largestDifference(at(player, -1.0), drawn(k0)), 1e-15);
    // As authored, a rotation: normalized keys.
    EXPECT_LT(largestDifference(at(authored, 1.0), drawnNormalized(k1)), 1e-15);
    EXPECT_LT(largestDifference(at(authored, 2.0), drawnNormalized(k2)), 1e-15);
    // Where the two sides of a key differ: key 1 (slerped before, lerped after) and key 2 (lerped
    // before, held as stored after); key 0 starts a slerped interval, as stored on both sides.
    EXPECT_EQ(player.oneSidedKeyTimes(0.0, 2.0), (std::vector<double>{1.0, 2.0}));
    EXPECT_EQ(player.oneSidedKeyTimes(-1.0, 2.0), (std::vector<double>{1.0, 2.0}));
    EXPECT_EQ(player.oneSidedKeyTimes(0.0, 1.5), (std::vector<double>{1.0}));
    EXPECT_TRUE(authored.oneSidedKeyTimes(0.0, 2.0).empty());
}

// A one-joint skin: a vertex 1 along X from the joint.
struct OneJoint {
    retime::Rig rig;
    retime::Skins skins;
    OneJoint() {
        rig.nodes.resize(2);
        rig.nodes[1].parent = 0;
        rig.order = {0, 1};
        retime::Skin s;
        s.joints = {1};
        s.inverseBind = {glm::dmat4(1.0)};
        skins.skins.push_back(s);
        retime::SkinnedMesh m;
        m.node = 0, m.skin = 0;
        m.positions = {{1, 0, 0}};
        m.joints = {{0, 0, 0, 0, 0, 0, 0, 0}};
        m.weights = {{1, 0, 0, 0, 0, 0, 0, 0}};
        m.diagonal = 1.0;
        skins.meshes.push_back(m);
    }
};

// How far the vertex (1, 0, 0) is from where the normalized key puts it when key k is drawn as stored:
// (1 - L^2) |p - R p|.
double storedOffset(const std::array<float, 4>& k) {
    const glm::dvec3 p(1, 0, 0);
    return glm::length(drawn(k) * p - drawnNormalized(k) * p);
}

TEST(PlayedPoseModel, MeasuresBothSidesAsAPlayerDrawsThem) {
    OneJoint arm;
    // The same rotations on both sides, 40 degrees apart (slerped), stored at length 0.999 in the output:
    // the largest offset is at the key farthest from the identity.
    const std::array<float, 4> k1 = aboutY(40, 0.999);
    Track src = rotationTrack(1, {0, 1}, {aboutY(0), aboutY(40)});
    Track out = rotationTrack(1, {0, 1}, {aboutY(0, 0.999), k1});
    out.storage = retime::ValueStorage::Short;
    retime::RetimePlan plan;
    plan.sourceStart = 0, plan.sourceEnd = 1;
    const retime::PoseDeviation played = retime::measurePoseDeviation(arm.rig, arm.skins, {1, 1}, {&src}, {&out}, plan,
                                                                      1, {}, retime::PoseModel::Played);
    ASSERT_EQ(played.skins.size(), 1u);
    EXPECT_GT(storedOffset(k1), 1e-3);
    EXPECT_NEAR(played.skins[0].max, storedOffset(k1), 1e-6);
    // Float keys equal on both sides: the compaction model slerps both exactly, a zero figure.
    Track same = src;
    EXPECT_EQ(retime::measurePoseDeviation(arm.rig, arm.skins, {1, 1}, {&src}, {&same}, plan, 1, {},
                                           retime::PoseModel::Compaction)
                  .skins[0]
                  .max,
              0.0);
    // A source of length-0.999 keys plays as stored too, in the report's model as in the compaction
    // model's (for normalized integers there): against an output of the same rotations, unit, the
    // figure is the keys' own scaling.
    Track quantizedSource = out;
    const retime::PoseDeviation asPlayed = retime::measurePoseDeviation(arm.rig, arm.skins, {1, 1}, {&quantizedSource},
                                                                        {&src}, plan, 1, {}, retime::PoseModel::Played);
    EXPECT_NEAR(asPlayed.skins[0].max, storedOffset(k1), 1e-6);
    const retime::PoseDeviation asStored = retime::measurePoseDeviation(
        arm.rig, arm.skins, {1, 1}, {&quantizedSource}, {&src}, plan, 1, {}, retime::PoseModel::Compaction);
    EXPECT_NEAR(asStored.skins[0].max, storedOffset(k1), 1e-6);
}

// Keys: the identity, a key of length L, and a unit key 1 degree from it. [0, 1] slerps, so the stored
// key's offset grows towards key 1; at key 1 the lerp of [1, 2] normalizes it (no offset). The largest
// offset is the limit just before key 1, which only a look from the left finds exactly. `jumping`: those
// keys; `smooth`: the same with key 1 normalized (float32), which plays without a jump.
struct JumpAtKeyOne {
    Track jumping, smooth;
    double offset;  // between the two at key 1: what the vertex (1, 0, 0) moves by there
    JumpAtKeyOne() {
        const double L = 0.9999;
        const retime::Quat k2q(0.5, 0.5, 0.5, 0.5);  // w, x, y, z: exactly unit in float32
        std::array<float, 4> k1, k1unit, k2;
        const retime::Quat k1q = retime::fromAxisAngle({0, 1, 0}, M_PI / 180) * k2q;
        retime::toXYZW(retime::Quat(k1q * L), k1.data());
        retime::toXYZW(k1q, k1unit.data());
        retime::toXYZW(k2q, k2.data());
        const std::array<float, 4> k0 = {0, 0, 0, 1};
        jumping = rotationTrack(1, {0, 1, 2}, {k0, k1, k2});
        smooth = rotationTrack(1, {0, 1, 2}, {k0, k1unit, k2});
        EXPECT_FALSE(retime::kernels::slerpFlatKeepsKeys(k1.data(), k2.data()));
        EXPECT_TRUE(retime::kernels::slerpFlatKeepsKeys(k0.data(), k1.data()));
        const glm::dvec3 p(1, 0, 0);
        offset = glm::length(drawn(k1) * p - drawn(k1unit) * p);
    }
};

TEST(PlayedPoseModel, LooksJustBeforeKeysWhereTheOutputJumps) {
    OneJoint arm;
    JumpAtKeyOne keys;
    keys.jumping.storage = retime::ValueStorage::Short;
    retime::RetimePlan plan;
    plan.sourceStart = 0, plan.sourceEnd = 2;
    const retime::PoseDeviation d = retime::measurePoseDeviation(
        arm.rig, arm.skins, {1, 1}, {&keys.smooth}, {&keys.jumping}, plan, 1, {}, retime::PoseModel::Played);
    ASSERT_EQ(d.skins.size(), 1u);
    EXPECT_GT(keys.offset, 1e-4);
    EXPECT_NEAR(d.skins[0].max, keys.offset, 1e-12);
    EXPECT_EQ(d.skins[0].atTime, std::nextafter(1.0, 0.0));
    // The same keys on both sides play alike: nothing.
    EXPECT_EQ(retime::measurePoseDeviation(arm.rig, arm.skins, {1, 1}, {&keys.jumping}, {&keys.jumping}, plan, 1, {},
                                           retime::PoseModel::Played)
                  .skins[0]
                  .max,
              0.0);
}

// The source jumps as the output does: just before its key, on the output's timeline. On the same
// timeline to rounding; through a time map that does not give the key's time back exactly, as near as
// the output's float32 key times let the two keys meet.
TEST(PlayedPoseModel, LooksJustBeforeKeysWhereTheSourceJumps) {
    OneJoint arm;
    JumpAtKeyOne keys;
    struct Case {
        double speed, shift, tolerance;
    };
    for (const Case& c : {Case{1.0, 0.0, 1e-12}, Case{1.3, 0.0, 1e-3 * keys.offset}}) {
        retime::RetimePlan plan;
        plan.map.speed = c.speed, plan.map.shift = c.shift;
        plan.sourceStart = c.shift, plan.sourceEnd = 2;
        // the output on its own timeline: the smooth keys where the source has them
        Track out = keys.smooth;
        for (float& t : out.times) t = float(plan.map.toOutput(t));
        const retime::PoseDeviation d = retime::measurePoseDeviation(arm.rig, arm.skins, {1, 1}, {&keys.jumping},
                                                                     {&out}, plan, 1, {}, retime::PoseModel::Played);
        ASSERT_EQ(d.skins.size(), 1u);
        SCOPED_TRACE(c.speed);
        EXPECT_NEAR(d.skins[0].max, keys.offset, c.tolerance);
        // the worst time is the last the source player maps before its key (the output's own keys, at
        // float32 times, map to either side of it)
        double lastBefore = plan.map.toOutput(1.0);
        while (plan.map.toSource(lastBefore) >= 1.0) lastBefore = std::nextafter(lastBefore, -1e300);
        while (plan.map.toSource(std::nextafter(lastBefore, 1e300)) < 1.0)
            lastBefore = std::nextafter(lastBefore, 1e300);
        EXPECT_EQ(d.skins[0].atTime, lastBefore);
    }
}

// The public measurePoseDeviation plays by the report's model: an output of float keys stored off unit
// length is drawn as stored, as three.js draws it (the compaction check slerps them normalized: no figure).
TEST(PlayedPoseModel, ThePublicOverloadIsTheReportsModel) {
    OneJoint arm;
    const std::array<float, 4> k1 = aboutY(40, 0.999);
    Track src = rotationTrack(1, {0, 1}, {aboutY(0), aboutY(40)});
    Track out = rotationTrack(1, {0, 1}, {aboutY(0, 0.999), k1});
    retime::RetimePlan plan;
    plan.sourceStart = 0, plan.sourceEnd = 1;
    const retime::PoseDeviation publicOne =
        retime::measurePoseDeviation(arm.rig, arm.skins, {1, 1}, {&src}, {&out}, plan);
    const retime::PoseDeviation played = retime::measurePoseDeviation(arm.rig, arm.skins, {1, 1}, {&src}, {&out}, plan,
                                                                      1, {}, retime::PoseModel::Played);
    const retime::PoseDeviation compaction = retime::measurePoseDeviation(arm.rig, arm.skins, {1, 1}, {&src}, {&out},
                                                                          plan, 1, {}, retime::PoseModel::Compaction);
    ASSERT_EQ(publicOne.skins.size(), 1u);
    EXPECT_EQ(publicOne.skins[0].max, played.skins[0].max);
    EXPECT_NEAR(publicOne.skins[0].max, storedOffset(k1), 1e-6);
    // compaction's check plays the stored keys as three.js does too (unit weights: the same figure)
    EXPECT_EQ(compaction.skins[0].max, played.skins[0].max);
    EXPECT_GT(storedOffset(k1), 1e-3);
}

}  // namespace
