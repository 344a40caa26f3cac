#pragma once
// Frame rates as exact ratios, so that frame k lands at k * den / num computed from integers; and how a
// clip's output time relates to its source time (resample.hpp's time model): what retiming resolves to, and
// what measuring plays the source by.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace retime {

struct FrameRate {
    std::int64_t num = 0;  // frames ...
    std::int64_t den = 1;  // ... per this many seconds
    double fps() const { return double(num) / double(den); }
    double frameTime(std::int64_t k) const { return double(k) * double(den) / double(num); }
    std::string toString() const;  // "30", "30000/1001"
};

// Accepts an integer ("24"), a ratio ("30000/1001") or a decimal ("12.5"). A decimal that is an NTSC rate
// written to its usual digits (29.97, 23.976, 59.94, 47.952, 119.88: N*1000/1001 for integer N, matching to
// the digits given) becomes that exact ratio. Returns nothing for zero, negative or malformed text.
std::optional<FrameRate> parseFrameRate(std::string_view text);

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
