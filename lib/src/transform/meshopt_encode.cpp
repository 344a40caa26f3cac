#include "transform/meshopt_encode.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include <meshoptimizer.h>

#include "read/component_type.hpp"
#include "core/pointer_targets.hpp"
#include "retime/error.hpp"
#include "retime/impl/metric.hpp"
#include "retime/impl/reduce.hpp"

namespace retime {

namespace {

constexpr int kMaxRounds = 8;  // encode-then-decode rounds before a value must be a fixed point

// The chord of meshoptRotationBound: half a step of the three stored components (scaled by sqrt(2)),
// the 16-bit output's rounding of four, and what the rounds to a fixed point add (a quarter step more
// covers meshoptimizer 0.18's worst case over random unit keys at every bit count).
double quaternionChord(int bits) { return 1.25 / double((1 << (bits - 1)) - 1) + 2.0 / 32767.0; }

// The EXPONENTIAL filter's encoding of `count` elements of `width` floats at `bits` (with
// kMeshoptExpNonZero or not): meshoptimizer's own encoder, or the same with the element's exponent taken
// from its non-zero components only (meshoptimizer 0.18 counts a zero component's frexp exponent, 0, so
// a small vector with a zero component gets the step of one of length 1). Its decoder reads each
// component as mantissa * 2^exponent whatever exponent the encoder chose.
void encodeExponential(std::uint32_t* out, std::size_t count, std::size_t width, int bits, const float* in) {
    const int mantissa = bits & ~kMeshoptExpNonZero;
    if (!(bits & kMeshoptExpNonZero)) {
        meshopt_encodeFilterExp(out, count, width * 4, mantissa, in);
        return;
    }
    for (std::size_t i = 0; i < count; ++i) {
        const float* v = in + i * width;
        int top = -1000;
        for (std::size_t c = 0; c < width; ++c) {
            if (v[c] == 0.0f) continue;
            int e = 0;
            std::frexp(v[c], &e);
            top = std::max(top, e);
        }
        // all zero: any exponent; an exponent below the filter's 8 bits rounds the element to zero
        const int exponent = std::max(-128, (top == -1000 ? 0 : top) - (mantissa - 1));
        for (std::size_t c = 0; c < width; ++c) {
            const int m = int(std::ldexp(v[c], -exponent) + (v[c] >= 0.0f ? 0.5f : -0.5f));
            out[i * width + c] = (std::uint32_t(m) & 0xffffffu) | (std::uint32_t(exponent) << 24);
        }
    }
}

// One element through the filter and back: `in` -> `out` (`width` floats; 4 for QUATERNION).
void roundTrip(MeshoptFilter filter, int bits, const float* in, float* out, int width) {
    if (filter == MeshoptFilter::Quaternion) {
        std::int16_t e[4];
        meshopt_encodeFilterQuat(e, 1, 8, bits, in);
        meshopt_decodeFilterQuat(e, 1, 8);
        for (int i = 0; i < 4; ++i) out[i] = normalizedValue(float(e[i]), kShort);
    } else {
        std::uint32_t e[64];
        encodeExponential(e, 1, std::size_t(width), bits, in);
        meshopt_decodeFilterExp(e, 1, std::size_t(width) * 4);
        std::memcpy(out, e, std::size_t(width) * 4);
    }
}

bool sameBits(const float* a, const float* b, int n) { return std::memcmp(a, b, std::size_t(n) * 4) == 0; }

// One element (`width` floats) replaced by a fixed point of the filter's round trip near it; false when
// it reaches none within kMaxRounds.
bool fixedPoint(MeshoptFilter filter, int bits, float* element, int width) {
    float cur[64], next[64];
    std::memcpy(cur, element, std::size_t(width) * 4);
    bool fixed = false;
    for (int round = 0; round < kMaxRounds && !fixed; ++round) {
        roundTrip(filter, bits, cur, next, width);
        fixed = round > 0 && sameBits(cur, next, width);
        std::memcpy(cur, next, std::size_t(width) * 4);
    }
    if (fixed) std::memcpy(element, cur, std::size_t(width) * 4);
    return fixed;
}

// Every element of `values` replaced by a fixed point of the filter's round trip near it; false when
// some element reaches none.
bool roundValues(MeshoptFilter filter, int bits, std::vector<float>& values, int width) {
    for (std::size_t at = 0; at + std::size_t(width) <= values.size(); at += std::size_t(width))
        if (!fixedPoint(filter, bits, &values[at], width)) return false;
    return true;
}

double lengthOf(const float* q) {
    return std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] + double(q[2]) * q[2] + double(q[3]) * q[3]);
}

