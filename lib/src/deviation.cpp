#include "retime/deviation.hpp"

#include <algorithm>
#include <cmath>

#include "retime/evaluate.hpp"
#include "retime/rotation.hpp"

namespace retime {

namespace {

// Per-sample work is a monotone score of the difference; only the worst one becomes an angle or a
// distance at the end (the grid has many samples, the trigonometry is needed once).
double score(const Track& tr, const double* s, const double* o) {
    const int n = tr.components;
    if (tr.rotation && n == 4) {
        // Squared chord between the unit quaternions on the same side: angle = 4 asin(chord / 2).
        double ns = s[0] * s[0] + s[1] * s[1] + s[2] * s[2] + s[3] * s[3];
        double no = o[0] * o[0] + o[1] * o[1] + o[2] * o[2] + o[3] * o[3];
        double is = ns > 0 ? 1.0 / std::sqrt(ns) : 0.0, io = no > 0 ? 1.0 / std::sqrt(no) : 0.0;
        double dot = (s[0] * o[0] + s[1] * o[1] + s[2] * o[2] + s[3] * o[3]) * is * io;
        if (dot < 0) io = -io;
        double chord2 = 0;
        for (int c = 0; c < 4; ++c) chord2 += (s[c] * is - o[c] * io) * (s[c] * is - o[c] * io);
        return chord2;
    }
    double worst = 0.0;
    switch (tr.path) {
        case TargetPath::Scale:
            for (int c = 0; c < n; ++c)
                worst = std::max(worst, std::abs(s[c]) > 1e-12 ? std::abs(o[c] / s[c] - 1.0) : std::abs(o[c] - s[c]));
            return worst;
        case TargetPath::Weights:
            for (int c = 0; c < n; ++c) worst = std::max(worst, std::abs(o[c] - s[c]));
            return worst;
        default:
            for (int c = 0; c < n; ++c) worst += (o[c] - s[c]) * (o[c] - s[c]);
            return worst;  // squared distance
    }
}

double fromScore(const Track& tr, double score) {
    if (tr.rotation && tr.components == 4)
        return 4.0 * std::asin(std::min(1.0, 0.5 * std::sqrt(score))) * 180.0 / M_PI;
    if (tr.path == TargetPath::Scale || tr.path == TargetPath::Weights) return score;
    return std::sqrt(score);
}

}  // namespace

Deviation measureDeviation(const Track& source, const Track& output, const TimeMap& map, int subdivisions) {
    Deviation dev;
    if (output.keyCount() == 0 || source.keyCount() == 0) return dev;
    const double outLo = output.startTime(), outHi = output.endTime();
    const double srcLo = map.toSource(outLo), srcHi = map.toSource(outHi);
    const std::size_t nc = std::size_t(source.components);
    std::vector<double> s(nc), o(nc);
    Cursor srcCursor(source), outCursor(output);
    double worst = 0.0;

    auto sample = [&](double t) {  // t on the output timeline
        srcCursor.evaluate(std::clamp(map.toSource(t), srcLo, srcHi), s.data());
        outCursor.evaluate(t, o.data());
        double d = score(source, s.data(), o.data());
        // A NaN must never compare as small: it counts as the worst possible difference.
        if (std::isnan(d)) d = INFINITY;
        if (d > worst) worst = d, dev.atTime = t;
    };

    // Merge the two key sequences on the output timeline, and sample each gap between merged points.
    std::size_t i = 0, j = 0;
    while (i < source.keyCount() && double(source.times[i]) < srcLo) ++i;
    double prev = outLo;
    sample(prev);
    while (true) {
        double nextSrc = i < source.keyCount() && double(source.times[i]) <= srcHi ? map.toOutput(source.times[i]) : INFINITY;
        double nextOut = j < output.keyCount() ? double(output.times[j]) : INFINITY;
        double next = std::min(nextSrc, nextOut);
        if (!std::isfinite(next)) break;
        if (nextSrc == next) ++i;
        if (nextOut == next) ++j;
        next = std::clamp(next, outLo, outHi);
        if (next <= prev) continue;
        for (int k = 1; k <= subdivisions; ++k) sample(prev + (next - prev) * k / (subdivisions + 1));
        sample(next);
        prev = next;
    }
    dev.max = fromScore(source, worst);
    return dev;
}

}  // namespace retime
