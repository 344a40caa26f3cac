#include "retime/impl/deviation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

#include "retime/impl/metric.hpp"
#include "retime/impl/rotation.hpp"
#include "core/kernels.hpp"
#include "core/slerp_inline.hpp"

namespace retime {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// One curve as seen from the output timeline: track time s = shift + speed * t, clamped to [lo, hi].
// Values and bounds are given per key interval k ([times[k], times[k+1]]; a one-key track has one
// interval, a constant): what a gap needs, since inside a gap each curve stays in one interval.
class Side {
public:
    // `player`: a LINEAR rotation interpolated as three.js does (kernels::slerpFlat on the stored keys),
    // its direction compared (see DeviationSearch::out).
    Side(const Track& tr, double shift, double speed, double lo, double hi, bool player = false)
        : tr_(tr),
          shift_(shift),
          speed_(speed),
          lo_(lo),
          hi_(hi),
          nc_(std::size_t(tr.components)),
          quat_(tr.rotation && tr.components == 4),
          player_(player && quat_ && tr.interpolation == Interpolation::Linear),
          dlo_(nc_),
          dhi_(nc_),
          vlo_(nc_),
          vhi_(nc_) {}

    bool player() const { return player_; }

    std::size_t keys() const { return tr_.keyCount(); }
    std::size_t components() const { return nc_; }
    double trackTime(double t) const { return std::clamp(shift_ + speed_ * t, lo_, hi_); }
    double keyTime(std::size_t k) const { return tr_.times[k]; }
    // The interval starting at key k (the last one for the last key).
    std::size_t intervalFrom(std::size_t k) const { return keys() < 2 ? 0 : std::min(k, keys() - 2); }
    // The interval holding track time s: [t_k, t_k+1) from the right (`left` false), (t_k, t_k+1] from
    // the left, so that a time on a key belongs to the interval after it, or before it.
    std::size_t intervalAt(double s, bool left = false) {
        if (keys() < 2) return 0;
        // Sweeps go forward: walk from the last answer, searching only on a long jump or going back.
        const std::vector<float>& t = tr_.times;
        std::size_t k = walk_;
        auto inside = [&](std::size_t i) {
            return left ? (double(t[i]) < s && s <= double(t[i + 1])) : (double(t[i]) <= s && s < double(t[i + 1]));
        };
        for (int steps = 0; steps < 8 && k + 1 < t.size(); ++steps, ++k)
            if (inside(k)) return walk_ = k;
        walk_ = search(s, left);
        return walk_;
    }

    std::size_t search(double s, bool left) const {
        auto it = left ? std::lower_bound(tr_.times.begin(), tr_.times.end(), s,
                                          [](float key, double v) { return double(key) < v; })
                       : std::upper_bound(tr_.times.begin(), tr_.times.end(), s,
                                          [](double v, float key) { return v < double(key); });
        std::size_t k = std::size_t(it - tr_.times.begin());
        return intervalFrom(k == 0 ? 0 : k - 1);
    }

    // The value at output time t, inside interval k (clamped to it, so a time a rounding beyond the
    // interval's end gives the end's value as a player at that key would show it).
    void value(std::size_t k, double t, double* out) {
        const double s = trackTime(t);
        if (keys() < 2) return key(0, out);
        const double t0 = tr_.times[k], t1 = tr_.times[k + 1];
        if (s <= t0 || tr_.interpolation == Interpolation::Step) return key(k, out);
        if (s >= t1) return key(k + 1, out);
        interior(k, s, t0, t1, out);
    }

    // value() for a LINEAR (or one-key) curve of plain values: the straight sweep's inner loop, with NC
    // components (NC 0: as many as the track has).
    template <std::size_t NC = 0>
    void straightValue(std::size_t k, double t, double* out) const {
        const std::size_t nc = NC ? NC : nc_;
        const double s = trackTime(t);
        const float* a;
        if (keys() < 2) a = tr_.value(0);
        else if (s <= double(tr_.times[k])) a = tr_.value(k);
        else if (s >= double(tr_.times[k + 1])) a = tr_.value(k + 1);
        else return kernels::linearInside < NC == 3 ? 3 : 0 > (tr_, k, s, out);
        for (std::size_t c = 0; c < nc; ++c) out[c] = a[c];
    }

