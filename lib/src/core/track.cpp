#include "retime/impl/track.hpp"

#include <algorithm>

namespace retime {

const char* toString(Interpolation i) {
    switch (i) {
        case Interpolation::Step: return "STEP";
        case Interpolation::Linear: return "LINEAR";
        case Interpolation::CubicSpline: return "CUBICSPLINE";
    }
    return "?";
}

const char* toString(TargetPath p) {
    switch (p) {
        case TargetPath::Translation: return "translation";
        case TargetPath::Rotation: return "rotation";
        case TargetPath::Scale: return "scale";
        case TargetPath::Weights: return "weights";
        case TargetPath::Pointer: return "pointer";
    }
    return "?";
}

double Clip::startTime() const {
    double t = 0.0;
    bool any = false;
    for (const Track& tr : tracks)
        if (!tr.times.empty()) t = any ? std::min(t, tr.startTime()) : tr.startTime(), any = true;
    return t;
}

double Clip::endTime() const {
    double t = 0.0;
    bool any = false;
    for (const Track& tr : tracks)
        if (!tr.times.empty()) t = any ? std::max(t, tr.endTime()) : tr.endTime(), any = true;
    return t;
}

}  // namespace retime
