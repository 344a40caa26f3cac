#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "retime/impl/evaluate.hpp"
#include "test_util.hpp"

using namespace retime;
using namespace retime::test;

namespace {

TEST(Evaluate, StepHoldsKeyUntilNext) {
    Track t = vectorTrack(TargetPath::Translation, 1, {0.f, 1.f, 2.f}, {10.f, 20.f, 30.f}, Interpolation::Step);
    float v;
    for (auto [time, expect] :
         std::vector<std::pair<double, float>>{{-1, 10}, {0, 10}, {0.999, 10}, {1, 20}, {1.5, 20}, {2, 30}, {9, 30}}) {
        evaluate(t, time, &v);
        EXPECT_EQ(v, expect) << time;
    }
}

TEST(Evaluate, LinearAndClamp) {
    Track t = vectorTrack(TargetPath::Translation, 3, {1.f, 3.f}, {0, 0, 0, 2, 4, -6});
    double v[3];
    evaluate(t, 2.0, v);
    EXPECT_DOUBLE_EQ(v[0], 1.0);
    EXPECT_DOUBLE_EQ(v[1], 2.0);
    EXPECT_DOUBLE_EQ(v[2], -3.0);
    evaluate(t, 0.0, v);
    EXPECT_EQ(v[1], 0.0);
    evaluate(t, 5.0, v);
    EXPECT_EQ(v[1], 4.0);
}

TEST(Evaluate, LinearRotationSlerpsShortWayAcrossSignFlip) {
    Quat a = fromAxisAngle({0, 1, 0}, 0.0), b = fromAxisAngle({0, 1, 0}, M_PI / 2);
    Track t = rotationTrack({0.f, 1.f}, {a, -b});
    double v[4];
    evaluate(t, 0.5, v);
    Quat q = fromXYZW(v[0], v[1], v[2], v[3]);
    EXPECT_LT(angleBetween(q, fromAxisAngle({0, 1, 0}, M_PI / 4)), 1e-7);
}

TEST(Evaluate, KeyTimesReturnKeysExactly) {
    std::vector<Quat> qs = randomQuats(50, 1);
    Track t = rotationTrack(frameTimes(50, 60), qs);
    Cursor c(t);
    float v[4];
    for (std::size_t k = 0; k < 50; ++k) {
        c.evaluate(t.times[k], v);
        for (int i = 0; i < 4; ++i) EXPECT_EQ(v[i], t.value(k)[i]);
    }
}

TEST(Evaluate, CubicSplineWithZeroTangentsIsSmoothstep) {
    // in-tangent, value, out-tangent per key
    Track t = vectorTrack(TargetPath::Translation, 1, {0.f, 2.f}, {0, 0, 0, 0, 1, 0}, Interpolation::CubicSpline);
    for (double u : {0.0, 0.1, 0.5, 0.8, 1.0}) {
        double v;
        evaluate(t, 2.0 * u, &v);
        EXPECT_NEAR(v, 3 * u * u - 2 * u * u * u, 1e-12) << u;
    }
}

TEST(Evaluate, CubicSplineTangentsScaleWithInterval) {
    // p(t) = t on [0, 4]: value 0 -> 4 with slope 1; tangents are d/dt, multiplied by the interval inside.
    Track t = vectorTrack(TargetPath::Translation, 1, {0.f, 4.f}, {1, 0, 1, 1, 4, 1}, Interpolation::CubicSpline);
    for (double time : {0.5, 1.0, 2.7, 3.9}) {
        double v, d;
        evaluate(t, time, &v);
        cubicDerivative(t, time, &d);
        EXPECT_NEAR(v, time, 1e-12);
        EXPECT_NEAR(d, 1.0, 1e-12);
    }
}

TEST(Evaluate, CubicRotationIsNormalized) {
    Quat a = fromAxisAngle({1, 0, 0}, 0.0), b = fromAxisAngle({1, 0, 0}, 1.5);
    Track t;
    t.rotation = true;
    t.components = 4;
    t.path = TargetPath::Rotation;
    t.interpolation = Interpolation::CubicSpline;
    t.times = {0.f, 1.f};
    float va[4], vb[4];
    toXYZW(a, va);
    toXYZW(b, vb);
    t.values.assign(12, 0.f);
    std::copy(va, va + 4, t.values.begin() + 4);
    t.values.resize(24, 0.f);
    std::copy(vb, vb + 4, t.values.begin() + 16);
    double v[4];
    evaluate(t, 0.5, v);
    EXPECT_NEAR(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3], 1.0, 1e-12);
}

TEST(Cursor, SweepMatchesRandomAccess) {
    std::vector<Quat> qs = randomQuats(200, 2);
    Track t = rotationTrack(frameTimes(200, 30), qs);
    Cursor c(t);
    for (int i = -10; i < 8000; ++i) {
        double time = i / 1000.0, a[4], b[4];
        c.evaluate(time, a);
        evaluate(t, time, b);
        for (int k = 0; k < 4; ++k) EXPECT_EQ(a[k], b[k]);
    }
    double back[4], ref[4];  // going backwards still answers correctly
    c.evaluate(0.5, back);
    evaluate(t, 0.5, ref);
    EXPECT_EQ(back[0], ref[0]);
}

