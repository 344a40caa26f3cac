#pragma once
// Quaternion helpers on GLM double types. glTF stores (x, y, z, w); glm::dquat's constructor takes
// (w, x, y, z): fromXYZW/toXYZW are the only places that order is spelled out.
#include <array>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace retime {

using Quat = glm::dquat;

inline Quat fromXYZW(const float* q) { return Quat(q[3], q[0], q[1], q[2]); }
inline Quat fromXYZW(double x, double y, double z, double w) { return Quat(w, x, y, z); }
inline void toXYZW(const Quat& q, float* out) {
    out[0] = float(q.x), out[1] = float(q.y), out[2] = float(q.z), out[3] = float(q.w);
}

// Spherical linear interpolation along the shorter arc, of the normalized inputs, exact to double
// precision: trigonometric for wide arcs, and for arcs with 1 - cos(theta) <= kSeriesReach (theta about
// 11.5 degrees, a turn of 23 degrees between the keys) by a series in cos(theta) that needs neither
// trigonometry nor division.
Quat slerp(const Quat& a, const Quat& b, double u);
constexpr double kSeriesReach = 0.02;

// The same slerp with the arc's set-up done once, for many samples between one pair of keys.
struct SlerpArc {
    SlerpArc() = default;
    SlerpArc(const Quat& a, const Quat& b);
    Quat at(double u) const;
    double angle() const;  // theta: half the turn from a to b, in [0, pi/2]

    Quat a{1, 0, 0, 0}, b{1, 0, 0, 0};  // normalized, b on a's side
    double cosTheta = 1;
    // wide arcs only:
    double theta = 0, sinTheta = 0, inverseSinTheta = 0;
    bool series = true;
};

// asin, by its Taylor series for |x| <= 0.125 (exact to double precision there, and cheaper).
double asinSmall(double x);

// Angle in radians of the rotation taking a to b, in [0, pi]; q and -q count as the same rotation.
// Inputs are normalized first.
double angleBetween(const Quat& a, const Quat& b);

// Rotation matrices. fromMatrix picks the largest of trace and diagonal (Shepperd), so it holds at 180
// degrees about any axis, and first re-orthonormalizes the input (polar decomposition), so slightly
// skewed or scaled matrices give the nearest rotation. Throws std::invalid_argument on det <= 0.
glm::dmat3 toMatrix3(const Quat& q);
glm::dmat4 toMatrix4(const Quat& q);
Quat fromMatrix(const glm::dmat3& m);
Quat fromMatrix(const glm::dmat4& m);  // upper 3x3; translation ignored

// Axis-angle with angle in [0, pi] (q is taken with w >= 0); for angles below 1e-12 the axis is +X.
struct AxisAngle {
    glm::dvec3 axis{1.0, 0.0, 0.0};
    double angle = 0.0;  // radians
};
AxisAngle toAxisAngle(const Quat& q);
Quat fromAxisAngle(const glm::dvec3& axis, double angle);

// Tait-Bryan angles. Order XYZ means intrinsic rotations about X, then the new Y, then the newest Z:
// R = Rx(a0) * Ry(a1) * Rz(a2), the same as extrinsic Z, Y, X. The middle angle is in [-pi/2, pi/2], the
// others in (-pi, pi]. At gimbal lock (|middle| within 1e-7 rad of pi/2, where only a0 +- a2 is defined)
// `gimbalLock` is set and the third angle is chosen 0, so the first carries the whole free rotation.
enum class EulerOrder { XYZ, XZY, YXZ, YZX, ZXY, ZYX };
struct Euler {
    std::array<double, 3> angles{};  // radians, in the order's axis order
    bool gimbalLock = false;
};
Euler toEuler(const Quat& q, EulerOrder order);
Quat fromEuler(const std::array<double, 3>& angles, EulerOrder order);
const char* toString(EulerOrder);

}  // namespace retime
