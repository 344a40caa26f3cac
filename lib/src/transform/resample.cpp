#include "retime/impl/resample.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "retime/error.hpp"
#include "retime/impl/evaluate.hpp"
#include "retime/format.hpp"
#include "retime/impl/rotation.hpp"
#include "core/kernels.hpp"
#include "core/slerp_inline.hpp"

namespace retime {

static bool positiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

RetimePlan planRetime(const Clip& clip, const RetimeOptions& o) {
    return planRetime(clip.startTime(), clip.endTime(), o);
}

RetimePlan planRetime(double start, double end, const RetimeOptions& o) {
    if (o.speed && o.duration)
        throw Error(ExitCode::Usage, "", "`timing.speed` and `timing.duration` exclude each other");
    if (o.speed && !positiveFinite(*o.speed)) throw Error(ExitCode::Usage, "", "speed must be a positive number");
    if (o.duration && !positiveFinite(*o.duration))
        throw Error(ExitCode::Usage, "", "duration must be a positive number of seconds");
    RetimePlan plan;
    plan.rate = o.rate;
    double a = o.trimStart.value_or(start), b = o.trimEnd.value_or(end);
    if (o.trimStart || o.trimEnd) {
        if (!std::isfinite(a) || !std::isfinite(b) || !(a < b)) throw Error(ExitCode::Usage, "", "trim range is empty");
        if (!(a < end) || !(b > start))
            throw Error(ExitCode::Usage, "",
                        "trim range " + formatNumber(a) + ":" + formatNumber(b) + " lies outside the clip (" +
                            formatNumber(start) + " to " + formatNumber(end) + " s)");
        a = std::max(a, start);
        b = std::min(b, end);
    }
    plan.sourceStart = a;
    plan.sourceEnd = b;
    plan.map.shift = (o.trimStart && !o.keepTrimTimes) ? a : 0.0;
    if (o.speed) plan.map.speed = *o.speed;
    if (o.duration) plan.map.speed = b > a ? (b - a) / *o.duration : 1.0;
    return plan;
}

double estimateOutputKeys(double start, double end, std::size_t sourceKeys, const RetimePlan& plan) {
    const double lo = std::clamp(start, plan.sourceStart, plan.sourceEnd),
                 hi = std::clamp(end, plan.sourceStart, plan.sourceEnd);
    const double outLo = plan.map.toOutput(lo), outHi = plan.map.toOutput(hi);
    constexpr double kFloatMax = 3.4028234663852886e38;
    if (!std::isfinite(outLo) || !std::isfinite(outHi) || std::abs(outLo) > kFloatMax || std::abs(outHi) > kFloatMax)
        return INFINITY;
    if (!plan.rate) return double(sourceKeys) + 2.0;  // source keys plus the two cut points
    return (outHi - outLo) * plan.rate->fps() + 3.0;
}

std::vector<float> frameGrid(double outStart, double outEnd, const FrameRate& rate) {
    if (!(std::abs(outEnd * rate.fps()) < 4503599627370496.0) ||
        !(std::abs(outStart * rate.fps()) < 4503599627370496.0))
        throw Error(ExitCode::Usage, "",
                    "output times reach frame numbers beyond 2^52, where they are no longer exact");
    std::vector<float> times;
    // Room for the whole grid up front (within reason: a huge request is refused by its caller's key limit).
    times.reserve(std::size_t(std::clamp((outEnd - outStart) * rate.fps() + 3.0, 1.0, double(1 << 22))));
    const float first = float(outStart), last = float(outEnd);
    times.push_back(first);
    if (last > first) {
        // Grid points closer than 1e-4 frame to an end would make a sliver interval: the end key stands in.
        const double tol = 1e-4 * rate.frameTime(1);
        std::int64_t k = std::int64_t(std::floor(outStart * rate.fps())) - 1;
        for (;; ++k) {
            double t = rate.frameTime(k);
            if (t <= outStart + tol) continue;
            if (t >= outEnd - tol) break;
            float f = float(t);
            if (f > times.back() && f < last) times.push_back(f);
        }
        times.push_back(last);
    }
    return times;
}

namespace {

// The source range this track covers inside the plan, and its ends on the output timeline.
struct Span {
    double lo, hi;  // source time
    float outLo, outHi;
};

Span spanOf(const Track& src, const RetimePlan& plan) {
    Span s;
    s.lo = std::clamp(src.startTime(), plan.sourceStart, plan.sourceEnd);
    s.hi = std::clamp(src.endTime(), plan.sourceStart, plan.sourceEnd);
    s.outLo = float(plan.map.toOutput(s.lo));
    s.outHi = float(plan.map.toOutput(s.hi));
    return s;
}

// Source time of an output key: exact at the ends, otherwise mapped from the float time the file holds.
double sourceTimeOf(float outTime, const Span& span, const TimeMap& map) {
    if (outTime == span.outLo) return span.lo;
    if (outTime == span.outHi) return span.hi;
    return map.toSource(double(outTime));
}

Track emptyLike(const Track& src, Interpolation interp) {
    Track out;
    out.node = src.node;
    out.path = src.path;
    out.pointer = src.pointer;
    out.components = src.components;
    out.rotation = src.rotation;
    out.sourceSampler = src.sourceSampler;
    out.interpolation = interp;
    return out;
}

void finishValue(const Track& tr, double* v, float* out) {
    if (tr.rotation && tr.components == 4) {
        // Slerp results are unit to double precision already; raw keys (quantized ones) may not be.
        double n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3];
        if (std::abs(n2 - 1.0) > 1e-12 && n2 > 0.0) {
            const double inv = slerp_inline::inverseNorm(n2);
            for (int c = 0; c < 4; ++c) v[c] *= inv;
        }
    }
    for (int c = 0; c < tr.components; ++c) out[c] = float(v[c]);
}

// The interval [times[k], times[k+1]) holding t, first < t < last, walked forward from the previous
// sample's k (sweeps go forward; a step back searches). Cursor::seek finds the same k (the last key at or
// before t, times strictly increasing), but its out-of-line walk was a call per sample when downsampling,
// a tenth of a --no-measure run at 120 -> 30 fps.
inline std::size_t forwardInterval(const float* times, std::size_t n, std::size_t k, double t) {
    if (t < double(times[k]))
        k = std::size_t(std::upper_bound(times, times + n, t, [](double v, float key) { return v < double(key); }) -
                        times) -
            1;
    while (k + 2 < n && t >= double(times[k + 1])) ++k;
    return k;
}

// The walk both LINEAR sweeps share: each output time to its source time; before the first key, from the
// last key on and at a key, that key copied; inside an interval, `inside` evaluates it.
template <int N, class CopyKey, class Inside>
void sweepLinear(const Track& src, const RetimePlan& plan, const Span& span, Track& out, CopyKey&& copyKey,
                 Inside&& inside) {
    const std::size_t n = src.keyCount();
    const float* times = src.times.data();
    const double first = times[0], last = times[n - 1];
    float* dst = out.values.data();
    std::size_t k = 0;
    for (std::size_t i = 0; i < out.times.size(); ++i, dst += N) {
        const double t = sourceTimeOf(out.times[i], span, plan.map);
        if (t <= first) {
            copyKey(0, dst);
            continue;
        }
        if (t >= last) {
            copyKey(n - 1, dst);
            continue;
        }
        k = forwardInterval(times, n, k, t);  // first < t < last: times[k] <= t < times[k + 1]
        if (t == double(times[k])) {
            copyKey(k, dst);
            continue;
        }
        inside(k, t, dst);
    }
}

// LINEAR vectors of three (translations, scales): Cursor::evaluate's values through finishValue (a
// copied key as stored, a lerp in double rounded to float) without its block buffer and calls.
void sampleLinearVectors(const Track& src, const RetimePlan& plan, const Span& span, Track& out) {
    sweepLinear<3>(
        src, plan, span, out,
        [&](std::size_t key, float* dst) {
            const float* v = src.value(key);
            dst[0] = v[0], dst[1] = v[1], dst[2] = v[2];
        },
        [&](std::size_t k, double t, float* dst) {
            double v[3];
            kernels::linearInside<3>(src, k, t, v);
            dst[0] = float(v[0]), dst[1] = float(v[1]), dst[2] = float(v[2]);
        });
}

// LINEAR rotations, the hot loop of resampling: the values Cursor and finishValue give (a test holds
// them bit-identical) without the generic evaluator's dispatch per key, and without the norm check on
// slerp results, which are unit to double precision already; copied keys still go through finishValue.
void sampleLinearRotations(const Track& src, const RetimePlan& plan, const Span& span, Track& out) {
    std::size_t arcKey = std::size_t(-1);
    SlerpArc arc;
    sweepLinear<4>(
        src, plan, span, out,
        [&](std::size_t key, float* dst) {  // finishValue for a rotation, spelled out
            const float* v = src.value(key);
            const double n2 = double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2] + double(v[3]) * v[3];
            const double inv = std::abs(n2 - 1.0) > 1e-12 && n2 > 0.0 ? slerp_inline::inverseNorm(n2) : 1.0;
            for (int c = 0; c < 4; ++c) dst[c] = inv == 1.0 ? v[c] : float(double(v[c]) * inv);
        },
        [&](std::size_t k, double t, float* dst) {
            double q[4] = {};  // written whole (a rotation track), which the compiler cannot see
            kernels::linearInside(src, k, t, q, {&arcKey, &arc});
            dst[0] = float(q[0]), dst[1] = float(q[1]), dst[2] = float(q[2]), dst[3] = float(q[3]);
        });
}

