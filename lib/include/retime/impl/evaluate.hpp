#pragma once
// glTF 2.0 sampler evaluation. Before the first key and after the last the value is clamped. At a key time
// the key's own value is returned exactly. LINEAR rotations slerp on the short arc; CUBICSPLINE is the
// component-wise Hermite spline with tangents scaled by the key interval, rotations normalized after.
#include <cstddef>
#include <vector>

#include "retime/impl/rotation.hpp"
#include "retime/impl/track.hpp"

namespace retime {

// Writes track.components floats. Random access: binary search for the key interval.
void evaluate(const Track& track, double t, float* out);
void evaluate(const Track& track, double t, double* out);

// Where a block of times falls among one track's keys: before the first key, at or after the last, on
// key `key`, or inside interval `key` at fraction `u` (as (t - t_k) / (t_k+1 - t_k)). Found once by one
// cursor, they serve every track with the same key times (most channels of a clip share one sampler
// input, or one output grid), which then skips the search and the division.
struct KeyIntervals {
    enum Where : unsigned char { Before, AtOrAfterLast, AtKey, Inside };
    std::vector<Where> where;
    std::vector<std::size_t> key;
    std::vector<double> u;
};

// For sweeps with non-decreasing t: remembers the interval, so a sweep costs O(keys + samples).
// Going backwards still works (it searches again), it just is not cheap.
class Cursor {
public:
    explicit Cursor(const Track& track) : track_(&track) {}
    // Whether evaluate(intervals, ...) plays this track: LINEAR, of three components or a rotation's
    // four, with at least two keys and the first before the last.
    bool playsIntervals() const;
    // The intervals of `count` times (at least two keys, the first before the last).
    void findIntervals(const double* t, std::size_t count, KeyIntervals& out);
    // evaluate(t, count, out) where `intervals` are those of t in a track with this track's key times
    // (playsIntervals()): the same values, bit for bit.
    void evaluate(const KeyIntervals& intervals, std::size_t count, double* out);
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
    // The interval the last seek found.
    std::size_t key() const { return key_; }

private:
    std::size_t seekFar(double t);
    template <int NC>
    void evaluateLinear(const double* t, std::size_t count, double* out);
    template <int NC>
    void evaluateLinear(const KeyIntervals& intervals, std::size_t count, double* out);

    const Track* track_;
    std::size_t key_ = 0;
    // The slerp arc of the last rotation interval used: upsampling evaluates it many times.
    std::size_t arcKey_ = std::size_t(-1);
    SlerpArc arc_;
};

// Derivative with respect to time of a CUBICSPLINE track's component-wise spline at t (un-normalized).
void cubicDerivative(const Track& track, double t, double* out);

}  // namespace retime
