#pragma once
// Skinned meshes decoded for measuring (positions, Draco-compressed or normalized-integer ones too,
// JOINTS_0/1, WEIGHTS_0/1, morph target positions) and linear blend skinning.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "retime/document.hpp"
#include "retime/impl/rotation.hpp"

namespace retime {

// Which skin weights skinning uses: as the file stores them, or as a player loads them (every pose figure
// and compaction's check, measure/pose_player.hpp).
enum class SkinWeights { Stored, Loaded };

struct Skin {
    std::string name;
    std::vector<int> joints;              // node indices
    std::vector<glm::dmat4> inverseBind;  // one per joint (identity when the skin has none)
};

// One node's skinned mesh, its primitives' vertices one after the other.
struct SkinnedMesh {
    int node = -1, skin = -1, mesh = -1;
    int influences = 4;                                // 4 or 8 (JOINTS_1 / WEIGHTS_1 present)
    std::vector<glm::dvec3> positions;                 // bind space
    std::vector<std::array<std::uint16_t, 8>> joints;  // indices into the skin's joints
    std::vector<std::array<float, 8>> weights;         // as stored (not renormalized)
    // As three.js's GLTFLoader loads them (loadedSkinWeights): empty where every vertex's are the stored
    // ones bit for bit, as for weights that sum to 1 to float precision.
    std::vector<std::array<float, 8>> loadedWeights;
    const std::vector<std::array<float, 8>>& weightsAs(SkinWeights which) const {
        return which == SkinWeights::Loaded && !loadedWeights.empty() ? loadedWeights : weights;
    }
    // POSITION displacement per morph target, one per vertex. Targets that name the same accessors share
    // one decoded array (MorphTargetCache): 2,000 targets of one 65,536-vertex accessor hold it once.
    std::vector<std::shared_ptr<const std::vector<glm::dvec3>>> targets;
    double diagonal = 0.0;  // of the rest positions' bounding box
};

struct Skins {
    std::vector<Skin> skins;
    std::vector<SkinnedMesh> meshes;  // every node that has both a mesh and a skin
};

// Morph target POSITION displacements decoded once per list of accessors (one per primitive of a mesh, -1
// where a primitive's target has no POSITION), however many targets and meshes name them.
class MorphTargetCache {
public:
    // The displacements of `accessors` one after the other; `counts` are the primitives' vertex counts.
    // Throws InputError (naming `where`) for an accessor that is not VEC3 of the primitive's count.
    std::shared_ptr<const std::vector<glm::dvec3>> get(const Document& doc, const std::vector<int>& accessors,
                                                       const std::vector<std::size_t>& counts,
                                                       const std::string& where);

private:
    std::map<std::vector<int>, std::shared_ptr<const std::vector<glm::dvec3>>> decoded_;
};

// Throws InputError for skinning data that cannot be used (joint indices past the skin's joints, a
// Draco mesh that does not decode, non-finite positions or weights). Fills loadedWeights.
Skins decodeSkins(const Document& doc);

// One vertex's weights as three.js 0.187 loads them: GLTFLoader calls SkinnedMesh.normalizeSkinWeights,
// which scales the weights by 1 / (sum of their absolute values), in double precision, and writes them
// back into the attribute: rounded to float32, or for a normalized integer accessor to its grid again
// (round(w * N) / N, N = 255 or 65535); a zero sum (1 / sum infinite) becomes (1, 0, 0, 0). `grid` gives N
// for weights 0-3 and 4-7 (0: float). three.js reads WEIGHTS_0 only; with WEIGHTS_1 (influences 8) the
// eight are normalized together, as a loader that reads both would.
std::array<float, 8> loadedSkinWeights(const std::array<float, 8>& stored, int influences,
                                       const std::array<double, 2>& grid);

// The skinned position of vertex v: morph targets applied with `morphWeights` (missing ones count 0),
// then sum of weight * jointMatrix * position, with jointMatrices[i] = world(joint i) * inverseBind[i].
glm::dvec3 skinVertex(const SkinnedMesh& mesh, std::size_t v, const std::vector<glm::dmat4>& jointMatrices,
                      const std::vector<double>& morphWeights, SkinWeights which = SkinWeights::Stored);
// The morph weights that are not 0 (of the first `targets`), as (target, weight) in target order, and the
// same skinning with them: the same value, without a pass over every target per vertex (a mesh may have
// thousands of targets, few of them weighted at a time).
using ActiveMorph = std::vector<std::pair<std::size_t, double>>;
ActiveMorph activeMorph(const std::vector<double>& morphWeights, std::size_t targets);
glm::dvec3 skinVertex(const SkinnedMesh& mesh, std::size_t v, const std::vector<glm::dmat4>& jointMatrices,
                      const ActiveMorph& morph, SkinWeights which);

// A mesh on a node without a skin, as the pose figures measure it: at a bounded sample of its vertices, in
// the mesh's own space (the node's world matrix places them). Every distinct position when the mesh has at
// most kRigidSampleCap of them; else the vertex farthest along each of kRigidDirections fixed directions
// (a set of convex-hull vertices: for a rigid motion the largest displacement is at a hull vertex, since
// |A p - B p| is convex in p), and with morph targets the vertex each target moves farthest (targets by
// reach, until the cap). Instanced meshes are decoded once and shared by their nodes.
struct RigidMesh {
    int mesh = -1;
    std::size_t vertexCount = 0;      // over the primitives, in order
    bool everyVertex = false;         // the sample holds every distinct vertex (the figure is exact)
    std::vector<glm::dvec3> samples;  // sampled positions
    std::vector<std::size_t> vertex;  // their indices over the primitives
    // Per morph target, the sampled vertices' POSITION displacements (none: all zero).
    std::vector<std::vector<glm::dvec3>> targets;
    // Where the sample is not every vertex: all of them and all their targets' displacements (shared with
    // the targets naming the same accessors), which the pose pass's tree over them searches at every time it
    // looks at, so the figure is the largest displacement of any vertex (pose_deviation.cpp).
    std::vector<glm::dvec3> positions;
    std::vector<std::shared_ptr<const std::vector<glm::dvec3>>> allTargets;
    glm::dvec3 lo{0.0}, hi{0.0};  // the bounding box of every vertex, mesh space
};
constexpr std::size_t kRigidSampleCap = 256;
constexpr std::size_t kRigidDirections = 128;

// Throws InputError as decodeSkins does. Its morph targets' accessors are decoded once each, held only
// while the sample is taken.
RigidMesh decodeRigidMesh(const Document& doc, int mesh);

// The largest distance of a mesh's rest positions from its node's origin (POSITION min/max corners; no
// decoding): the shell radius used for props. 0 when the mesh has no positions.
double meshRadius(const Document& doc, int mesh);

// The eight corners of each primitive's POSITION min/max box, in the mesh's own units (a normalized
// accessor's stored integers turned into the values they stand for, as KHR_mesh_quantization stores them).
std::vector<glm::dvec3> positionCorners(const Document& doc, int mesh);

}  // namespace retime
