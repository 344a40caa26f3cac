#pragma once
// Playing channels over a rig (internal): the pose pass's player, and the channels it can read from the
// file a window of keys at a time instead of holding them decoded. The decoder's side of those stored
// channels (the key times shared per sampler input, where the values lie) is here too.
#include <map>
#include <memory>
#include <mutex>

#include "retime/decode.hpp"
#include "retime/deviation.hpp"
#include "retime/evaluate.hpp"
#include "retime/pose.hpp"

namespace retime {

// Key times read once per sampler input accessor for the channels that share it (most channels of an
// animation do), when they are plain (finite, >= 0, strictly increasing): decodeChannel copies them
// instead of reading and checking them again. Shared by threads.
struct TimesCache {
    std::mutex lock;
    std::map<std::size_t, std::shared_ptr<const std::vector<float>>> byAccessor;  // null: not plain
    // The plain times of that accessor, once a channel has read them; null otherwise.
    std::shared_ptr<const std::vector<float>> find(std::size_t accessor);
};

// decodeChannel with the times of shared sampler inputs read once (`times`, shared by threads).
Track decodeChannel(const Document& doc, std::size_t animation, std::size_t channel, const DecodeOptions& options, Repairs* repairs,
                    TimesCache* times);

// Where a channel's values lie when they are stored as tightly packed FLOATs (no sparse part, no stride
// between elements), so that a pass that cannot hold every decoded channel reads a window of keys again:
// the same floats decodeChannel gave, when it repaired nothing.
struct StoredValues {
    const Bytes* bytes = nullptr;
    std::uint64_t offset = 0;  // of key 0's first float in `bytes`
    std::size_t floatsPerKey = 0, keys = 0;
    // Keys [first, first + count) to `to` (count * floatsPerKey floats), through pread for a mapped file.
    // Throws InputError when the file has shrunk under the run.
    void read(std::size_t first, std::size_t count, float* to) const;
};
// Nothing for other storage, or when `decoded` (the channel as decodeChannel gave it) is not the stored
// keys one for one (decoding dropped repeated times).
std::optional<StoredValues> storedValues(const Document& doc, std::size_t animation, std::size_t channel, const Track& decoded);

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
        // Rotations stored as normalized integers are played as a player that does not renormalize
        // plays them (kernels::slerpAsStored, rotationMatrixAsStored): what the figures must bound.
        const Track* asStored = nullptr;
    };
    void evaluateAsStored(Channel& c, std::size_t count, double* out);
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
        bool rotationAsStored;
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

// measurePoseDeviation with more source channels read from the file a window of keys at a time.
PoseDeviation measurePoseDeviation(const Rig& rig, const Skins& skins, const std::vector<double>& shellDistance,
                                   const std::vector<const Track*>& sources, const std::vector<const Track*>& outputs,
                                   const RetimePlan& plan, int threads, const std::vector<StoredChannel>& storedSources);

}  // namespace retime
