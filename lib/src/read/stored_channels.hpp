#pragma once
// The decoder's side of channels played from the file (internal): the key times shared per sampler input,
// and where a channel's values lie, so that the pose pass (measure/pose_player.hpp) can read a window of
// keys at a time instead of holding every channel decoded.
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "retime/impl/decode.hpp"
#include "retime/document.hpp"
#include "retime/impl/track.hpp"

namespace retime {

// Key times read once per sampler input accessor for the channels that share it (most channels of an
// animation do), when they are plain (finite, >= 0, strictly increasing): decodeChannel copies them
// instead of reading and checking them again. Shared by threads.
struct TimesCache {
    std::mutex lock;
    std::map<std::size_t, std::shared_ptr<const std::vector<float>>> byAccessor;  // null: not plain
    // The plain times of that accessor, once a channel has read them; null otherwise.
    std::shared_ptr<const std::vector<float>> find(std::size_t accessor);

    // A sampler's keys as decodeChannel made them (times and values checked or repaired), for the other
    // channels that play it as the same kind of value: an accessor of 2^26 zeros that eight channels name
    // is read once, not eight times. Held until the last channel naming the sampler has taken them.
    struct SharedKeys {
        std::mutex lock;  // held by the channel decoding them; the others wait
        bool done = false;
        std::vector<float> times, values;
        Repairs repairs;
        bool dropped = false, keepSource = false;
    };
    // Null for a sampler only one channel names (nothing to share).
    std::shared_ptr<SharedKeys> sharedKeys(const Document& doc, std::size_t animation, std::size_t sampler,
                                           const Track& kind);

private:
    std::map<std::tuple<std::size_t, int, int, bool, std::string>, std::shared_ptr<SharedKeys>> bySampler_;
    // Per sampler: the channels naming it, and those yet to take its keys.
    std::map<std::size_t, std::pair<std::size_t, std::size_t>> samplerUsers_;
    bool usersCounted_ = false;
};

// decodeChannel with the times of shared sampler inputs read once (`times`, shared by threads).
Track decodeChannel(const Document& doc, std::size_t animation, std::size_t channel, const DecodeOptions& options,
                    Repairs* repairs, TimesCache* times);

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
std::optional<StoredValues> storedValues(const Document& doc, std::size_t animation, std::size_t channel,
                                         const Track& decoded);

// A channel played from the file a window of keys at a time instead of held decoded (a long clip's
// sources are as large as the file): what it animates (a Track without keys), its key times (shared by
// the channels of one sampler input) and where its values lie.
struct StoredChannel {
    const Track* description = nullptr;
    std::shared_ptr<const std::vector<float>> times;
    StoredValues values;
};

}  // namespace retime