// The chord between two keys as rotations: both renormalized, `decoded` or its negation, whichever is
// nearer (the angle a player turns by, degreesOfChord).
double rotationChord(const float* key, const float* decoded) {
    const double a = lengthOf(key), b = lengthOf(decoded);
    if (!(a > 0.0) || !(b > 0.0)) return 2.0;
    double dot = 0.0;
    for (int i = 0; i < 4; ++i) dot += double(key[i]) * decoded[i];
    const double s = dot < 0.0 ? -1.0 : 1.0;
    double chord = 0.0;
    for (int i = 0; i < 4; ++i) {
        const double d = double(key[i]) / a - s * double(decoded[i]) / b;
        chord += d * d;
    }
    return std::sqrt(chord);
}

bool unitWithinSlack(const float* q) { return std::abs(lengthOf(q) - 1.0) <= kMeshoptUnitSlack; }

// QUATERNION: the fixed point the filter's rounds reach. Its decoder rebuilds the largest component
// from the other three and rounds all four to 16 bits, so the key is unit up to that rounding (2.9e-5
// at worst over random keys at every bit count); the check keeps it so.
bool quaternionKey(int bits, const float* key, float* out) {
    std::memcpy(out, key, 16);
    return fixedPoint(MeshoptFilter::Quaternion, bits, out, 4) && rotationChord(key, out) <= quaternionChord(bits) &&
           unitWithinSlack(out);
}

// EXPONENTIAL: the element's components share one exponent (the largest frexp exponent among them, as
// meshoptimizer's encoder picks it), so the decoded key is a point of the grid of step h = 2^exponent,
// and rounding each component to its nearest point leaves the key off unit length by up to about 2h.
// Instead the key is a grid point unit within kMeshoptUnitSlack and within `maxChord` of the source: the
// three smaller components each at their nearest point or up to kMaxSearchSteps steps from it, the
// largest at the point below or above the value that makes the key unit (or at its own nearest). The
// neighbourhoods are searched from the nearest outwards (the shell of r steps, r = 0, 1, ...), and in the
// first shell that holds any, the candidate nearest the source key (Euclidean, on the raw values: a key
// already on the grid and unit enough is itself) that the filter gives back unchanged is taken (a
// component reaching 1 raises the exponent, and that grid may not hold the others).
constexpr int kMaxSearchSteps = 3;

