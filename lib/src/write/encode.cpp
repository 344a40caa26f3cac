#include "retime/impl/encode.hpp"

#include "read/component_type.hpp"
#include "read/json_check.hpp"
#include "transform/meshopt_encode.hpp"
#include "boundary/page_buffer.hpp"
#include "core/pointer_targets.hpp"
#include "read/refs.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <tuple>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>

#define XXH_INLINE_ALL
#include <xxhash.h>

namespace retime {
namespace {

const Json& animations_(const Json& j, const Clip& c) { return required(j, "animations")[std::size_t(c.sourceIndex)]; }

// Drops the entries marked in `remove` and places `added` in the freed slots first (so that indices of
// kept entries move as little as possible), appending what does not fit. Returns old -> new (-1 removed)
// and where each added entry landed.
struct Renumbering {
    std::vector<int> oldToNew;
    std::vector<int> addedAt;
};

Renumbering replaceEntries(Json& arr, const std::vector<bool>& remove, std::vector<Json> added) {
    Renumbering r;
    std::vector<std::size_t> slots;
    for (std::size_t i = 0; i < remove.size(); ++i)
        if (remove[i]) slots.push_back(i);
    std::size_t filled = std::min(slots.size(), added.size());
    std::vector<bool> drop(arr.size(), false);
    for (std::size_t i = 0; i < slots.size(); ++i) {
        if (i < filled) arr[slots[i]] = std::move(added[i]);
        else drop[slots[i]] = true;
    }
    Json kept = Json::array();
    r.oldToNew.assign(arr.size(), -1);
    for (std::size_t i = 0; i < arr.size(); ++i) {
        if (drop[i]) continue;
        r.oldToNew[i] = int(kept.size());
        kept.push_back(std::move(arr[i]));
    }
    for (std::size_t i = 0; i < filled; ++i) r.addedAt.push_back(r.oldToNew[slots[i]]);
    for (std::size_t i = filled; i < added.size(); ++i) {
        r.addedAt.push_back(int(kept.size()));
        kept.push_back(std::move(added[i]));
    }
    // The filled slots were replaced, not kept: their old entries are gone.
    for (std::size_t i = 0; i < filled; ++i) r.oldToNew[slots[i]] = -1;
    arr = std::move(kept);
    return r;
}

void renumber(Json& ref, const std::vector<int>& oldToNew) {
    int i = indexOf(ref);
    if (i >= 0 && std::size_t(i) < oldToNew.size() && oldToNew[std::size_t(i)] >= 0) ref = oldToNew[std::size_t(i)];
}

const char* typeName(int components) {
    switch (components) {
        case 1: return "SCALAR";
        case 2: return "VEC2";
        case 3: return "VEC3";
        case 4: return "VEC4";
        case 16: return "MAT4";
    }
    return nullptr;
}

// What the pieces of a plain output buffer point into: the clips' arrays and the integers of quantized
// rotations, kept as long as the document holds the buffer.
struct PieceOwner {
    std::vector<Clip> clips;
    std::vector<std::vector<std::uint8_t>> ints;  // (moving a vector keeps its bytes where they are)
};

// The output's animation bytes. Uncompressed (`pieced`), pieces over the arrays that hold them, written
// from there: a copy into a new block would cost its page faults (on some machines more than the writing)
// and as much memory again as the tracks. Compressed, one block of huge-page memory per group, sized up
// front; growing past the estimate moves to a larger block.
struct Blob {
    explicit Blob(bool pieced = false) : pieced(pieced) {}
    bool pieced;
    std::shared_ptr<PageBuffer> buffer = std::make_shared<PageBuffer>();
    std::vector<Bytes::Piece> pieces;
    std::size_t used = 0;
    void reserve(std::size_t n) {
        if (pieced || n <= buffer->size()) return;
        auto bigger = std::make_shared<PageBuffer>(n);
        if (used) std::memcpy(bigger->data(), buffer->data(), used);
        buffer = std::move(bigger);
    }
    // Pieced, `p` must stay where it is as long as the buffer is used.
    void append(const std::uint8_t* p, std::size_t n) {
        if (pieced) {
            if (n) pieces.push_back({used, p, n});
            used += n;
            return;
        }
        if (used + n > buffer->size()) reserve(std::max(used + n, 2 * buffer->size()));
        if (n) std::memcpy(buffer->data() + used, p, n);
        used += n;
    }
    void pad4() {
        if (pieced) {
            used = (used + 3) & ~std::size_t(3);  // zeros between pieces
            return;
        }
        static const std::uint8_t zeros[4] = {0, 0, 0, 0};
        append(zeros, (4 - used % 4) % 4);
    }
    std::size_t size() const { return used; }
    bool empty() const { return used == 0; }
    // The bytes appended at `offset` (the start of an append).
    const std::uint8_t* at(std::size_t offset) const {
        if (!pieced) return buffer->data() + offset;
        auto it = std::lower_bound(pieces.begin(), pieces.end(), offset,
                                   [](const Bytes::Piece& p, std::size_t o) { return p.offset < o; });
        if (it == pieces.end() || it->offset != offset) throw std::logic_error("Blob::at: no piece starts there");
        return it->data;
    }
    // (compressed groups only)
    const std::uint8_t* data() const { return buffer->data(); }
};

// What the compressed writer stores in one bufferView: elements of one size through one filter; times
// apart from values. Both filters' encoded elements carry their own precision (QUATERNION its scale in the
// fourth component, EXPONENTIAL each component's exponent), so accessors rounded at different bits share a
// view: each is encoded at its own, and a file gets a view per filter rather than per bit count.
struct GroupKey {
    bool times = false;
    std::size_t stride = 0;
    MeshoptFilter filter = MeshoptFilter::None;
    bool operator<(const GroupKey& o) const {  // times first
        return std::make_tuple(!times, stride, filter) < std::make_tuple(!o.times, o.stride, o.filter);
    }
};

// The new animation data: one blob of floats (compressed: one per group), accessors over it, equal arrays
// stored once.
struct Packer {
    // Uncompressed with `owner`, the blob is pieces over the owner's arrays (and the integers it keeps there).
    explicit Packer(bool grouped, std::shared_ptr<PieceOwner> owner = nullptr)
        : grouped(grouped), owner(std::move(owner)), groups(grouped ? 0 : 1) {
        if (!grouped) blobs.emplace_back(this->owner != nullptr);
    }
    bool grouped;  // EXT_meshopt_compression: a blob per group, in the order groups were made
    std::shared_ptr<PieceOwner> owner;
    std::vector<Blob> blobs;
    std::vector<GroupKey> groups;
    std::map<GroupKey, std::size_t> groupIndex;
    std::vector<Json> accessors;
    std::vector<std::size_t> groupOf;                          // accessor -> its blob
    std::unordered_multimap<std::uint64_t, std::size_t> seen;  // content hash -> accessor
    std::vector<std::pair<std::size_t, std::size_t>> ranges;   // accessor -> (offset, bytes)
    std::vector<int> filterBits;                               // accessor -> the bits its filter encodes it at

