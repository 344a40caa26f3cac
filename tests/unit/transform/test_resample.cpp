#include <gtest/gtest.h>

#include "retime/impl/deviation.hpp"
#include "retime/impl/evaluate.hpp"
#include "retime/impl/hemisphere.hpp"
#include "retime/impl/resample.hpp"
#include "test_util.hpp"

using namespace retime;
using namespace retime::test;

namespace {

RetimePlan planFor(const Track& t, RetimeOptions o) {
    Clip c;
    c.tracks = {t};
    return planRetime(c, o);
}

Track resampled(const Track& t, const char* rate) {
    RetimeOptions o;
    o.rate = parseFrameRate(rate);
    return retimeTrack(t, planFor(t, o));
}

double maxKeyAngle(const Track& a, const Track& b) {
    EXPECT_EQ(a.keyCount(), b.keyCount());
    double worst = 0;
    for (std::size_t k = 0; k < std::min(a.keyCount(), b.keyCount()); ++k)
        worst = std::max(worst, angleBetween(fromXYZW(a.value(k)), fromXYZW(b.value(k))));
    return degrees(worst);
}

// A rotation spinning at constant speed about `axis`, keyed at `fps`, with alternating stored signs.
Track spinning(double fps, int keys, double radPerSec, bool alternateSigns, double start = 0.0) {
    glm::dvec3 axis = glm::normalize(glm::dvec3(0.2, 1, -0.3));
    std::vector<Quat> qs;
    std::vector<float> times = frameTimes(keys, fps, start);
    for (int k = 0; k < keys; ++k) {
        Quat q = fromAxisAngle(axis, radPerSec * times[k]);
        qs.push_back(alternateSigns && k % 2 ? -q : q);
    }
    return rotationTrack(times, qs);
}

TEST(FrameRate, ParsesIntegersDecimalsRatiosAndNtsc) {
    auto r = [](const char* s) { return parseFrameRate(s); };
    EXPECT_EQ(r("24")->num, 24);
    EXPECT_EQ(r("29.97")->num, 30000);
    EXPECT_EQ(r("29.97")->den, 1001);
    EXPECT_EQ(r("23.976")->num, 24000);
    EXPECT_EQ(r("59.94")->num, 60000);
    EXPECT_EQ(r("30000/1001")->den, 1001);
    EXPECT_EQ(r("12.5")->num, 25);
    EXPECT_EQ(r("12.5")->den, 2);
    EXPECT_EQ(r("60.0")->num, 60);
    EXPECT_EQ(r("60.0")->den, 1);
    // Exponents parse like any number, exactly.
    EXPECT_EQ(r("1e6")->num, 1000000);
    EXPECT_EQ(r("1e6")->den, 1);
    EXPECT_EQ(r("2.5E1")->num, 25);
    EXPECT_EQ(r("3e-1")->num, 3);
    EXPECT_EQ(r("3e-1")->den, 10);
    EXPECT_EQ(r("1000000000.999999999")->num, 1000000000999999999);
    EXPECT_EQ(r("1000000000.999999999")->den, 1000000000);
    EXPECT_EQ(r("9223372036854775807")->num, 9223372036854775807);
    for (const char* bad : {"0", "-24", "abc", "", "24fps", "1/0", "0/5", ".", "1e", "1e+", "1e400", "1e-30",
                            "99999999999999999999", "1.5.2", "e5", "0e5"})
        EXPECT_FALSE(r(bad)) << bad;
}

TEST(FrameGrid, KeepsExactEndsAndUsesIntegerFrames) {
    FrameRate r = *parseFrameRate("30000/1001");
    std::vector<float> g = frameGrid(0.25, 100.0, r);
    EXPECT_EQ(g.front(), 0.25f);
    EXPECT_EQ(g.back(), 100.0f);
    for (std::size_t i = 1; i + 1 < g.size(); ++i) {
        std::int64_t k = std::llround(double(g[i]) * 30000 / 1001);
        EXPECT_EQ(g[i], float(double(k) * 1001 / 30000)) << i;
    }
    for (std::size_t i = 1; i < g.size(); ++i) EXPECT_GT(g[i], g[i - 1]);
}

TEST(Resample, ConstantAngularSpeedReproducedToFloatPrecision) {
    Track src = spinning(60, 121, 5.0, true);  // 5 rad/s: 4.8 degrees between keys
    for (const char* rate : {"24", "30", "29.97", "120", "23.976", "1000"}) {
        Track out = resampled(src, rate);
        EXPECT_EQ(out.times.front(), src.times.front());
        EXPECT_EQ(out.times.back(), src.times.back());
        glm::dvec3 axis = glm::normalize(glm::dvec3(0.2, 1, -0.3));
        for (std::size_t k = 0; k < out.keyCount(); ++k) {
            Quat expect = fromAxisAngle(axis, 5.0 * out.times[k]);
            EXPECT_LT(degrees(angleBetween(fromXYZW(out.value(k)), expect)), 2e-5) << rate << " " << k;
        }
    }
}

TEST(Resample, MatchesSpecEvaluationAtEveryOutputKey) {
    std::vector<Quat> qs = randomQuats(90, 21);
    Track src = rotationTrack(frameTimes(90, 60, 0.37), qs);
    Track out = resampled(src, "24");
    for (std::size_t k = 0; k < out.keyCount(); ++k) {
        double ref[4];
        evaluate(src, out.times[k], ref);
        EXPECT_LT(degrees(angleBetween(fromXYZW(out.value(k)), fromXYZW(ref[0], ref[1], ref[2], ref[3]))), 2e-5);
        const float* q = out.value(k);
        EXPECT_NEAR(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]), 1.0, 1e-6);
    }
}