    void interior(std::size_t k, double s, double t0, double t1, double* out) {
        if (player_) {
            kernels::slerpFlat(tr_.value(k), tr_.value(k + 1), (s - t0) / (t1 - t0), out);
            return normalize(out);
        }
        if (tr_.interpolation == Interpolation::Linear) return kernels::linearInside(tr_, k, s, out, {&arcKey_, &arc_});
        const kernels::CubicSegment seg = kernels::cubicSegment(tr_, k);
        kernels::hermiteValue(nc_, (s - t0) / (t1 - t0), t1 - t0, seg.v0, seg.b0, seg.a1, seg.v1, out);
        if (quat_) normalize(out);
    }

    // Bounds over interval k, per output second: the derivative's range per component (dlo, dhi), the
    // value's range per component (vlo, vhi) and, for rotations, the world angular velocity (for slerp
    // arcs, which turn at a constant rate about a fixed world axis) or a bound on its length.
    void prepare(std::size_t k) {
        if (k == prepared_) return;
        prepared_ = k;
        omegaExact_ = true;
        omega_ = glm::dvec3(0.0);
        omegaMax_ = 0.0;
        if (keys() < 2 || tr_.interpolation == Interpolation::Step) {
            const float* v = tr_.value(keys() < 2 ? 0 : k);
            for (std::size_t c = 0; c < nc_; ++c) dlo_[c] = dhi_[c] = 0.0, vlo_[c] = vhi_[c] = v[c];
            return;
        }
        const double td = double(tr_.times[k + 1]) - double(tr_.times[k]);
        const float* v0 = tr_.value(k);
        const float* v1 = tr_.value(k + 1);
        if (tr_.interpolation == Interpolation::Linear) {
            for (std::size_t c = 0; c < nc_; ++c) {
                dlo_[c] = dhi_[c] = (double(v1[c]) - double(v0[c])) / td * speed_;
                vlo_[c] = std::min(v0[c], v1[c]), vhi_[c] = std::max(v0[c], v1[c]);
            }
            if (quat_) {
                // r = b conj(a) turns a into b about a fixed world axis: the arc's angular velocity is
                // axis * 2 theta / td, with sin(theta) = |vec(r)|. (Keys are unit to float precision.)
                const Quat a = fromXYZW(v0);
                Quat b = fromXYZW(v1);
                if (a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w < 0) b = -b;
                const Quat r = b * glm::conjugate(a);
                const glm::dvec3 v(r.x, r.y, r.z);
                const double sinTheta = glm::length(v);
                const double rate = 2.0 * speed_ / td;
                omega_ = sinTheta > 1e-300 ? v * (asinSmall(std::min(1.0, sinTheta)) / sinTheta * rate) : v * rate;
                omegaMax_ = glm::length(omega_);
                if (player_) omegaExact_ = false, omegaMax_ = 2.0 * playerSpeed(v0, v1) * speed_ / td * (1.0 + 1e-9);
            }
            return;
        }
        prepareCubic(k, tr_.times[k], tr_.times[k + 1]);
    }

    bool cubic() const { return keys() >= 2 && tr_.interpolation == Interpolation::CubicSpline; }

    // sin^2 of half the turn over LINEAR rotation interval k: |vec(b conj(a))|^2 = |a|^2 |b|^2 - dot^2 for
    // unit keys (widened for float keys), and the interval's length.
    double sinSquared(std::size_t k, double* td) const {
        const float* a = tr_.value(k);
        const float* b = tr_.value(k + 1);
        double dot = 0.0;
        for (int c = 0; c < 4; ++c) dot += double(a[c]) * b[c];
        *td = double(tr_.times[k + 1]) - double(tr_.times[k]);
        return std::max(0.0, (1.0 + 1e-6) - dot * dot);
    }

    // |angular velocity| of a rotation's interval k per output second (0 for STEP and constants): all the
    // endpoint bound of straight rotation gaps needs.
    double turnRate(std::size_t k) {
        return rate_.get(k, [&] {
            if (keys() < 2 || tr_.interpolation != Interpolation::Linear) return 0.0;
            double td;
            const double s2 = sinSquared(k, &td);
            return 2.0 * asinSmall(std::min(1.0, std::sqrt(s2))) / td * speed_;
        });
    }

    // An upper bound of turnRate(k)^2 without its square root and arcsine (asin x <= x pi / 2 on [0, 1]):
    // enough to show most gaps cannot hold a new maximum.
    double turnRateSquaredAbove(std::size_t k) {
        return rateBound_.get(k, [&] {
            if (keys() < 2 || tr_.interpolation != Interpolation::Linear) return 0.0;
            double td;
            const double s2 = std::min(1.0, sinSquared(k, &td));
            const double perSecond = speed_ / td;
            return M_PI * M_PI * s2 * perSecond * perSecond * (1.0 + 1e-12);
        });
    }