// frameGrid(lo, hi, rate), made once per thread for a run of channels that share it: the channels of a
// clip mostly span the same range, and remaking the grid for each was a twentieth of a --no-measure run.
// A copy of the same floats, so nothing depends on which thread resampled which channel.
const std::vector<float>& sharedGrid(float lo, float hi, const FrameRate& rate) {
    struct Last {
        bool made = false;
        float lo = 0, hi = 0;
        FrameRate rate;
        std::vector<float> times;
    };
    static thread_local Last last;
    if (!last.made || last.lo != lo || last.hi != hi || last.rate.num != rate.num || last.rate.den != rate.den) {
        last.made = false;  // stays so if frameGrid throws
        last.times = frameGrid(lo, hi, rate);
        last.lo = lo, last.hi = hi, last.rate = rate, last.made = true;
    }
    return last.times;
}

Track sampleOnGrid(const Track& src, const RetimePlan& plan, const Span& span) {
    Track out = emptyLike(src, src.interpolation == Interpolation::Step ? Interpolation::Step : Interpolation::Linear);
    out.times = sharedGrid(span.outLo, span.outHi, *plan.rate);  // one key when the range collapses in float
    const int nc = src.components;
    out.values.resize(out.times.size() * std::size_t(nc));
    if (src.rotation && nc == 4 && src.interpolation == Interpolation::Linear) {
        sampleLinearRotations(src, plan, span, out);
        return out;
    }
    if (!src.rotation && nc == 3 && src.interpolation == Interpolation::Linear && src.keyCount() >= 2) {
        sampleLinearVectors(src, plan, span, out);
        return out;
    }
    // A block of keys at a time: the cursor's block evaluation dispatches on interpolation once.
    constexpr std::size_t kBlock = 256;
    Cursor cursor(src);
    std::vector<double> at(kBlock), v(kBlock * std::size_t(nc));
    for (std::size_t first = 0; first < out.times.size(); first += kBlock) {
        const std::size_t m = std::min(kBlock, out.times.size() - first);
        for (std::size_t j = 0; j < m; ++j) at[j] = sourceTimeOf(out.times[first + j], span, plan.map);
        cursor.evaluate(at.data(), m, v.data());
        for (std::size_t j = 0; j < m; ++j)
            finishValue(src, v.data() + j * std::size_t(nc), out.values.data() + (first + j) * std::size_t(nc));
    }
    return out;
}