// resample.cpp samples LINEAR rotations in a loop of its own; it must give exactly what the generic
// evaluator gives (Cursor, then the finishing norm check), for narrow and wide arcs, every kind of rate,
// speed and trim, and tracks starting after the clip does.
TEST(Resample, LinearRotationLoopMatchesTheGenericEvaluatorBitForBit) {
    std::vector<Track> sources = {rotationTrack(frameTimes(90, 24, 0.0), randomQuats(90, 5)),
                                  spinning(24, 61, 3.0, true, 0.4), spinning(120, 300, 0.7, false, 0.0),
                                  rotationTrack({0.5f}, {Quat(1, 0, 0, 0)})};
    Track wide = vectorTrack(TargetPath::Translation, 1, {0.0f, 3.1f}, {0, 1});  // the clip's range
    int compared = 0;
    for (const Track& src : sources)
        for (const char* rate : {"24", "30", "30000/1001", "120", "7", "1000"})
            for (int variant = 0; variant < 4; ++variant) {
                RetimeOptions o;
                o.rate = parseFrameRate(rate);
                if (variant & 1) o.speed = 0.37;
                if (variant & 2) o.trimStart = 0.61, o.trimEnd = 2.2;
                Clip clip;
                clip.tracks = {src, wide};
                const RetimePlan plan = planRetime(clip, o);
                const Track out = retimeTrack(src, plan);
                const double lo = std::clamp(src.startTime(), plan.sourceStart, plan.sourceEnd);
                const double hi = std::clamp(src.endTime(), plan.sourceStart, plan.sourceEnd);
                const float outLo = float(plan.map.toOutput(lo)), outHi = float(plan.map.toOutput(hi));
                Cursor cursor(src);
                for (std::size_t i = 0; i < out.keyCount(); ++i) {
                    const float tOut = out.times[i];
                    double v[4];
                    cursor.evaluate(tOut == outLo ? lo : tOut == outHi ? hi : plan.map.toSource(double(tOut)), v);
                    const double n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3];
                    if (std::abs(n2 - 1.0) > 1e-12 && n2 > 0.0) {
                        const double inv = 1.0 / std::sqrt(n2);
                        for (double& c : v) c *= inv;
                    }
                    for (int c = 0; c < 4; ++c)
                        ASSERT_EQ(out.value(i)[c], float(v[c])) << rate << " variant " << variant << " key " << i;
                    ++compared;
                }
            }
    EXPECT_GT(compared, 10000);
}

