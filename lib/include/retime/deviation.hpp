#pragma once
// How far an output curve strays from its source, measured on a dense grid.
#include "retime/resample.hpp"
#include "retime/track.hpp"

namespace retime {

// Units by path: rotation in degrees (angle between the two rotations), translation and pointer values
// in scene units (Euclidean distance), scale as a ratio (max over components of |out/src - 1|, absolute
// where the source component is ~0), weights absolute (max component difference).
struct Deviation {
    double max = 0.0;
    double atTime = 0.0;  // output time of the worst sample
};

// The grid: every source key time inside the plan's range and every output key time (both on the output
// timeline), plus `subdivisions` evenly spaced points inside each gap between them. Linear in keys.
Deviation measureDeviation(const Track& source, const Track& output, const TimeMap& map, int subdivisions = 3);

}  // namespace retime