// A CUBICSPLINE rotation cut inside a segment has a non-unit spline value at the cut, which glTF does not
// allow as a key. Each segment with such an end is replaced by the spline of s(t) f(t), with s linear from
// 1/|f| at one end to 1/|f| at the other: the same direction everywhere (players normalize), unit values
// at the keys. The Hermite data of s f at an end: value s f, tangent s' f + s f'. Only the cut segments
// change; the cubic fit of the quartic s f differs from it by what the deviation report then measures.
void normalizeCubicCuts(Track& t) {
    const std::size_t n = t.keyCount();
    std::vector<double> sigma(n, 1.0);
    bool any = false;
    for (std::size_t k = 0; k < n; ++k) {
        const float* v = t.value(k);
        const double len =
            std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2] + double(v[3]) * v[3]);
        if (len > 0 && std::abs(len - 1.0) > 1e-7) sigma[k] = 1.0 / len, any = true;
    }
    if (!any) return;
    std::vector<float> v = t.values;  // the original Hermite data, read while t.values is rewritten
    auto at = [&](std::size_t k, int element, int c) {
        return double(v[(3 * k + std::size_t(element)) * 4 + std::size_t(c)]);
    };
    for (std::size_t k = 0; k + 1 < n; ++k) {
        if (sigma[k] == 1.0 && sigma[k + 1] == 1.0) continue;
        const double slope = (sigma[k + 1] - sigma[k]) / (double(t.times[k + 1]) - double(t.times[k]));
        for (int c = 0; c < 4; ++c) {
            t.values[(3 * k + 2) * 4 + std::size_t(c)] = float(slope * at(k, 1, c) + sigma[k] * at(k, 2, c));
            t.values[(3 * (k + 1)) * 4 + std::size_t(c)] =
                float(slope * at(k + 1, 1, c) + sigma[k + 1] * at(k + 1, 0, c));
        }
    }
    for (std::size_t k = 0; k < n; ++k)
        if (sigma[k] != 1.0)
            for (int c = 0; c < 4; ++c) t.values[(3 * k + 1) * 4 + std::size_t(c)] = float(sigma[k] * at(k, 1, c));
}