TEST(Resample, SourceRateReproducesSourceKeys) {
    std::mt19937 rng(4);
    for (int trial = 0; trial < 20; ++trial) {
        std::vector<Quat> qs;
        int n = 2 + int(rng() % 200);
        for (int i = 0; i < n; ++i) qs.push_back(randomQuat(rng));
        Track src = rotationTrack(frameTimes(n, 60), qs);
        Track out = resampled(src, "60");
        ASSERT_EQ(out.keyCount(), src.keyCount());
        EXPECT_EQ(out.times, src.times);
        EXPECT_LT(maxKeyAngle(src, out), 2e-5);
    }
}

TEST(Resample, UpByIntegerFactorAndBackDown) {
    std::mt19937 rng(8);
    for (auto [base, up] :
         std::vector<std::pair<const char*, const char*>>{{"30", "120"}, {"24", "48"}, {"29.97", "59.94"}}) {
        FrameRate r = *parseFrameRate(base);
        std::vector<Quat> qs;
        std::vector<float> times;
        for (int k = 0; k < 100; ++k) qs.push_back(randomQuat(rng)), times.push_back(float(r.frameTime(k)));
        Track src = rotationTrack(times, qs);
        Track back = resampled(resampled(src, up), base);
        EXPECT_EQ(back.times, src.times) << base;
        EXPECT_LT(maxKeyAngle(src, back), 2e-5) << base;
    }
}

TEST(Retime, SpeedThenInverseReturnsSource) {
    Track src = spinning(60, 61, 3.0, false);
    src.times = frameTimes(61, 60, 0.5);
    for (double s : {2.0, 0.5, 3.0, 1.25}) {
        RetimeOptions a, b;
        a.speed = s;
        b.speed = 1.0 / s;
        Track fast = retimeTrack(src, planFor(src, a));
        EXPECT_FLOAT_EQ(fast.times.back(), float(src.times.back() / s));
        Track back = retimeTrack(fast, planFor(fast, b));
        ASSERT_EQ(back.keyCount(), src.keyCount());
        for (std::size_t k = 0; k < src.keyCount(); ++k) EXPECT_NEAR(back.times[k], src.times[k], 1e-6);
        EXPECT_LT(maxKeyAngle(src, back), 2e-5);
    }
}

TEST(Retime, SpeedWithRateScalesTimesAndKeepsEnds) {
    Track src = spinning(30, 31, 2.0, false);
    RetimeOptions o;
    o.speed = 2.0;
    o.rate = parseFrameRate("30");
    Track out = retimeTrack(src, planFor(src, o));
    EXPECT_EQ(out.times.back(), 0.5f);
    EXPECT_EQ(out.keyCount(), 16u);
    for (std::size_t k = 0; k < out.keyCount(); ++k) {
        double ref[4];
        evaluate(src, out.times[k] * 2.0, ref);
        EXPECT_LT(degrees(angleBetween(fromXYZW(out.value(k)), fromXYZW(ref[0], ref[1], ref[2], ref[3]))), 2e-5);
    }
}

