// Reduction and quantization on tracks: analytic cases, seeded random tracks against dense sweeps.
#include <gtest/gtest.h>

#include <random>

#include "retime/impl/deviation.hpp"
#include "retime/impl/evaluate.hpp"
#include "retime/impl/hemisphere.hpp"
#include "retime/impl/quantize.hpp"
#include "retime/impl/reduce.hpp"
#include "retime/impl/resample.hpp"
#include "test_util.hpp"

using namespace retime;
using namespace retime::test;

namespace {

Quat aboutY(double degrees) { return fromAxisAngle({0, 1, 0}, degrees * M_PI / 180); }

// The largest difference between two tracks over a dense sweep, in the tolerance's unit.
double sweep(const Track& a, const Track& b, int points = 20001) {
    double worst = 0;
    std::vector<float> va(std::size_t(a.components)), vb(std::size_t(a.components));
    const double lo = a.startTime(), hi = a.endTime();
    for (int i = 0; i < points; ++i) {
        const double t = lo + (hi - lo) * i / (points - 1);
        evaluate(a, t, va.data());
        evaluate(b, t, vb.data());
        worst = std::max(worst, valueDifference(a, va.data(), vb.data()));
    }
    return worst;
}

TEST(Reduce, ConstantSpeedRotationKeepsItsEnds) {
    std::vector<Quat> q;
    for (int k = 0; k <= 60; ++k) q.push_back(aboutY(2.5 * k));  // 150 degrees at constant speed
    Track t = rotationTrack(frameTimes(61, 30), q);
    Track r = reduceTrack(t, 0.01);
    ASSERT_EQ(r.keyCount(), 2u);
    EXPECT_EQ(r.times.front(), t.times.front());
    EXPECT_EQ(r.times.back(), t.times.back());
    EXPECT_LT(sweep(t, r), 1e-4);
}

TEST(Reduce, PiecewiseLinearTrackKeepsItsCorners) {
    // k = 5 straight pieces of 12 keys each: k + 1 keys remain.
    std::vector<float> times = frameTimes(61, 30), values;
    const double corners[6] = {0, 3, -1, 4, 4, -2};
    for (int i = 0; i <= 60; ++i) {
        const int p = std::min(i / 12, 4);
        const double u = (i - 12 * p) / 12.0;
        values.push_back(float(corners[p] + (corners[p + 1] - corners[p]) * u));
    }
    Track t = vectorTrack(TargetPath::Weights, 1, times, values);
    Track r = reduceTrack(t, 1e-4);
    EXPECT_EQ(r.keyCount(), 6u);
    for (std::size_t k = 0; k < r.keyCount(); ++k) EXPECT_FLOAT_EQ(r.times[k], times[12 * k]);
}

TEST(Reduce, NeverMergesAcrossHalfATurn) {
    // 179 then 181 degrees about one axis at constant speed: one arc would be short, but the two
    // halves must stay apart (a segment spanning half a turn or more could play the long way).
    Track t = rotationTrack({0.f, 1.f, 2.f}, {aboutY(0), aboutY(179), aboutY(360)});
    alignHemispheres(t);
    Track r = reduceTrack(t, 5.0);
    EXPECT_EQ(r.keyCount(), 3u);
    Track exact = rotationTrack({0.f, 1.f, 2.f}, {aboutY(0), aboutY(180), aboutY(360)});
    alignHemispheres(exact);
    EXPECT_EQ(reduceTrack(exact, 5.0).keyCount(), 3u);
}

TEST(Reduce, SignAlternatingTrackReducesLikeItsAlignedTwin) {
    std::mt19937 rng(7);
    std::vector<Quat> q;
    for (int k = 0; k <= 90; ++k) q.push_back(fromAxisAngle({0.3, 1, -0.2}, 0.8 * std::sin(k * 0.07) + 0.01 * k));
    std::vector<Quat> alternating = q;
    for (std::size_t k = 1; k < alternating.size(); k += 2) alternating[k] = -alternating[k];
    Track a = rotationTrack(frameTimes(91, 30), q), b = rotationTrack(frameTimes(91, 30), alternating);
    alignHemispheres(b);
    Track ra = reduceTrack(a, 0.5), rb = reduceTrack(b, 0.5);
    EXPECT_EQ(ra.times, rb.times);
    EXPECT_LT(ra.keyCount(), 30u);
}

TEST(Reduce, StepTracksKeepEveryChange) {
    Track t = vectorTrack(TargetPath::Translation, 1, {0, 1, 2, 3, 4, 5}, {1, 1, 1, 2, 2, 1}, Interpolation::Step);
    Track r = reduceTrack(t, 1e-6);
    EXPECT_EQ(r.times, (std::vector<float>{0, 3, 5}));
    EXPECT_LT(sweep(t, r), 1e-12);
}

TEST(Reduce, RandomTracksStayWithinToleranceOnTheGrid) {
    std::mt19937 rng(2026);
    std::normal_distribution<double> n;
    for (int trial = 0; trial < 40; ++trial) {
        // a smooth random curve sampled at 60 fps, then resampled at 30 and reduced
        const int keys = 121;
        std::vector<Quat> q;
        std::vector<float> v;
        double a0 = n(rng), a1 = n(rng), a2 = n(rng);
        for (int k = 0; k < keys; ++k) {
            const double t = k / 60.0;
            q.push_back(fromAxisAngle({std::sin(a0 + t), 1, std::cos(a1 * t)}, a2 * std::sin(2 * t) + 3 * t));
            v.push_back(float(std::sin(a0 * t) + 0.3 * std::cos(5 * t + a1)));
        }
        const bool rotation = trial % 2 == 0;
        Track src = rotation ? rotationTrack(frameTimes(keys, 60), q)
                             : vectorTrack(TargetPath::Weights, 1, frameTimes(keys, 60), v);
        RetimeOptions o;
        o.rate = parseFrameRate("30");
        Track grid = retimeTrack(src, planRetime(src.startTime(), src.endTime(), o));
        alignHemispheres(grid);
        const double tol = rotation ? 0.5 : 1e-2;
        Track r = reduceTrack(grid, tol);
        alignHemispheres(r);
        EXPECT_LT(r.keyCount(), grid.keyCount());
        EXPECT_EQ(r.times.front(), grid.times.front());
        EXPECT_EQ(r.times.back(), grid.times.back());
        for (float t : r.times) EXPECT_TRUE(std::find(grid.times.begin(), grid.times.end(), t) != grid.times.end());
        EXPECT_LE(measureDeviation(grid, r, TimeMap{}).max, tol * (1 + 1e-6)) << trial;
        EXPECT_LE(sweep(grid, r), tol * (1 + 1e-6)) << trial;
        EXPECT_EQ(countHemisphereFlips(r), 0);
    }
}

TEST(Quantize, ErrorStaysWithinTheBound) {
    for (int bits : {16, 8}) {
        std::vector<Quat> q = randomQuats(500, unsigned(bits));
        Track t = rotationTrack(frameTimes(500, 30), q);
        Track before = t;
        const double worst = quantizeRotations(t, bits);
        EXPECT_EQ(t.storage, bits == 8 ? ValueStorage::Byte : ValueStorage::Short);
        EXPECT_LE(worst, quantizationBound(bits));
        const double scale = bits == 8 ? 127.0 : 32767.0;
        for (std::size_t k = 0; k < t.keyCount(); ++k) {
            EXPECT_LE(angleBetween(fromXYZW(before.value(k)), fromXYZW(t.value(k))) * 180 / M_PI,
                      quantizationBound(bits));
            for (int c = 0; c < 4; ++c) {
                const double stored = t.value(k)[c] * scale;
                EXPECT_NEAR(stored, std::round(stored), 1e-3);  // exactly a representable integer
            }
        }
    }
}

}  // namespace
