#pragma once
// Facts about a document before retiming it: animations, their ranges and source frame rates, skins,
// per-channel figures, and the quirks worth a warning. Plain data; the CLI prints it as a table or JSON.
#include <optional>
#include <string>
#include <vector>

#include "retime/document.hpp"
#include "retime/gltf_read.hpp"
#include "retime/impl/rate.hpp"
#include "retime/impl/rotation.hpp"
#include "retime/impl/track.hpp"

namespace retime {

// The frame rate key times sit on: the coarsest common rate R (24, 25, 30, 30000/1001, 60, ...) with every
// time within 1e-4 of a frame period (or float32 rounding, if more) of a multiple of 1/R; or none
// ("irregular"), with the median step. Keys listed in `ends` (each channel's first and last time) may
// lie off the grid, as resampled output's exact clip ends do, when at least three other keys are on it.
struct RateEstimate {
    std::optional<FrameRate> rate;
    double medianStep = 0.0;                               // seconds between consecutive keys (0 for a single key)
    std::size_t endsOffGrid = 0;                           // of the `ends` keys, those off the grid of `rate`
    bool firstKeyOffGrid = false, lastKeyOffGrid = false;  // the first, the last key is one of them
};
// `ends`: the first and last of `times`.
RateEstimate estimateRate(const std::vector<float>& times);
RateEstimate estimateRate(const std::vector<float>& times, const std::vector<float>& ends);
// "30", "30000/1001", "30 fps, last key at the clip's end", "irregular (median step 0.0417 s)", "-".
std::string describeRate(const RateEstimate& r);

struct ChannelFacts {
    int channel = 0;
    int node = -1;
    std::string nodeName;
    std::string path;  // translation, rotation, scale, weights, or the pointer
    Interpolation interpolation = Interpolation::Linear;
    std::size_t keys = 0;
    double start = 0, end = 0;
    RateEstimate rate;
    int flips = 0;                    // consecutive rotation keys in opposite hemispheres
    bool constant = false;            // every key equals the first (exactly, as stored)
    double peakDegreesPerSecond = 0;  // rotations: the fastest turn between consecutive keys
    std::size_t nonUnit = 0;          // rotation keys not of unit length (as stored)
    std::size_t gimbal = 0;           // rotation keys within the gimbal threshold in the chosen Euler order
    bool strided = false;             // an accessor of its sampler has a byteStride
};

struct AnimationFacts {
    int index = 0;
    std::string name;
    std::size_t channels = 0, samplers = 0, keys = 0;
    double start = 0, end = 0;
    std::vector<Interpolation> interpolations;  // used, in STEP, LINEAR, CUBICSPLINE order
    RateEstimate rate;                          // over every key time of the animation
    std::vector<ChannelFacts> channelFacts;
};

struct SkinFacts {
    int index = 0;
    std::string name;
    std::size_t joints = 0;
    int root = -1;                // skeleton, else the joints' common root
    std::vector<int> animations;  // that animate one of its joints
};

struct DocumentFacts {
    std::vector<AnimationFacts> animations;  // a channel that does not decode even with `repair` has no row
    std::vector<SkinFacts> skins;
    std::vector<std::string> warnings;
    // Everything found wrong: what glTF forbids (severity "error": the file's load problems first, then
    // its animations'), and each of `warnings` as a "warning".
    std::vector<Problem> problems;
};

struct InspectOptions {
    EulerOrder euler = EulerOrder::XYZ;
    double gimbalThresholdDegrees = 1.0;  // |middle angle| within this of 90 degrees
};

// Never throws for a channel that does not decode, a clip whose key times are negative or not finite, or
// a broken node hierarchy: each is a problem (`loadProblems`: what readDocument listed), and the facts are
// of what can be read (the hierarchy as a player builds it).
DocumentFacts inspectDocument(const Document& doc, const InspectOptions& options = {},
                              const std::vector<Problem>& loadProblems = {});

}  // namespace retime

namespace retime {

// The facts as JSON (the `inspect --json` format, README "inspect"). Rates are "30", "30000/1001", or null
// with a median step for irregular keys.
Json toJson(const DocumentFacts& facts, bool channels);

}  // namespace retime