TEST(Retime, DurationAndTrim) {
    Track src = vectorTrack(TargetPath::Translation, 1, {0.f, 1.f, 2.f, 3.f, 4.f}, {0, 1, 2, 3, 4});
    RetimeOptions o;
    o.trimStart = 1.5;
    o.trimEnd = 3.25;
    Track out = retimeTrack(src, planFor(src, o));
    EXPECT_EQ(out.times, (std::vector<float>{0.f, 0.5f, 1.5f, 1.75f}));
    EXPECT_EQ(out.values, (std::vector<float>{1.5f, 2.f, 3.f, 3.25f}));
    o.keepTrimTimes = true;
    out = retimeTrack(src, planFor(src, o));
    EXPECT_EQ(out.times.front(), 1.5f);
    EXPECT_EQ(out.times.back(), 3.25f);
    RetimeOptions d;
    d.duration = 8.0;
    out = retimeTrack(src, planFor(src, d));
    EXPECT_EQ(out.times.back(), 8.0f);
    RetimeOptions bad;
    bad.trimStart = 5.0;
    bad.trimEnd = 6.0;
    EXPECT_THROW(planFor(src, bad), retime::Error);
    bad.trimStart = 2.0;
    bad.trimEnd = 2.0;
    EXPECT_THROW(planFor(src, bad), retime::Error);
    RetimeOptions both;
    both.speed = 2;
    both.duration = 2;
    EXPECT_THROW(planFor(src, both), retime::Error);
}

TEST(Retime, ChannelOutsideTheTrimHoldsItsPose) {
    // Clip range is 0..3 (the long channel); the short one ends at 1.5, before the kept range 2..3.
    Track shortOne = vectorTrack(TargetPath::Translation, 1, {0.5f, 1.5f}, {1, 7});
    Track longOne = vectorTrack(TargetPath::Translation, 1, {0.f, 3.f}, {0, 3});
    Clip clip;
    clip.tracks = {shortOne, longOne};
    RetimeOptions o;
    o.trimStart = 2.0;
    o.trimEnd = 3.0;
    o.rate = parseFrameRate("10");
    RetimePlan plan = planRetime(clip, o);
    Track held = retimeTrack(shortOne, plan);
    EXPECT_EQ(held.times, std::vector<float>{0.f});
    EXPECT_EQ(held.values, std::vector<float>{7.f});
    Track kept = retimeTrack(longOne, plan);
    EXPECT_EQ(kept.keyCount(), 11u);
    EXPECT_FLOAT_EQ(kept.values.front(), 2.f);
    EXPECT_FLOAT_EQ(kept.values.back(), 3.f);
}

TEST(Retime, CubicSplineTrimSplitsExactly) {
    Track src = vectorTrack(TargetPath::Translation, 1, {0.f, 1.f, 3.f}, {0, 0, 2, -1, 1, 0.5f, 3, 0, 0},
                            Interpolation::CubicSpline);
    RetimeOptions o;
    o.trimStart = 0.3;
    o.trimEnd = 2.2;
    o.keepTrimTimes = true;
    Track out = retimeTrack(src, planFor(src, o));
    EXPECT_EQ(out.interpolation, Interpolation::CubicSpline);
    for (double t = 0.3; t <= 2.2; t += 0.01) {
        double a, b;
        evaluate(src, t, &a);
        evaluate(out, t, &b);
        EXPECT_NEAR(a, b, 1e-5) << t;
    }
    o.speed = 2.0;
    out = retimeTrack(src, planFor(src, o));
    for (double t = 0.3; t <= 2.2; t += 0.01) {
        double a, b;
        evaluate(src, t, &a);
        evaluate(out, t / 2.0, &b);
        EXPECT_NEAR(a, b, 1e-5) << t;
    }
}

TEST(Resample, StepStaysStepCubicBecomesLinear) {
    Track step = vectorTrack(TargetPath::Translation, 1, {0.f, 1.f}, {0, 1}, Interpolation::Step);
    EXPECT_EQ(resampled(step, "10").interpolation, Interpolation::Step);
    Track out = resampled(step, "10");
    EXPECT_EQ(out.values[9], 0.f);
    EXPECT_EQ(out.values[10], 1.f);
    Track cubic = vectorTrack(TargetPath::Translation, 1, {0.f, 1.f}, {0, 0, 0, 0, 1, 0}, Interpolation::CubicSpline);
    Track lin = resampled(cubic, "100");
    EXPECT_EQ(lin.interpolation, Interpolation::Linear);
    EXPECT_EQ(lin.keyCount(), 101u);
    EXPECT_LT(measureDeviation(cubic, lin, TimeMap{}).max, 1e-4);
}

