#pragma once
// glTF 2.0 sampler evaluation. Before the first key and after the last the value is clamped. At a key time
// the key's own value is returned exactly. LINEAR rotations slerp on the short arc; CUBICSPLINE is the
// component-wise Hermite spline with tangents scaled by the key interval, rotations normalized after.
#include <cstddef>

#include "retime/rotation.hpp"
#include "retime/track.hpp"

namespace retime {

// Writes track.components floats. Random access: binary search for the key interval.
void evaluate(const Track& track, double t, float* out);
void evaluate(const Track& track, double t, double* out);

// For sweeps with non-decreasing t: remembers the interval, so a sweep costs O(keys + samples).
// Going backwards still works (it searches again), it just is not cheap.
class Cursor {
public:
    explicit Cursor(const Track& track) : track_(&track) {}
    void evaluate(double t, double* out);
    void evaluate(double t, float* out);
    // At `count` times (cheapest non-decreasing): components values per time, one after the other, those
    // of evaluate(t) one at a time, with the dispatch on interpolation done once.
    void evaluate(const double* t, std::size_t count, double* out);
    // The index k of the interval [times[k], times[k+1]) holding t (clamped to the key range). Inline for
    // the sweeps' common case, t in the same interval as before or the next one.
    std::size_t seek(double t) {
        const float* times = track_->times.data();
        const std::size_t n = track_->times.size();
        if (key_ + 3 < n && double(times[key_]) <= t && t < double(times[key_ + 2]))
            return t < double(times[key_ + 1]) ? key_ : ++key_;
        return seekFar(t);
    }

private:
    std::size_t seekFar(double t);
    template <int NC>
    void evaluateLinear(const double* t, std::size_t count, double* out);

    const Track* track_;
    std::size_t key_ = 0;
    // The slerp arc of the last rotation interval used: upsampling evaluates it many times.
    std::size_t arcKey_ = std::size_t(-1);
    SlerpArc arc_;
};

// Derivative with respect to time of a CUBICSPLINE track's component-wise spline at t (un-normalized).
void cubicDerivative(const Track& track, double t, double* out);

}  // namespace retime
