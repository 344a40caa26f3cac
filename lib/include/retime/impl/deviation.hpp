#pragma once
// How far an output curve strays from its source: the maximum over time, found exactly (to a stated
// tolerance), not sampled.
#include <string>
#include <vector>

#include "retime/impl/pose.hpp"
#include "retime/impl/rate.hpp"
#include "retime/impl/skin.hpp"
#include "retime/impl/track.hpp"

namespace retime {

// Units by path: rotation in degrees (angle between the two rotations), translation and pointer values
// in scene units (Euclidean distance), scale as a ratio (max over components of |out/src - 1|, absolute
// where the source component is ~0), weights absolute (max component difference).
struct Deviation {
    double max = 0.0;
    double atTime = 0.0;  // output time of the worst point
};

// Method: the merged key times of both curves (source keys mapped to the output timeline, output keys)
// split time into gaps inside which each curve is one segment. A Lipschitz bound on the difference is
// derived per gap from the two segments (for two slerp arcs from their constant world angular velocities,
// for splines from the Bernstein hulls of their derivatives), so a gap whose bound cannot beat the
// largest difference seen is skipped, and the others are bisected until it cannot. The reported maximum
// is never below the true one by more than the tolerance: 1e-4 degrees or 0.05 % for rotations, 0.05 %
// (at least 1e-9) otherwise. Where both curves step (STEP) at times that differ by less than the float32
// resolution of the key times, they are compared as a player sees them: as stepping together. The source
// plays as authored (rotations: the exact slerp of its normalized keys); an output rotation stored as
// normalized integers plays as three.js interpolates it (Quaternion.slerpFlat on the dequantized keys),
// its direction compared; float outputs by the exact slerp, within 5.9e-5 degrees of slerpFlat's (see
// measureDeviation in deviation.cpp).
Deviation measureDeviation(const Track& source, const Track& output, const TimeMap& map);

// --- whole-pose figures (skins and props) ------------------------------------------------------------

// A skin's largest vertex displacement between the source and the output pose, in scene units.
struct SkinDeviation {
    int skin = -1, node = -1;  // the skin, and the mesh node it deforms
    std::string name;          // the skin's name
    double max = 0.0;
    double diagonal = 0.0;  // of the mesh's rest bounding box; max / diagonal is the relative figure
    double atTime = 0.0;
    std::size_t vertex = 0;  // over the mesh's primitives, in order
    int joint = -1;          // node of the joint weighing most on that vertex
    bool morphed = false;    // the mesh has morph targets and the animation plays its weights
    double relative() const { return diagonal > 0 ? max / diagonal : 0.0; }
};

// A mesh without a skin that the animation moves: on an animated node or below one (as on the "-Pivot"
// child assimp puts under an animated node), or whose morph weights it plays. The largest displacement
// of its sampled vertices (RigidMesh, skin.hpp), morph targets applied with the played weights, between
// the source and the output pose, in scene units.
struct MeshDeviation {
    int node = -1, mesh = -1;  // the node carrying the mesh, and the mesh
    std::string name;          // the node's name
    int movedBy = -1;          // the nearest node at or above it that the animation animates
    bool morphed = false;      // the mesh has morph targets and the animation plays the node's weights
    double max = 0.0;
    // Of the mesh's bounding box, its diagonal through the node's rest world matrix (scene units);
    // max / diagonal is the relative figure.
    double diagonal = 0.0;
    double atTime = 0.0;
    std::size_t vertex = 0;  // over the mesh's primitives, in order
    std::size_t sampledVertices = 0, vertices = 0;
    double relative() const { return diagonal > 0 ? max / diagonal : 0.0; }
};

// An animated node outside any skin with no mesh at or below it that is measured as a MeshDeviation (a
// camera, an empty): world displacement of its origin and of the six points at `shellDistance` along its
// local axes (the larger of 1 and its mesh's radius).
struct NodeDeviation {
    int node = -1;
    std::string name;
    double origin = 0.0, shell = 0.0, shellDistance = 1.0;
    double atTime = 0.0;  // of the worst shell displacement
};

struct PoseDeviation {
    std::vector<SkinDeviation> skins;   // skins the animation moves
    std::vector<NodeDeviation> nodes;   // nodes it animates that are not joints of a skin, nothing measured below
    std::vector<MeshDeviation> meshes;  // meshes without a skin it moves (given a RigidMeshSource)
};

// Plays every channel of one animation, source (at plan.map.toSource(t), clamped to the plan's source
// range) against output, over the rig, by the report's playback model (the one model,
// lib/src/measure/pose_player.hpp): each side as three.js plays it, skinned with the weights as its loader
// loads them. This overload measures skins and props (no meshes without a skin: the report's figures come from
// the internal one, which measures those too). Time grid: every source and output key time of the animation,
// then golden-section refinement in the gaps beside each figure's worst time. A joint whose worst
// possible contribution at a time (its matrix difference times the reach of its vertices) cannot beat
// the skin's figure so far is not skinned there. `shellDistance` is per node. `threads` split the time
// grid; the figures do not depend on it.
PoseDeviation measurePoseDeviation(const Rig& rig, const Skins& skins, const std::vector<double>& shellDistance,
                                   const std::vector<const Track*>& sources, const std::vector<const Track*>& outputs,
                                   const RetimePlan& plan, int threads = 1);

}  // namespace retime
