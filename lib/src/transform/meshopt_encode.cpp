#include "transform/meshopt_encode.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include <meshoptimizer.h>

#include "read/component_type.hpp"
#include "core/pointer_targets.hpp"
#include "retime/error.hpp"
#include "retime/metric.hpp"
#include "retime/reduce.hpp"

namespace retime {

namespace {

constexpr int kMaxRounds = 8;  // encode-then-decode rounds before a value must be a fixed point

// The chord of meshoptRotationBound: half a step of the three stored components (scaled by sqrt(2)),
// the 16-bit output's rounding of four, and what the rounds to a fixed point add (a quarter step more
// covers meshoptimizer 0.18's worst case over random unit keys at every bit count).
double quaternionChord(int bits) { return 1.25 / double((1 << (bits - 1)) - 1) + 2.0 / 32767.0; }

// One element through the filter and back: `in` -> `out` (`width` floats; 4 for QUATERNION).
void roundTrip(MeshoptFilter filter, int bits, const float* in, float* out, int width) {
    if (filter == MeshoptFilter::Quaternion) {
        std::int16_t e[4];
        meshopt_encodeFilterQuat(e, 1, 8, bits, in);
        meshopt_decodeFilterQuat(e, 1, 8);
        for (int i = 0; i < 4; ++i) out[i] = normalizedValue(float(e[i]), kShort);
    } else {
        std::uint32_t e[64];
        meshopt_encodeFilterExp(e, 1, std::size_t(width) * 4, bits, in);
        meshopt_decodeFilterExp(e, 1, std::size_t(width) * 4);
        std::memcpy(out, e, std::size_t(width) * 4);
    }
}

bool sameBits(const float* a, const float* b, int n) { return std::memcmp(a, b, std::size_t(n) * 4) == 0; }

// Every element of `values` replaced by a fixed point of the filter's round trip near it; false when
// some element reaches none within kMaxRounds.
bool roundValues(MeshoptFilter filter, int bits, std::vector<float>& values, int width) {
    float cur[64], next[64];
    for (std::size_t at = 0; at + std::size_t(width) <= values.size(); at += std::size_t(width)) {
        std::memcpy(cur, &values[at], std::size_t(width) * 4);
        bool fixed = false;
        for (int round = 0; round < kMaxRounds && !fixed; ++round) {
            roundTrip(filter, bits, cur, next, width);
            fixed = round > 0 && sameBits(cur, next, width);
            std::memcpy(cur, next, std::size_t(width) * 4);
        }
        if (!fixed) return false;
        std::memcpy(&values[at], cur, std::size_t(width) * 4);
    }
    return true;
}

// Whether each rounded element is as near its original as the filter's precision promises (a value the
// filter cannot represent, such as an exponent out of its 8 bits, is not).
bool nearEnough(MeshoptFilter filter, int bits, const std::vector<float>& in, const std::vector<float>& out, int width) {
    for (std::size_t at = 0; at + std::size_t(width) <= in.size(); at += std::size_t(width)) {
        if (filter == MeshoptFilter::Quaternion) {
            // q or -q, within the bound's chord of the key (the decoded key renormalized, as the angle is)
            double dot = 0.0, len = 0.0;
            for (int i = 0; i < 4; ++i) {
                dot += double(in[at + std::size_t(i)]) * out[at + std::size_t(i)];
                len += double(out[at + std::size_t(i)]) * out[at + std::size_t(i)];
            }
            const double s = dot < 0.0 ? -1.0 : 1.0, inv = len > 0.0 ? 1.0 / std::sqrt(len) : 0.0;
            double chord = 0.0;
            for (int i = 0; i < 4; ++i) {
                const double d = double(in[at + std::size_t(i)]) - s * inv * out[at + std::size_t(i)];
                chord += d * d;
            }
            if (!(std::sqrt(chord) <= quaternionChord(bits))) return false;
        } else {
            // The elements' components share the largest frexp exponent among them (0 for a zero
            // component, in meshoptimizer 0.18), and the mantissa has `bits` bits: half a step of error;
            // when a round raised the exponent (a component rounded up to a power of two), half of the
            // doubled step on top: within two steps.
            int largest = -1000;
            for (int i = 0; i < width; ++i) {
                int e = 0;
                std::frexp(in[at + std::size_t(i)], &e);
                largest = std::max(largest, e);
            }
            const double step = std::ldexp(1.0, largest - bits + 2);
            for (int i = 0; i < width; ++i)
                if (!(std::abs(double(in[at + std::size_t(i)]) - out[at + std::size_t(i)]) <= step)) return false;
        }
    }
    return true;
}

bool finite(const std::vector<float>& v) {
    return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
}

// dot(q[k-1], q[k]) >= 0 for every pair of consecutive keys.
bool aligned(const Track& t, const std::vector<float>& values) {
    for (std::size_t k = 1; k < t.keyCount(); ++k) {
        const float* a = &values[(k - 1) * 4];
        const float* b = &values[k * 4];
        if (double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2] + double(a[3]) * b[3] < 0.0) return false;
    }
    return true;
}

// Every key within kUnitSlack of unit length, as readers and the validator want rotations.
bool unitEnough(const std::vector<float>& values) {
    constexpr double kUnitSlack = 0.006;  // quantize.cpp's margin below the validator's 0.00769
    for (std::size_t at = 0; at + 4 <= values.size(); at += 4) {
        const double len = std::sqrt(double(values[at]) * values[at] + double(values[at + 1]) * values[at + 1] +
                                     double(values[at + 2]) * values[at + 2] + double(values[at + 3]) * values[at + 3]);
        if (!(std::abs(len - 1.0) <= kUnitSlack)) return false;
    }
    return true;
}

[[noreturn]] void internal(const std::string& what) {
    throw Error(ExitCode::Internal, "", "EXT_meshopt_compression data written by this tool " + what + " (a bug in gltf-retime)");
}

enum class Kind { None, Rotation, Vector, Scalar };

Kind kindOf(const Track& t) {
    if (t.dropped || t.keepSource || t.values.empty() || !finite(t.values)) return Kind::None;
    if (t.rotation && t.components == 4)  // tangents are not unit; quantized keys stay the integers they are
        return t.interpolation == Interpolation::CubicSpline || t.storage != ValueStorage::Float ? Kind::None : Kind::Rotation;
    if (!t.rotation && (t.path == TargetPath::Translation || t.path == TargetPath::Scale) && t.components == 3) return Kind::Vector;
    if (t.path == TargetPath::Weights || isWeightsArray(t.pointer)) return Kind::Scalar;
    return Kind::None;
}

// The track's values through `filter` at `bits`, when every key reaches a fixed point near enough its
// value (and rotations keep their hemispheres); else false and the track as it was.
bool filterAt(Track& t, Kind kind, MeshoptFilter filter, int bits) {
    const int width = kind == Kind::Rotation ? 4 : kind == Kind::Vector ? 3 : 1;
    std::vector<float> v = t.values;
    if (!roundValues(filter, bits, v, width) || !nearEnough(filter, bits, t.values, v, width)) return false;
    if (kind == Kind::Rotation && (!aligned(t, v) || !unitEnough(v))) return false;
    t.values = std::move(v);
    t.meshoptFilter = filter;
    t.meshoptBits = bits;
    if (kind == Kind::Rotation) t.storage = filter == MeshoptFilter::Quaternion ? ValueStorage::Short : ValueStorage::Float;
    return true;
}

// The filters and bit counts to try, coarsest first: each keeps keys at least as near as the one before.
// Rotations: QUATERNION, then EXPONENTIAL from 17 bits (finer than the QUATERNION filter's 16-bit output);
// those whose keys QUATERNION would flip, EXPONENTIAL only.
std::vector<std::pair<MeshoptFilter, int>> ladder(Kind kind, bool quaternion) {
    std::vector<std::pair<MeshoptFilter, int>> out;
    if (quaternion)
        for (int b = 4; b <= 16; ++b) out.emplace_back(MeshoptFilter::Quaternion, b);
    for (int b = quaternion ? 17 : kind == Kind::Rotation ? 5 : 1; b <= 23; ++b) out.emplace_back(MeshoptFilter::Exponential, b);
    return out;
}

double largestMove(const Track& before, const Track& after) {
    double worst = 0.0;
    for (std::size_t k = 0; k < before.keyCount(); ++k) worst = std::max(worst, valueDifference(before, before.value(k), after.value(k)));
    return worst;
}

}  // namespace

