#pragma once
// The node hierarchy at rest and what a track animates of it; the player that poses it at a time
// (forward kinematics over the animation's channels) is internal, lib/src/measure/pose_player.hpp.
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "retime/impl/decode.hpp"
#include "retime/document.hpp"
#include "retime/impl/evaluate.hpp"
#include "retime/impl/rate.hpp"
#include "retime/impl/rotation.hpp"
#include "retime/impl/track.hpp"

namespace retime {

struct RestNode {
    glm::dvec3 translation{0.0}, scale{1.0};
    Quat rotation{1.0, 0.0, 0.0, 0.0};  // normalized
    // The rotation as the file stores it (a matrix node's: decomposed), which a player composes as it is:
    // three.js builds the node's matrix from the raw quaternion, so a key off unit length scales the node.
    // Unset (rigs built by hand): `rotation`.
    std::optional<Quat> storedRotation;
    std::optional<glm::dmat4> matrix;  // a node given by a matrix (spec: never animated)
    int parent = -1;
    int mesh = -1, skin = -1;
    std::vector<double> weights;  // morph weights (node's, else its mesh's)
    std::string name;
    // How many of the file's animations have channels on the node's translation, rotation, scale and weights
    // (indexed by TargetPath; plain targets and KHR_animation_pointer ones), 0 where every one of them holds
    // the rest value exactly: a property at most one animation moves shows its rest value whenever that one
    // does not (rigOf; 0 in rigs built by hand).
    std::array<int, 4> animatedBy{};
};

// The node hierarchy at rest. `order` lists every node reachable from a root, parents first.
struct Rig {
    std::vector<RestNode> nodes;
    std::vector<int> order;
};

// Throws InputError for a hierarchy glTF forbids (a node with two parents, a cycle).
Rig rigOf(const Document& doc);
// The same, a broken hierarchy built as a player builds it instead (`inspect`, which lists the problem).
Rig rigOf(const Document& doc, bool tolerateBrokenHierarchy);

// The node and property a track animates, also through KHR_animation_pointer ("/nodes/3/translation").
// Nothing for tracks that do not move a node (materials, unknown paths).
struct NodeTarget {
    int node = -1;
    TargetPath path = TargetPath::Translation;
};
std::optional<NodeTarget> nodeTarget(const Track& track);

// Per node, the largest factor by which its parents can scale its translation over the clip: the product,
// over its ancestors, of each one's largest scale component (at rest, or the largest an animated scale
// reaches in `tracks`). What turns a world tolerance into a local one, and a local deviation into (at
// most) a world one.
std::vector<double> largestParentScales(const Rig& rig, const std::vector<const Track*>& tracks);

glm::dmat4 composeTRS(const glm::dvec3& t, const Quat& r, const glm::dvec3& s);

// Every node's world matrix at rest (identity for nodes no root reaches).
std::vector<glm::dmat4> restWorldMatrices(const Rig& rig);

}  // namespace retime