    // CUBICSPLINE bounds over track times [s0, s1] inside interval k: the Bezier control points of that
    // piece of the Hermite segment bound its values (convex hull) and its derivative, 3 (P[i+1] - P[i]),
    // by the same property one degree down. Smaller pieces give tighter bounds, so refinement recomputes
    // them per piece.
    void prepareCubic(std::size_t k, double s0, double s1) {
        prepared_ = std::size_t(-1);  // the interval-wide bounds are no longer the ones held
        omegaExact_ = false;
        const double t0 = tr_.times[k], td = double(tr_.times[k + 1]) - t0;
        const double u0 = std::clamp((s0 - t0) / td, 0.0, 1.0), u1 = std::clamp((s1 - t0) / td, 0.0, 1.0);
        const double span = u1 - u0;
        const float* v0 = tr_.value(k);
        const float* b0 = v0 + nc_;
        const float* v1 = tr_.value(k + 1);
        const float* a1 = v1 - nc_;
        auto basis = [](double u, double* h, double* d) {
            kernels::hermiteBasis(u, h), kernels::hermiteBasisDerivative(u, d);
        };
        double h0[4], d0[4], h1[4], d1[4];
        basis(u0, h0, d0);
        basis(u1, h1, d1);
        double dmax2 = 0.0, dots[4] = {0, 0, 0, 0}, nmid = 0.0;
        const double perSecond = span > 0 ? speed_ / (span * td) : 0.0;
        for (std::size_t c = 0; c < nc_; ++c) {
            const double w[4] = {v0[c], td * b0[c], v1[c], td * a1[c]};
            const double f0 = h0[0] * w[0] + h0[1] * w[1] + h0[2] * w[2] + h0[3] * w[3];
            const double f1 = h1[0] * w[0] + h1[1] * w[1] + h1[2] * w[2] + h1[3] * w[3];
            const double g0 = d0[0] * w[0] + d0[1] * w[1] + d0[2] * w[2] + d0[3] * w[3];
            const double g1 = d1[0] * w[0] + d1[1] * w[1] + d1[2] * w[2] + d1[3] * w[3];
            const double p[4] = {f0, f0 + span / 3.0 * g0, f1 - span / 3.0 * g1, f1};
            vlo_[c] = std::min({p[0], p[1], p[2], p[3]}), vhi_[c] = std::max({p[0], p[1], p[2], p[3]});
            double d[3];
            for (int i = 0; i < 3; ++i) d[i] = 3.0 * (p[i + 1] - p[i]) * perSecond;
            dlo_[c] = std::min({d[0], d[1], d[2]}), dhi_[c] = std::max({d[0], d[1], d[2]});
            const double m = std::max(std::abs(dlo_[c]), std::abs(dhi_[c]));
            dmax2 += m * m;
            const double mid = p[0] + p[3];
            for (int i = 0; i < 4; ++i) dots[i] += p[i] * mid;
            nmid += mid * mid;
        }
        if (quat_) {
            // |d/dt (f / |f|)| <= |f'| / |f|, and |f| >= min_i <P_i, n> for the unit n between the ends;
            // the rotation turns twice as fast as the unit quaternion moves.
            const double minProjection =
                nmid > 0 ? std::min({dots[0], dots[1], dots[2], dots[3]}) / std::sqrt(nmid) : 0.0;
            omegaMax_ = minProjection > 1e-9 ? 2.0 * std::sqrt(dmax2) / minProjection : kInf;
        }
    }