const char* meshoptFilterName(MeshoptFilter filter) {
    switch (filter) {
        case MeshoptFilter::Quaternion: return "QUATERNION";
        case MeshoptFilter::Exponential: return "EXPONENTIAL";
        case MeshoptFilter::None: break;
    }
    return "NONE";
}

bool meshoptFilterApplies(const Track& t) { return kindOf(t) != Kind::None; }

double meshoptRotationBound(int bits) { return degreesOfChord(quaternionChord(bits)); }

MeshoptFilter applyMeshoptFilter(Track& t, const MeshoptFilterBits& bits) {
    const Kind kind = kindOf(t);
    if (kind == Kind::None || t.meshoptFilter != MeshoptFilter::None) return t.meshoptFilter;  // again: as it is
    if (kind == Kind::Rotation) {
        const int b = std::clamp(bits.rotation, 4, 16);
        // Keys whose largest component changes sign: the EXPONENTIAL filter keeps signs (a shared exponent
        // and a mantissa of one bit more than the QUATERNION filter's, about as fine a step).
        if (!filterAt(t, kind, MeshoptFilter::Quaternion, b)) filterAt(t, kind, MeshoptFilter::Exponential, b + 1);
    } else {
        filterAt(t, kind, MeshoptFilter::Exponential, std::clamp(bits.mantissa, 1, 23));
    }
    return t.meshoptFilter;
}

