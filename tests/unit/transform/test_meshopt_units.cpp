// Rotation keys written through EXT_meshopt_compression's filters decode unit length within
// kMeshoptUnitSlack (what rounding the unit-closest key to 16 bits gives), as meshoptimizer's own decoder
// yields them, and no further from their source keys than the filter's precision or the channel's budget.
// A player such as three.js composes the node matrix from the raw quaternion, so a key off unit length
// scales its node by the square of that length.
#include <gtest/gtest.h>

#include <meshoptimizer.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <sstream>

#include "retime/impl/metric.hpp"
#include "retime/impl/reduce.hpp"
#include "test_util.hpp"
#include "transform/meshopt_encode.hpp"

using namespace retime;
using namespace retime::test;

namespace {

constexpr int kKeys = 100000;

double lengthOf(const float* q) {
    return std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] + double(q[2]) * q[2] + double(q[3]) * q[3]);
}

// The angle between two keys as rotations, in degrees (both renormalized; q and -q are one rotation).
double degreesBetween(const float* a, const float* b) {
    const double la = lengthOf(a), lb = lengthOf(b);
    double dot = 0.0;
    for (int i = 0; i < 4; ++i) dot += double(a[i]) * b[i];
    return degrees(2.0 * std::acos(std::min(1.0, std::abs(dot) / (la * lb))));
}

// What a reader gets from the stored key: encoded by meshoptimizer at `bits` and decoded by its decoder
// (the QUATERNION filter's 16-bit output as a normalized SHORT reads; no filter: the SHORT the writer
// rounds the value to). The writer stores exactly that encoding (meshoptFilterEncode), so a key the
// writer keeps must come back bit for bit.
void throughDecoder(MeshoptFilter filter, int bits, const float* key, float* out) {
    if (filter == MeshoptFilter::None) {
        for (int i = 0; i < 4; ++i) out[i] = std::max(float(std::lround(double(key[i]) * 32767.0)) / 32767.0f, -1.0f);
    } else if (filter == MeshoptFilter::Quaternion) {
        std::int16_t e[4];
        meshopt_encodeFilterQuat(e, 1, 8, bits, key);
        meshopt_decodeFilterQuat(e, 1, 8);
        for (int i = 0; i < 4; ++i) out[i] = std::max(float(e[i]) / 32767.0f, -1.0f);
    } else {
        std::uint32_t e[4];
        meshopt_encodeFilterExp(e, 1, 16, bits, key);
        meshopt_decodeFilterExp(e, 1, 16);
        std::memcpy(out, e, 16);
    }
}

std::string keyText(const float* q) {
    std::ostringstream s;
    s.precision(9);
    s << "(" << q[0] << ", " << q[1] << ", " << q[2] << ", " << q[3] << ")";
    return s.str();
}

// A rotation about a random axis from 0 to 315 degrees: w, its largest component at first, ends largest
// and negative, so the QUATERNION filter would flip it and it goes through EXPONENTIAL.
Track signChangingTrack(int keys, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const glm::dvec3 axis = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)) + glm::dvec3(0.0, 0.0, 0.1));
    std::vector<Quat> q;
    for (int k = 0; k < keys; ++k) q.push_back(fromAxisAngle(axis, 5.5 * k / (keys - 1) + 0.05 * std::sin(k * 0.7)));
    return rotationTrack(frameTimes(keys, 30), q);
}

void expectUnitAlignedWithin(const Track& source, const Track& t, double degreesAllowed, const std::string& what) {
    ASSERT_EQ(t.keyCount(), source.keyCount()) << what;
    double worstLength = 0.0, worstMove = 0.0;
    for (std::size_t k = 0; k < t.keyCount(); ++k) {
        worstLength = std::max(worstLength, std::abs(lengthOf(t.value(k)) - 1.0));
        worstMove = std::max(worstMove, degreesBetween(source.value(k), t.value(k)));
        if (k > 0) {
            const float *a = t.value(k - 1), *b = t.value(k);
            EXPECT_GE(double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2] + double(a[3]) * b[3], 0.0)
                << what << ": flip at key " << k;
        }
        float back[4];
        throughDecoder(t.meshoptFilter, t.meshoptBits, t.value(k), back);
        EXPECT_EQ(std::memcmp(back, t.value(k), 16), 0)
            << what << ": key " << k << " is not what the decoder gives back";
    }
    EXPECT_LE(worstLength, kMeshoptUnitSlack) << what;
    EXPECT_LE(worstMove, degreesAllowed) << what;
}

}  // namespace

