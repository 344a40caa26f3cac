#include "retime/deviation.hpp"

#include <algorithm>
#include <cmath>

#include "retime/evaluate.hpp"
#include "retime/rotation.hpp"

namespace retime {

static double difference(const Track& tr, const double* s, const double* o) {
    const int n = tr.components;
    if (tr.rotation && n == 4) {
        Quat a = fromXYZW(s[0], s[1], s[2], s[3]), b = fromXYZW(o[0], o[1], o[2], o[3]);
        double la = std::sqrt(glm::dot(a, a)), lb = std::sqrt(glm::dot(b, b));
        if (la > 0) a = a / la;
        if (lb > 0) b = b / lb;
        return angleBetween(a, b) * 180.0 / M_PI;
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
            return std::sqrt(worst);
    }
}

Deviation measureDeviation(const Track& source, const Track& output, const TimeMap& map, int subdivisions) {
    Deviation dev;
    if (output.keyCount() == 0 || source.keyCount() == 0) return dev;
    const double outLo = output.startTime(), outHi = output.endTime();
    const double srcLo = map.toSource(outLo), srcHi = map.toSource(outHi);
    const std::size_t nc = std::size_t(source.components);
    std::vector<double> s(nc), o(nc);
    Cursor srcCursor(source), outCursor(output);

    auto sample = [&](double t) {  // t on the output timeline
        srcCursor.evaluate(std::clamp(map.toSource(t), srcLo, srcHi), s.data());
        outCursor.evaluate(t, o.data());
        double d = difference(source, s.data(), o.data());
        if (d > dev.max) dev.max = d, dev.atTime = t;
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
    return dev;
}

}  // namespace retime