// The search itself, over a grid of integers m whose values are valueOf(m) (monotone, about m * step):
// `nearest` holds each component's nearest integer; `accept` says whether the filter gives a candidate
// back unchanged.
template <class ValueOf, class Accept>
bool unitGridKey(const float* key, float* out, double maxChord, double step, ValueOf&& valueOf, Accept&& accept) {
    int largest = 0;
    for (int i = 1; i < 4; ++i)
        if (std::abs(key[i]) > std::abs(key[largest])) largest = i;
    int others[3], n = 0;
    for (int i = 0; i < 4; ++i)
        if (i != largest) others[n++] = i;
    double nearest[4];
    for (int i = 0; i < 4; ++i) nearest[i] = std::nearbyint(double(key[i]) / step);
    const double sign = key[largest] < 0.0f ? -1.0 : 1.0;
    // Steps further than the chord allows cannot give a candidate (a component moved by r steps moves
    // the key by at least (r - 1/2) h before renormalizing, about as much after).
    const int reach = std::min(kMaxSearchSteps, int(std::ceil(maxChord / step + 0.5)));
    struct Candidate {
        double distance;
        float q[4];
    };
    constexpr double kShortest = 1.0 - kMeshoptUnitSlack, kLongest = 1.0 + kMeshoptUnitSlack;
    std::vector<Candidate> found;
    found.reserve(64);
    for (int r = 0; r <= reach; ++r) {
        found.clear();
        for (int a = -r; a <= r; ++a)
            for (int b = -r; b <= r; ++b)
                for (int c = -r; c <= r; ++c) {
                    if (std::max({std::abs(a), std::abs(b), std::abs(c)}) != r) continue;  // inner shells were searched
                    double m[4];
                    m[others[0]] = nearest[others[0]] + a, m[others[1]] = nearest[others[1]] + b,
                    m[others[2]] = nearest[others[2]] + c;
                    double rest = 0.0;
                    for (int i : others) rest += valueOf(m[i]) * valueOf(m[i]);
                    const double ideal = std::sqrt(std::max(0.0, 1.0 - rest)) / step;
                    const double bigs[3] = {sign * std::floor(ideal), sign * std::ceil(ideal), nearest[largest]};
                    for (int j = 0; j < 3; ++j) {
                        if (j == 2 && (bigs[2] == bigs[0] || bigs[2] == bigs[1])) continue;
                        if (j == 1 && bigs[1] == bigs[0]) continue;
                        // the length first (in doubles), the few that pass on
                        const double squared = rest + valueOf(bigs[j]) * valueOf(bigs[j]);
                        if (!(squared >= kShortest * kShortest && squared <= kLongest * kLongest)) continue;
                        m[largest] = bigs[j];
                        Candidate cand;
                        for (int i = 0; i < 4; ++i) cand.q[i] = float(valueOf(m[i]));
                        if (!unitWithinSlack(cand.q) || !(rotationChord(key, cand.q) <= maxChord)) continue;
                        cand.distance = 0.0;
                        for (int i = 0; i < 4; ++i)
                            cand.distance += (double(cand.q[i]) - key[i]) * (double(cand.q[i]) - key[i]);
                        found.push_back(cand);
                    }
                }
        std::stable_sort(found.begin(), found.end(),
                         [](const Candidate& x, const Candidate& y) { return x.distance < y.distance; });
        for (const Candidate& cand : found)
            if (accept(cand.q)) {
                std::memcpy(out, cand.q, 16);
                return true;
            }
    }
    return false;
}

bool exponentialKey(int bits, const float* key, float* out, double maxChord) {
    int top = -1000;
    for (int i = 0; i < 4; ++i) {
        int e = 0;
        std::frexp(key[i], &e);
        top = std::max(top, e);
    }
    const int exponent = top - (bits - 1);
    // exact: |m| < 2^24
    return unitGridKey(
        key, out, maxChord, std::ldexp(1.0, exponent), [&](double m) { return double(float(std::ldexp(m, exponent))); },
        [&](const float* q) {
            float back[4];
            roundTrip(MeshoptFilter::Exponential, bits, q, back, 4);
            return sameBits(back, q, 4);
        });
}

// Plain SHORT (no filter): the components are normalized 16-bit integers c, decoded as c / 32767, here
// multiples of 2^(16 - bits) (bits 8..16): fewer distinct low bits for the vertex codec, on a grid still
// searched for a key unit within the slack.
bool snormKey(int bits, const float* key, float* out, double maxChord) {
    const double multiple = std::ldexp(1.0, 16 - bits);
    return unitGridKey(
        key, out, maxChord, multiple / 32767.0,
        [&](double m) { return double(normalizedValue(float(std::clamp(m * multiple, -32767.0, 32767.0)), kShort)); },
        [&](const float* q) {
            for (int i = 0; i < 4; ++i)  // the integer the writer stores decodes back to the value
                if (normalizedValue(float(std::lround(double(q[i]) * 32767.0)), kShort) != q[i]) return false;
            return true;
        });
}

