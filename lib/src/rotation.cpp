#include "retime/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <glm/gtc/matrix_inverse.hpp>

namespace retime {

Quat fromXYZW(const float* q) { return Quat(q[3], q[0], q[1], q[2]); }
Quat fromXYZW(double x, double y, double z, double w) { return Quat(w, x, y, z); }
void toXYZW(const Quat& q, float* out) {
    out[0] = float(q.x);
    out[1] = float(q.y);
    out[2] = float(q.z);
    out[3] = float(q.w);
}

static double dot4(const Quat& a, const Quat& b) { return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w; }

static Quat normalized(const Quat& q) {
    double n2 = dot4(q, q);
    if (n2 == 1.0) return q;
    if (!(n2 > 0.0)) return Quat(1.0, 0.0, 0.0, 0.0);
    // Keys stored as float32 are unit to ~1e-7: there 1/sqrt(1+e) = 1 - e/2 + 3e^2/8 is exact to ~1e-21,
    // and cheaper than a square root and a division on the hot path.
    double e = n2 - 1.0;
    double inv = std::abs(e) < 1e-6 ? 1.0 - 0.5 * e + 0.375 * e * e : 1.0 / std::sqrt(n2);
    return Quat(q.w * inv, q.x * inv, q.y * inv, q.z * inv);
}

double asinSmall(double x) {
    if (std::abs(x) > 0.125) return std::asin(x);
    // Taylor series; the first term left out is below 4e-17 relative at |x| = 0.125.
    const double x2 = x * x;
    return x * (1.0 + x2 * (1.0 / 6 + x2 * (3.0 / 40 + x2 * (5.0 / 112 + x2 * (35.0 / 1152 + x2 * (63.0 / 2816 + x2 * (231.0 / 13312 + x2 * (143.0 / 10240))))))));
}

SlerpArc::SlerpArc(const Quat& aIn, const Quat& bIn) {
    // Decoded normalized-integer keys are only nearly unit: interpolate the rotations they stand for.
    a = normalized(aIn);
    b = normalized(bIn);
    if (dot4(a, b) < 0.0) b = -b;
    cosTheta = std::min(1.0, dot4(a, b));
    series = 1.0 - cosTheta <= kSeriesReach;
    if (series) return;
    theta = angle();
    // From |a-b| = 2 sin(theta/2) and |a+b| = 2 cos(theta/2): sine and cosine stay accurate at both ends
    // of the range, where sqrt(1 - dot^2) loses digits.
    const Quat diff = a - b, sum = a + b;
    const double d = std::sqrt(dot4(diff, diff)), s = std::sqrt(dot4(sum, sum));
    sinTheta = 0.5 * d * s;
    cosTheta = 0.25 * (s * s - d * d);
    inverseSinTheta = 1.0 / sinTheta;  // one division per arc, not per sample
}

double SlerpArc::angle() const {
    // b is on a's side, so theta <= pi/2 and theta/2 <= pi/4, where asin is well conditioned (and cheaper
    // than atan2); |a-b| = 2 sin(theta/2) keeps small angles accurate, where acos(dot) would not.
    const Quat diff = a - b;
    return 2.0 * asinSmall(std::min(1.0, 0.5 * std::sqrt(dot4(diff, diff))));
}

// sin and cos of |x| <= 0.5 by their Taylor series, to double precision (the next terms are below
// 1e-17): cheaper than the library calls.
static inline void smallSinCos(double x, double* s, double* c) {
    const double x2 = x * x;
    *s = x * (1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 + x2 * (-1.0 / 39916800 + x2 * (1.0 / 6227020800.0)))))));
    *c = 1.0 + x2 * (-0.5 + x2 * (1.0 / 24 + x2 * (-1.0 / 720 + x2 * (1.0 / 40320 + x2 * (-1.0 / 3628800 + x2 * (1.0 / 479001600.0 + x2 * (-1.0 / 87178291200.0)))))));
}

