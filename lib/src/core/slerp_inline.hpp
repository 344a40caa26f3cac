#pragma once
// The slerp of rotation.hpp as inline functions (internal): the resampling and measuring loops call them
// once per key, where a call's cost and a result returned through memory would be a third of the work.
// SlerpArc's constructor and at() are these same functions, so every path computes the same bits.
#include <algorithm>
#include <cmath>

#include "retime/impl/rotation.hpp"

namespace retime::slerp_inline {

inline double dot4(const Quat& a, const Quat& b) { return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w; }

// 1 / sqrt(n2). Keys stored as float32 are unit to ~1e-7: there 1/sqrt(1+e) = 1 - e/2 + 3e^2/8 is exact to
// ~1e-21, and cheaper than a square root and a division on the hot path.
inline double inverseNorm(double n2) {
    const double e = n2 - 1.0;
    return std::abs(e) < 1e-6 ? 1.0 - 0.5 * e + 0.375 * e * e : 1.0 / std::sqrt(n2);
}

inline Quat normalized(const Quat& q) {
    double n2 = dot4(q, q);
    if (n2 == 1.0) return q;
    if (!(n2 > 0.0)) return Quat(1.0, 0.0, 0.0, 0.0);
    const double inv = inverseNorm(n2);
    return Quat(q.w * inv, q.x * inv, q.y * inv, q.z * inv);
}

// sin and cos of |x| <= 0.5 by their Taylor series, to double precision (the next terms are below
// 1e-17): cheaper than the library calls.
inline void smallSinCos(double x, double* s, double* c) {
    const double x2 = x * x;
    *s = x * (1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 +
                                                             x2 * (1.0 / 362880 + x2 * (-1.0 / 39916800 +
                                                                                        x2 * (1.0 / 6227020800.0)))))));
    *c = 1.0 +
         x2 * (-0.5 + x2 * (1.0 / 24 +
                            x2 * (-1.0 / 720 +
                                  x2 * (1.0 / 40320 + x2 * (-1.0 / 3628800 +
                                                            x2 * (1.0 / 479001600.0 + x2 * (-1.0 / 87178291200.0)))))));
}

// sin(t theta) / sin(theta) as a power series in d = cos(theta) - 1: t * sum_i c_i, c_0 = 1,
// c_i = c_(i-1) d (t^2 - i^2) / (i (2i + 1)). For t in [0, 1] the factor's size is below |d| / 2, so the
// terms after the M-th add less than (|d| / 2)^(M + 1) relative: below 1e-18 with 8 terms for |d| <=
// kSeriesReach, with 6 for |d| <= 5e-3 and with 4 for |d| <= 5e-4 (short arcs, the common case, need
// fewer). Exact at the ends: t = 0 gives 0, t = 1 gives 1 (every c_i, i >= 1, is 0). A slerp needs it at
// t = 1 - u and t = u: both at once, in the two lanes of a vector (the same operations in the same order
// as one at a time).
typedef double Pair __attribute__((vector_size(16)));
template <int M>
inline Pair sinRatios(Pair t, double d) {
    static constexpr double inv[9] = {0,        1.0 / 3,  1.0 / 10,  1.0 / 21, 1.0 / 36,
                                      1.0 / 55, 1.0 / 78, 1.0 / 105, 1.0 / 136};
    const Pair t2 = t * t;
    Pair x[M + 1];
    for (int i = 1; i <= M; ++i) x[i] = d * (t2 - double(i * i)) * inv[i];
    // The prefix products and their sum as trees, not chains (every term is >= 0, so the order of the
    // additions costs no accuracy): the latency of a few products rather than of M.
    const Pair p2 = x[1] * x[2], p3 = p2 * x[3], p4 = p2 * (x[3] * x[4]);
    const Pair head = (1.0 + x[1]) + (p2 + p3);
    if constexpr (M == 4) {
        return t * (head + p4);
    } else if constexpr (M == 6) {
        const Pair p5 = p4 * x[5], p6 = p4 * (x[5] * x[6]);
        return t * (head + ((p4 + p5) + p6));
    } else {
        static_assert(M == 8);
        const Pair x56 = x[5] * x[6];
        const Pair p5 = p4 * x[5], p6 = p4 * x56, p7 = p6 * x[7], p8 = p6 * (x[7] * x[8]);
        return t * (head + ((p4 + p5) + (p6 + p7)) + p8);
    }
}

