#pragma once
// Accessors to tracks. Reads FLOAT and the normalized integer types with the spec's decoding
// (max(c / 127, -1), c / 255, max(c / 32767, -1), c / 65535), sparse accessors and strided bufferViews.
// Every offset, stride and count is checked in overflow-free 64-bit arithmetic before a byte is read or
// memory reserved; channels are held to the spec's rules (accessor types per path, times >= 0 and
// increasing, finite values, non-zero rotations) so nothing invalid reaches the math or the output.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "retime/document.hpp"
#include "retime/error.hpp"
#include "retime/track.hpp"

namespace retime {

// Accessors without a bufferView are all zeros of any declared count: at most this many elements are
// materialized, so a hostile count cannot exhaust memory.
constexpr std::uint64_t kMaxElementsWithoutData = std::uint64_t(1) << 26;

// Components per element of an accessor type: SCALAR 1, VEC2..4, MAT2 4, MAT3 9, MAT4 16; 0 if unknown.
int typeComponents(const std::string& type);

// Bounds of every bufferView and accessor (sparse parts included) against the buffers they read, and
// the indices that point at them. Throws InputError naming the first offender.
void checkReferences(const Document& doc);

// Whether bufferView `v` has bytes to read: its buffer has data (read, or decoded from meshopt views).
bool viewReadable(const Document& doc, std::size_t v);
// The bytes of bufferView `v`, bounds-checked; throws InputError naming why a view has none.
std::pair<const std::uint8_t*, std::size_t> bufferViewBytes(const Document& doc, std::size_t v);

// `components` floats per element, `count` elements. Throws InputError on any out-of-bounds reference.
std::vector<float> readAccessor(const Document& doc, int accessor, int* components = nullptr);

struct DecodeOptions {
    // Replace non-finite values and zero-length rotations by the neighbouring valid key (tangents by
    // zero) instead of refusing the file.
    bool repair = false;
    // Rotation keys off unit length normalized (counted in Repairs::normalizedRotations either way). Off:
    // the keys as stored, which a player plays (three.js neither normalizes them nor their interpolation).
    bool normalizeRotations = true;
};

// What decoding changed to make a channel playable; all zero for a clean channel.
struct Repairs {
    std::size_t duplicateTimes = 0;       // keys dropped because they repeat the previous key's time
    std::size_t invalidValues = 0;        // keys replaced (repair only): non-finite or zero-length
    std::size_t normalizedRotations = 0;  // rotation keys that were not unit length (normalized unless asked not to)
    bool any() const { return duplicateTimes || invalidValues || normalizedRotations; }
    Repairs& operator+=(const Repairs& o) {
        duplicateTimes += o.duplicateTimes, invalidValues += o.invalidValues, normalizedRotations += o.normalizedRotations;
        return *this;
    }
};

// Every animation of the document, one Track per channel. Throws InputError on malformed samplers.
std::vector<Clip> decodeAnimations(const Document& doc, const DecodeOptions& options = {});

// The same a channel at a time, so a pipeline can hold one source track in memory at once.
std::size_t animationCount(const Document& doc);
std::size_t channelCount(const Document& doc, std::size_t animation);
std::string animationName(const Document& doc, std::size_t animation);
Track decodeChannel(const Document& doc, std::size_t animation, std::size_t channel, const DecodeOptions& options = {},
                    Repairs* repairs = nullptr);
// The first and last key times, without decoding the rest when the times are plain floats.
std::pair<double, double> channelTimeRange(const Document& doc, std::size_t animation, std::size_t channel);
std::size_t channelKeyCount(const Document& doc, std::size_t animation, std::size_t channel);


// The accessor indices each channel's sampler reads.
struct SamplerAccessors {
    int input = -1, output = -1;
};
SamplerAccessors samplerAccessors(const Document& doc, int animation, int sampler);

}  // namespace retime
