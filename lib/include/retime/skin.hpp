#pragma once
// Skinned meshes decoded for measuring (positions, Draco-compressed or normalized-integer ones too,
// JOINTS_0/1, WEIGHTS_0/1, morph target positions) and linear blend skinning.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "retime/document.hpp"
#include "retime/rotation.hpp"

namespace retime {

// Which skin weights skinning uses: as the file stores them (what compaction's check has always used, so
// that what it decides does not change), or as a player loads them (the report's figures).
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
    std::vector<std::vector<glm::dvec3>> targets;  // POSITION displacement per morph target
    double diagonal = 0.0;                         // of the rest positions' bounding box
};

struct Skins {
    std::vector<Skin> skins;
    std::vector<SkinnedMesh> meshes;  // every node that has both a mesh and a skin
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

// The largest distance of a mesh's rest positions from its node's origin (POSITION min/max corners; no
// decoding): the shell radius used for props. 0 when the mesh has no positions.
double meshRadius(const Document& doc, int mesh);

// The eight corners of each primitive's POSITION min/max box, in the mesh's own units (a normalized
// accessor's stored integers turned into the values they stand for, as KHR_mesh_quantization stores them).
std::vector<glm::dvec3> positionCorners(const Document& doc, int mesh);

}  // namespace retime