    std::size_t blobFor(const GroupKey& key) {
        if (!grouped) return 0;
        auto [it, inserted] = groupIndex.emplace(key, blobs.size());
        if (inserted) {
            blobs.emplace_back();
            groups.push_back(key);
        }
        return it->second;
    }

    // Collisions only cost a memcmp; the salt keeps arrays of other shapes apart.
    static std::uint64_t hash(const std::uint8_t* p, std::size_t n, std::uint64_t salt) {
        return XXH3_64bits_withSeed(p, n, salt);
    }

    // Returns the accessor's position in `accessors`. Floats are stored as FLOAT, or (rotations) as
    // normalized SHORT or BYTE when `storage` says so; every accessor starts 4-byte aligned. With a pieced
    // blob, `values` must be an array the owner keeps (a track of its clips).
    std::size_t add(const std::vector<float>& values, int components, bool withMinMax,
                    ValueStorage storage = ValueStorage::Float, MeshoptFilter filter = MeshoptFilter::None,
                    int bits = 0) {
        std::vector<std::uint8_t> ints;
        int componentType = kFloat;
        const std::uint8_t* p = reinterpret_cast<const std::uint8_t*>(values.data());
        std::size_t n = values.size() * 4;
        if (storage != ValueStorage::Float) {
            // The values are what a reader decodes from the integers (quantize.hpp): c = round(v * scale).
            const bool shorts = storage == ValueStorage::Short;
            const double scale = shorts ? 32767.0 : 127.0;
            componentType = shorts ? kShort : kByte;
            ints.resize(values.size() * (shorts ? 2 : 1));
            for (std::size_t i = 0; i < values.size(); ++i) {
                const long c = std::lround(double(values[i]) * scale);
                if (shorts) {
                    const std::int16_t v = std::int16_t(c);
                    std::memcpy(&ints[2 * i], &v, 2);
                } else {
                    ints[i] = std::uint8_t(std::int8_t(c));
                }
            }
            p = ints.data();
            n = ints.size();
        }
        const char* type = typeName(components);
        const int width =
            type ? components : 1;  // weights and pointer targets of other widths: scalars, count = values
        const std::size_t elementBytes = std::size_t(width) * std::size_t(componentSize(componentType));
        const std::size_t g = blobFor(GroupKey{withMinMax, elementBytes, filter});
        Blob& blob = blobs[g];
        const std::uint64_t h =
            hash(p, n,
                 std::uint64_t(components) * 4 + (withMinMax ? 1 : 0) + std::uint64_t(componentType) * 64 +
                     (grouped ? std::uint64_t(g + 1) << 40 : 0));
        auto [lo, hi] = seen.equal_range(h);
        for (auto it = lo; it != hi; ++it) {
            auto [off, bytes] = ranges[it->second];
            const Json& a = accessors[it->second];
            if (bytes == n && groupOf[it->second] == g && required(a, "type") == typeName(components) &&
                required(a, "componentType") == componentType && a.contains("min") == withMinMax &&
                (n == 0 || std::memcmp(blobs[g].at(off), p, n) == 0))
                return it->second;
        }
        if (!type) {
            type = "SCALAR";
            components = 1;
        }
        if (!grouped) blob.pad4();  // a group holds whole elements of a multiple of 4 bytes
        Json a = Json::object();
        a["bufferView"] = 0;  // set once the new bufferView's index is known
        a["byteOffset"] = blob.size();
        a["componentType"] = componentType;
        if (componentType != kFloat) a["normalized"] = true;
        a["count"] = values.size() / std::size_t(components);
        a["type"] = type;
        if (withMinMax && !values.empty()) {
            float mn = values.front(), mx = values.front();
            for (float v : values) mn = std::min(mn, v), mx = std::max(mx, v);
            a["min"] = Json::array({double(mn)});
            a["max"] = Json::array({double(mx)});
        }
        ranges.emplace_back(blob.size(), n);
        filterBits.push_back(filter == MeshoptFilter::None ? 0 : bits);
        if (blob.pieced && !ints.empty()) {
            owner->ints.push_back(std::move(ints));
            p = owner->ints.back().data();
        }
        blob.append(p, n);
        accessors.push_back(std::move(a));
        groupOf.push_back(g);
        seen.emplace(h, accessors.size() - 1);
        return accessors.size() - 1;
    }
};

// Which animations the clips replace. A clip that names no animation of the document, or whose tracks
// are not that animation's channels one for one, is the caller's error: found before anything changes.
std::set<std::size_t> replacedAnimations(Json& j, const std::vector<Clip>& clips) {
    std::set<std::size_t> replaced;
    for (const Clip& c : clips) {
        if (c.sourceIndex < 0 || !j.contains("animations") || std::size_t(c.sourceIndex) >= j["animations"].size())
            throw std::logic_error("clip does not name an animation of this document");
        if (j["animations"][std::size_t(c.sourceIndex)]["channels"].size() != c.tracks.size())
            throw std::logic_error("clip tracks do not match the animation's channels");
        replaced.insert(std::size_t(c.sourceIndex));
    }
    return replaced;
}

// The top-level arrays the encoder may add to (the extension lists only when compressing), added where
// missing; returns which were there, so that those added and left empty go again at the end.
// ordered_json keeps its keys in a vector: adding one moves the others, so every key the encoder adds is
// added here, before any reference into the document is taken.
std::map<std::string, bool> addMissingArrays(Json& j, bool compress) {
    std::map<std::string, bool> had;
    for (const char* key : {"bufferViews", "accessors", "buffers", "extensionsUsed", "extensionsRequired"}) {
        had[key] = j.contains(key);
        if (!had[key] && (compress || key[0] != 'e')) j[key] = Json::array();
    }
    return had;
}

// The accessors of channels written back as stored: they stay although the replaced animations read them.
std::set<std::size_t> keptSourceAccessors(const Json& j, const std::vector<Clip>& clips) {
    std::set<std::size_t> kept;
    for (const Clip& c : clips)
        for (const Track& t : c.tracks)
            if (t.keepSource && !t.dropped) {
                const Json& s = required(animations_(j, c), "samplers")[std::size_t(t.sourceSampler)];
                kept.insert(required(s, "input").get<std::size_t>()),
                    kept.insert(required(s, "output").get<std::size_t>());
            }
    return kept;
}

// A sampler of a replaced animation: its two accessors (new ones, or with `stored` the document's own),
// interpolation and what else the sampler it replaces holds. Channels with equal keys share one sampler:
// a stored one per source sampler; new ones wherever their accessors and interpolation are the same and
// the samplers they replace hold nothing else (or the same extensions and extras).
struct SamplerKey {
    std::size_t input, output;  // new accessors, or with `stored` the document's own
    Interpolation interp;
    int source;         // stored: the sampler kept
    std::string extra;  // new: the replaced sampler's JSON less input, output and interpolation
    bool stored = false;
    bool operator<(const SamplerKey& o) const {
        return std::tie(stored, input, output, interp, source, extra) <
               std::tie(o.stored, o.input, o.output, o.interp, o.source, o.extra);
    }
};

// Per replaced animation its new samplers (each with the JSON it starts from), and per channel the
// index of its sampler (-1: the channel is dropped).
struct NewSamplers {
    std::vector<std::vector<std::pair<SamplerKey, Json>>> samplers;
    std::vector<std::vector<std::size_t>> ofChannel;
};

// A track's times and values as new accessors (their positions in the packer's list).
std::pair<std::size_t, std::size_t> packTrack(const Track& t, Packer& packer, bool compress) {
    // weights are SCALAR whatever the number of morph targets
    const int width = t.path == TargetPath::Weights || isWeightsArray(t.pointer) ? 1 : t.components;
    // Compressed, through the filter the compact stage rounded the track to (what was measured)
    const MeshoptFilter filter = compress ? t.meshoptFilter : MeshoptFilter::None;
    const std::size_t input = packer.add(t.times, 1, true);
    return {input, packer.add(t.values, width, false, t.storage, filter, t.meshoptBits)};
}

// A track's sampler: the stored one's accessors (keepSource), or the track's times and values packed
// as new accessors.
SamplerKey samplerKeyOf(const Track& t, Json& animation, Packer& packer, bool compress) {
    if (t.keepSource) {
        const Json& old = animation["samplers"][std::size_t(t.sourceSampler)];
        return SamplerKey{required(old, "input").get<std::size_t>(),
                          required(old, "output").get<std::size_t>(),
                          t.interpolation,
                          t.sourceSampler,
                          {},
                          true};
    }
    const auto [input, output] = packTrack(t, packer, compress);
    std::string extra;
    const Json& samplers = animation["samplers"];
    if (t.sourceSampler >= 0 && std::size_t(t.sourceSampler) < samplers.size()) {
        Json rest = samplers[std::size_t(t.sourceSampler)];
        for (const char* key : {"input", "output", "interpolation"}) rest.erase(key);
        if (!rest.empty()) extra = rest.dump();
    }
    return SamplerKey{input, output, t.interpolation, -1, std::move(extra)};
}

// Encodes the tracks: samplers are rebuilt per replaced animation, each new one from the JSON of the
// sampler it replaces (so its extensions and extras stay).
NewSamplers encodeTracks(Json& animations, const std::vector<Clip>& clips, Packer& packer, bool compress) {
    NewSamplers ns{std::vector<std::vector<std::pair<SamplerKey, Json>>>(animations.size()),
                   std::vector<std::vector<std::size_t>>(animations.size())};
    for (const Clip& c : clips) {
        const std::size_t ai = std::size_t(c.sourceIndex);
        std::map<SamplerKey, std::size_t> index;
        for (const Track& t : c.tracks) {
            if (t.dropped) {
                ns.ofChannel[ai].push_back(std::size_t(-1));
                continue;
            }
            const SamplerKey key = samplerKeyOf(t, animations[ai], packer, compress);
            auto [it, inserted] = index.emplace(key, ns.samplers[ai].size());
            if (inserted) {
                Json s = Json::object();
                const Json& old = animations[ai]["samplers"];
                if (t.sourceSampler >= 0 && std::size_t(t.sourceSampler) < old.size())
                    s = old[std::size_t(t.sourceSampler)];
                s["input"] = key.input;
                s["output"] = key.output;
                // LINEAR is glTF's default: a rebuilt sampler says only what differs from it
                if (!key.stored && t.interpolation == Interpolation::Linear) s.erase("interpolation");
                else if (!key.stored) s["interpolation"] = toString(t.interpolation);
                ns.samplers[ai].emplace_back(key, std::move(s));
            }
            ns.ofChannel[ai].push_back(it->second);
        }
    }
    return ns;
}

// The accessor references of the animations, once the new accessors have their places: kept animations'
// samplers renumbered; replaced ones get their new samplers, and their channels (less the dropped ones,
// the others keeping their JSON: targets, extensions, extras) point at them.
void rewriteAnimations(Json& animations, const std::set<std::size_t>& replaced, const Renumbering& acc,
                       NewSamplers& ns) {
    for (std::size_t a = 0; a < animations.size(); ++a) {
        Json& anim = animations[a];
        if (!replaced.count(a)) {
            forEachSamplerAccessorRef(anim, [&](Json& ref) { renumber(ref, acc.oldToNew); });
            continue;
        }
        Json samplers = Json::array();
        for (auto& [key, s] : ns.samplers[a]) {
            s["input"] = key.stored ? acc.oldToNew[key.input] : acc.addedAt[key.input];
            s["output"] = key.stored ? acc.oldToNew[key.output] : acc.addedAt[key.output];
            samplers.push_back(std::move(s));
        }
        anim["samplers"] = std::move(samplers);
        Json channels = Json::array();
        for (std::size_t c = 0; c < anim["channels"].size(); ++c) {
            if (ns.ofChannel[a][c] == std::size_t(-1)) continue;
            Json ch = std::move(anim["channels"][c]);
            ch["sampler"] = ns.ofChannel[a][c];
            channels.push_back(std::move(ch));
        }
        anim["channels"] = std::move(channels);
    }
}

// Uncompressed, the new data becomes a buffer of its own with one bufferView (appended to `addedViews`);
// the writer lays buffers out anew. Returns the bytes written.
std::size_t addPlainBuffer(Document& doc, Json& j, Blob& blob, const std::shared_ptr<PieceOwner>& owner,
                           std::vector<Json>& addedViews) {
    blob.pad4();
    const std::size_t written = blob.size();
    if (!blob.empty()) {
        Json view = Json::object();
        view["buffer"] = j["buffers"].size();
        view["byteOffset"] = 0;  // the writer places it
        view["byteLength"] = blob.size();
        addedViews.push_back(std::move(view));
        Json buffer = Json::object();
        buffer["byteLength"] = blob.size();
        j["buffers"].push_back(std::move(buffer));
        doc.buffers.emplace_back(owner, std::move(blob.pieces), blob.size());
    }
    return written;
}

// One group's bufferView, compressed: its stream appended to `compressed` (data buffer `dataBuffer`),
// its decoded bytes to `plain` (the fallback buffer without data, `fallback`), which the view covers.
Json compressGroup(const Packer& packer, std::size_t g, std::size_t dataBuffer, std::size_t fallback, Blob& compressed,
                   Blob& plain) {
    const Blob& b = packer.blobs[g];
    const GroupKey& k = packer.groups[g];
    const std::size_t count = b.size() / k.stride;
    // each accessor through the filter at its own bits
    std::vector<std::uint8_t> filtered(b.size());
    for (std::size_t a = 0; a < packer.accessors.size(); ++a) {
        if (packer.groupOf[a] != g) continue;
        const auto [offset, bytes] = packer.ranges[a];
        const std::vector<std::uint8_t> part =
            meshoptFilterEncode(k.filter, packer.filterBits[a], b.data() + offset, bytes / k.stride, k.stride);
        if (!part.empty()) std::memcpy(filtered.data() + offset, part.data(), part.size());
    }
    const std::vector<std::uint8_t> stream =
        meshoptEncodeAttributes(filtered.data(), b.data(), count, k.stride, k.filter);
    compressed.pad4();
    Json m = Json::object();
    m["buffer"] = dataBuffer;
    m["byteOffset"] = compressed.size();
    m["byteLength"] = stream.size();
    m["byteStride"] = k.stride;
    m["mode"] = "ATTRIBUTES";
    if (k.filter != MeshoptFilter::None) m["filter"] = meshoptFilterName(k.filter);
    m["count"] = count;
    compressed.append(stream.data(), stream.size());
    Json view = Json::object();
    view["buffer"] = fallback;
    view["byteOffset"] = plain.size();
    view["byteLength"] = b.size();
    view["extensions"] = Json::object();
    view["extensions"]["EXT_meshopt_compression"] = std::move(m);
    plain.append(b.data(), b.size());
    return view;
}

// Compressed: a bufferView per group (appended to `addedViews`) in a fallback buffer without data, its
// compressed stream in a new data buffer; the extension becomes used and required. Returns the bytes
// of the compressed streams.
std::size_t addCompressedBuffers(Document& doc, Json& j, const Packer& packer, std::vector<Json>& addedViews) {
    const std::size_t dataBuffer = j["buffers"].size(), fallback = dataBuffer + 1;
    Blob compressed, plain;
    for (std::size_t g = 0; g < packer.blobs.size(); ++g)
        addedViews.push_back(compressGroup(packer, g, dataBuffer, fallback, compressed, plain));
    compressed.pad4();
    const std::size_t written = compressed.size();
    Json data = Json::object();
    data["byteLength"] = compressed.size();
    j["buffers"].push_back(std::move(data));
    Json fallbackBuffer = Json::object();
    fallbackBuffer["byteLength"] = plain.size();
    fallbackBuffer["extensions"] = {{"EXT_meshopt_compression", {{"fallback", true}}}};
    j["buffers"].push_back(std::move(fallbackBuffer));
    doc.buffers.emplace_back(compressed.buffer, compressed.data(), compressed.size());
    // The decoded bytes stay readable in memory; the writer never writes a decoded buffer.
    doc.buffers.emplace_back(plain.buffer, plain.data(), plain.size());
    doc.bufferUnavailable.resize(doc.buffers.size());
    doc.bufferDecoded.resize(doc.buffers.size(), false);
    doc.bufferDecoded[fallback] = true;
    for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
        Json& list = j[key];
        if (std::find(list.begin(), list.end(), "EXT_meshopt_compression") == list.end())
            list.push_back("EXT_meshopt_compression");
    }
    return written;
}

// The new bufferViews take their places. References to kept views are renumbered, then the new
// accessors are pointed at the new views (the indices they were created with are not old ones and must
// not go through the renumbering).
void placeNewViews(Json& j, const std::vector<bool>& removeView, std::vector<Json> addedViews, const Renumbering& acc,
                   const Packer& packer) {
    Renumbering views = replaceEntries(j["bufferViews"], removeView, std::move(addedViews));
    std::vector<int> groupOfNew(j["accessors"].size(), -1);
    for (std::size_t i = 0; i < acc.addedAt.size(); ++i)
        groupOfNew[std::size_t(acc.addedAt[i])] = int(packer.groupOf[i]);
    forEachBufferViewRef(j, [&](Json& ref) { renumber(ref, views.oldToNew); });
    std::size_t ai = 0;
    forEachIn(j, "accessors", [&](Json& a) {
        const int g = groupOfNew[ai++];
        if (g >= 0) a["bufferView"] = views.addedAt.at(std::size_t(g));
    });
}

// The arrays addMissingArrays added and nothing filled go again: the document gains no empty arrays.
void dropAddedEmptyArrays(Json& j, const std::map<std::string, bool>& had) {
    for (const char* key : {"bufferViews", "accessors", "buffers", "extensionsUsed", "extensionsRequired"})
        if (j.contains(key) && j[key].empty() && !had.at(key)) j.erase(key);
}

}  // namespace

