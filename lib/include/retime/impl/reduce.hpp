#pragma once
// Error-bounded key removal: as few keys as possible while the curve through the kept keys, played as the
// spec plays it (slerp for rotations), stays within a tolerance of the track's own curve.
#include "retime/impl/track.hpp"

namespace retime {

// Tolerances in the report's units, by the channel's metric (metric.hpp): rotation degrees (angle between
// rotations; pointer angles in radians take it converted), translation and pointer places scene units
// (distance), scale a ratio (|reduced / kept - 1|), weights (and pointer colours and factors) absolute.
struct Tolerances {
    double rotationDegrees = 0.01;
    double translation = 1e-5;  // the pipeline's default is 1e-5 of the scene's bounding-box diagonal
    double scale = 1e-5;
    double weights = 1e-4;
    double of(const Track& t) const;  // the one that applies to the track
};

// Keeps the first and last keys, and of the others as few as the greedy search finds (from each kept
// key, the farthest key that a single segment can reach within `tolerance`), so the kept keys are a
// subset of the track's keys and its ends never move. A segment is accepted only if the difference to
// the track's curve is within tolerance at every key it spans and, by the straight-curve bound of
// deviation.hpp, between them; a rotation segment never spans half a turn or more (so no runtime can go
// the long way). LINEAR and STEP tracks; others are returned unchanged. Hemispheres are not touched.
Track reduceTrack(const Track& track, double tolerance);

// True when every key is within `tolerance` of the first: the channel holds one value.
bool isConstant(const Track& track, double tolerance);

// The difference of two values of a track's kind, in its tolerance's unit (b is the reference).
double valueDifference(const Track& track, const float* a, const float* b);

}  // namespace retime
