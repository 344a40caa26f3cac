#include "meshopt_encode.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include <meshoptimizer.h>

#include "pointer_targets.hpp"
#include "retime/error.hpp"

namespace retime {

namespace {

constexpr int kMaxRounds = 8;  // encode-then-decode rounds before a value must be a fixed point

// What a reader decodes from a normalized SHORT (decode.cpp does the same).
float fromShort(std::int16_t c) { return std::max(float(c) / 32767.0f, -1.0f); }

// One element through the filter and back: `in` -> `out` (`width` floats; 4 for QUATERNION).
void roundTrip(MeshoptFilter filter, int bits, const float* in, float* out, int width) {
    if (filter == MeshoptFilter::Quaternion) {
        std::int16_t e[4];
        meshopt_encodeFilterQuat(e, 1, 8, bits, in);
        meshopt_decodeFilterQuat(e, 1, 8);
        for (int i = 0; i < 4; ++i) out[i] = fromShort(e[i]);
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
            // q or -q, each component within two steps of the filter (plus the 16-bit output's rounding)
            double dot = 0.0;
            for (int i = 0; i < 4; ++i) dot += double(in[at + std::size_t(i)]) * out[at + std::size_t(i)];
            const double s = dot < 0.0 ? -1.0 : 1.0, step = 1.0 / double((1 << (bits - 1)) - 1);
            for (int i = 0; i < 4; ++i)
                if (!(std::abs(s * in[at + std::size_t(i)] - out[at + std::size_t(i)]) <= 2.0 * step + 1e-4)) return false;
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

[[noreturn]] void internal(const std::string& what) {
    throw Error(ExitCode::Internal, "", "EXT_meshopt_compression data written by this tool " + what + " (a bug in gltf-retime)");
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

MeshoptFilter applyMeshoptFilter(Track& t, const MeshoptFilterBits& bits) {
    if (t.dropped || t.keepSource || t.values.empty() || !finite(t.values)) return t.meshoptFilter;
    const bool weights = t.path == TargetPath::Weights || isWeightsArray(t.pointer);
    if (t.rotation && t.components == 4) {
        if (t.interpolation == Interpolation::CubicSpline) return t.meshoptFilter;  // tangents are not unit
        // Rotations quantized to SHORT or BYTE (--quantize-rotations) at those 16 or 8 bits, float ones at
        // `bits.rotation`; again, at the bits it was given (its storage is Short by now).
        const int b = t.meshoptFilter == MeshoptFilter::Quaternion ? t.meshoptBits
                      : t.storage == ValueStorage::Byte            ? 8
                      : t.storage == ValueStorage::Short           ? 16
                                                                   : std::clamp(bits.rotation, 4, 16);
        std::vector<float> v = t.values;
        if (t.meshoptFilter != MeshoptFilter::Exponential && roundValues(MeshoptFilter::Quaternion, b, v, 4) &&
            nearEnough(MeshoptFilter::Quaternion, b, t.values, v, 4) && aligned(t, v)) {
            t.values = std::move(v);
            t.storage = ValueStorage::Short;
            t.meshoptFilter = MeshoptFilter::Quaternion;
            t.meshoptBits = b;
            return t.meshoptFilter;
        }
        // Keys whose largest component changes sign: the EXPONENTIAL filter keeps signs (a shared exponent
        // and a mantissa of one bit more than the QUATERNION filter's, about as fine a step), floats again.
        const int e = t.meshoptFilter == MeshoptFilter::Exponential ? t.meshoptBits : std::clamp(b + 1, 2, 23);
        v = t.values;
        if (roundValues(MeshoptFilter::Exponential, e, v, 4) && nearEnough(MeshoptFilter::Exponential, e, t.values, v, 4) && aligned(t, v)) {
            t.values = std::move(v);
            t.storage = ValueStorage::Float;
            t.meshoptFilter = MeshoptFilter::Exponential;
            t.meshoptBits = e;
            return t.meshoptFilter;
        }
        t.meshoptFilter = MeshoptFilter::None, t.meshoptBits = 0;  // as they are
        return t.meshoptFilter;
    }
    const bool vectors = !t.rotation && (t.path == TargetPath::Translation || t.path == TargetPath::Scale) && t.components == 3;
    if (!vectors && !weights) return t.meshoptFilter;
    const int width = vectors ? 3 : 1;
    const int b = t.meshoptFilter == MeshoptFilter::Exponential ? t.meshoptBits : std::clamp(bits.mantissa, 1, 23);
    std::vector<float> v = t.values;
    if (!roundValues(MeshoptFilter::Exponential, b, v, width) || !nearEnough(MeshoptFilter::Exponential, b, t.values, v, width))
        return t.meshoptFilter;
    t.values = std::move(v);
    t.meshoptFilter = MeshoptFilter::Exponential;
    t.meshoptBits = b;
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
            floats[i] = fromShort(c);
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
