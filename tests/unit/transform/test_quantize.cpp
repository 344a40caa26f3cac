// Quantized rotations: within their angle bound, and as near to unit length as the bound allows.
#include <gtest/gtest.h>

#include <random>

#include "retime/impl/quantize.hpp"
#include "test_util.hpp"

using namespace retime;
using namespace retime::test;

namespace {

std::vector<Quat> randomRotations(std::size_t n) {
    std::mt19937 rng(7);
    std::normal_distribution<double> g;
    std::vector<Quat> q;
    for (std::size_t i = 0; i < n; ++i) q.push_back(glm::normalize(Quat(g(rng), g(rng), g(rng), g(rng))));
    return q;
}

TEST(Quantize, SixteenBitKeysStayWithinTheBoundAndNearUnitLength) {
    const std::vector<Quat> q = randomRotations(20000);
    Track t = rotationTrack(frameTimes(int(q.size()), 30), q);
    const double worst = quantizeRotations(t, 16);
    EXPECT_EQ(t.storage, ValueStorage::Short);
    EXPECT_LE(worst, quantizationBound(16));
    double lengthError = 0.0, plainRounding = 0.0;
    for (std::size_t k = 0; k < q.size(); ++k) {
        const float* v = t.value(k);
        double len2 = 0.0, nearest2 = 0.0;
        const double in[4] = {q[k].x, q[k].y, q[k].z, q[k].w};
        for (int c = 0; c < 4; ++c) {
            len2 += double(v[c]) * v[c];
            EXPECT_EQ(v[c], float(std::round(double(v[c]) * 32767.0)) / 32767.0f);  // a value a SHORT decodes to
            const double r = std::round(in[c] * 32767.0) / 32767.0;
            nearest2 += r * r;
        }
        lengthError = std::max(lengthError, std::abs(std::sqrt(len2) - 1.0));
        plainRounding = std::max(plainRounding, std::abs(std::sqrt(nearest2) - 1.0));
    }
    // rounding each component to nearest leaves keys off unit length by up to about 3e-5; choosing among
    // the neighbours keeps them within about 1.5e-5 here
    EXPECT_LT(lengthError, 2e-5);
    EXPECT_LT(lengthError, plainRounding);
}

TEST(Quantize, EightBitKeysAreUnitEnoughForTheValidator) {
    const std::vector<Quat> q = randomRotations(5000);
    Track t = rotationTrack(frameTimes(int(q.size()), 30), q);
    EXPECT_LE(quantizeRotations(t, 8), quantizationBound(8));
    for (std::size_t k = 0; k < q.size(); ++k) {
        const float* v = t.value(k);
        double len2 = 0.0;
        for (int c = 0; c < 4; ++c) len2 += double(v[c]) * v[c];
        EXPECT_LE(std::abs(std::sqrt(len2) - 1.0), 0.00769) << k;  // the validator's unit-length slack
    }
}

TEST(Quantize, OtherTracksAreLeftAlone) {
    Track t = vectorTrack(TargetPath::Translation, 3, {0, 1}, {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f});
    const std::vector<float> before = t.values;
    EXPECT_EQ(quantizeRotations(t, 16), 0.0);
    EXPECT_EQ(t.values, before);
    EXPECT_EQ(t.storage, ValueStorage::Float);
}

}  // namespace