MeshoptFilter applyMeshoptFilterWithin(Track& t, double budget) {
    const Kind kind = kindOf(t);
    if (kind == Kind::None || t.meshoptFilter != MeshoptFilter::None) return t.meshoptFilter;
    Track probe = t;
    const bool quaternion = kind == Kind::Rotation && filterAt(probe, kind, MeshoptFilter::Quaternion, 16);
    const std::vector<std::pair<MeshoptFilter, int>> steps = ladder(kind, quaternion);
    auto attempt = [&](std::size_t i, Track& into) {
        into = t;
        return filterAt(into, kind, steps[i].first, steps[i].second) && largestMove(t, into) <= budget;
    };
    // The fewest bits that fit, by bisection (the moves shrink with the bits; where rounding makes them
    // not quite monotone, the step found still fits, perhaps a bit or so above the fewest).
    Track best, trial;
    std::size_t hi = steps.size() - 1;
    if (!attempt(hi, best)) return t.meshoptFilter;  // as they are
    std::size_t lo = 0;
    while (lo < hi) {
        const std::size_t mid = (lo + hi) / 2;
        if (attempt(mid, trial)) hi = mid, best = std::move(trial);
        else lo = mid + 1;
    }
    t = std::move(best);
    return t.meshoptFilter;
}

std::vector<std::uint8_t> meshoptFilterEncode(MeshoptFilter filter, int bits, const std::uint8_t* decoded, std::size_t count,
                                              std::size_t stride) {
    std::vector<std::uint8_t> out(count * stride);
    if (filter == MeshoptFilter::None) {
        if (!out.empty()) std::memcpy(out.data(), decoded, out.size());
        return out;
    }
    std::vector<float> floats(count * stride / (filter == MeshoptFilter::Quaternion ? 2 : 4));
    if (filter == MeshoptFilter::Quaternion) {
        if (stride != 8) internal("has a QUATERNION stream of stride " + std::to_string(stride));
        for (std::size_t i = 0; i < floats.size(); ++i) {
            std::int16_t c;
            std::memcpy(&c, decoded + 2 * i, 2);
            floats[i] = normalizedValue(float(c), kShort);
        }
        meshopt_encodeFilterQuat(out.data(), count, stride, bits, floats.data());
    } else {
        if (stride % 4 || stride > 256) internal("has an EXPONENTIAL stream of stride " + std::to_string(stride));
        if (!floats.empty()) std::memcpy(floats.data(), decoded, floats.size() * 4);
        meshopt_encodeFilterExp(out.data(), count, stride, bits, floats.data());
    }
    std::vector<std::uint8_t> back = out;
    if (filter == MeshoptFilter::Quaternion) meshopt_decodeFilterQuat(back.data(), count, stride);
    else meshopt_decodeFilterExp(back.data(), count, stride);
    if (!back.empty() && std::memcmp(back.data(), decoded, back.size()) != 0)
        internal("does not decode to the values measured: a " + std::string(meshoptFilterName(filter)) + " value is not a fixed point of its filter");
    return out;
}

std::vector<std::uint8_t> meshoptEncodeAttributes(const std::uint8_t* filtered, const std::uint8_t* decoded, std::size_t count,
                                                  std::size_t stride, MeshoptFilter filter) {
    // Version 0 of the vertex codec, meshoptimizer 0.18's only one (and the one every decoder reads); its
    // encoder's global version setting is left alone, since other threads may be encoding.
    std::vector<std::uint8_t> out(meshopt_encodeVertexBufferBound(count, stride));
    out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), filtered, count, stride));
    if (out.empty()) internal("could not be encoded (" + std::to_string(count) + " elements of " + std::to_string(stride) + " bytes)");
    std::vector<std::uint8_t> back(count * stride);
    if (meshopt_decodeVertexBuffer(back.data(), count, stride, out.data(), out.size()) != 0) internal("does not decode");
    if (filter == MeshoptFilter::Quaternion) meshopt_decodeFilterQuat(back.data(), count, stride);
    else if (filter == MeshoptFilter::Exponential) meshopt_decodeFilterExp(back.data(), count, stride);
    if (!back.empty() && std::memcmp(back.data(), decoded, back.size()) != 0) internal("does not decode to the bytes it was made from");
    return out;
}

}  // namespace retime