// sin(t theta) / sin(theta) as a power series in d = cos(theta) - 1: t * sum_i c_i, c_0 = 1,
// c_i = c_(i-1) d (t^2 - i^2) / (i (2i + 1)). For t in [0, 1] the factor's size is below i / (2i + 1), so
// with |d| <= kSeriesReach the terms after the eighth add less than 3e-17 relative. Exact at the ends:
// t = 0 gives 0, t = 1 gives 1 (every c_i, i >= 1, is 0). A slerp needs it at t = 1 - u and t = u: both
// at once, in the two lanes of a vector (the same operations in the same order as one at a time).
typedef double Pair __attribute__((vector_size(16)));
static inline Pair sinRatios(Pair t, double d) {
    static constexpr double inv[9] = {0, 1.0 / 3, 1.0 / 10, 1.0 / 21, 1.0 / 36, 1.0 / 55, 1.0 / 78, 1.0 / 105, 1.0 / 136};
    const Pair t2 = t * t;
    Pair x[9];
    for (int i = 1; i <= 8; ++i) x[i] = d * (t2 - double(i * i)) * inv[i];
    // The prefix products and their sum as trees, not chains (every term is >= 0, so the order of the
    // additions costs no accuracy): the latency of a few products rather than of eight.
    const Pair p2 = x[1] * x[2], x34 = x[3] * x[4], x56 = x[5] * x[6], x78 = x[7] * x[8];
    const Pair p3 = p2 * x[3], p4 = p2 * x34, p5 = p4 * x[5], p6 = p4 * x56, p7 = p6 * x[7], p8 = p6 * x78;
    return t * (((1.0 + x[1]) + (p2 + p3)) + ((p4 + p5) + (p6 + p7)) + p8);
}

Quat SlerpArc::at(double u) const {
    double wa, wb;
    if (series) {
        const Pair w = sinRatios(Pair{1.0 - u, u}, cosTheta - 1.0);
        wa = w[0], wb = w[1];
    } else {
        // sin((1-u) theta) = sin(theta) cos(u theta) - cos(theta) sin(u theta): one sincos per sample.
        const double x = u * theta;
        double su, cu;
        if (std::abs(x) <= 0.5) smallSinCos(x, &su, &cu);
        else su = std::sin(x), cu = std::cos(x);
        wb = su * inverseSinTheta;
        wa = cu - cosTheta * wb;
    }
    return Quat(wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z);
}

Quat slerp(const Quat& a, const Quat& b, double u) { return SlerpArc(a, b).at(u); }

double angleBetween(const Quat& aIn, const Quat& bIn) {
    Quat a = normalized(aIn), b = normalized(bIn);
    Quat bb = dot4(a, b) < 0.0 ? -b : b;
    Quat diff = a - bb, sum = a + bb;
    return 4.0 * std::atan2(std::sqrt(dot4(diff, diff)), std::sqrt(dot4(sum, sum)));
}

glm::dmat3 toMatrix3(const Quat& qIn) {
    Quat q = normalized(qIn);
    double x = q.x, y = q.y, z = q.z, w = q.w;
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

glm::dmat4 toMatrix4(const Quat& q) { return glm::dmat4(toMatrix3(q)); }

// Nearest rotation by the polar decomposition, iterating X <- (X + X^-T) / 2 (Newton), which converges
// quadratically for matrices with positive determinant.
static glm::dmat3 orthonormalize(glm::dmat3 m) {
    double det = glm::determinant(m);
    if (!(det > 0.0) || !std::isfinite(det))
        throw std::invalid_argument("matrix is not a rotation (determinant <= 0)");
    for (int i = 0; i < 30; ++i) {
        glm::dmat3 next = 0.5 * (m + glm::inverseTranspose(m));
        double change = 0.0;
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 3; ++r) change = std::max(change, std::abs(next[c][r] - m[c][r]));
        m = next;
        if (change < 1e-15) break;
    }
    return m;
}

Quat fromMatrix(const glm::dmat3& in) {
    glm::dmat3 m = orthonormalize(in);
    auto R = [&](int r, int c) { return m[c][r]; };
    double trace = R(0, 0) + R(1, 1) + R(2, 2);
    double x, y, z, w;
    // Shepperd: divide by the largest of the four candidates, never by a value near zero.
    if (trace >= R(0, 0) && trace >= R(1, 1) && trace >= R(2, 2)) {
        double s = std::sqrt(1.0 + trace) * 2.0;  // 4w
        w = 0.25 * s;
        x = (R(2, 1) - R(1, 2)) / s;
        y = (R(0, 2) - R(2, 0)) / s;
        z = (R(1, 0) - R(0, 1)) / s;
    } else if (R(0, 0) >= R(1, 1) && R(0, 0) >= R(2, 2)) {
        double s = std::sqrt(1.0 + R(0, 0) - R(1, 1) - R(2, 2)) * 2.0;  // 4x
        x = 0.25 * s;
        w = (R(2, 1) - R(1, 2)) / s;
        y = (R(0, 1) + R(1, 0)) / s;
        z = (R(0, 2) + R(2, 0)) / s;
    } else if (R(1, 1) >= R(2, 2)) {
        double s = std::sqrt(1.0 + R(1, 1) - R(0, 0) - R(2, 2)) * 2.0;  // 4y
        y = 0.25 * s;
        w = (R(0, 2) - R(2, 0)) / s;
        x = (R(0, 1) + R(1, 0)) / s;
        z = (R(1, 2) + R(2, 1)) / s;
    } else {
        double s = std::sqrt(1.0 + R(2, 2) - R(0, 0) - R(1, 1)) * 2.0;  // 4z
        z = 0.25 * s;
        w = (R(1, 0) - R(0, 1)) / s;
        x = (R(0, 2) + R(2, 0)) / s;
        y = (R(1, 2) + R(2, 1)) / s;
    }
    return normalized(Quat(w, x, y, z));
}