    const std::vector<double>& dlo() const { return dlo_; }
    const std::vector<double>& dhi() const { return dhi_; }
    const std::vector<double>& vlo() const { return vlo_; }
    const std::vector<double>& vhi() const { return vhi_; }
    bool omegaExact() const { return omegaExact_; }
    const glm::dvec3& omega() const { return omega_; }
    double omegaMax() const { return omegaMax_; }

private:
    // An upper bound, per unit of u, of how fast the direction of slerpFlat(a, b, u) turns (the
    // quaternion's; the rotation turns twice as fast): |d/du (q / |q|)| <= |q'| / |q|. With a.b = cos(theta)
    // and |a|^2 = 1 + alpha, |b|^2 = 1 + beta, the slerp weights w give |q|^2 = 1 + alpha wa^2 + beta wb^2
    // and |q'|^2 = theta^2 + alpha wa'^2 + beta wb'^2, where wa, wb <= 1 and wa'^2 + wb'^2 <= 2 (theta /
    // sin theta)^2. A lerp moves by |b - a| per unit u, at a length of at least sqrt(min(|a|^2, |b|^2, a.b)).
    static double playerSpeed(const float* a, const float* b) {
        if (a[0] == b[0] && a[1] == b[1] && a[2] == b[2] && a[3] == b[3]) return 0.0;
        double na = 0.0, nb = 0.0, dot = 0.0, diff = 0.0;
        for (int c = 0; c < 4; ++c) na += double(a[c]) * a[c], nb += double(b[c]) * b[c], dot += double(a[c]) * b[c];
        const double sign = dot < 0 ? -1.0 : 1.0;
        for (int c = 0; c < 4; ++c) diff += (double(a[c]) - sign * b[c]) * (double(a[c]) - sign * b[c]);
        dot = std::abs(dot);
        if (dot < kernels::kPlayerLerpFrom) {
            const double theta = std::acos(dot), ratio = theta / std::sin(theta);
            const double grow = std::max({na - 1.0, nb - 1.0, 0.0}), shrink = std::min({na - 1.0, nb - 1.0, 0.0});
            return std::sqrt((theta * theta + 2.0 * grow * ratio * ratio) / (1.0 + shrink));
        }
        return std::sqrt(diff / std::min({na, nb, dot}));
    }
    void key(std::size_t k, double* out) const {
        const float* v = tr_.value(k);
        for (std::size_t c = 0; c < nc_; ++c) out[c] = v[c];
        if (quat_) normalize(out);
    }
    static void normalize(double* q) {
        const double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
        // every source key passes here: inverseNorm avoids the square root for keys unit to float precision
        const double inv = n2 > 0 ? slerp_inline::inverseNorm(n2) : 1.0;
        for (int c = 0; c < 4; ++c) q[c] *= inv;
    }
    const SlerpArc& arcFor(std::size_t k) {
        if (arcKey_ != k)
            arc_ = slerp_inline::arcBetween(fromXYZW(tr_.value(k)), fromXYZW(tr_.value(k + 1))), arcKey_ = k;
        return arc_;
    }

