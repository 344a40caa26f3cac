#include "retime/impl/metric.hpp"

#include "core/pointer_targets.hpp"

namespace retime {

double score(Metric m, std::size_t n, const double* a, const double* b) {
    switch (m) {
        case Metric::Chord: return scoreOf<Metric::Chord>(n, a, b);
        case Metric::Distance: return scoreOf<Metric::Distance>(n, a, b);
        case Metric::MaxAbs: return scoreOf<Metric::MaxAbs>(n, a, b);
        case Metric::Ratio: return scoreOf<Metric::Ratio>(n, a, b);
    }
    return 0.0;
}

ChannelMetric metricOf(TargetPath path, const std::string& pointer, bool rotation) {
    if (rotation) return {Metric::Chord, "degrees", ToleranceKind::Rotation, 1.0};
    switch (path) {
        case TargetPath::Scale: return {Metric::Ratio, "ratio", ToleranceKind::Scale, 0.0};
        case TargetPath::Weights: return {Metric::MaxAbs, "absolute", ToleranceKind::Weights, 0.0};
        case TargetPath::Pointer: break;
        default: return {Metric::Distance, "units", ToleranceKind::Translation, 0.0};
    }
    // A pointer: by the kind of value its target holds (pointer_targets.hpp); values of a target the table
    // does not list are compared as a distance between what is stored.
    const auto match = matchPointer(pointer);
    if (!match) return {Metric::Distance, "units", ToleranceKind::Translation, 0.0};
    // A node's own properties by pointer are measured as their plain channels are.
    if (match->target->pattern == "/nodes/{}/scale") return metricOf(TargetPath::Scale, "", false);
    if (match->target->pattern == "/nodes/{}/translation") return metricOf(TargetPath::Translation, "", false);
    const char* unit = deviationUnit(*match->target);
    switch (match->target->kind) {
        case ValueKind::Quaternion: return {Metric::Chord, "degrees", ToleranceKind::Rotation, 1.0};
        case ValueKind::Angle: return {Metric::Distance, unit, ToleranceKind::Radians, kDegreesPerRadian};
        case ValueKind::Weights: return {Metric::MaxAbs, unit, ToleranceKind::Weights, 0.0};
        case ValueKind::Colour:
        case ValueKind::Factor: return {Metric::MaxAbs, unit, ToleranceKind::Weights, 0.0};
        case ValueKind::Direction:
        case ValueKind::Position: return {Metric::Distance, unit, ToleranceKind::Translation, 0.0};
    }
    return {Metric::Distance, unit, ToleranceKind::Translation, 0.0};
}

ChannelMetric metricOf(const Track& t) { return metricOf(t.path, t.pointer, t.rotation && t.components == 4); }

}  // namespace retime