// Whether each element rounded by the EXPONENTIAL filter (translations, scales, weights) is as near its
// original as the filter's precision promises (a value the filter cannot represent, such as an exponent
// out of its 8 bits, is not). The element's components share the largest frexp exponent among them (0
// for a zero component, in meshoptimizer 0.18), and the mantissa has `bits` bits: half a step of error;
// when a round raised the exponent (a component rounded up to a power of two), half of the doubled step
// on top: within two steps.
bool nearEnough(int bits, const std::vector<float>& in, const std::vector<float>& out, int width) {
    const bool nonZero = bits & kMeshoptExpNonZero;
    const int mantissa = bits & ~kMeshoptExpNonZero;
    for (std::size_t at = 0; at + std::size_t(width) <= in.size(); at += std::size_t(width)) {
        int largest = -1000;
        for (int i = 0; i < width; ++i) {
            if (nonZero && in[at + std::size_t(i)] == 0.0f) continue;
            int e = 0;
            std::frexp(in[at + std::size_t(i)], &e);
            largest = std::max(largest, e);
        }
        if (largest == -1000) largest = 0;
        const double step = std::ldexp(1.0, largest - mantissa + 2);
        for (int i = 0; i < width; ++i)
            if (!(std::abs(double(in[at + std::size_t(i)]) - out[at + std::size_t(i)]) <= step)) return false;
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

[[noreturn]] void internal(const std::string& what) {
    throw Error(ExitCode::Internal, "",
                "EXT_meshopt_compression data written by this tool " + what + " (a bug in gltf-retime)");
}

enum class Kind { None, Rotation, Vector, Scalar };

Kind kindOf(const Track& t) {
    if (t.dropped || t.keepSource || t.values.empty() || !finite(t.values)) return Kind::None;
    if (t.rotation && t.components == 4)  // tangents are not unit; quantized keys stay the integers they are
        return t.interpolation == Interpolation::CubicSpline || t.storage != ValueStorage::Float ? Kind::None
                                                                                                 : Kind::Rotation;
    if (!t.rotation && (t.path == TargetPath::Translation || t.path == TargetPath::Scale) && t.components == 3)
        return Kind::Vector;
    if (t.path == TargetPath::Weights || isWeightsArray(t.pointer)) return Kind::Scalar;
    return Kind::None;
}

// The track's values through `filter` at `bits`, when every key reaches a fixed point near enough its
// value (and rotations keep their hemispheres); else false and the track as it was. A rotation with
// MeshoptFilter::None: plain SHORT components on the grid of snormKey at `bits`.
// `maxDegrees`: how far an EXPONENTIAL or SHORT rotation key may move to reach unit length, when more
// than the grid's own bound (meshoptRotationKey).
bool filterAt(Track& t, Kind kind, MeshoptFilter filter, int bits, double maxDegrees = 0.0) {
    const int width = kind == Kind::Rotation ? 4 : kind == Kind::Vector ? 3 : 1;
    std::vector<float> v = t.values;
    if (kind == Kind::Rotation) {
        for (std::size_t at = 0; at + 4 <= v.size(); at += 4)
            if (!meshoptRotationKey(filter, bits, &t.values[at], &v[at], maxDegrees)) return false;
        if (!aligned(t, v)) return false;
    } else if (!roundValues(filter, bits, v, width) || !nearEnough(bits, t.values, v, width)) {
        return false;
    }
    t.values = std::move(v);
    t.meshoptFilter = filter;
    t.meshoptBits = bits;  // (plain SHORT: the grid's, for the record; the writer needs none)
    if (kind == Kind::Rotation)
        t.storage = filter == MeshoptFilter::Exponential ? ValueStorage::Float : ValueStorage::Short;
    return true;
}

// The bytes of a filtered track's values as the vertex codec stores them alone: what one way of storing
// a channel is weighed against another by (the bytes of the group it joins follow them closely).
std::size_t streamBytes(const Track& t) {
    const std::size_t width =
        t.path == TargetPath::Weights || isWeightsArray(t.pointer) ? 1 : std::size_t(t.components);
    const std::size_t count = t.values.size() / width;
    std::vector<std::uint8_t> raw;
    std::size_t stride = width * 4;
    if (t.storage == ValueStorage::Short) {
        stride = width * 2;
        raw.resize(t.values.size() * 2);
        for (std::size_t i = 0; i < t.values.size(); ++i) {
            const std::int16_t c = std::int16_t(std::lround(double(t.values[i]) * 32767.0));
            std::memcpy(&raw[2 * i], &c, 2);
        }
    } else {
        raw.resize(t.values.size() * 4);
        if (!raw.empty()) std::memcpy(raw.data(), t.values.data(), raw.size());
    }
    if (stride % 4) return raw.size();  // (the writer pads such elements; not a filtered kind)
    const std::vector<std::uint8_t> filtered =
        meshoptFilterEncode(t.meshoptFilter, t.meshoptBits, raw.data(), count, stride);
    std::vector<std::uint8_t> out(meshopt_encodeVertexBufferBound(count, stride));
    return meshopt_encodeVertexBuffer(out.data(), out.size(), filtered.data(), count, stride);
}

// The ways of storing a kind, each a ladder of bit counts, coarsest first: each keeps keys at least as
// near as the one before. Rotations: QUATERNION, then EXPONENTIAL from 17 bits (finer than the QUATERNION
// filter's 16-bit output); those whose keys QUATERNION would flip, plain SHORT on a grid (8..16 bits), or
// EXPONENTIAL. Vectors: EXPONENTIAL with either exponent rule (encodeExponential). Scalars: EXPONENTIAL.
using Ladder = std::vector<std::pair<MeshoptFilter, int>>;

std::vector<Ladder> ladders(Kind kind, bool quaternion) {
    std::vector<Ladder> out;
    auto exponential = [](int from, int flags) {
        Ladder l;
        for (int b = from; b <= 23; ++b) l.emplace_back(MeshoptFilter::Exponential, b | flags);
        return l;
    };
    if (kind == Kind::Rotation && quaternion) {
        Ladder l;
        for (int b = 4; b <= 16; ++b) l.emplace_back(MeshoptFilter::Quaternion, b);
        const Ladder e = exponential(17, 0);
        l.insert(l.end(), e.begin(), e.end());
        out.push_back(std::move(l));
    } else if (kind == Kind::Rotation) {
        Ladder l;
        for (int b = 8; b <= 16; ++b) l.emplace_back(MeshoptFilter::None, b);
        out.push_back(std::move(l));
        out.push_back(exponential(5, 0));
    } else {
        out.push_back(exponential(1, 0));
        if (kind == Kind::Vector) out.push_back(exponential(1, kMeshoptExpNonZero));
    }
    return out;
}

double largestMove(const Track& before, const Track& after) {
    double worst = 0.0;
    for (std::size_t k = 0; k < before.keyCount(); ++k)
        worst = std::max(worst, valueDifference(before, before.value(k), after.value(k)));
    return worst;
}

// Of the candidates (each the track through one way of storing it), the one the vertex codec stores in
// the fewest bytes (the first of equals); false when there is none.
bool keepSmallest(Track& t, std::vector<Track>& candidates) {
    if (candidates.empty()) return false;
    std::size_t best = 0, bestBytes = streamBytes(candidates[0]);
    for (std::size_t i = 1; i < candidates.size(); ++i)
        if (const std::size_t b = streamBytes(candidates[i]); b < bestBytes) best = i, bestBytes = b;
    t = std::move(candidates[best]);
    return true;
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

bool meshoptRotationKey(MeshoptFilter filter, int bits, const float* key, float* decoded, double maxDegrees) {
    if (filter == MeshoptFilter::Quaternion) return bits >= 4 && bits <= 16 && quaternionKey(bits, key, decoded);
    if (filter == MeshoptFilter::None ? bits < 8 || bits > 16
                                      : filter != MeshoptFilter::Exponential || bits < 5 || bits > 23)
        return false;
    const double bound = quaternionChord(bits - 1);
    const double chord = maxDegrees > 0.0 ? std::max(bound, chordOfDegrees(maxDegrees)) : bound;
    return filter == MeshoptFilter::None ? snormKey(bits, key, decoded, chord)
                                         : exponentialKey(bits, key, decoded, chord);
}

MeshoptFilter applyMeshoptFilter(Track& t, const MeshoptFilterBits& bits) {
    const Kind kind = kindOf(t);
    if (kind == Kind::None || t.meshoptFilter != MeshoptFilter::None) return t.meshoptFilter;  // again: as it is
    std::vector<Track> candidates;
    auto attempt = [&](MeshoptFilter filter, int b) {
        Track c = t;
        if (!filterAt(c, kind, filter, b)) return false;
        candidates.push_back(std::move(c));
        return true;
    };
    if (kind == Kind::Rotation) {
        const int b = std::clamp(bits.rotation, 4, 16);
        // Keys whose largest component changes sign: kept signs, as plain SHORT components or through the
        // EXPONENTIAL filter, each on a grid of about the QUATERNION filter's step (one bit more) or finer
        // where that grid has no point unit enough near some key; whichever the codec stores smaller.
        if (!attempt(MeshoptFilter::Quaternion, b)) {
            for (int s = b + 1; s <= 16 && !attempt(MeshoptFilter::None, s); ++s) {}
            for (int e = b + 1; e <= 23 && !attempt(MeshoptFilter::Exponential, e); ++e) {}
        }
    } else {
        const int m = std::clamp(bits.mantissa, 1, 23);
        attempt(MeshoptFilter::Exponential, m);
        // vectors: the same precision on an exponent that ignores zero components too
        if (kind == Kind::Vector) attempt(MeshoptFilter::Exponential, m | kMeshoptExpNonZero);
    }
    keepSmallest(t, candidates);
    return t.meshoptFilter;
}

MeshoptFilter applyMeshoptFilterWithin(Track& t, double budget) {
    const Kind kind = kindOf(t);
    if (kind == Kind::None || t.meshoptFilter != MeshoptFilter::None) return t.meshoptFilter;
    Track probe = t;
    const bool quaternion = kind == Kind::Rotation && filterAt(probe, kind, MeshoptFilter::Quaternion, 16);
    std::vector<Track> candidates;
    for (const Ladder& steps : ladders(kind, quaternion)) {
        auto attempt = [&](std::size_t i, Track& into) {
            into = t;
            return filterAt(into, kind, steps[i].first, steps[i].second, budget) && largestMove(t, into) <= budget;
        };
        // The fewest bits that fit, by bisection (the moves shrink with the bits; where rounding makes them
        // not quite monotone, the step found still fits, perhaps a bit or so above the fewest).
        Track best, trial;
        std::size_t hi = steps.size() - 1;
        if (!attempt(hi, best)) continue;
        std::size_t lo = 0;
        while (lo < hi) {
            const std::size_t mid = (lo + hi) / 2;
            if (attempt(mid, trial)) hi = mid, best = std::move(trial);
            else lo = mid + 1;
        }
        candidates.push_back(std::move(best));
    }
    keepSmallest(t, candidates);  // none: the values as they are
    return t.meshoptFilter;
}

std::vector<std::uint8_t> meshoptFilterEncode(MeshoptFilter filter, int bits, const std::uint8_t* decoded,
                                              std::size_t count, std::size_t stride) {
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
        encodeExponential(reinterpret_cast<std::uint32_t*>(out.data()), count, stride / 4, bits, floats.data());
    }
    std::vector<std::uint8_t> back = out;
    if (filter == MeshoptFilter::Quaternion) meshopt_decodeFilterQuat(back.data(), count, stride);
    else meshopt_decodeFilterExp(back.data(), count, stride);
    if (!back.empty() && std::memcmp(back.data(), decoded, back.size()) != 0)
        internal("does not decode to the values measured: a " + std::string(meshoptFilterName(filter)) +
                 " value is not a fixed point of its filter");
    return out;
}

std::vector<std::uint8_t> meshoptEncodeAttributes(const std::uint8_t* filtered, const std::uint8_t* decoded,
                                                  std::size_t count, std::size_t stride, MeshoptFilter filter) {
    // Version 0 of the vertex codec, meshoptimizer 0.18's only one (and the one every decoder reads); its
    // encoder's global version setting is left alone, since other threads may be encoding.
    std::vector<std::uint8_t> out(meshopt_encodeVertexBufferBound(count, stride));
    out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), filtered, count, stride));
    if (out.empty())
        internal("could not be encoded (" + std::to_string(count) + " elements of " + std::to_string(stride) +
                 " bytes)");
    std::vector<std::uint8_t> back(count * stride);
    if (meshopt_decodeVertexBuffer(back.data(), count, stride, out.data(), out.size()) != 0)
        internal("does not decode");
    if (filter == MeshoptFilter::Quaternion) meshopt_decodeFilterQuat(back.data(), count, stride);
    else if (filter == MeshoptFilter::Exponential) meshopt_decodeFilterExp(back.data(), count, stride);
    if (!back.empty() && std::memcmp(back.data(), decoded, back.size()) != 0)
        internal("does not decode to the bytes it was made from");
    return out;
}

}  // namespace retime