std::size_t compressedBytes(const std::vector<Track>& tracks) {
    Packer packer(true);
    // the samplers' JSON too: tracks whose accessors come out equal share one (encodeTracks)
    std::set<std::tuple<std::size_t, std::size_t, Interpolation>> samplers;
    std::size_t bytes = 0;
    for (const Track& t : tracks)
        if (!t.dropped && !t.keepSource) {
            const auto [input, output] = packTrack(t, packer, true);
            if (!samplers.emplace(input, output, t.interpolation).second) continue;
            Json s = {{"input", input}, {"output", output}};
            if (t.interpolation != Interpolation::Linear) s["interpolation"] = toString(t.interpolation);
            bytes += s.dump().size() + 1;
        }
    for (const Json& a : packer.accessors) bytes += a.dump().size();
    Blob compressed, plain;
    for (std::size_t g = 0; g < packer.blobs.size(); ++g)
        bytes += compressGroup(packer, g, 0, 1, compressed, plain).dump().size();
    return bytes + compressed.size();
}

std::size_t encodeAnimations(Document& doc, std::vector<Clip> given, const EncodeOptions& options) {
    Json& j = doc.json;
    if (given.empty()) return 0;
    const bool compress = options.compression == Compression::Meshopt;
    // Uncompressed, the new buffer is pieces over the tracks' own arrays: the clips move into what keeps them.
    auto owner = std::make_shared<PieceOwner>();
    owner->clips = std::move(given);
    const std::vector<Clip>& clips = owner->clips;
    const std::set<std::size_t> replaced = replacedAnimations(j, clips);
    const std::map<std::string, bool> had = addMissingArrays(j, compress);
    Json& animations = j["animations"];

    // Accessors used by the replaced samplers and by nothing else go, with the bufferViews only they read;
    // channels written back as stored keep theirs.
    const AnimationOnly dropped = animationOnly(j, replaced, keptSourceAccessors(j, clips));

    Packer packer(compress, compress ? nullptr : owner);
    NewSamplers samplers = encodeTracks(animations, clips, packer, compress);

    // Place the new accessors, renumber every reference to kept ones.
    const Renumbering acc = replaceEntries(j["accessors"], dropped.accessors, packer.accessors);
    forEachNonAnimationAccessorRef(j, [&](Json& ref) { renumber(ref, acc.oldToNew); });
    rewriteAnimations(animations, replaced, acc, samplers);

    std::vector<Json> addedViews;
    std::size_t written = 0;
    if (!compress) written = addPlainBuffer(doc, j, packer.blobs[0], owner, addedViews);
    else if (!packer.accessors.empty()) written = addCompressedBuffers(doc, j, packer, addedViews);
    placeNewViews(j, dropped.views, std::move(addedViews), acc, packer);
    dropAddedEmptyArrays(j, had);
    return written;
}

}  // namespace retime
