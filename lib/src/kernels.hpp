#pragma once
// The evaluation kernels (internal): a curve's value inside one key interval, as glTF plays it. LINEAR
// is a slerp on the short arc for rotations (slerp_inline.hpp) and a component-wise lerp otherwise;
// CUBICSPLINE is the cubic Hermite segment. evaluate (and its cursor), resample and the deviation
// measure all call these, so every stage computes the same value with the same bits.
#include <cstddef>

#include "retime/rotation.hpp"
#include "retime/track.hpp"
#include "slerp_inline.hpp"

namespace retime::kernels {

// The slerp arc of the last interval a caller played, so a sweep prepares each interval's arc once.
struct ArcCache {
    std::size_t* key = nullptr;  // the interval the arc belongs to (size_t(-1): none yet)
    SlerpArc* arc = nullptr;
};

// LINEAR inside interval k, times[k] < t < times[k+1]. NC 3: a vector of three components, known at
// compile time (block loops), else 0 (quaternions of a rotation track, or any width).
template <int NC = 0>
inline void linearInside(const Track& tr, std::size_t k, double t, double* out, ArcCache cache = {}) {
    const double t0 = tr.times[k], t1 = tr.times[k + 1];
    const double u = (t - t0) / (t1 - t0);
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
inline void hermiteValue(std::size_t nc, double u, double td, const float* v0, const float* b0, const float* a1, const float* v1,
                         double* out) {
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