    const Track& tr_;
    double shift_, speed_, lo_, hi_;
    std::size_t nc_;
    bool quat_, player_;
    std::size_t arcKey_ = std::size_t(-1), prepared_ = std::size_t(-1);
    SlerpArc arc_;
    bool omegaExact_ = true;
    glm::dvec3 omega_{0.0};
    double omegaMax_ = 0.0;
    // A value of the last interval asked for (sweeps ask for the same one in a row).
    struct LastInterval {
        std::size_t key = std::size_t(-1);
        double value = 0.0;
        template <class F>
        double get(std::size_t k, F&& compute) {
            if (k != key) key = k, value = compute();
            return value;
        }
    };
    LastInterval rate_, rateBound_;
    std::size_t walk_ = 0;
    std::vector<double> dlo_, dhi_, vlo_, vhi_;
};

// Largest |d/dt score| inside a gap where the two sides are in the intervals they were prepared for.
// `scoreBound` is an upper bound of the score on the gap (used by the rotation bound, which grows with
// the angle between the two).
double lipschitz(Metric m, const Side& s, const Side& o, double scoreBound, double width) {
    const std::size_t n = s.components();
    auto diffBound = [&](std::size_t c) {
        return std::max(std::abs(s.dhi()[c] - o.dlo()[c]), std::abs(s.dlo()[c] - o.dhi()[c]));
    };
    switch (m) {
        case Metric::Chord: {
            // chord = 2 sin(e / 4) for the angle e between the rotations, so |chord'| <= |e'| / 2; and
            // |e'| <= |w_s - R(d) w_o| <= |w_s - w_o| + |w_o| e for the world angular velocities w.
            const double loose = s.omegaMax() + o.omegaMax();
            if (!s.omegaExact() || !o.omegaExact()) return 0.5 * loose;
            const double rel = glm::length(s.omega() - o.omega()), wo = o.omegaMax();
            const double c = std::min(scoreBound, std::sqrt(2.0));
            const double angle = 2.0 * c + 0.25 * c * c * c;  // >= 4 asin(c / 2) on [0, sqrt 2]
            // The angle itself grows inside the gap by at most |e'| * width / 2 beyond the ends' bound.
            const double denom = 1.0 - wo * width * 0.5;
            const double tight = denom > 0.1 ? (rel + wo * angle) / denom : kInf;
            return 0.5 * std::min(loose, tight);
        }
        case Metric::Distance: {
            double l2 = 0.0;
            for (std::size_t c = 0; c < n; ++c) l2 += diffBound(c) * diffBound(c);
            return std::sqrt(l2);
        }
        case Metric::MaxAbs: {
            double l = 0.0;
            for (std::size_t c = 0; c < n; ++c) l = std::max(l, diffBound(c));
            return l;
        }
        case Metric::Ratio: {
            // r = o / s - 1: r' = (o' - s') / s - r s' / s, so |r'| <= (|o' - s'| + R |s'|) / |s| with R the
            // bound on |r| in the gap, itself at most the ends' bound plus |r'| width / 2. Where s may come
            // near 0 the score switches to |o - s|: no bound, the gap is sampled instead.
            double l = 0.0;
            for (std::size_t c = 0; c < n; ++c) {
                if (s.vlo()[c] <= 1e-12 && s.vhi()[c] >= -1e-12) return kInf;
                const double smin = std::min(std::abs(s.vlo()[c]), std::abs(s.vhi()[c]));
                const double dsm = std::max(std::abs(s.dlo()[c]), std::abs(s.dhi()[c]));
                const double denom = 1.0 - dsm * width / (2.0 * smin);
                if (denom < 0.1) return kInf;
                l = std::max(l, (diffBound(c) + scoreBound * dsm) / smin / denom);
            }
            return l;
        }
    }
    return kInf;
}

// A stretch of time inside which each curve stays in one interval. Its bound on the score is either the
// Lipschitz tent over its ends, or, where both curves are straight (LINEAR or constant) and `curvature`
// is set (>= 0), max(ea, eb) / sqrt(1 - curvature * width^2) (see DeviationSearch::setBound).
struct Gap {
    double a, b, ea, eb, lipschitz, curvature;
    std::size_t ks, ko;
};

// The search for the largest score between a source curve and its output (see measureDeviation): the two
// sides, the largest score so far and its time, and the steps the two sweeps share (scoring a time,
// bounding a gap, bisecting it). One object rather than one body so that each step has a name and a
// length a reader can check; the steps share the running maximum, which is what makes pruning work.
struct DeviationSearch {
    DeviationSearch(const Track& s, const Track& o, const TimeMap& m)
        : source(s),
          output(o),
          map(m),
          metric(metricOf(s).metric),
          outLo(o.startTime()),
          outHi(o.endTime()),
          src(sourceSide(s, m, outLo, outHi)),
          out(o, 0.0, 1.0, outLo, outHi, o.storage != ValueStorage::Float),
          nc(std::size_t(s.components)),
          sv(nc),
          ov(nc),
          cubicSides(src.cubic() || out.cubic()),
          straightChord(!cubicSides && metric == Metric::Chord),
          arcs(straightChord && !out.player()),
          speed(std::abs(m.speed) > 0 ? std::abs(m.speed) : 1.0),
          stepping(s.interpolation == Interpolation::Step || o.interpolation == Interpolation::Step),
          no(o.keyCount()),
          nblocks(no > 1 ? no - 1 : 1) {}

    // The source as seen from the output timeline, clamped to the source range the output's span maps to.
    static Side sourceSide(const Track& source, const TimeMap& map, double outLo, double outHi) {
        const double srcLo = map.toSource(outLo), srcHi = map.toSource(outHi);
        return Side(source, map.shift, map.speed, std::min(srcLo, srcHi), std::max(srcLo, srcHi));
    }

    // Two straight curves (LINEAR or constant) in a metric that peaks at a gap's ends on them (distance,
    // largest component, ratio; not rotations) take the shortcut of scoreStraightEnds: the same figure and
    // time. (A NaN score, which finite keys never give, takes the full sweep after all.)
    Deviation run() {
        if (!cubicSides && metric != Metric::Chord && !stepping) {
            if (scoreStraightEnds()) {
                dev.max = fromScore(metric, best);
                return dev;
            }
            best = 0.0, dev = Deviation{};
        }
        sweepBlocks();
        dev.max = fromScore(metric, best);
        return dev;
    }

    // Keeps the largest score and its time: the first of equal maxima, as the sweeps go forward in time.
    void consider(double e, double t) {
        if (std::isnan(e)) e = kInf;  // a NaN never compares as small
        if (e > best) best = e, dev.atTime = t;
    }