TEST(Resample, SingleKeyAndOffGridChannel) {
    Track one = vectorTrack(TargetPath::Scale, 3, {0.7f}, {1, 2, 3});
    Track out = resampled(one, "30");
    EXPECT_EQ(out.times, std::vector<float>{0.7f});
    EXPECT_EQ(out.values, (std::vector<float>{1, 2, 3}));
    Track off = vectorTrack(TargetPath::Translation, 1, {0.01f, 0.05f}, {0, 4});
    out = resampled(off, "30");
    EXPECT_EQ(out.times, (std::vector<float>{0.01f, float(1.0 / 30), 0.05f}));
}

TEST(Hemisphere, AlternatingSignsAre90DegreesApart) {
    std::vector<Quat> qs;
    for (int k = 0; k < 9; ++k) {
        Quat q = fromAxisAngle({0, 0, 1}, k * M_PI / 2);
        qs.push_back(k % 2 ? -q : q);
    }
    Track t = rotationTrack(frameTimes(9, 1), qs);
    int before = countHemisphereFlips(t);
    float first[4];
    std::copy(t.value(0), t.value(0) + 4, first);
    int fixed = alignHemispheres(t);
    EXPECT_EQ(fixed, before);
    EXPECT_GT(fixed, 0);
    EXPECT_EQ(countHemisphereFlips(t), 0);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(t.value(0)[i], first[i]);
    for (std::size_t k = 0; k < 9; ++k) EXPECT_LT(angleBetween(fromXYZW(t.value(k)), qs[k]), 1e-6);  // same rotations
}

TEST(Hemisphere, CubicSplineIsNeverFlipped) {
    Track t = rotationTrack({0.f, 1.f, 2.f},
                            {Quat(1, 0, 0, 0), Quat(-1, 0, 0, 0), Quat(1, 0, 0, 0), Quat(1, 0, 0, 0), Quat(-1, 0, 0, 0),
                             Quat(1, 0, 0, 0), Quat(1, 0, 0, 0), Quat(-1, 0, 0, 0), Quat(1, 0, 0, 0)},
                            Interpolation::CubicSpline);
    std::vector<float> before = t.values;
    EXPECT_EQ(alignHemispheres(t), 0);
    EXPECT_EQ(t.values, before);
}

TEST(Hemisphere, ResampledRandomTracksAreAligned) {
    std::mt19937 rng(99);
    for (int trial = 0; trial < 30; ++trial) {
        std::vector<Quat> qs;
        for (int i = 0; i < 60; ++i) qs.push_back(randomQuat(rng));
        Track out = resampled(rotationTrack(frameTimes(60, 60), qs), trial % 2 ? "24" : "120");
        alignHemispheres(out);
        EXPECT_EQ(countHemisphereFlips(out), 0);
    }
}

TEST(Deviation, MeasuresKnownError) {
    // Output holds a constant where the source turns 10 degrees: worst error at the end, 10 degrees.
    Track src = rotationTrack({0.f, 1.f}, {Quat(1, 0, 0, 0), fromAxisAngle({1, 0, 0}, 10 * M_PI / 180)});
    Track out = rotationTrack({0.f, 1.f}, {Quat(1, 0, 0, 0), Quat(1, 0, 0, 0)});
    Deviation d = measureDeviation(src, out, TimeMap{});
    EXPECT_NEAR(d.max, 10.0, 1e-5);  // the keys are float32
    EXPECT_EQ(d.atTime, 1.0);
    // A dropped middle key: the error shows at that key's time.
    Track tri = vectorTrack(TargetPath::Translation, 1, {0.f, 1.f, 2.f}, {0, 5, 0});
    Track flat = vectorTrack(TargetPath::Translation, 1, {0.f, 2.f}, {0, 0});
    d = measureDeviation(tri, flat, TimeMap{});
    EXPECT_NEAR(d.max, 5.0, 1e-12);
    EXPECT_NEAR(d.atTime, 1.0, 1e-12);
}

}  // namespace