// Keeps the source keys inside the span, mapped; adds exact keys at cut points.
Track keepKeys(const Track& src, const RetimePlan& plan, const Span& span) {
    Track out = emptyLike(src, src.interpolation);
    const int nc = src.components;
    const bool cubic = src.interpolation == Interpolation::CubicSpline;
    const std::size_t stride = std::size_t(nc) * (cubic ? 3 : 1);
    std::vector<double> v(static_cast<std::size_t>(nc)), d(static_cast<std::size_t>(nc));
    const double speed = plan.map.speed;

    // Copies source key k, its tangents rescaled: d/dt' = speed * d/dt.
    auto pushKey = [&](std::size_t k, float outTime) {
        out.times.push_back(outTime);
        const float* p = src.values.data() + k * stride;
        out.values.insert(out.values.end(), p, p + stride);
        if (cubic && speed != 1.0)
            for (std::size_t e = out.values.size() - stride, i = 0; i < std::size_t(nc); ++i)
                out.values[e + i] *= float(speed), out.values[e + 2 * nc + i] *= float(speed);
    };
    auto pushCut = [&](double srcTime, float outTime) {
        auto it = std::lower_bound(src.times.begin(), src.times.end(), srcTime,
                                   [](float key, double t) { return double(key) < t; });
        if (it != src.times.end() && double(*it) == srcTime)
            return pushKey(std::size_t(it - src.times.begin()), outTime);
        if (it == src.times.begin()) return pushKey(0, outTime);  // clamped: outside the track's own keys
        if (it == src.times.end()) return pushKey(src.keyCount() - 1, outTime);
        out.times.push_back(outTime);
        std::size_t at = out.values.size();
        out.values.resize(at + stride);
        evaluate(src, srcTime, v.data());
        if (!cubic) return finishValue(src, v.data(), out.values.data() + at);
        // A split Hermite segment stays exact with tangents equal to the spline's derivative at the cut and
        // the raw (un-normalized) spline value as the key, so both pieces trace the original curve.
        cubicDerivative(src, srcTime, d.data());
        const std::size_t k = std::size_t(it - src.times.begin()) - 1;  // srcTime is strictly inside [k, k+1]
        const double t0 = src.times[k], td = double(src.times[k + 1]) - t0;
        const kernels::CubicSegment seg = kernels::cubicSegment(src, k);
        kernels::hermiteValue(std::size_t(nc), (srcTime - t0) / td, td, seg.v0, seg.b0, seg.a1, seg.v1,
                              v.data());  // the raw spline value
        float* dst = out.values.data() + at;
        for (int c = 0; c < nc; ++c) {
            dst[c] = float(d[c] * speed);
            dst[nc + c] = float(v[std::size_t(c)]);
            dst[2 * nc + c] = float(d[c] * speed);
        }
    };

    pushCut(span.lo, span.outLo);
    for (std::size_t k = 0; k < src.keyCount(); ++k) {
        double t = src.times[k];
        if (!(t > span.lo && t < span.hi)) continue;
        float ot = float(plan.map.toOutput(t));
        if (ot > out.times.back() && ot < span.outHi) pushKey(k, ot);
    }
    if (span.outHi > out.times.back()) pushCut(span.hi, span.outHi);
    if (cubic && src.rotation && nc == 4) normalizeCubicCuts(out);
    return out;
}

}  // namespace

Track retimeTrack(const Track& src, const RetimePlan& plan) {
    if (src.keyCount() == 0) return emptyLike(src, src.interpolation);
    Span span = spanOf(src, plan);
    return plan.rate ? sampleOnGrid(src, plan, span) : keepKeys(src, plan, span);
}

}  // namespace retime
