#pragma once
// Playing channels over a rig (internal): the pose pass's player, which can read channels from the
// file a window of keys at a time instead of holding them decoded (read/stored_channels.hpp).
#include <functional>
#include <map>
#include <memory>
#include <mutex>

#include "read/stored_channels.hpp"
#include "retime/impl/decode.hpp"
#include "retime/impl/deviation.hpp"
#include "retime/impl/evaluate.hpp"
#include "retime/impl/pose.hpp"

namespace retime {

// Plays a set of tracks over a rig: evaluate(t) then world(n). `map` takes the player's time to the
// tracks' time, clamped to [lo, hi] (a source played on the output timeline); the identity by default.
// Non-decreasing times are cheap (cursors); any order works. For a sweep, prepare(times, n) evaluates
// every channel at n times, one channel after the other, so each track's keys are read in one pass
// rather than one cache miss per channel and time; pose(j) then sets up the j-th of them. The world
// matrices are the same as evaluate(times[j]) gives. `stored` channels play as the tracks they were
// decoded to: each holds the keys around the times asked for, and a sweep's block reads the next few
// hundred at once.
//
// `rotations` says how rotation channels play: Authored, as glTF defines them (keys normalized, exact
// slerp, unit rotations); Player, as three.js plays them (kernels::slerpFlat on the stored values, the
// matrix made from the quaternion as it is, the stored key outside the keys and at STEP), which every
// pose figure and compaction's vertex bound play both sides by (measurePoseDeviation below).
enum class RotationPlayback { Authored, Player };

// How far from 1 a float32 rotation key's squared length may be for the decoder to leave it as it is:
// float rounding of a unit quaternion keeps it within about 2.4e-7.
constexpr double kFloatUnit = 5e-7;

class PosePlayer {
public:
    PosePlayer(const Rig& rig, const std::vector<const Track*>& tracks, const TimeMap& map = {}, double lo = -1e300,
               double hi = 1e300, const std::vector<StoredChannel>& stored = {},
               RotationPlayback rotations = RotationPlayback::Authored);
    void evaluate(double t);
    void prepare(const double* times, std::size_t count);
    void pose(std::size_t j);
    const glm::dmat4& world(int node) const { return world_[std::size_t(node)]; }
    // Morph weights of a node at the last evaluate(): animated ones, else the rest ones.
    const std::vector<double>& weights(int node) const { return weights_[std::size_t(node)]; }
    // Nodes some track moves (directly; descendants move with them).
    const std::vector<bool>& animated() const { return animated_; }
    // Nodes whose morph weights some track plays.
    const std::vector<bool>& weighted() const { return weighted_; }
    // Times (on the player's timeline, inside [lo, hi]) of keys where a rotation plays one value just
    // before the key and another at it, by RotationPlayback::Player: a key between a slerped and a lerped
    // interval (stored there, normalized here), the first and last keys of lerped or CUBICSPLINE
    // intervals (held as stored outside the keys). A player shows both: the figures look on both sides.
    // STEP keys are left out: there the left side is the key before, which the sweep reaches inside the
    // interval; so are keys whose squared length is within `unitWithin` of 1 (0: exactly unit, as
    // normalizing leaves them). Sorted, without repeats.
    std::vector<double> oneSidedKeyTimes(double lo, double hi, double unitWithin = 0.0) const;
    // Times (inside [lo, hi]) where a lerped rotation interval (RotationPlayback::Player) strays farthest
    // from the exact slerp of its keys: for an arc of quaternion angle theta the normalized lerp's angle
    // runs ahead of the slerp's by theta^3 u (1 - u) (1 - 2u) / 6 to leading order, largest at u = 1/2 -+
    // 1/sqrt(12), where the sweep looks (key times alone would not see it: the lerp is exact there).
    // Intervals whose largest difference is below 1e-16 (theta under 2e-5) are left out. Sorted, unique.
    std::vector<double> lerpPeakTimes(double lo, double hi) const;

private:
    // The keys of a stored channel held now: [first, first + keys.keyCount()) of its times.
    struct Window {
        const StoredChannel* stored;
        Track keys;
        std::size_t first = 0;
        // playsIntervals of the keys held, found as they are read: a sweep asks at every block, and the
        // answer lies in the keys' own allocation, one more cache miss per channel and block in a big rig.
        bool intervals = false;
    };
    struct Channel {
        Cursor cursor;
        NodeTarget target;
        int components;
        std::size_t offset;              // of its values in a prepared block, in doubles per prepared time
        std::unique_ptr<Window> window;  // stored channels: the cursor plays window->keys
        // Rotations played on their stored values by three.js's interval rules (RotationPlayback::Player):
        // the keys.
        const Track* asStored = nullptr;
        bool player = false;
        const Track* played = nullptr;  // what the cursor plays
    };
    void evaluateAsStored(Channel& c, std::size_t count, double* out);
    void evaluateAsStored(Channel& c, const KeyIntervals& intervals, std::size_t count, double* out);
    bool playsIntervals(const Channel& c) const;
    void groupByTimes();
    // Per channel, the channel whose KeyIntervals it plays by (the first with the same key times; -1:
    // none, it finds its own): for channels held decoded, set once; for windows, at each prepare.
    std::vector<int> sameTimes_;
    std::vector<KeyIntervals> intervals_;  // of the channels others play by
    // Per channel, its keys where the last prepared block ended, where the next one starts: fetched into
    // the cache a few channels ahead, as in a big rig each channel's keys are a cache miss away.
    std::vector<const float*> nextKeys_;
    void cover(Channel& c, double s0, double s1, std::size_t ahead);

