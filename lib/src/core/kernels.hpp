#pragma once
// The evaluation kernels (internal): a curve's value inside one key interval, as glTF plays it. LINEAR
// is a slerp on the short arc for rotations (slerp_inline.hpp) and a component-wise lerp otherwise;
// CUBICSPLINE is the cubic Hermite segment. evaluate (and its cursor), resample and the deviation
// measure all call these, so every stage computes the same value with the same bits.
#include <cmath>
#include <cstddef>

#include "retime/impl/rotation.hpp"
#include "retime/impl/track.hpp"
#include "core/slerp_inline.hpp"

namespace retime::kernels {

// The slerp arc of the last interval a caller played, so a sweep prepares each interval's arc once.
struct ArcCache {
    std::size_t* key = nullptr;  // the interval the arc belongs to (size_t(-1): none yet)
    SlerpArc* arc = nullptr;
};

// LINEAR inside interval k, times[k] < t < times[k+1]. NC 3: a vector of three components, known at
// compile time (block loops), else 0 (quaternions of a rotation track, or any width).
template <int NC = 0>
inline void linearInsideAt(const Track& tr, std::size_t k, double u, double* out, ArcCache cache = {});

template <int NC = 0>
inline void linearInside(const Track& tr, std::size_t k, double t, double* out, ArcCache cache = {}) {
    const double t0 = tr.times[k], t1 = tr.times[k + 1];
    linearInsideAt<NC>(tr, k, (t - t0) / (t1 - t0), out, cache);
}

// The same at the interval's fraction u = (t - t_k) / (t_k+1 - t_k), found once for every track with
// these key times (KeyIntervals in evaluate.hpp).
template <int NC>
inline void linearInsideAt(const Track& tr, std::size_t k, double u, double* out, ArcCache cache) {
    const float* a = tr.value(k);
    const float* b = tr.value(k + 1);
    if (NC != 3 && tr.rotation && tr.components == 4) {
        Quat q;
        if (cache.key) {
            if (*cache.key != k) *cache.arc = slerp_inline::arcBetween(fromXYZW(a), fromXYZW(b)), *cache.key = k;
            q = slerp_inline::slerpAt(*cache.arc, u);
        } else {
            q = slerp_inline::slerpAt(slerp_inline::arcBetween(fromXYZW(a), fromXYZW(b)), u);
        }
        out[0] = q.x, out[1] = q.y, out[2] = q.z, out[3] = q.w;
        return;
    }
    const int nc = NC ? NC : tr.components;
    for (int c = 0; c < nc; ++c) out[c] = double(a[c]) + (double(b[c]) - double(a[c])) * u;
}

// A LINEAR rotation between two keys as a web player interpolates them: three.js's
// Quaternion.slerpFlat (the interpolant of its AnimationMixer, which the web's glTF loaders use), on the
// keys as stored (float32, or decoded normalized integers, neither quite unit length), step for step in
// its order of operations. Bitwise-equal keys give key a; otherwise b is negated when the dot product is
// negative, and a dot below three's threshold 0.9995 (kPlayerLerpFrom) slerps with theta = acos(dot) and the
// weights sin((1-u) theta) / sin(theta), sin(u theta) / sin(theta) applied to the keys as they are (not
// normalized: a key of length L keeps about that length), while a dot at or above it lerps and normalizes.
// u = 0 and u = 1 are not special: at u = 0 a slerp gives a exactly (weights 1 and 0), a lerp gives a
// normalized. The result is not unit length either; rotationMatrixAsStored of it is what such a player draws.
constexpr double kPlayerLerpFrom = 0.9995;
inline void slerpFlat(const float* a, const float* b, double u, double* out) {
    double x0 = a[0], y0 = a[1], z0 = a[2], w0 = a[3];
    double x1 = b[0], y1 = b[1], z1 = b[2], w1 = b[3];
    if (w0 == w1 && x0 == x1 && y0 == y1 && z0 == z1) {
        out[0] = x0, out[1] = y0, out[2] = z0, out[3] = w0;
        return;
    }
    double dot = x0 * x1 + y0 * y1 + z0 * z1 + w0 * w1;
    if (dot < 0) x1 = -x1, y1 = -y1, z1 = -z1, w1 = -w1, dot = -dot;
    double s = 1 - u, t = u;
    if (dot < kPlayerLerpFrom) {
        const double theta = std::acos(dot), sine = std::sin(theta);
        s = std::sin(s * theta) / sine;
        t = std::sin(t * theta) / sine;
        out[0] = x0 * s + x1 * t, out[1] = y0 * s + y1 * t, out[2] = z0 * s + z1 * t, out[3] = w0 * s + w1 * t;
        return;
    }
    x0 = x0 * s + x1 * t, y0 = y0 * s + y1 * t, z0 = z0 * s + z1 * t, w0 = w0 * s + w1 * t;
    const double f = 1 / std::sqrt(x0 * x0 + y0 * y0 + z0 * z0 + w0 * w0);
    out[0] = x0 * f, out[1] = y0 * f, out[2] = z0 * f, out[3] = w0 * f;
}

// Whether slerpFlat returns interval (a, b)'s end keys as they are (true: a slerp, or equal keys) or
// normalized (false: a lerp). A key between intervals of the two kinds plays differently from its two
// sides; so do the first and last keys of a lerp interval, since outside its keys a player holds the end
// key as stored.
inline bool slerpFlatKeepsKeys(const float* a, const float* b, double lerpFrom = kPlayerLerpFrom) {
    if (a[3] == b[3] && a[0] == b[0] && a[1] == b[1] && a[2] == b[2]) return true;
    const double dot = double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2] + double(a[3]) * b[3];
    return std::abs(dot) < lerpFrom;
}

// The cubic Hermite basis of CUBICSPLINE at u in [0, 1]: the weights of the segment's start value v0, its
// out-tangent times the interval (td b0), its end value v1 and its in-tangent times the interval (td a1).
inline void hermiteBasis(double u, double h[4]) {
    const double u2 = u * u, u3 = u2 * u;
    h[0] = 2 * u3 - 3 * u2 + 1, h[1] = u3 - 2 * u2 + u, h[2] = -2 * u3 + 3 * u2, h[3] = u3 - u2;
}
// Their derivatives by u.
inline void hermiteBasisDerivative(double u, double d[4]) {
    const double u2 = u * u;
    d[0] = 6 * u2 - 6 * u, d[1] = 3 * u2 - 4 * u + 1, d[2] = -6 * u2 + 6 * u, d[3] = 3 * u2 - 2 * u;
}

// The segment's value at u per component, not normalized: v0, b0, a1, v1 point at the key's value, the
// key's out-tangent, the next key's in-tangent and its value.
inline void hermiteValue(std::size_t nc, double u, double td, const float* v0, const float* b0, const float* a1,
                         const float* v1, double* out) {
    double h[4];
    hermiteBasis(u, h);
    for (std::size_t c = 0; c < nc; ++c) out[c] = h[0] * v0[c] + h[1] * td * b0[c] + h[2] * v1[c] + h[3] * td * a1[c];
}

// CUBICSPLINE interval k of a track holding (in-tangent, value, out-tangent) per key: where its four
// Hermite data lie.
struct CubicSegment {
    const float *v0, *b0, *a1, *v1;
};
inline CubicSegment cubicSegment(const Track& tr, std::size_t k) {
    const std::size_t nc = std::size_t(tr.components);
    const float* v = tr.values.data();
    return {v + (3 * k + 1) * nc, v + (3 * k + 2) * nc, v + 3 * (k + 1) * nc, v + (3 * (k + 1) + 1) * nc};
}

}  // namespace retime::kernels
