#pragma once
// Rotations stored as normalized integers (core glTF 2.0: SHORT or BYTE, normalized), with their error.
#include "retime/impl/track.hpp"

namespace retime {

// Rounds each rotation key (LINEAR or STEP) to `bits` 16 (SHORT) or 8 (BYTE) normalized components. 16
// bits: of the 16 ways to round the four components down or up, among those within quantizationBound(16)
// of the key, the one whose length is nearest to 1 (players such as three.js use a stored quaternion
// without renormalizing it, and its length error then scales the joint). 8 bits: the nearest in angle
// among the combinations within the validator's unit-length slack (one step further when none of the 16
// is). The track then holds the values a reader decodes (c / 32767 or c / 127) and says how it is to be
// stored. Returns the largest angle in degrees between a key and its rounded form, normalized.
double quantizeRotations(Track& track, int bits);

// The largest angle (degrees) that rounding a unit quaternion to `bits` can cost, for any key: what a
// rotation tolerance must leave room for.
double quantizationBound(int bits);

}  // namespace retime
