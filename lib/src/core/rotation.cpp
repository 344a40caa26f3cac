#include "retime/impl/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <glm/gtc/matrix_inverse.hpp>

#include "core/euler_unwrap.hpp"
#include "core/slerp_inline.hpp"

namespace retime {

using namespace slerp_inline;

double asinSmall(double x) {
    if (std::abs(x) > 0.125) return std::asin(x);
    // Taylor series; the first term left out is below 4e-17 relative at |x| = 0.125.
    const double x2 = x * x;
    return x *
           (1.0 +
            x2 * (1.0 / 6 +
                  x2 * (3.0 / 40 +
                        x2 * (5.0 / 112 +
                              x2 * (35.0 / 1152 + x2 * (63.0 / 2816 + x2 * (231.0 / 13312 + x2 * (143.0 / 10240))))))));
}

SlerpArc::SlerpArc(const Quat& aIn, const Quat& bIn) { *this = arcBetween(aIn, bIn); }

double SlerpArc::angle() const {
    // b is on a's side, so theta <= pi/2 and theta/2 <= pi/4, where asin is well conditioned (and cheaper
    // than atan2); |a-b| = 2 sin(theta/2) keeps small angles accurate, where acos(dot) would not.
    const Quat diff = a - b;
    return 2.0 * asinSmall(std::min(1.0, 0.5 * std::sqrt(dot4(diff, diff))));
}

Quat SlerpArc::at(double u) const { return slerpAt(*this, u); }

Quat slerp(const Quat& a, const Quat& b, double u) { return SlerpArc(a, b).at(u); }

double angleBetween(const Quat& aIn, const Quat& bIn) {
    Quat a = normalized(aIn), b = normalized(bIn);
    Quat bb = dot4(a, b) < 0.0 ? -b : b;
    Quat diff = a - bb, sum = a + bb;
    return 4.0 * std::atan2(std::sqrt(dot4(diff, diff)), std::sqrt(dot4(sum, sum)));
}

glm::dmat3 toMatrix3(const Quat& q) { return rotationMatrix(q); }

glm::dmat4 toMatrix4(const Quat& q) { return glm::dmat4(toMatrix3(q)); }

// Nearest rotation by the polar decomposition, iterating X <- (X + X^-T) / 2 (Newton), which converges
// quadratically for matrices with positive determinant.
static glm::dmat3 orthonormalize(glm::dmat3 m) {
    double det = glm::determinant(m);
    if (!(det > 0.0) || !std::isfinite(det)) throw std::invalid_argument("matrix is not a rotation (determinant <= 0)");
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

namespace {

double wrapNear(double angle, double reference) {
    return angle + 2.0 * M_PI * std::round((reference - angle) / (2.0 * M_PI));
}

}  // namespace

std::array<double, 3> nearestEuler(const Quat& q, const Euler& e, EulerOrder order,
                                   const std::array<double, 3>& reference) {
    std::array<double, 3> a = e.angles;
    std::array<double, 3> b = {a[0] + M_PI, M_PI - a[1], a[2] + M_PI};
    double da = 0, db = 0;
    for (std::size_t i = 0; i < 3; ++i) {
        a[i] = wrapNear(a[i], reference[i]);
        b[i] = wrapNear(b[i], reference[i]);
        da += std::abs(a[i] - reference[i]);
        db += std::abs(b[i] - reference[i]);
    }
    if (db < da - 1e-12 && angleBetween(fromEuler(b, order), q) < 1e-9) return b;
    return a;
}

}  // namespace retime