inline SlerpArc arcBetween(const Quat& aIn, const Quat& bIn) {
    // Decoded normalized-integer keys are only nearly unit: interpolate the rotations they stand for.
    SlerpArc arc;
    Quat& a = arc.a;
    Quat& b = arc.b;
    a = normalized(aIn);
    b = normalized(bIn);
    if (dot4(a, b) < 0.0) b = -b;
    arc.cosTheta = std::min(1.0, dot4(a, b));
    arc.series = 1.0 - arc.cosTheta <= kSeriesReach;
    if (arc.series) return arc;
    arc.theta = arc.angle();
    // From |a-b| = 2 sin(theta/2) and |a+b| = 2 cos(theta/2): sine and cosine stay accurate at both ends
    // of the range, where sqrt(1 - dot^2) loses digits.
    const Quat diff = a - b, sum = a + b;
    const double d = std::sqrt(dot4(diff, diff)), s = std::sqrt(dot4(sum, sum));
    arc.sinTheta = 0.5 * d * s;
    arc.cosTheta = 0.25 * (s * s - d * d);
    arc.inverseSinTheta = 1.0 / arc.sinTheta;  // one division per arc, not per sample
    return arc;
}

inline Quat slerpAt(const SlerpArc& arc, double u) {
    double wa, wb;
    if (arc.series) {
        const double d = arc.cosTheta - 1.0;
        const Pair t{1.0 - u, u};
        const Pair w = d >= -5e-4 ? sinRatios<4>(t, d) : d >= -5e-3 ? sinRatios<6>(t, d) : sinRatios<8>(t, d);
        wa = w[0], wb = w[1];
    } else {
        // sin((1-u) theta) = sin(theta) cos(u theta) - cos(theta) sin(u theta): one sincos per sample.
        const double x = u * arc.theta;
        double su, cu;
        if (std::abs(x) <= 0.5) smallSinCos(x, &su, &cu);
        else su = std::sin(x), cu = std::cos(x);
        wb = su * arc.inverseSinTheta;
        wa = cu - arc.cosTheta * wb;
    }
    return Quat(wa * arc.a.w + wb * arc.b.w, wa * arc.a.x + wb * arc.b.x, wa * arc.a.y + wb * arc.b.y,
                wa * arc.a.z + wb * arc.b.z);
}

// The rotation matrix of a quaternion, normalized first (rotation.hpp's toMatrix3 is this; the pose
// players call it per node and time).
// The rotation matrix of q taken as it is (the textbook formula, which assumes unit length): for a q of
// length L it is (1 - L^2) I + L^2 R, what a player that does not renormalize draws.
inline glm::dmat3 rotationMatrixAsStored(const Quat& q) {
    const double x = q.x, y = q.y, z = q.z, w = q.w;
    glm::dmat3 m;  // column-major: m[column][row]
    m[0][0] = 1 - 2 * (y * y + z * z);
    m[0][1] = 2 * (x * y + z * w);
    m[0][2] = 2 * (x * z - y * w);
    m[1][0] = 2 * (x * y - z * w);
    m[1][1] = 1 - 2 * (x * x + z * z);
    m[1][2] = 2 * (y * z + x * w);
    m[2][0] = 2 * (x * z + y * w);
    m[2][1] = 2 * (y * z - x * w);
    m[2][2] = 1 - 2 * (x * x + y * y);
    return m;
}

inline glm::dmat3 rotationMatrix(const Quat& q) { return rotationMatrixAsStored(normalized(q)); }

}  // namespace retime::slerp_inline