    // The score at output time t, the source in interval ks and the output in ko.
    double eval(std::size_t ks, std::size_t ko, double t) {
        src.value(ks, t, sv.data());
        out.value(ko, t, ov.data());
        return straightChord ? scoreOf<Metric::Chord>(4, sv.data(), ov.data())
                             : score(metric, nc, sv.data(), ov.data());
    }

    // How far above the best score a gap's bound may stay and still be left unrefined: the figure's
    // resolution (1e-4 degrees for rotations), or 0.05 % of the best.
    double tolerance() const {
        const double absolute = metric == Metric::Chord ? 0.5 * 1e-4 * M_PI / 180.0 : 1e-9;
        return std::max(absolute, 5e-4 * best);
    }

    // The largest score a gap can hold, from the bound setBound chose for it.
    static double bound(const Gap& h) {
        const double w = h.b - h.a;
        if (h.curvature >= 0) {
            const double e = std::max(h.ea, h.eb), q = 1.0 - h.curvature * w * w;
            return q > 0.5 ? e / std::sqrt(q) : kInf;
        }
        return 0.5 * (h.ea + h.eb) + 0.5 * h.lipschitz * w;
    }

    // Whether a gap's bound cannot beat `limit`, most often decided without the bound's square root:
    // 1 / sqrt(1 - y) <= 1 + y for 0 <= y <= 1/2.
    static bool cannotBeat(const Gap& h, double limit) {
        if (h.curvature >= 0) {
            const double w = h.b - h.a, y = h.curvature * w * w;
            if (y <= 0.5 && std::max(h.ea, h.eb) * (1.0 + y) <= limit) return true;
        }
        return bound(h) <= limit;
    }

    // A gap's bound. Two straight curves: values peak at the gap's ends (curvature 0, exact); rotations
    // turning at constant rates w_s and w_o peak there but for a second-order term: with f = <s, o> =
    // 1 - chord^2 / 2 one finds f'' <= (|w_s|^2 + |w_o|^2) c^2 / 8 for the largest chord c on the gap, so
    // f stays above its chord less that times width^2 / 8, and c <= max(ca, cb) / sqrt(1 - (|w_s|^2 +
    // |w_o|^2) width^2 / 32) (`curvature` holds the (...) / 32). Splines: the Lipschitz tent, with
    // bounds for exactly that piece.
    void setBound(Gap& h) {
        h.curvature = -1.0;
        if (!cubicSides) {
            if (metric != Metric::Chord) {
                h.curvature = 0.0;
                return;
            }
            if (arcs && std::max(h.ea, h.eb) < 1.0) {
                const double ws = src.turnRate(h.ks), wo = out.turnRate(h.ko);
                h.curvature = (ws * ws + wo * wo) / 32.0 * (1.0 + 1e-6);
                return;
            }
        }
        if (src.cubic()) src.prepareCubic(h.ks, src.trackTime(h.a), src.trackTime(h.b));
        else src.prepare(h.ks);
        if (out.cubic()) out.prepareCubic(h.ko, h.a, h.b);
        else out.prepare(h.ko);
        h.lipschitz = lipschitz(metric, src, out, std::max(h.ea, h.eb), h.b - h.a);
    }

    // Bisection of one gap, most promising part first, until no part of it can hold a larger score than
    // `best` plus the tolerance (or, as a guard against a useless bound, a budget of evaluations is spent).
    void refine(const Gap& g) {
        auto lower = [](const Gap& x, const Gap& y) { return bound(x) < bound(y); };
        heap.assign(1, g);
        for (int budget = 4096; !heap.empty() && budget > 0; --budget) {
            std::pop_heap(heap.begin(), heap.end(), lower);
            Gap h = heap.back();
            heap.pop_back();
            if (bound(h) <= best + tolerance()) break;  // the best part cannot win: neither can the rest
            const double width = h.b - h.a;
            if (!(width > 1e-9 * std::max(1.0, std::abs(h.b)))) continue;
            const double m = 0.5 * (h.a + h.b);
            const double em = eval(h.ks, h.ko, m);
            consider(em, m);
            Gap left = h, right = h;
            left.b = m, left.eb = em, right.a = m, right.ea = em;
            if (cubicSides) setBound(left), setBound(right);
            for (const Gap& child : {left, right}) {
                heap.push_back(child);
                std::push_heap(heap.begin(), heap.end(), lower);
            }
        }
    }

