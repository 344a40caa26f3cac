#pragma once
// Compact output, one animation at a time, over plain tracks: the tolerance of each channel (by kind, or
// from a skinned-vertex tolerance through the reach of each joint's vertices), key reduction with
// hemispheres re-aligned, constant channels collapsed to one key (or dropped where they hold their node's
// rest value), one time grid shared where that is smaller, rotations quantized. The stage ACL calls
// "compress a clip"; the pipeline only hands it the tracks and records what it did.
#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "retime/impl/deviation.hpp"
#include "retime/document.hpp"
#include "retime/impl/pose.hpp"
#include "retime/impl/reduce.hpp"
#include "retime/impl/skin.hpp"
#include "retime/impl/track.hpp"

namespace retime {

// Off unless `enabled`, `quantizeBits` or `compression` is set. Tolerances are in world units (a
// translation under a scaled parent gets the share of it that the parent's largest scale over the clip
// leaves). Reduction without any tolerance given, on a file whose animation moves meshes (skinned, or
// without a skin on or below an animated node), is bound by their vertices: kDefaultVertexTolerance of
// each one's rest diagonal, with the channel tolerances as a floor; with rotations quantized at bits that
// fit the rotation tolerance (16), on top of what the rounding alone moves.
struct ReduceOptions {
    bool enabled = false;
    Tolerances tolerances;
    // Which tolerances were asked for: those are checked on the final output (quantized and all), a
    // figure past one failing the file (a gate). The others are defaults (translation: 1e-5 of the
    // scene's bounding-box diagonal, at least 1e-6).
    struct Given {
        bool rotation = false, translation = false, scale = false, weights = false;
        bool any() const { return rotation || translation || scale || weights; }
    } given;
    std::optional<double> vertexTolerance;  // bound by vertex deviation instead (units, or a fraction)
    // vertexTolerance is a fraction of each measured mesh's rest diagonal: a skin's skinned rest pose, a
    // mesh without a skin its bounding box through its node's rest world matrix (the report's `diagonal`)
    bool vertexRelative = false;
    bool dropRestChannels = false;  // remove constant channels equal to their node's rest value
    int quantizeBits = 0;           // 16 or 8: rotations as normalized SHORT or BYTE
    // Meshopt: the values become what EXT_meshopt_compression's filters decode (meshopt_encode.hpp), so
    // that the vertex bound, the gates and the report see what a reader plays; the encoder stores them
    // through those filters. Reducing, each channel's tolerance is shared between the keys' reduction and
    // the filter's rounding (the fewest bits within its share); otherwise gltfpack's precision.
    // Quantized rotations are stored as the integers they are.
    Compression compression = Compression::None;
    bool active() const { return enabled || quantizeBits || compression != Compression::None; }
};

constexpr double kDefaultVertexTolerance = 1e-4;  // of each measured mesh's rest diagonal

// What the stage needs of the file besides the tracks.
struct CompactScene {
    const Rig* rig = nullptr;      // rest values (constant and rest channels), the hierarchy
    const Skins* skins = nullptr;  // the skins whose vertices bound the reduction (a vertex tolerance, or none given)
    double diagonal = 0.0;         // of the scene at rest: the default translation tolerance's scale
    std::vector<double> worldScales;  // per node, largestParentScales (pose.hpp); empty: 1 everywhere
    // The bytes a layout of one clip's tracks takes as the writer stores it compressed (encode.hpp's
    // compressedBytes, handed down by the caller since the writer is a later stage): reducing with
    // Compression::Meshopt, the clip's layouts are weighed by it. Required there.
    std::function<std::size_t(const std::vector<Track>&)> compressedBytes;
    // The sampled vertices of a mesh by index (decodeRigidMesh, skin.hpp; the pipeline's MeasureScene):
    // with it, the meshes without a skin that the animation moves bound the reduction with the skins,
    // measured as the report measures them. Asked from one thread at a time.
    std::function<const RigidMesh&(int mesh)> rigidMeshes;
};

// Per channel, what compaction made of it.
struct ChannelCompaction {
    bool constant = false;  // every key within tolerance of the first: one key (or its ends) kept
    bool dropped = false;   // constant at its node's rest value and removed (dropRestChannels)
};

struct CompactResult {
    std::vector<ChannelCompaction> channels;
    // With a vertex bound (given, or the default one): each skin's largest vertex deviation of the
    // compacted pose (quantized and filtered, both sides played by the report's model,
    // measurePoseDeviation in measure/pose_player.hpp) from the unreduced one, against the bound's distance for that skin; and
    // the same for each mesh without a skin that the animation moves (at its sampled vertices).
    // The tolerances are searched upward until the largest deviation over its limit reaches at least 80%
    // or more tolerance saves nothing (`atFloor`: the output gets no smaller, and may then play less),
    // never past it.
    struct Skin {
        SkinDeviation deviation;
        double limit = 0.0;
        bool atFloor = false;
    };
    std::vector<Skin> skins;
    struct Mesh {
        MeshDeviation deviation;
        double limit = 0.0;
        bool atFloor = false;
    };
    std::vector<Mesh> meshes;
    bool vertexGiven = false;  // the bound was asked for: a skin or mesh past it fails the file
};

// `unreduced` (the output as resampled, hemisphere-aligned) compacted into `tracks`, one per channel.
CompactResult compactTracks(const std::vector<Track>& unreduced, std::vector<Track>& tracks,
                            const ReduceOptions& options, const CompactScene& scene, int threads = 1);

// A tolerance in force for a channel, in its own (local) units: the kind's, a translation's divided by
// its node's world scale.
double channelTolerance(const Track& track, const Tolerances& tolerances, const std::vector<double>& worldScales);

// The diagonal of the scene's bounding box at rest: mesh POSITION bounds placed by their nodes' rest
// world matrices (node origins when there are no meshes).
double sceneDiagonal(const Document& doc, const Rig& rig);

// The value a node's channel of this kind holds when it is not animated (what a dropped channel plays).
std::vector<float> restValue(const RestNode& node, const Track& kind);

}  // namespace retime
