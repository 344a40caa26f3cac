#pragma once
// Accessors to tracks. Reads FLOAT and the normalized integer types with the spec's decoding
// (max(c / 127, -1), c / 255, max(c / 32767, -1), c / 65535), sparse accessors and strided bufferViews.
// Every offset, stride and count is checked in overflow-free 64-bit arithmetic before a byte is read or
// memory reserved; channels are held to the spec's rules (accessor types per path, times >= 0 and
// increasing, finite values, non-zero rotations) so nothing invalid reaches the math or the output.
#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "retime/document.hpp"
#include "retime/error.hpp"
#include "retime/impl/rate.hpp"
#include "retime/impl/track.hpp"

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
    // zero) instead of refusing the file; drop a channel whose key times are not all finite (it comes back
    // `dropped`, without keys); move a clip that starts before 0 to start at 0 (every channel by `timeShift`).
    bool repair = false;
    // With `repair`: the seconds added to every key time, its clip's ClipTimes::shift(). Found for the
    // channel when not given; a caller decoding every channel of a clip finds it once and gives it.
    std::optional<double> timeShift;
    // Key times before 0 kept as stored instead of refused: for `inspect`, which lists the clip's problem.
    bool keepNegativeTimes = false;
    // Rotation keys off unit length normalized (counted in Repairs::normalizedRotations either way). Off:
    // the keys as stored, which a player plays (three.js neither normalizes them nor their interpolation).
    bool normalizeRotations = true;
    // A channel whose key times are not all finite (a DirectX .x file without a frame rate) gets times
    // k / rate, k = 0..n-1, as if stored so (before `repair`, which then finds nothing to drop; a clip's
    // shift moves them with its other channels). For users who know the rate the keys were sampled at.
    std::optional<FrameRate> rebuildTimes = std::nullopt;
};

// What decoding changed to make a channel playable; all zero for a clean channel.
struct Repairs {
    std::size_t duplicateTimes = 0;       // keys dropped because they repeat the previous key's time
    std::size_t invalidValues = 0;        // keys replaced (repair only): non-finite or zero-length
    std::size_t normalizedRotations = 0;  // rotation keys that were not unit length (normalized unless asked not to)
    std::size_t nonFiniteTimes = 0;       // key times NaN or infinite (repair only: the channel is dropped)
    std::size_t droppedChannels = 0;      // channels dropped for those (one for such a channel)
    double timeShift = 0;  // seconds added to every key time to start the clip at 0 (repair only); summed: the largest
    std::size_t rebuiltTimes = 0;          // channels whose times were not finite, rebuilt as k / rate (rebuildTimes)
    std::optional<FrameRate> rebuildRate;  // that rate
    // The document's repairs (transform/repair_document.hpp), one entry for the file:
    std::size_t normalizedWeights = 0;  // vertices whose skin weights were scaled to sum to 1
    std::size_t unrepairedWeights = 0;  // such vertices left as stored (Draco-compressed: not rewritten)
    std::size_t inverseBindRows = 0;    // inverse bind matrices given the exact last row (0, 0, 0, 1)
    std::size_t matrixNodes = 0;        // animated nodes whose matrix was replaced by its TRS decomposition
    bool any() const {
        return duplicateTimes || invalidValues || normalizedRotations || nonFiniteTimes || droppedChannels ||
               timeShift != 0 || rebuiltTimes || normalizedWeights || unrepairedWeights || inverseBindRows ||
               matrixNodes;
    }
    Repairs& operator+=(const Repairs& o) {
        duplicateTimes += o.duplicateTimes, invalidValues += o.invalidValues,
            normalizedRotations += o.normalizedRotations;
        nonFiniteTimes += o.nonFiniteTimes, droppedChannels += o.droppedChannels,
            timeShift = std::max(timeShift, o.timeShift);
        rebuiltTimes += o.rebuiltTimes;
        if (o.rebuildRate) rebuildRate = o.rebuildRate;
        normalizedWeights += o.normalizedWeights, unrepairedWeights += o.unrepairedWeights,
            inverseBindRows += o.inverseBindRows, matrixNodes += o.matrixNodes;
        return *this;
    }
};

// Repairs as a run's summary and its report page list them ("3 keys with a repeated time dropped, 2 channels
// dropped: their key times are not finite"); empty when there are none.
std::string describeRepairs(const Repairs& r);

// An animation's key times as glTF's rule for them (finite, >= 0) sees them, before a channel is decoded:
// a clip that starts before 0 (assimp writes FBX takes so) and channels whose times are NaN or infinite (a
// DirectX .x file without a frame rate). Reads the first and last time of each channel, and all of them
// only where those break the rule; a NaN between finite ends is found when the channel is decoded.
// With `rebuildTimes` (DecodeOptions::rebuildTimes), such channels count as timed k / rate instead.
struct ClipTimes {
    std::size_t channels = 0;
    double start = 0, end = 0;                   // as stored, over the channels whose times are finite
    std::vector<std::size_t> nonFiniteChannels;  // channels with a time NaN or infinite, in order
    std::size_t nonFiniteKeys = 0;               // their keys so timed
    std::vector<std::size_t> rebuiltChannels;    // with `rebuildTimes`: those channels, timed k / rate
    bool broken() const { return start < 0 || !nonFiniteChannels.empty(); }
    bool nothingLeft() const { return channels > 0 && nonFiniteChannels.size() == channels; }  // with `repair`
    bool isNonFinite(std::size_t channel) const;
    double shift() const { return start < 0 ? -start : 0.0; }  // what `repair` adds to every key time
    // The clip's first and last time as it plays: as stored, or with `repair` as the decoded channels
    // have them (shifted, in float32).
    std::pair<double, double> range(bool repair) const {
        if (!repair || shift() == 0) return {start, end};
        return {double(float(start + shift())), double(float(end + shift()))};
    }
};
ClipTimes clipTimes(const Document& doc, std::size_t animation,
                    const std::optional<FrameRate>& rebuildTimes = std::nullopt);

// Every animation of the document, one Track per channel. Throws InputError on malformed samplers.
std::vector<Clip> decodeAnimations(const Document& doc, const DecodeOptions& options = {});

// The same a channel at a time, so a pipeline can hold one source track in memory at once.
std::size_t animationCount(const Document& doc);
std::size_t channelCount(const Document& doc, std::size_t animation);
std::string animationName(const Document& doc, std::size_t animation);
Track decodeChannel(const Document& doc, std::size_t animation, std::size_t channel, const DecodeOptions& options = {},
                    Repairs* repairs = nullptr);
// The first and last key times, without decoding the rest when the times are plain floats; with `repair`,
// shifted as decodeChannel shifts them ({0, 0} for a channel it drops).
std::pair<double, double> channelTimeRange(const Document& doc, std::size_t animation, std::size_t channel,
                                           const DecodeOptions& options = {});
std::size_t channelKeyCount(const Document& doc, std::size_t animation, std::size_t channel);

// The accessor indices each channel's sampler reads.
struct SamplerAccessors {
    int input = -1, output = -1;
};
SamplerAccessors samplerAccessors(const Document& doc, int animation, int sampler);

}  // namespace retime
