// The metric of each channel kind, and the chord <-> degrees conversions: no file, no CLI.
#include <gtest/gtest.h>

#include "retime/impl/metric.hpp"
#include "retime/impl/rotation.hpp"
#include "test_util.hpp"

using namespace retime;
using namespace retime::test;

namespace {

Track pointerTrack(const std::string& pointer, int components) {
    Track t;
    t.path = TargetPath::Pointer;
    t.pointer = pointer;
    t.components = components;
    return t;
}

TEST(Metric, EachKindHasItsUnitAndTolerance) {
    Track rotation = rotationTrack({0}, {Quat(1, 0, 0, 0)});
    EXPECT_EQ(metricOf(rotation).metric, Metric::Chord);
    EXPECT_STREQ(metricOf(rotation).unit, "degrees");
    EXPECT_TRUE(metricOf(rotation).angle());
    EXPECT_EQ(metricOf(vectorTrack(TargetPath::Translation, 3, {0}, {0, 0, 0})).tolerance, ToleranceKind::Translation);
    EXPECT_EQ(metricOf(vectorTrack(TargetPath::Scale, 3, {0}, {1, 1, 1})).metric, Metric::Ratio);
    EXPECT_EQ(metricOf(vectorTrack(TargetPath::Weights, 2, {0}, {0, 0})).metric, Metric::MaxAbs);
    // by pointer: a colour is a largest component difference, a texture rotation an angle in radians
    // (gated in degrees), a node's scale a ratio as its plain channel is
    EXPECT_EQ(metricOf(pointerTrack("/materials/0/pbrMetallicRoughness/baseColorFactor", 4)).metric, Metric::MaxAbs);
    const ChannelMetric uv = metricOf(pointerTrack(
        "/materials/0/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform/rotation", 1));
    EXPECT_EQ(uv.tolerance, ToleranceKind::Radians);
    EXPECT_STRNE(uv.unit, "degrees");
    EXPECT_NEAR(uv.degreesPerUnit, 180.0 / M_PI, 1e-12);
    EXPECT_EQ(metricOf(pointerTrack("/nodes/3/scale", 3)).metric, Metric::Ratio);
    EXPECT_EQ(metricOf(pointerTrack("/nodes/3/translation", 3)).metric, Metric::Distance);
    // a target the table does not list: a distance between what is stored
    EXPECT_EQ(metricOf(pointerTrack("/extensions/UNKNOWN_ext/thing", 2)).metric, Metric::Distance);
}

TEST(Metric, ChordAndDegreesAreInverseAndSignBlind) {
    for (double degrees : {0.0, 1e-6, 0.01, 1.0, 45.0, 90.0, 179.0}) {
        EXPECT_NEAR(degreesOfChord(chordOfDegrees(degrees)), degrees, 1e-9 * std::max(1.0, degrees));
        const Quat a = fromAxisAngle({0, 0, 1}, 0.3), b = a * fromAxisAngle({1, 0, 0}, degrees * M_PI / 180);
        double qa[4] = {a.x, a.y, a.z, a.w}, qb[4] = {b.x, b.y, b.z, b.w}, nb[4] = {-b.x, -b.y, -b.z, -b.w};
        const ChannelMetric m = metricOf(rotationTrack({0}, {a}));
        EXPECT_NEAR(difference(m, 4, qa, qb), degrees, 1e-6);
        EXPECT_NEAR(difference(m, 4, qa, nb), degrees, 1e-6);  // q and -q are the same rotation
    }
}

TEST(Metric, ScoresAreWhatTheUnitsSay) {
    const double a[3] = {1, 2, 0}, b[3] = {1.5, 1, 0};
    EXPECT_NEAR(score(Metric::Distance, 3, a, b), std::sqrt(0.25 + 1.0), 1e-15);
    EXPECT_NEAR(score(Metric::MaxAbs, 3, a, b), 1.0, 1e-15);
    EXPECT_NEAR(score(Metric::Ratio, 3, a, b), 0.5, 1e-15);  // |1.5/1 - 1| and |1/2 - 1|; 0 -> 0 absolute
}

}  // namespace