// Every filter and bit count a rotation is written at, over 100,000 random unit keys: each key the filter
// takes is a fixed point of meshoptimizer's encode-then-decode, decodes unit within the slack, and lies
// within the filter's bound of its source (QUATERNION at its bits; EXPONENTIAL at the QUATERNION bound of
// one bit fewer). The grids fine enough for the channels compression writes take (almost) every key.
TEST(MeshoptUnits, EveryFilterAndBitCountDecodesUnitKeys) {
    struct Case {
        MeshoptFilter filter;
        int bits;
    };
    std::vector<Case> cases;
    for (int b = 4; b <= 16; ++b) cases.push_back({MeshoptFilter::Quaternion, b});
    for (int b = 5; b <= 23; ++b) cases.push_back({MeshoptFilter::Exponential, b});
    for (int b = 8; b <= 16; ++b) cases.push_back({MeshoptFilter::None, b});  // plain SHORT on a grid
    for (const Case& c : cases) {
        const std::string what = std::string(meshoptFilterName(c.filter)) + " at " + std::to_string(c.bits) + " bits";
        const double bound = meshoptRotationBound(c.filter == MeshoptFilter::Quaternion ? c.bits : c.bits - 1);
        std::mt19937 rng(unsigned(1000 + c.bits));
        int taken = 0, notFixed = 0, offUnit = 0, tooFar = 0;
        std::string example;
        for (int i = 0; i < kKeys; ++i) {
            float key[4], decoded[4], back[4];
            toXYZW(randomQuat(rng), key);
            if (!meshoptRotationKey(c.filter, c.bits, key, decoded)) continue;
            ++taken;
            throughDecoder(c.filter, c.bits, decoded, back);
            const bool fixed = std::memcmp(back, decoded, 16) == 0;
            const bool unit = std::abs(lengthOf(back) - 1.0) <= kMeshoptUnitSlack;
            const bool near = degreesBetween(key, back) <= bound;
            notFixed += !fixed, offUnit += !unit, tooFar += !near;
            if ((!fixed || !unit || !near) && example.empty())
                example = keyText(key) + " -> " + keyText(back) + ", length " + std::to_string(lengthOf(back)) + ", " +
                          std::to_string(degreesBetween(key, back)) + " degrees";
        }
        EXPECT_EQ(notFixed, 0) << what << ": " << example;
        EXPECT_EQ(offUnit, 0) << what << ": " << example;
        EXPECT_EQ(tooFar, 0) << what << ": " << example;
        // QUATERNION's rounds settle on nearly every key (a few in a hundred at 4 bits do not); the
        // EXPONENTIAL grid has a point unit enough near every key from 15 bits, near all but a few in a
        // thousand at 13 and 14 (the writer then takes more bits).
        if (c.filter == MeshoptFilter::Quaternion) EXPECT_GE(taken, kKeys * 95 / 100) << what;
        else if (c.filter == MeshoptFilter::None) EXPECT_GE(taken, c.bits >= 13 ? kKeys * 99 / 100 : 0) << what;
        else if (c.bits >= 15) EXPECT_EQ(taken, kKeys) << what;
        else if (c.bits >= 13) EXPECT_GE(taken, kKeys * 99 / 100) << what;
    }
}

