#pragma once
// q and -q are one rotation, but a runtime interpolating component-wise (nlerp) or one that trusts the
// stored signs goes the long way when consecutive keys sit in opposite hemispheres.
#include "retime/impl/track.hpp"

namespace retime {

// Negates keys so that dot(q[k-1], q[k]) >= 0 for every k; the first key keeps its sign. Only LINEAR and
// STEP rotation tracks: a CUBICSPLINE spline is component-wise, so a flip would change its curve. Returns
// the number of adjacent pairs that had a negative dot product (the sign flips fixed).
int alignHemispheres(Track& track);

// Adjacent pairs with a negative dot product, without changing anything.
int countHemisphereFlips(const Track& track);

}  // namespace retime
