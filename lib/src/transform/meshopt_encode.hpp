#pragma once
// EXT_meshopt_compression on the writing side (internal): the filters' rounding applied to a track, so
// that what is measured is what a reader decodes, and the ATTRIBUTES streams the compressed writer stores.
//
// The QUATERNION filter keeps three components of each key at `bits` bits and rebuilds the fourth, the
// largest, as positive: a decoded key is q or -q, whichever has its largest component >= 0. A channel
// whose aligned keys change the sign of their largest component (a joint swinging past 90 degrees from
// where its largest component was) would decode with hemisphere flips, so such a channel goes through the
// EXPONENTIAL filter instead, which keeps signs. QUATERNION decodes to 16-bit normalized integers, so a
// filtered rotation's values are SHORT values (c / 32767). The EXPONENTIAL filter stores each element
// with a `bits`-bit signed mantissa and one exponent for the element's components (meshoptimizer 0.18
// takes the largest frexp exponent among them, 0 for a zero component); it decodes exactly to m * 2^e,
// floats again. Rounded component by component, an EXPONENTIAL key would be off unit length by up to two
// steps of its grid (5.6e-3 at 8 bits), and a player that composes the node matrix from the raw
// quaternion (three.js) scales the node by the square of that length; so a rotation key is instead the
// grid point nearest it that is unit within kMeshoptUnitSlack (meshoptRotationKey), with more bits where
// the grid has none near enough. Every rotation key either filter writes decodes unit within that slack.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "retime/impl/track.hpp"

namespace retime {

// The defaults are gltfpack's (-ar 12, -at 16, -as 16): a rotation key within 0.08 degrees, a translation
// or scale component within 2^-16 of its vector's largest power of two.
struct MeshoptFilterBits {
    int rotation = 12;  // QUATERNION: 4..16 bits per stored component (EXPONENTIAL rotations: one more)
    int mantissa = 16;  // EXPONENTIAL: 1..23 mantissa bits (translations, scales, morph weights)
};

// Replaces the track's values by what EXT_meshopt_compression's filter for them decodes to and records
// the filter in the track (meshoptFilter, meshoptBits; a QUATERNION rotation's storage becomes Short, an
// EXPONENTIAL one's Float), so that measuring the track measures what a reader plays. Float rotations
// (LINEAR and STEP): QUATERNION, unless the decoded keys would flip hemispheres; then EXPONENTIAL with one
// bit more (about as fine a step), or the fewest more bits at which every key has a grid point unit
// enough (meshoptRotationKey), when that keeps every dot(q[k-1], q[k]) >= 0; else as they are.
// Translations, scales and weights: EXPONENTIAL. Times, rotations already quantized to SHORT or BYTE
// (stored as those integers), CUBICSPLINE rotations and other pointer targets: no filter (stored
// losslessly). Values become a fixed point of encode-then-decode, so the writer encodes them again to the
// same bytes; a channel where that does not hold, or where a key would move further than the filter's
// precision (meshoptRotationBound; an exponent out of range), is stored without the filter. Dropped and
// kept-as-stored tracks are left alone; calling it again changes nothing. Returns the filter.
MeshoptFilter applyMeshoptFilter(Track& track, const MeshoptFilterBits& bits = {});

// The same with the fewest bits (QUATERNION 4..16, then EXPONENTIAL up to 23 mantissa bits for rotations;
// EXPONENTIAL 1..23 for the others) at which no key moves further than `budget` in the channel's metric
// (reduce.hpp's valueDifference: degrees, units, ratio...). Where none does, the values stay as they are
// (no filter, stored losslessly). Since each key is filtered on its own, a track made of some of another's
// keys moves no further than that track did.
MeshoptFilter applyMeshoptFilterWithin(Track& track, double budget);

// Whether the compressed writer stores this track through a filter at all (applyMeshoptFilter's kinds).
bool meshoptFilterApplies(const Track& track);

// The furthest a rotation key moves through the QUATERNION filter at `bits`, in degrees (its three
// components' rounding, the 16-bit output's and the rounds to a fixed point): applyMeshoptFilter keeps no
// key that moved further.
double meshoptRotationBound(int bits);

// A flag on an EXPONENTIAL bit count (Track::meshoptBits): each element's exponent is taken from its
// non-zero components only (meshoptimizer 0.18's encoder counts a zero component as exponent 0, which
// gives a small vector with a zero component the step of a unit one). The decoder is the same; the
// filters that write a vector weigh both rules by the vertex codec's bytes and keep the smaller.
constexpr int kMeshoptExpNonZero = 1 << 8;

// How far off unit length a rotation key written through a filter may decode: what rounding the
// unit-closest key to 16 bits gives (the QUATERNION filter's output), and the validator's 0.00769 far above.
constexpr double kMeshoptUnitSlack = 3e-5;

// One rotation key (x, y, z, w) as `filter` at `bits` stores it: `decoded` is what meshoptimizer's
// decoder gives back, a fixed point of the filter's encode-then-decode, unit within kMeshoptUnitSlack and
// no further from `key` than the filter's bound: QUATERNION at `bits` (4..16), meshoptRotationBound(bits);
// EXPONENTIAL at `bits` (5..23), a point of its grid within meshoptRotationBound(bits - 1), or within
// `maxDegrees` when that is more (a reduction's filter budget: a coarser grid may then do). False where
// the filter has no such point (a key QUATERNION's rounds do not settle; an EXPONENTIAL grid too coarse
// to hold a key that unit near this one), `decoded` then unspecified.
bool meshoptRotationKey(MeshoptFilter filter, int bits, const float* key, float* decoded, double maxDegrees = 0.0);

// The filter's encoded form of `count` decoded elements of `stride` bytes (what the ATTRIBUTES codec
// compresses). Throws Error(Internal) when it does not decode back to exactly `decoded`.
std::vector<std::uint8_t> meshoptFilterEncode(MeshoptFilter filter, int bits, const std::uint8_t* decoded,
                                              std::size_t count, std::size_t stride);

// One ATTRIBUTES stream (vertex codec version 0, which every decoder reads) of `count` elements of
// `stride` bytes, checked by decoding it again (and the filter after it) against `decoded`: a stream
// that does not give those bytes back is Error(Internal).
std::vector<std::uint8_t> meshoptEncodeAttributes(const std::uint8_t* filtered, const std::uint8_t* decoded,
                                                  std::size_t count, std::size_t stride, MeshoptFilter filter);

const char* meshoptFilterName(MeshoptFilter filter);  // "NONE", "QUATERNION", "EXPONENTIAL"

}  // namespace retime
