#pragma once
// A whole animation played at a time: each node's local transform from the animation's channels over its
// rest TRS (or matrix), then forward kinematics over the hierarchy.
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "retime/decode.hpp"
#include "retime/document.hpp"
#include "retime/evaluate.hpp"
#include "retime/resample.hpp"
#include "retime/rotation.hpp"
#include "retime/track.hpp"

namespace retime {

struct RestNode {
    glm::dvec3 translation{0.0}, scale{1.0};
    Quat rotation{1.0, 0.0, 0.0, 0.0};
    std::optional<glm::dmat4> matrix;  // a node given by a matrix (spec: never animated)
    int parent = -1;
    int mesh = -1, skin = -1;
    std::vector<double> weights;       // morph weights (node's, else its mesh's)
    std::string name;
};

// The node hierarchy at rest. `order` lists every node reachable from a root, parents first.
struct Rig {
    std::vector<RestNode> nodes;
    std::vector<int> order;
};

// Throws InputError for a hierarchy glTF forbids (a node with two parents, a cycle).
Rig rigOf(const Document& doc);

// The node and property a track animates, also through KHR_animation_pointer ("/nodes/3/translation").
// Nothing for tracks that do not move a node (materials, unknown paths).
struct NodeTarget {
    int node = -1;
    TargetPath path = TargetPath::Translation;
};
std::optional<NodeTarget> nodeTarget(const Track& track);

// A channel played from the file a window of keys at a time instead of held decoded (a long clip's
// sources are as large as the file): what it animates (a Track without keys), its key times (shared by
// the channels of one sampler input) and where its values lie.
struct StoredChannel {
    const Track* description = nullptr;
    std::shared_ptr<const std::vector<float>> times;
    StoredValues values;
};

// Plays a set of tracks over a rig: evaluate(t) then world(n). `map` takes the player's time to the
// tracks' time, clamped to [lo, hi] (a source played on the output timeline); the identity by default.
// Non-decreasing times are cheap (cursors); any order works. For a sweep, prepare(times, n) evaluates
// every channel at n times, one channel after the other, so each track's keys are read in one pass
// rather than one cache miss per channel and time; pose(j) then sets up the j-th of them. The world
// matrices are the same as evaluate(times[j]) gives. `stored` channels play as the tracks they were
// decoded to: each holds the keys around the times asked for, and a sweep's block reads the next few
// hundred at once.
class PosePlayer {
public:
    PosePlayer(const Rig& rig, const std::vector<const Track*>& tracks, const TimeMap& map = {},
               double lo = -1e300, double hi = 1e300, const std::vector<StoredChannel>& stored = {});
    void evaluate(double t);
    void prepare(const double* times, std::size_t count);
    void pose(std::size_t j);
    const glm::dmat4& world(int node) const { return world_[std::size_t(node)]; }
    // Morph weights of a node at the last evaluate(): animated ones, else the rest ones.
    const std::vector<double>& weights(int node) const { return weights_[std::size_t(node)]; }
    // Nodes some track moves (directly; descendants move with them).
    const std::vector<bool>& animated() const { return animated_; }

private:
    // The keys of a stored channel held now: [first, first + keys.keyCount()) of its times.
    struct Window {
        const StoredChannel* stored;
        Track keys;
        std::size_t first = 0;
    };
    struct Channel {
        Cursor cursor;
        NodeTarget target;
        int components;
        std::size_t offset;  // of its values in a prepared block, in doubles per prepared time
        std::unique_ptr<Window> window;  // stored channels: the cursor plays window->keys
    };
    void cover(Channel& c, double s0, double s1, std::size_t ahead);

    const Rig& rig_;
    std::vector<Channel> channels_;
    TimeMap map_;
    double lo_, hi_;
    // The nodes in rig order, parents first, with what pose() needs of each: the channel of its
    // translation, rotation and scale (or -1), and where their values start in a prepared block.
    struct Step {
        std::size_t node;
        int parent;
        bool animated;
        std::array<int, 3> channel;
        std::array<std::size_t, 3> at;
    };
    std::vector<Step> steps_;
    bool hasOthers_ = false;              // channels of morph weights (or other node properties)
    std::vector<std::vector<double>> weights_;
    std::vector<glm::dmat4> local_, world_;  // local_ of a node nothing animates: its rest transform
    std::vector<bool> animated_;
    bool affine_ = true;
    std::vector<double> block_;  // channel c's value at prepared time j: block_[c.offset * count_ + j * components]
    std::vector<double> sourceTimes_;  // of the prepared times
    std::size_t width_ = 0, count_ = 0;
    static constexpr std::size_t kWindowKeys = 512;  // keys a sweep block reads at once per stored channel
};

glm::dmat4 composeTRS(const glm::dvec3& t, const Quat& r, const glm::dvec3& s);

}  // namespace retime
