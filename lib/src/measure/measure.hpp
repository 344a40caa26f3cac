#pragma once
// What measuring one animation needs besides its tracks (internal): the sources the pose pass plays,
// and the file's rig, skinned meshes and prop shells, made on first use.
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "retime/impl/skin.hpp"
#include "measure/pose_player.hpp"

namespace retime {

// The sources the pose pass plays. A channel that decoding left as stored is read again from the file a
// window of keys at a time, its times those the decoder keeps once per sampler input; the others stay
// decoded. Holding every decoded source through the pass would hold as much memory as the file has
// animation data. A channel whose rotation keys the decoder normalized is played by its keys as stored
// (`asStored`: decoded again with normalizeRotations off), as a player plays them; its normalized keys
// (decoded) are what the channel figures measure from, as they measure angles.
class PoseSources {
public:
    explicit PoseSources(std::size_t channels)
        : tracks_(channels), asStored_(channels), values_(channels), times_(channels) {}
    // From the channel pass, on any thread. `streamable`: nothing needs the decoded keys later.
    void keep(const Document& doc, std::size_t ai, std::size_t ci, Track&& source, bool streamable, TimesCache& cache,
              std::optional<Track>&& asStored = std::nullopt) {
        asStored_[ci] = std::move(asStored);
        if (asStored_[ci]) streamable = false;
        if (streamable)
            if (std::optional<StoredValues> v = storedValues(doc, ai, ci, source))
                if ((times_[ci] =
                         cache.find(std::size_t(samplerAccessors(doc, int(ai), source.sourceSampler).input)))) {
                    values_[ci] = v;
                    source.times = std::vector<float>(),
                    source.values = std::vector<float>();  // freed, not just emptied
                }
        tracks_[ci] = std::move(source);
    }
    const Track& decoded(std::size_t ci) const { return tracks_[ci]; }
    std::vector<const Track*> held() const {
        std::vector<const Track*> out;
        for (std::size_t ci = 0; ci < tracks_.size(); ++ci)
            if (!values_[ci]) out.push_back(asStored_[ci] ? &*asStored_[ci] : &tracks_[ci]);
        return out;
    }
    std::vector<StoredChannel> stored() const {
        std::vector<StoredChannel> out;
        for (std::size_t ci = 0; ci < tracks_.size(); ++ci)
            if (values_[ci]) out.push_back({&tracks_[ci], times_[ci], *values_[ci]});
        return out;
    }

private:
    std::vector<Track> tracks_;  // decoded, or what a stored channel animates (no keys)
    std::vector<std::optional<Track>> asStored_;
    std::vector<std::optional<StoredValues>> values_;
    std::vector<std::shared_ptr<const std::vector<float>>> times_;
};

// The file's rest hierarchy, skinned meshes, sampled meshes without a skin and prop shell distances, each
// made the first time a stage asks (Draco meshes are decoded only then; a mesh without a skin only when
// an animation moves a node that carries it), then shared by the file's animations.
class MeasureScene {
public:
    explicit MeasureScene(const Document& doc) : doc_(doc) {}
    const Rig& rig();
    const Skins& skins();
    const std::vector<double>& shells();
    // Mesh `mesh` sampled for measuring (decodeRigidMesh), decoded on first ask. Not thread-safe: the
    // pose pass asks before its threads start.
    const RigidMesh& rigidMesh(int mesh);
    const Skins* skinsIfDecoded() const { return skins_ ? &*skins_ : nullptr; }

private:
    const Document& doc_;
    std::optional<Rig> rig_;
    std::optional<Skins> skins_;
    std::vector<double> shells_;
    std::map<int, RigidMesh> rigidMeshes_;
};

}  // namespace retime
