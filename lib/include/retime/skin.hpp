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

struct Skin {
    std::string name;
    std::vector<int> joints;              // node indices
    std::vector<glm::dmat4> inverseBind;  // one per joint (identity when the skin has none)
};

// One node's skinned mesh, its primitives' vertices one after the other.
struct SkinnedMesh {
    int node = -1, skin = -1, mesh = -1;
    int influences = 4;                               // 4 or 8 (JOINTS_1 / WEIGHTS_1 present)
    std::vector<glm::dvec3> positions;                // bind space
    std::vector<std::array<std::uint16_t, 8>> joints; // indices into the skin's joints
    std::vector<std::array<float, 8>> weights;        // as stored (not renormalized)
    std::vector<std::vector<glm::dvec3>> targets;     // POSITION displacement per morph target
    double diagonal = 0.0;                            // of the rest positions' bounding box
};

struct Skins {
    std::vector<Skin> skins;
    std::vector<SkinnedMesh> meshes;  // every node that has both a mesh and a skin
};

// Throws InputError for skinning data that cannot be used (joint indices past the skin's joints, a
// Draco mesh that does not decode, non-finite positions or weights).
Skins decodeSkins(const Document& doc);

// The skinned position of vertex v: morph targets applied with `morphWeights` (missing ones count 0),
// then sum of weight * jointMatrix * position, with jointMatrices[i] = world(joint i) * inverseBind[i].
glm::dvec3 skinVertex(const SkinnedMesh& mesh, std::size_t v, const std::vector<glm::dmat4>& jointMatrices,
                      const std::vector<double>& morphWeights);

// The largest distance of a mesh's rest positions from its node's origin (POSITION min/max corners; no
// decoding): the shell radius used for props. 0 when the mesh has no positions.
double meshRadius(const Document& doc, int mesh);

// The eight corners of each primitive's POSITION min/max box, in the mesh's own units (a normalized
// accessor's stored integers turned into the values they stand for, as KHR_mesh_quantization stores them).
std::vector<glm::dvec3> positionCorners(const Document& doc, int mesh);

}  // namespace retime
