#include "retime/impl/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "retime/impl/rotation.hpp"
#include "core/kernels.hpp"
#include "core/slerp_inline.hpp"

namespace retime {
namespace {

constexpr int kMaxComponents = 64;  // stack scratch; larger (many morph targets) falls back to the heap

// Index k of the interval [times[k], times[k+1]) holding t; t past the ends is clamped by the caller.
std::size_t findInterval(const std::vector<float>& times, double t) {
    auto it = std::upper_bound(times.begin(), times.end(), t, [](double v, float key) { return v < double(key); });
    std::size_t k = std::size_t(it - times.begin());
    return k == 0 ? 0 : k - 1;
}

void copyKey(const Track& tr, std::size_t key, double* out) {
    const float* v = tr.value(key);
    for (int c = 0; c < tr.components; ++c) out[c] = v[c];
}

void normalize4(double* q) {
    double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (n > 0.0)
        for (int c = 0; c < 4; ++c) q[c] /= n;
}

using kernels::ArcCache;
using kernels::linearInside;
using kernels::linearInsideAt;

// Evaluate inside interval k (times[k] <= t <= times[k+1]) or clamp outside the key range.
void evaluateAt(const Track& tr, std::size_t k, double t, double* out, ArcCache cache = {nullptr, nullptr}) {
    const std::size_t n = tr.keyCount();
    if (n == 0) {
        std::fill(out, out + tr.components, 0.0);
        return;
    }
    if (t <= double(tr.times[0])) return copyKey(tr, 0, out);
    if (t >= double(tr.times[n - 1])) return copyKey(tr, n - 1, out);
    const double t0 = tr.times[k], t1 = tr.times[k + 1];
    if (t == t0 || tr.interpolation == Interpolation::Step) return copyKey(tr, k, out);
    if (tr.interpolation == Interpolation::Linear) return linearInside(tr, k, t, out, cache);
    const double td = t1 - t0;
    const kernels::CubicSegment seg = kernels::cubicSegment(tr, k);
    kernels::hermiteValue(std::size_t(tr.components), (t - t0) / td, td, seg.v0, seg.b0, seg.a1, seg.v1, out);
    if (tr.rotation && tr.components == 4) normalize4(out);
}

template <class F>
void withScratch(int n, F&& f) {
    if (n <= kMaxComponents) {
        double tmp[kMaxComponents];
        f(tmp);
    } else {
        std::vector<double> tmp(static_cast<std::size_t>(n));
        f(tmp.data());
    }
}

}  // namespace

void evaluate(const Track& tr, double t, double* out) {
    evaluateAt(tr, tr.keyCount() > 1 ? findInterval(tr.times, t) : 0, t, out);
}

void evaluate(const Track& tr, double t, float* out) {
    withScratch(tr.components, [&](double* tmp) {
        evaluate(tr, t, tmp);
        for (int c = 0; c < tr.components; ++c) out[c] = float(tmp[c]);
    });
}

std::size_t Cursor::seekFar(double t) {
    const std::vector<float>& times = track_->times;
    const std::size_t n = times.size();
    if (n < 2) return key_ = 0;
    if (key_ >= n - 1 || t < double(times[key_])) {
        key_ = findInterval(times, t);
    } else {
        // Forward walk; a long jump (downsampling by a large factor) switches to binary search.
        std::size_t steps = 0;
        while (key_ + 2 < n && t >= double(times[key_ + 1])) {
            ++key_;
            if (++steps == 16) {
                key_ = findInterval(times, t);
                break;
            }
        }
    }
    return key_ = std::min(key_, n - 2);
}

void Cursor::evaluate(double t, double* out) { evaluateAt(*track_, seek(t), t, out, {&arcKey_, &arc_}); }

// LINEAR rotations (NC 4) and vectors (NC 3): evaluateAt's steps in its order, the dispatch on
// interpolation and component count once per call.
template <int NC>
void Cursor::evaluateLinear(const double* t, std::size_t count, double* out) {
    const Track& tr = *track_;
    const std::size_t n = tr.keyCount();
    const double first = tr.times[0], last = tr.times[n - 1];
    auto copy = [&](std::size_t key) {
        const float* v = tr.value(key);
        for (int c = 0; c < NC; ++c) out[c] = v[c];
    };
    for (std::size_t j = 0; j < count; ++j, out += NC) {
        const double s = t[j];
        if (s <= first) {
            copy(0);
            continue;
        }
        if (s >= last) {
            copy(n - 1);
            continue;
        }
        const std::size_t k = seek(s);
        if (s == double(tr.times[k])) copy(k);
        else linearInside<NC == 3 ? 3 : 0>(tr, k, s, out, {&arcKey_, &arc_});
    }
}

bool Cursor::playsIntervals() const {
    const Track& tr = *track_;
    const std::size_t n = tr.keyCount(), nc = std::size_t(tr.components);
    return n >= 2 && tr.interpolation == Interpolation::Linear && (nc == 3 || nc == 4) && (nc == 4) == tr.rotation &&
           double(tr.times[0]) < double(tr.times[n - 1]);
}

void Cursor::findIntervals(const double* t, std::size_t count, KeyIntervals& out) {
    const Track& tr = *track_;
    if (tr.keyCount() < 2 || !(double(tr.times.front()) < double(tr.times.back())))
        throw std::logic_error("Cursor::findIntervals needs two keys, the first before the last");
    const double first = tr.times.front(), last = tr.times.back();
    out.where.resize(count), out.key.resize(count), out.u.resize(count);
    for (std::size_t j = 0; j < count; ++j) {
        const double s = t[j];
        out.key[j] = 0, out.u[j] = 0.0;
        if (s < first) {
            out.where[j] = KeyIntervals::Before;
        } else if (s >= last) {
            out.where[j] = KeyIntervals::AtOrAfterLast;
        } else {
            const std::size_t k = seek(s);
            const double t0 = tr.times[k], t1 = tr.times[k + 1];
            out.key[j] = k;
            out.where[j] = s == t0 ? KeyIntervals::AtKey : KeyIntervals::Inside;
            out.u[j] = (s - t0) / (t1 - t0);
        }
    }
}

// evaluateLinear's cases by where each time lies: before the first key or on it (first < last, so a time
// at or after the last is after the first), at or after the last, on a key, inside.
template <int NC>
void Cursor::evaluateLinear(const KeyIntervals& iv, std::size_t count, double* out) {
    const Track& tr = *track_;
    const std::size_t n = tr.keyCount();
    auto copy = [&](std::size_t key) {
        const float* v = tr.value(key);
        for (int c = 0; c < NC; ++c) out[c] = v[c];
    };
    for (std::size_t j = 0; j < count; ++j, out += NC) {
        switch (iv.where[j]) {
            case KeyIntervals::Before: copy(0); break;
            case KeyIntervals::AtOrAfterLast: copy(n - 1); break;
            case KeyIntervals::AtKey: copy(iv.key[j]); break;
            case KeyIntervals::Inside:
                linearInsideAt<NC == 3 ? 3 : 0>(tr, iv.key[j], iv.u[j], out, {&arcKey_, &arc_});
                break;
        }
    }
}

void Cursor::evaluate(const KeyIntervals& intervals, std::size_t count, double* out) {
    // (playsIntervals() is the caller's to check once: it reads both end times, far in memory in a big sweep)
    if (intervals.where.size() < count || (track_->components != 3 && track_->components != 4))
        throw std::logic_error("Cursor::evaluate: the track does not play by these intervals");
    if (track_->components == 4) evaluateLinear<4>(intervals, count, out);
    else evaluateLinear<3>(intervals, count, out);
}

void Cursor::evaluate(const double* t, std::size_t count, double* out) {
    const Track& tr = *track_;
    const std::size_t n = tr.keyCount(), nc = std::size_t(tr.components);
    if (n < 2 || tr.interpolation != Interpolation::Linear || (nc != 3 && nc != 4) || (nc == 4) != tr.rotation) {
        for (std::size_t j = 0; j < count; ++j) evaluateAt(tr, seek(t[j]), t[j], out + j * nc, {&arcKey_, &arc_});
        return;
    }
    if (nc == 4) evaluateLinear<4>(t, count, out);
    else evaluateLinear<3>(t, count, out);
}

void Cursor::evaluate(double t, float* out) {
    withScratch(track_->components, [&](double* tmp) {
        evaluate(t, tmp);
        for (int c = 0; c < track_->components; ++c) out[c] = float(tmp[c]);
    });
}

void cubicDerivative(const Track& tr, double t, double* out) {
    const int nc = tr.components;
    std::fill(out, out + nc, 0.0);
    const std::size_t n = tr.keyCount();
    if (n < 2 || tr.interpolation != Interpolation::CubicSpline) return;
    std::size_t k = findInterval(tr.times, t);
    if (k >= n - 1) k = n - 2;
    const double t0 = tr.times[k], t1 = tr.times[k + 1], td = t1 - t0;
    const double u = std::clamp((t - t0) / td, 0.0, 1.0);
    const kernels::CubicSegment seg = kernels::cubicSegment(tr, k);
    double d[4];  // d/du of the basis; divided by td for d/dt
    kernels::hermiteBasisDerivative(u, d);
    for (int c = 0; c < nc; ++c)
        out[c] = (d[0] * seg.v0[c] + d[2] * seg.v1[c]) / td + d[1] * seg.b0[c] + d[3] * seg.a1[c];
}

}  // namespace retime