Quat fromMatrix(const glm::dmat4& m) { return fromMatrix(glm::dmat3(m)); }

AxisAngle toAxisAngle(const Quat& qIn) {
    Quat q = normalized(qIn);
    if (q.w < 0.0) q = -q;
    double s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
    AxisAngle r;
    r.angle = 2.0 * std::atan2(s, q.w);  // well conditioned near 0 and near pi, unlike 2 acos(w)
    if (s > 1e-300 && r.angle >= 1e-12) r.axis = glm::dvec3(q.x, q.y, q.z) / s;
    else r.angle = 0.0;
    return r;
}

Quat fromAxisAngle(const glm::dvec3& axis, double angle) {
    double len = glm::length(axis);
    if (len == 0.0 || angle == 0.0) return Quat(1.0, 0.0, 0.0, 0.0);
    glm::dvec3 a = axis / len;
    double s = std::sin(0.5 * angle);
    return Quat(std::cos(0.5 * angle), a.x * s, a.y * s, a.z * s);
}

namespace {
struct Axes {
    int i, j, k;    // first, middle, last axis
    double parity;  // +1 when (i, j, k) is a cyclic permutation of (0, 1, 2)
};
Axes axesOf(EulerOrder o) {
    switch (o) {
        case EulerOrder::XYZ: return {0, 1, 2, 1.0};
        case EulerOrder::YZX: return {1, 2, 0, 1.0};
        case EulerOrder::ZXY: return {2, 0, 1, 1.0};
        case EulerOrder::XZY: return {0, 2, 1, -1.0};
        case EulerOrder::YXZ: return {1, 0, 2, -1.0};
        case EulerOrder::ZYX: return {2, 1, 0, -1.0};
    }
    return {0, 1, 2, 1.0};
}
Quat axisQuat(int axis, double angle) {
    glm::dvec3 a(0.0);
    a[axis] = 1.0;
    return fromAxisAngle(a, angle);
}
}  // namespace

const char* toString(EulerOrder o) {
    static const char* names[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
    return names[int(o)];
}

Euler toEuler(const Quat& q, EulerOrder order) {
    // With R = Ri(a) Rj(b) Rk(c): R[i][k] = p sin b, and a, c come from the row i / column k entries.
    Axes ax = axesOf(order);
    glm::dmat3 m = toMatrix3(q);
    auto R = [&](int r, int c) { return m[c][r]; };
    const double p = ax.parity;
    double sinB = std::clamp(p * R(ax.i, ax.k), -1.0, 1.0);
    double cosB = std::hypot(R(ax.i, ax.i), R(ax.i, ax.j));
    Euler e;
    e.angles[1] = std::atan2(sinB, cosB);
    if (std::abs(std::abs(e.angles[1]) - M_PI / 2) < 1e-7) {
        // Gimbal lock: only a +- c is determined. Choose c = 0; then column j of R is Ri(a) e_j.
        e.gimbalLock = true;
        e.angles[0] = std::atan2(p * R(ax.k, ax.j), R(ax.j, ax.j));
        e.angles[2] = 0.0;
    } else {
        e.angles[0] = std::atan2(-p * R(ax.j, ax.k), R(ax.k, ax.k));
        e.angles[2] = std::atan2(-p * R(ax.i, ax.j), R(ax.i, ax.i));
    }
    return e;
}

Quat fromEuler(const std::array<double, 3>& angles, EulerOrder order) {
    Axes ax = axesOf(order);
    return axisQuat(ax.i, angles[0]) * axisQuat(ax.j, angles[1]) * axisQuat(ax.k, angles[2]);
}

}  // namespace retime
