#include "retime/impl/quantize.hpp"

#include <cmath>

#include "retime/impl/metric.hpp"
#include "retime/impl/rotation.hpp"
#include "read/component_type.hpp"

namespace retime {

double quantizationBound(int bits) {
    // Each component moves by at most half a step, 0.5 / scale: the quaternion by at most sqrt(4) of that,
    // and the rotation angle is at most twice the quaternion's (4D) angle, which is below the chord / (1 -
    // the chord) for small chords: a safe, slightly pessimistic bound.
    const double scale = bits == 8 ? 127.0 : 32767.0;
    const double chord = 2.0 * 0.5 / scale;
    return 2.0 * 2.0 * std::asin(std::min(1.0, chord / 2.0)) * 180.0 / M_PI * 1.01;
}

namespace {

// Readers (and the Khronos validator) accept a quantized rotation whose length is within 0.00769 of 1:
// a margin below that.
constexpr double kUnitSlack = 0.006;

struct Rounded {
    float c[4];
    double angle = 1e300, lengthError = 1e300;  // `angle` is the chord to the key: monotone in the angle
};

double chordTo(const Quat& q, const float* c, double len) {
    const double d0 = c[0] / len - q.x, d1 = c[1] / len - q.y, d2 = c[2] / len - q.z, d3 = c[3] / len - q.w;
    return std::sqrt(d0 * d0 + d1 * d1 + d2 * d2 + d3 * d3);
}

// One way of rounding the key: `component(i)` is component i's integer before clamping. False when the
// rounded quaternion is zero (no rotation).
template <class Component>
bool roundWith(const Quat& q, double scale, Component&& component, Rounded& r) {
    double len2 = 0.0;
    for (int i = 0; i < 4; ++i) {
        const double clamped = std::max(-scale, std::min(scale, component(i)));
        r.c[i] = normalizedValue(float(clamped), scale == 127.0 ? kByte : kShort);  // exactly what a reader decodes
        len2 += double(r.c[i]) * r.c[i];
    }
    if (len2 == 0.0) return false;
    const double len = std::sqrt(len2);
    r.lengthError = std::abs(len - 1.0);
    r.angle = chordTo(q, r.c, len);
    return true;
}

// The best of the given per-component choices: unit enough first, then nearest in angle, then nearest
// to unit length.
template <class Choices>
Rounded best(const Quat& q, double scale, int perComponent, Choices&& choice) {
    Rounded out;
    int combos = 1;
    for (int i = 0; i < 4; ++i) combos *= perComponent;
    for (int mask = 0; mask < combos; ++mask) {
        Rounded r;
        int digits[4];
        for (int i = 0, m = mask; i < 4; ++i, m /= perComponent) digits[i] = m % perComponent;
        if (!roundWith(
                q, scale, [&](int i) { return choice(i, digits[i]); }, r))
            continue;
        const bool unit = r.lengthError <= kUnitSlack, bestUnit = out.lengthError <= kUnitSlack;
        if ((unit && !bestUnit) ||
            (unit == bestUnit && (r.angle < out.angle - 1e-15 ||
                                  (std::abs(r.angle - out.angle) <= 1e-15 && r.lengthError < out.lengthError))))
            out = r;
    }
    return out;
}

// 16 bits: of the 16 ways to round each component down or up, the one nearest to unit length among
// those within `maxChord` of the key (rounding to nearest always is). A player that does not renormalize
// draws a key of length L as (1 - L^2) I + L^2 R, so length error is vertex error there; the angle bound
// stays the one rounding to nearest gives.
// The lengths come first (each component's two values and their squares once, the same sums roundWith
// makes), and a combination's angle only where its length could win: the choice is roundWith's over all
// 16, at a fraction of the cost (a quantized run rounds every rotation key of the file).
Rounded nearestToUnit(const Quat& q, const double* in, double scale, double maxChord) {
    const int type = scale == 127.0 ? kByte : kShort;
    float value[4][2];
    double square[4][2];
    for (int i = 0; i < 4; ++i)
        for (int up = 0; up < 2; ++up) {
            const double c = up ? std::ceil(in[i]) : std::floor(in[i]);
            value[i][up] = normalizedValue(float(std::max(-scale, std::min(scale, c))), type);
            square[i][up] = double(value[i][up]) * value[i][up];
        }
    Rounded out;
    for (int mask = 0; mask < 16; ++mask) {
        double len2 = 0.0;
        for (int i = 0; i < 4; ++i) len2 += square[i][mask >> i & 1];
        if (len2 == 0.0) continue;
        // |sqrt(x) - 1| = |x - 1| / (sqrt(x) + 1) >= 2 |x - 1| / (3 + x), as sqrt(x) <= (1 + x) / 2: a
        // length that cannot win is known before its square root
        if (2.0 * std::abs(len2 - 1.0) / (3.0 + len2) * (1.0 - 1e-12) > out.lengthError) continue;
        const double len = std::sqrt(len2), lengthError = std::abs(len - 1.0);
        if (lengthError > out.lengthError) continue;  // cannot win, whatever its angle
        Rounded r;
        for (int i = 0; i < 4; ++i) r.c[i] = value[i][mask >> i & 1];
        r.lengthError = lengthError;
        r.angle = chordTo(q, r.c, len);
        if (r.angle > maxChord) continue;
        if (r.lengthError < out.lengthError || (r.lengthError == out.lengthError && r.angle < out.angle)) out = r;
    }
    return out;
}

}  // namespace

double quantizeRotations(Track& t, int bits) {
    if (!(t.rotation && t.components == 4) || t.interpolation == Interpolation::CubicSpline) return 0.0;
    const double scale = bits == 8 ? 127.0 : 32767.0;
    const double boundChord = chordOfDegrees(quantizationBound(16));
    double worst = 0.0;
    for (std::size_t k = 0; k < t.keyCount(); ++k) {
        float* v = t.value(k);
        const Quat q = glm::normalize(fromXYZW(v));
        const double in[4] = {q.x * scale, q.y * scale, q.z * scale, q.w * scale};
        // 8 bits: each component rounded down or up, and if none of those 16 is unit enough (the
        // validator's slack), one step further too; the nearest in angle among those.
        Rounded r;
        if (bits == 16) {
            const Rounded nearest = best(q, scale, 1, [&](int i, int) { return std::round(in[i]); });
            r = nearestToUnit(q, in, scale, std::max(nearest.angle, boundChord));
        } else {
            r = best(q, scale, 2, [&](int i, int up) { return up ? std::ceil(in[i]) : std::floor(in[i]); });
            if (r.lengthError > kUnitSlack)
                r = best(q, scale, 4, [&](int i, int step) { return std::floor(in[i]) + double(step - 1); });
        }
        std::copy(r.c, r.c + 4, v);
        // chord c between unit quaternions on one side: the rotation angle is 4 asin(c / 2)
        worst = std::max(worst, 4.0 * std::asin(std::min(1.0, r.angle / 2.0)) * 180.0 / M_PI);
    }
    t.storage = bits == 8 ? ValueStorage::Byte : ValueStorage::Short;
    return worst;
}

}  // namespace retime
