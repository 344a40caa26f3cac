#include "retime/impl/reduce.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "retime/impl/metric.hpp"
#include "retime/impl/rotation.hpp"

namespace retime {

namespace {

bool isQuat(const Track& t) { return t.rotation && t.components == 4; }

Quat keyQuat(const Track& t, std::size_t k) { return fromXYZW(t.value(k)); }

// Chord between unit quaternions on the same side, the monotone stand-in for their angle.
double chord(const Quat& a, const Quat& b) {
    const double dot = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
    const Quat d = dot < 0 ? a + b : a - b;
    return std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z + d.w * d.w);
}

// How far `value` is from the track's key `key`, in the channel's metric (the key is the reference).
double differenceToKey(const ChannelMetric& m, std::size_t n, const double* value, const float* key) {
    double k[16];
    for (std::size_t c = 0; c < n && c < 16; ++c) k[c] = key[c];
    return score(m.metric, n, k, value);
}

Quat unit(const Quat& q) { return glm::normalize(q); }

class Reducer {
public:
    Reducer(const Track& t, double tolerance)
        : t_(t), metric_(metricOf(t)), n_(t.keyCount()), nc_(std::size_t(t.components)), quat_(isQuat(t)) {
        if (quat_) {
            tolerance_ = chordOfDegrees(tolerance);
            keys_.resize(n_);
            for (std::size_t k = 0; k < n_; ++k) keys_[k] = unit(keyQuat(t, k));
            // turn rate of each of the track's own arcs, for the bound between keys
            rates_.assign(n_, 0.0);
            for (std::size_t k = 0; k + 1 < n_ && t.interpolation == Interpolation::Linear; ++k)
                rates_[k] = rate(keys_[k], keys_[k + 1], double(t.times[k + 1]) - double(t.times[k]));
        } else {
            tolerance_ = tolerance;
        }
        scratch_.resize(nc_);
    }

    // Whether one segment from key i to key j stands in for the keys between within the tolerance.
    bool fits(std::size_t i, std::size_t j) {
        if (j <= i + 1) return true;
        const double ti = t_.times[i], tj = t_.times[j], span = tj - ti;
        if (t_.interpolation == Interpolation::Step) {
            for (std::size_t m = i + 1; m < j; ++m)
                if (!(difference(t_.value(i), m) <= tolerance_)) return false;
            return true;
        }
        if (quat_) {
            const Quat a = keys_[i];
            Quat b = keys_[j];
            const double dot = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
            if (std::abs(dot) < 1e-6) return false;  // half a turn: a runtime could go either way
            if (dot < 0) b = -b;
            const SlerpArc arc(a, b);
            const double wo = 2.0 * arc.angle() / span;
            double prev = 0.0;  // the segment meets the track exactly at key i
            for (std::size_t m = i + 1; m <= j; ++m) {
                double e = 0.0;
                if (m < j) {
                    const Quat q = arc.at((double(t_.times[m]) - ti) / span);
                    e = chord(q, keys_[m]);
                }
                // Between keys m-1 and m both curves turn at constant rates: the difference peaks at the ends
                // up to the second-order factor of deviation.hpp.
                const double w = double(t_.times[m]) - double(t_.times[m - 1]), ws = rates_[m - 1];
                const double q = 1.0 - (ws * ws + wo * wo) * w * w / 32.0;
                if (!(q > 0.5) || !(std::max(prev, e) <= tolerance_ * std::sqrt(q))) return false;
                prev = e;
            }
            return true;
        }
        const float* a = t_.value(i);
        const float* b = t_.value(j);
        for (std::size_t m = i + 1; m < j; ++m) {
            const double u = (double(t_.times[m]) - ti) / span;
            for (std::size_t c = 0; c < nc_; ++c) scratch_[c] = double(a[c]) + (double(b[c]) - double(a[c])) * u;
            if (!(differenceToKey(metric_, nc_, scratch_.data(), t_.value(m)) <= tolerance_)) return false;
        }
        return true;
    }

    std::vector<std::size_t> keep() {
        std::vector<std::size_t> kept{0};
        std::size_t i = 0;
        while (i + 1 < n_) {
            // Farthest reach from i: double the span while it fits, then bisect between the last fit and
            // the first miss. Every accepted segment was checked, whatever the shape of the track.
            std::size_t ok = i + 1, miss = n_;
            for (std::size_t step = 2;; step *= 2) {
                const std::size_t j = std::min(i + step, n_ - 1);
                if (!fits(i, j)) {
                    miss = j;
                    break;
                }
                ok = j;
                if (j == n_ - 1) break;
            }
            while (miss < n_ && miss - ok > 1) {
                const std::size_t mid = ok + (miss - ok) / 2;
                if (fits(i, mid)) ok = mid;
                else miss = mid;
            }
            kept.push_back(ok);
            i = ok;
        }
        return kept;
    }

private:
    static double rate(const Quat& a, const Quat& b, double w) {
        return w > 0 ? 4.0 * asinSmall(std::min(1.0, 0.5 * chord(a, b))) / w : 0.0;
    }
    double difference(const float* held, std::size_t m) {
        if (quat_) return chord(unit(fromXYZW(held)), keys_[m]);
        for (std::size_t c = 0; c < nc_; ++c) scratch_[c] = held[c];
        return differenceToKey(metric_, nc_, scratch_.data(), t_.value(m));
    }

    const Track& t_;
    ChannelMetric metric_;
    std::size_t n_, nc_;
    bool quat_;
    double tolerance_ = 0.0;
    std::vector<Quat> keys_;
    std::vector<double> rates_, scratch_;
};

}  // namespace

double Tolerances::of(const Track& t) const {
    switch (metricOf(t).tolerance) {
        case ToleranceKind::Rotation: return rotationDegrees;
        case ToleranceKind::Radians: return rotationDegrees / kDegreesPerRadian;
        case ToleranceKind::Scale: return scale;
        case ToleranceKind::Weights: return weights;
        case ToleranceKind::Translation: return translation;
    }
    return translation;
}

double valueDifference(const Track& t, const float* a, const float* b) {
    if (isQuat(t)) return angleBetween(fromXYZW(a), fromXYZW(b)) * kDegreesPerRadian;
    std::vector<double> x(a, a + t.components);
    return differenceToKey(metricOf(t), std::size_t(t.components), x.data(), b);
}

bool isConstant(const Track& t, double tolerance) {
    for (std::size_t k = 1; k < t.keyCount(); ++k)
        if (!(valueDifference(t, t.value(k), t.value(0)) <= tolerance)) return false;
    return true;
}

Track reduceTrack(const Track& t, double tolerance) {
    if (t.keyCount() < 3 || t.interpolation == Interpolation::CubicSpline) return t;
    Reducer r(t, tolerance);
    const std::vector<std::size_t> kept = r.keep();
    Track out = t;
    const std::size_t nc = std::size_t(t.components);
    out.times.resize(kept.size());
    out.values.resize(kept.size() * nc);
    for (std::size_t i = 0; i < kept.size(); ++i) {
        out.times[i] = t.times[kept[i]];
        std::copy_n(t.value(kept[i]), nc, out.values.begin() + std::ptrdiff_t(i * nc));
    }
    return out;
}

}  // namespace retime
