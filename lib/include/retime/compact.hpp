#pragma once
// Compact output, one animation at a time, over plain tracks: the tolerance of each channel (by kind, or
// from a skinned-vertex tolerance through the reach of each joint's vertices), key reduction with
// hemispheres re-aligned, constant channels collapsed to one key (or dropped where they hold their node's
// rest value), one time grid shared where that is smaller, rotations quantized. The stage ACL calls
// "compress a clip"; the pipeline only hands it the tracks and records what it did.
#include <optional>
#include <vector>

#include "retime/document.hpp"
#include "retime/pose.hpp"
#include "retime/reduce.hpp"
#include "retime/skin.hpp"
#include "retime/track.hpp"

namespace retime {

// Off unless `enabled` or `quantizeBits` is set.
struct ReduceOptions {
    bool enabled = false;
    Tolerances tolerances;
    bool translationGiven = false;          // else 1e-5 of the scene's bounding-box diagonal, at least 1e-6
    std::optional<double> vertexTolerance;  // bound by skinned-vertex deviation instead (units, or a fraction)
    bool vertexRelative = false;            // vertexTolerance is a fraction of each skin's rest diagonal
    bool dropRestChannels = false;          // remove constant channels equal to their node's rest value
    int quantizeBits = 0;                   // 16 or 8: rotations as normalized SHORT or BYTE
    bool active() const { return enabled || quantizeBits; }
};

// What the stage needs of the file besides the tracks.
struct CompactScene {
    const Rig* rig = nullptr;       // rest values (constant and rest channels), the hierarchy
    const Skins* skins = nullptr;   // with a vertex tolerance: the meshes whose vertices bound it
    double diagonal = 0.0;          // of the scene at rest: the default translation tolerance's scale
};

// Per channel, what compaction made of it.
struct ChannelCompaction {
    bool constant = false;  // every key within tolerance of the first: one key (or its ends) kept
    bool dropped = false;   // constant at its node's rest value and removed (dropRestChannels)
};

// `unreduced` (the output as resampled, hemisphere-aligned) compacted into `tracks`, one per channel.
// Throws Error(Usage) when quantization alone would exceed the rotation tolerance.
std::vector<ChannelCompaction> compactTracks(const std::vector<Track>& unreduced, std::vector<Track>& tracks, const ReduceOptions& options,
                                             const CompactScene& scene, int threads = 1);

// The diagonal of the scene's bounding box at rest: mesh POSITION bounds placed by their nodes' rest
// world matrices (node origins when there are no meshes).
double sceneDiagonal(const Document& doc, const Rig& rig);

// The value a node's channel of this kind holds when it is not animated (what a dropped channel plays).
std::vector<float> restValue(const RestNode& node, const Track& kind);

}  // namespace retime