// The block evaluation the pose players use (one loop per component count) gives what evaluate() gives
// one time at a time, bit for bit: at key times, inside intervals, before the first key and after the
// last, for rotations, vectors, and the interpolations it hands to the generic path, in order and not.
TEST(Cursor, BlockEvaluationMatchesOneTimeAtATime) {
    std::vector<Quat> qs = randomQuats(40, 3);
    const std::vector<float> times = frameTimes(40, 24);
    std::vector<float> values;
    for (int k = 0; k < 40; ++k) values.insert(values.end(), {float(k), float(std::sin(k)), float(k * k) / 7.0f});
    std::vector<Track> tracks = {rotationTrack(times, qs), vectorTrack(TargetPath::Translation, 3, times, values),
                                 vectorTrack(TargetPath::Translation, 3, times, values, Interpolation::Step)};
    std::vector<double> at;
    for (float k : times) at.push_back(double(k));
    for (int i = -5; i < 1800; ++i) at.push_back(i / 1000.0);
    std::sort(at.begin(), at.end());
    std::vector<double> shuffled = at;
    std::reverse(shuffled.begin(), shuffled.end());
    for (const Track& t : tracks)
        for (const std::vector<double>* ts : {&at, &shuffled}) {
            const std::size_t nc = std::size_t(t.components);
            Cursor block(t);
            std::vector<double> got(ts->size() * nc);
            for (std::size_t from = 0; from < ts->size(); from += 32)
                block.evaluate(ts->data() + from, std::min<std::size_t>(32, ts->size() - from), got.data() + from * nc);
            for (std::size_t j = 0; j < ts->size(); ++j) {
                double expect[4];
                evaluate(t, (*ts)[j], expect);
                for (std::size_t c = 0; c < nc; ++c)
                    ASSERT_EQ(got[j * nc + c], expect[c]) << "time " << (*ts)[j] << " component " << c;
            }
        }
}

// Tracks with the same key times play a block by the KeyIntervals one cursor found (the pose players'
// channels sharing a sampler input or an output grid): bit for bit what each gives finding them itself,
// at key times, inside intervals, before the first key, on it, on the last and after it, for rotations
// and vectors, in order and not; a Step track or a single key does not play by intervals.
TEST(Cursor, SharedIntervalsMatchEachTracksOwnSearch) {
    const std::vector<float> times = frameTimes(40, 24);
    std::vector<float> values, other;
    for (int k = 0; k < 40; ++k) {
        values.insert(values.end(), {float(k), float(std::sin(k)), float(k * k) / 7.0f});
        other.insert(other.end(), {float(std::cos(k)), -float(k), 0.5f});
    }
    std::vector<Track> tracks = {rotationTrack(times, randomQuats(40, 3)), rotationTrack(times, randomQuats(40, 4)),
                                 vectorTrack(TargetPath::Translation, 3, times, values),
                                 vectorTrack(TargetPath::Scale, 3, times, other)};
    std::vector<double> at;
    for (float k : times) at.push_back(double(k));
    for (int i = -5; i < 1800; ++i) at.push_back(i / 1000.0);
    at.push_back(double(times.back()));
    std::sort(at.begin(), at.end());
    std::vector<double> shuffled = at;
    std::reverse(shuffled.begin(), shuffled.end());
    for (const std::vector<double>* ts : {&at, &shuffled}) {
        Cursor finder(tracks[2]);
        std::vector<Cursor> players;
        for (const Track& t : tracks) players.emplace_back(t);
        KeyIntervals iv;
        for (std::size_t from = 0; from < ts->size(); from += 32) {
            const std::size_t n = std::min<std::size_t>(32, ts->size() - from);
            finder.findIntervals(ts->data() + from, n, iv);
            for (std::size_t i = 0; i < tracks.size(); ++i) {
                ASSERT_TRUE(players[i].playsIntervals());
                const std::size_t nc = std::size_t(tracks[i].components);
                std::vector<double> shared(n * nc), own(n * nc);
                players[i].evaluate(iv, n, shared.data());
                Cursor(tracks[i]).evaluate(ts->data() + from, n, own.data());
                for (std::size_t k = 0; k < n * nc; ++k)
                    ASSERT_EQ(shared[k], own[k]) << "track " << i << " time " << (*ts)[from + k / nc];
            }
        }
    }
    EXPECT_FALSE(Cursor(vectorTrack(TargetPath::Translation, 3, times, values, Interpolation::Step)).playsIntervals());
    EXPECT_FALSE(Cursor(vectorTrack(TargetPath::Translation, 3, {1.0f}, {1, 2, 3})).playsIntervals());
}

}  // namespace
