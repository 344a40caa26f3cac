#pragma once
// How a clip's output time relates to its source time (resample.hpp's time model): what retiming
// resolves to, and what measuring plays the source by.
#include <optional>

#include "retime/impl/rate.hpp"

namespace retime {

struct TimeMap {
    double shift = 0.0;
    double speed = 1.0;
    double toSource(double t) const { return shift + t * speed; }
    double toOutput(double s) const { return (s - shift) / speed; }
};

// What one clip's retime resolves to: the mapping and the kept source range.
struct RetimePlan {
    TimeMap map;
    double sourceStart = 0.0;  // kept source range, inside the clip's range
    double sourceEnd = 0.0;
    std::optional<FrameRate> rate;
};

}  // namespace retime