    // A gap: both curves in one interval each. Its ends are scored (`ea` known, when given); it is
    // refined unless its bound shows it cannot hold a larger score. Returns the score at b.
    double gap(double a, double b, std::size_t ks, std::size_t ko, double ea) {
        if (std::isnan(ea)) ea = eval(ks, ko, a), consider(ea, a);
        const double eb = eval(ks, ko, b);
        consider(eb, b);
        if (!(b > a)) return eb;
        // Two straight rotations: first the curvature bound from an upper bound of the source's turn rate.
        // Where even that shows the gap cannot hold a larger score, so would the exact one (below).
        if (arcs && std::max(ea, eb) < 1.0) {
            const double wo = out.turnRate(ko), w = b - a;
            const double y = (src.turnRateSquaredAbove(ks) + wo * wo) / 32.0 * (1.0 + 1e-6) * w * w;
            if (y <= 0.5 && std::max(ea, eb) * (1.0 + y) <= best + tolerance()) return eb;
        }
        Gap g{a, b, ea, eb, 0.0, -1.0, ks, ko};
        setBound(g);
        if (g.curvature < 0 && !std::isfinite(g.lipschitz) && !cubicSides) {
            // No bound here (a scale passing through 0): a fine sampling.
            for (int k = 1; k < 16; ++k) {
                const double t = a + (b - a) * k / 16.0;
                consider(eval(ks, ko, t), t);
            }
            return eb;
        }
        if (!cannotBeat(g, best + tolerance())) refine(g);
        return eb;
    }

    // Key times closer than the float32 resolution of the times count as one instant: a source key that
    // close to an output key changes interval together with it (as a player sees two steps there).
    // Only where a curve steps does this matter: continuous curves are compared at the exact times.
    static double ulp(double t) {
        float f = float(std::abs(t));
        std::uint32_t bits;
        std::memcpy(&bits, &f, 4);
        ++bits;
        float next;
        std::memcpy(&next, &bits, 4);
        return double(next) - double(f);
    }
    double eps(double t) const { return stepping ? 4.0 * (ulp(t) + ulp(map.toSource(t)) / speed) : 0.0; }
    // The source interval just after (side > 0) or just before (side < 0) output time t.
    std::size_t sourceInterval(double t, int side) {
        return src.intervalAt(src.trackTime(t + side * eps(t)), side < 0);
    }

    // Two straight curves in a metric that peaks at a gap's ends on them: no gap can be refined, so the
    // sweep of sweepBlocks reduces to scoring the gap ends. Here they are scored in its order, at its
    // intervals, without its bookkeeping. Returns false where a score was NaN (the full sweep decides).
    bool scoreStraightEnds() {
        // Translations and scales have three components: their loops unrolled.
        if (metric == Metric::Distance && nc == 3) return scoreStraightEndsOf<Metric::Distance, 3>();
        if (metric == Metric::Distance) return scoreStraightEndsOf<Metric::Distance, 0>();
        if (metric == Metric::MaxAbs) return scoreStraightEndsOf<Metric::MaxAbs, 0>();
        if (nc == 3) return scoreStraightEndsOf<Metric::Ratio, 3>();
        return scoreStraightEndsOf<Metric::Ratio, 0>();
    }

    // scoreStraightEnds for one metric, with kNC components (0: nc), the metric and width known to the
    // compiler as this is the inner loop of most channels.
    template <Metric kMetric, std::size_t kNC>
    bool scoreStraightEndsOf() {
        bool finite = true;
        double largestSquare = 0.0;  // distance: the largest squared distance so far, whose root is `best`
        auto point = [&](std::size_t ks, std::size_t ko, double t) {
            double fixedS[kNC ? kNC : 1], fixedO[kNC ? kNC : 1];
            double* sp = kNC ? fixedS : sv.data();
            double* op = kNC ? fixedO : ov.data();
            const std::size_t n = kNC ? kNC : nc;
            src.straightValue<kNC>(ks, t, sp);
            out.straightValue<kNC>(ko, t, op);
            if constexpr (kMetric == Metric::Distance) {
                // The root is monotone: a square no larger than the largest one's cannot raise `best`,
                // so only a larger one (or a NaN) is rooted and considered.
                double d2 = 0.0;
                for (std::size_t c = 0; c < n; ++c) d2 += (op[c] - sp[c]) * (op[c] - sp[c]);
                if (d2 <= largestSquare) return;
                largestSquare = d2;
            }
            const double e = scoreOf<kMetric>(n, sp, op);
            finite &= !std::isnan(e);
            consider(e, t);
        };
        bool carried = false;  // the block's start was scored as the end of the block before
        for (std::size_t j = 0; j < nblocks; ++j) {
            const double a = no > 1 ? double(output.times[j]) : outLo;
            const double b = no > 1 ? double(output.times[j + 1]) : outHi;
            if (no > 1 && !(b > a)) {
                carried = false;
                continue;
            }
            const std::size_t ksFirst = sourceInterval(a, +1), ksLast = std::max(ksFirst, sourceInterval(b, -1));
            std::size_t ks = ksFirst;
            bool scoredA = carried;
            for (std::size_t i = ks + 1; i <= ksLast; ++i) {
                const double t = map.toOutput(source.times[i]);
                if (!(t < b)) break;
                if (!(t > a)) continue;
                if (!scoredA) point(ks, j, a), scoredA = true;
                point(ks, j, t);
                ks = src.intervalFrom(i);
            }
            if (!scoredA) point(ksLast, j, a);
            point(ksLast, j, b);
            carried = true;
        }
        return finite;
    }