// Sign-changing channels through the writer's two entries: at gltfpack's precision (plain SHORT or
// EXPONENTIAL from 13 bits, no key further than the 12-bit QUATERNION bound) and within budgets of a
// reduction's filter, from loose (where the fewest bits used to leave keys 1e-3 and more off unit) to
// tight. Every key unit, within its budget of the source, no hemisphere flip, and what meshoptimizer
// decodes; stored the way the vertex codec makes smaller.
TEST(MeshoptUnits, SignChangingChannelsDecodeUnitKeys) {
    int shorts = 0, cases = 0;
    for (unsigned seed = 1; seed <= 6; ++seed) {
        const Track source = signChangingTrack(121, seed);
        Track plain = source;
        const MeshoptFilter f = applyMeshoptFilter(plain);
        ASSERT_NE(int(f), int(MeshoptFilter::Quaternion)) << "seed " << seed;
        EXPECT_EQ(int(plain.storage), int(f == MeshoptFilter::None ? ValueStorage::Short : ValueStorage::Float));
        shorts += f == MeshoptFilter::None;
        expectUnitAlignedWithin(source, plain, meshoptRotationBound(12), "plain, seed " + std::to_string(seed));
        for (double budget : {0.003, 0.02, 0.1, 0.5, 2.0}) {
            Track within = source;
            const std::string what = "within " + std::to_string(budget) + " degrees, seed " + std::to_string(seed);
            ASSERT_NE(int(applyMeshoptFilterWithin(within, budget)), int(MeshoptFilter::Quaternion)) << what;
            EXPECT_TRUE(within.meshoptFilter == MeshoptFilter::Exponential || within.storage == ValueStorage::Short)
                << what << ": stored through a filter or as SHORT";
            shorts += within.storage == ValueStorage::Short, ++cases;
            expectUnitAlignedWithin(source, within, budget, what);
        }
    }
    // each way is the smaller somewhere (8-byte SHORT elements against 16-byte EXPONENTIAL ones)
    EXPECT_GT(shorts, 0);
    EXPECT_LT(shorts, cases + 6);
}

// A small translation with a zero component, (0, 0.0012, 1e-5) and the like (a centimetre rig under a
// scaled root): meshoptimizer 0.18's encoder gives the element the exponent of a unit vector, 2^-15 steps
// at 16 bits; the exponent taken from the non-zero components keeps 16 significant bits of each element.
// Either decodes through meshoptimizer's own decoder to the values measured.
TEST(MeshoptUnits, SmallVectorsWithAZeroComponentKeepTheirPrecision) {
    Track t;
    t.path = TargetPath::Translation;
    t.components = 3;
    for (int k = 0; k < 60; ++k) {
        t.times.push_back(float(k / 30.0));
        t.values.insert(t.values.end(),
                        {0.0f, float(0.0012 + 1e-4 * std::sin(k * 0.3)), float(1e-5 * std::cos(k * 0.2))});
    }
    Track within = t;
    ASSERT_EQ(int(applyMeshoptFilterWithin(within, 1e-7)), int(MeshoptFilter::Exponential));
    double worst = 0.0;
    for (std::size_t i = 0; i < t.values.size(); ++i)
        worst = std::max(worst, std::abs(double(t.values[i]) - within.values[i]));
    EXPECT_LE(worst, 1e-7);
    // 0.18's rule alone rounds the 1e-5 component to steps of 2^-16 and more: 1e-7 needs the other rule
    EXPECT_NE(within.meshoptBits & kMeshoptExpNonZero, 0);
    std::vector<std::uint8_t> raw(within.values.size() * 4);
    std::memcpy(raw.data(), within.values.data(), raw.size());
    std::vector<std::uint8_t> encoded =
        meshoptFilterEncode(MeshoptFilter::Exponential, within.meshoptBits, raw.data(), t.keyCount(), 12);
    meshopt_decodeFilterExp(encoded.data(), t.keyCount(), 12);
    EXPECT_EQ(std::memcmp(encoded.data(), raw.data(), raw.size()), 0);
}

// A channel that stays in one hemisphere keeps the QUATERNION filter, its keys unit within the slack too.
TEST(MeshoptUnits, QuaternionChannelsDecodeUnitKeys) {
    std::vector<Quat> q;  // within 60 degrees of rest: w stays the largest component, positive
    for (int k = 0; k < 200; ++k)
        q.push_back(fromAxisAngle(glm::normalize(glm::dvec3(1, 2, 3)), 0.3 + 0.7 * std::sin(k * 0.05)));
    const Track source = rotationTrack(frameTimes(200, 30), q);
    for (int bits : {8, 12, 16}) {
        Track t = source;
        ASSERT_EQ(int(applyMeshoptFilter(t, MeshoptFilterBits{bits, 16})), int(MeshoptFilter::Quaternion)) << bits;
        expectUnitAlignedWithin(source, t, meshoptRotationBound(bits), "QUATERNION at " + std::to_string(bits));
    }
}
