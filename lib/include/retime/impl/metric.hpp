#pragma once
// What "how far apart" means for a channel's values: the one place every stage asks (the deviation
// figures, reduction, constant collapse, quantization bounds, the report's units and the gates). By
// target: a node rotation, or a KHR_animation_pointer quaternion, is an angle between rotations (degrees,
// compared through the chord |a - (+-b)|, which grows with the angle); a translation, or a pointer value
// that is a place or a plain number, is a distance; a scale is a ratio (max over components of
// |b / a - 1|, absolute where a ~ 0); morph weights, and pointer colours and factors, are the largest
// component difference; an angle in radians (texture rotation, camera fov) is a scalar difference whose
// unit is radians. Each kind takes its tolerance from Tolerances (reduce.hpp) in the same unit.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include "retime/impl/track.hpp"

namespace retime {

enum class Metric { Chord, Distance, MaxAbs, Ratio };

// Which of the tolerances (reduce.hpp) bounds a channel.
enum class ToleranceKind { Rotation, Translation, Scale, Weights, Radians };

struct ChannelMetric {
    Metric metric = Metric::Distance;
    const char* unit = "units";  // of a difference: "degrees", "units", "ratio", "absolute", "radians", ...
    ToleranceKind tolerance = ToleranceKind::Translation;
    double degreesPerUnit = 0.0;  // an angle: a difference times this is degrees (what --max-error gates); else 0
    bool angle() const { return degreesPerUnit > 0.0; }
};

ChannelMetric metricOf(const Track& track);
// The same from what a report keeps of a channel.
ChannelMetric metricOf(TargetPath path, const std::string& pointer, bool rotation);

constexpr double kDegreesPerRadian = 180.0 / M_PI;

// Rotations: the chord between unit quaternions and the rotation angle in degrees, both ways.
inline double degreesOfChord(double chord) { return 4.0 * std::asin(std::min(1.0, 0.5 * chord)) * kDegreesPerRadian; }
inline double chordOfDegrees(double degrees) { return 2.0 * std::sin(degrees / kDegreesPerRadian / 4.0); }

// The difference of two values (n components; quaternions x, y, z, w) in the metric's monotone score:
// the chord for rotations, the unit's value otherwise. Inline: the deviation sweeps call it per key.
template <Metric M>
inline double scoreOf(std::size_t n, const double* a, const double* b) {
    if constexpr (M == Metric::Chord) {
        const double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
        const double sign = dot < 0 ? -1.0 : 1.0;
        double c2 = 0.0;
        for (int c = 0; c < 4; ++c) c2 += (a[c] - sign * b[c]) * (a[c] - sign * b[c]);
        return std::sqrt(c2);
    } else if constexpr (M == Metric::Distance) {
        double d2 = 0.0;
        for (std::size_t c = 0; c < n; ++c) d2 += (b[c] - a[c]) * (b[c] - a[c]);
        return std::sqrt(d2);
    } else if constexpr (M == Metric::MaxAbs) {
        double w = 0.0;
        for (std::size_t c = 0; c < n; ++c) w = std::max(w, std::abs(b[c] - a[c]));
        return w;
    } else {
        double w = 0.0;
        for (std::size_t c = 0; c < n; ++c)
            w = std::max(w, std::abs(a[c]) > 1e-12 ? std::abs(b[c] / a[c] - 1.0) : std::abs(b[c] - a[c]));
        return w;
    }
}
double score(Metric m, std::size_t n, const double* a, const double* b);
// A score in the metric's unit (degrees for a chord).
inline double fromScore(Metric m, double s) { return m == Metric::Chord ? degreesOfChord(s) : s; }
inline double toScore(Metric m, double value) { return m == Metric::Chord ? chordOfDegrees(value) : value; }

// How far `b` is from the reference `a`, in the metric's unit.
inline double difference(const ChannelMetric& m, std::size_t n, const double* a, const double* b) {
    return fromScore(m.metric, score(m.metric, n, a, b));
}

}  // namespace retime