    // The full sweep: blocks (the output's intervals), split into gaps by the source keys inside them.
    // Where neither curve steps, a block's start is the block before's end, scored there: both curves give
    // the same values at that time from either side (the output its key, the source its key or the same
    // interior point), so the score carries over.
    void sweepBlocks() {
        const bool steps = source.interpolation == Interpolation::Step;
        double blockEnd = NAN;
        for (std::size_t j = 0; j < nblocks; ++j) {
            const double a = no > 1 ? double(output.times[j]) : outLo;
            const double b = no > 1 ? double(output.times[j + 1]) : outHi;
            // Output keys closer than the time resolution step together: the block between them is no time.
            if (no > 1 && !(b - a > eps(b))) {
                blockEnd = NAN;
                continue;
            }
            const std::size_t ksFirst = sourceInterval(a, +1), ksLast = std::max(ksFirst, sourceInterval(b, -1));
            // Source keys strictly inside the block (those within eps of its ends belong to the ends) split it.
            // A gap's end is the next gap's start: its score carries over unless the source steps there.
            std::size_t ks = ksFirst;
            double prev = a, ePrev = stepping ? NAN : blockEnd;
            for (std::size_t i = ks + 1; i <= ksLast; ++i) {
                const double t = map.toOutput(source.times[i]);
                if (!(t < b - eps(b))) break;
                if (!(t > a + eps(a))) continue;
                const double eb = gap(prev, t, ks, j, ePrev);
                ePrev = steps ? NAN : eb;
                prev = t;
                ks = src.intervalFrom(i);
            }
            blockEnd = gap(prev, b, ksLast, j, ePrev);
        }
    }

    const Track& source;
    const Track& output;
    const TimeMap& map;
    const Metric metric;
    const double outLo, outHi;
    Side src;
    // What the figure compares: the source as authored (rotations: the exact slerp of its normalized keys)
    // with the output as played. A rotation's figure is the angle between the two rotations' directions;
    // for an output stored as normalized integers the output's direction is the one three.js plays
    // (slerpFlat on the dequantized keys, whose lengths differ: up to hundredths of a degree for 8-bit
    // keys), with a Lipschitz bound from playerSpeed, as its turn rate is not constant. Float keys are
    // unit to float precision, and there slerpFlat's direction (a normalized lerp below 3.6 degrees per
    // interval) is within 5.9e-5 degrees of the exact slerp's: below the figure's 1e-4 degree resolution,
    // so float outputs keep the exact arcs and their tighter, faster bounds.
    Side out;
    const std::size_t nc;
    std::vector<double> sv, ov;  // the two values at a time, scratch
    const bool cubicSides;
    const bool straightChord;
    const bool arcs;  // two constant-rate arcs: the curvature bound holds
    const double speed;
    const bool stepping;
    // Blocks: the output's intervals, inside which only source keys split time.
    const std::size_t no;
    const std::size_t nblocks;
    double best = 0.0;  // the largest score seen
    Deviation dev;
    std::vector<Gap> heap;  // refine's gaps, kept for the next gap's refinement
};

}  // namespace

Deviation measureDeviation(const Track& source, const Track& output, const TimeMap& map) {
    if (output.keyCount() == 0 || source.keyCount() == 0) return Deviation{};
    return DeviationSearch(source, output, map).run();
}

}  // namespace retime