    const Rig& rig_;
    std::vector<Channel> channels_;
    TimeMap map_;
    double lo_, hi_;
    // The nodes in rig order, parents first, with what pose() needs of each: the channel of its
    // translation, rotation and scale (or -1), and where their values start in a prepared block (in
    // doubles per prepared time: the channels' offsets).
    struct Step {
        std::size_t node;
        int parent;
        bool animated;
        std::array<int, 3> channel;
        std::array<std::size_t, 3> at;
        bool rotationAsStored;
    };
    std::vector<Step> steps_;
    bool hasOthers_ = false;  // channels of morph weights (or other node properties)
    std::vector<std::vector<double>> weights_;
    std::vector<glm::dmat4> local_, world_;  // local_ of a node nothing animates: its rest transform
    std::vector<bool> animated_, weighted_;
    bool affine_ = true;
    // Rest rotations (of nodes no channel rotates) as the file stores them, not normalized: RotationPlayback
    // Player, since three.js composes a node's matrix from its quaternion as it is.
    bool restAsStored_ = false;
    std::vector<double> block_;  // channel c's value at prepared time j: block_[c.offset * count_ + j * components]
    std::vector<double> sourceTimes_;  // of the prepared times
    std::size_t width_ = 0, count_ = 0;
    static constexpr std::size_t kWindowKeys = 512;  // keys a sweep block reads at once per stored channel
};

// The pose figures' playback model, the one the report's skin, mesh and prop figures mean, the vertex
// gates check and compaction's vertex bound holds (compact.cpp): the largest distance between the source
// and the output, each as three.js plays it: its rotation keys as stored
// (float32, or dequantized normalized integers, neither normalized: the decoder is asked to keep a
// source's non-unit keys, so that their scaling is in the figure), Quaternion.slerpFlat on them (below
// dot 0.9995 a slerp that does not normalize, from it a normalized lerp), the stored key before the
// first and from the last key on and at STEP keys, CUBICSPLINE normalized (GLTFLoader's interpolant),
// and the joint matrix made from the quaternion as it is (a key of length L draws (1 - L^2) I + L^2 R);
// skinned with the weights as GLTFLoader loads them (SkinWeights::Loaded: normalized per vertex).
// Times are the output's float32 key times, the source's key times mapped to the output timeline,
// refinement between them, the instant before each key where either side plays one value up to the
// key and another at it (for the source, keys off unit length by more than float rounding), and the
// times inside lerped intervals where a lerp strays farthest from the slerp (neither for sources read
// from the file a window at a time), so a figure is not below what a player shows at any time. Both
// sides are played in double precision, as three's JavaScript does; the GPU's float32 rounding of its
// inputs is not modelled.

// The sampled vertices of a mesh (by mesh index), decoded on first ask (MeasureScene::rigidMesh).
using RigidMeshSource = std::function<const RigidMesh&(int mesh)>;

// measurePoseDeviation with more source channels read from the file a window of keys at a time, by the
// model above (the report's figures, the public overload's and compaction's check come from here). With
// `rigidMeshes`, every node with a mesh and no skin that the animation moves (at or below an animated node, or by
// its morph weights) is measured at its sampled vertices (PoseDeviation::meshes), and a prop's shell is left to
// the animated nodes with no such mesh at or below them; without it, skins and props only.
PoseDeviation measurePoseDeviation(const Rig& rig, const Skins& skins, const std::vector<double>& shellDistance,
                                   const std::vector<const Track*>& sources, const std::vector<const Track*>& outputs,
                                   const RetimePlan& plan, int threads, const std::vector<StoredChannel>& storedSources,
                                   const RigidMeshSource& rigidMeshes = {});

}  // namespace retime
