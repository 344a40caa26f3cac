#pragma once
// What a KHR_animation_pointer channel animates: the one table of the properties the glTF 2.0 Asset
// Object Model makes mutable (core, KHR_texture_transform, KHR_lights_punctual, the KHR_materials_*
// extensions, EXT_lights_ies and EXT_lights_image_based), each with its width, the kind of value it holds
// and its unit. The decoder checks output accessors against it and learns which channels are quaternions
// (slerped); the report labels deviations with its units; a deviation metric picks its formula from the
// value kind. Internal to the library, but self-contained: include it and call matchPointer().
//
//   if (auto m = matchPointer("/materials/0/pbrMetallicRoughness/baseColorFactor")) {
//       m->target->components;     // 4
//       m->target->kind;           // ValueKind::Colour
//       m->target->unit;           // "linear RGBA"
//       m->indices;                // {0}: the numbers that stood for the pattern's {}
//   }
//
// Pointers the table does not list (vendor extensions, `extras`, read-only properties such as
// /nodes/{}/matrix) match nothing: the pipeline keeps such channels as generic values and inspect warns.
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace retime {

// How values of a property behave, which decides how they are interpolated and how far apart two of them
// are. Only Quaternion is slerped; every other kind is interpolated component by component (an Angle in
// radians is a scalar like any other).
enum class ValueKind {
    Position,    // a length or a place in scene units (translation, camera near/far/magnification, light range)
    Direction,   // a unitless vector or scalar ratio (scale, texture offset and scale, anisotropy strength)
    Colour,      // linear RGB or RGBA components
    Factor,      // a scalar or weight in its own unit (roughness, intensity, IOR, thickness in nm)
    Angle,       // radians (texture rotation, camera yfov, spot cone angles)
    Quaternion,  // a unit rotation (x, y, z, w)
    Weights,     // morph target weights: one per target of the mesh
};

const char* toString(ValueKind kind);  // "position", "direction", "colour", "factor", "angle", "quaternion", "weights"

struct PointerTarget {
    std::string_view pattern;  // RFC 6901 pointer with {} for each array index: "/nodes/{}/rotation"
    int components;            // floats per key; 0 for a weights array (the morph target count decides)
    ValueKind kind;
    const char* unit;  // what one unit of the values means, for reports: "units" (scene), "radians", ...
};

// Every entry, in the Object Model's order.
std::span<const PointerTarget> pointerTargets();

struct PointerMatch {
    const PointerTarget* target = nullptr;
    std::vector<std::size_t> indices;  // the array indices that stood for the pattern's {}, in order
};

// The entry a pointer names, with its indices; nothing for pointers the table does not list, and for
// indices that are not plain decimal numbers (a leading zero, a sign, more than 9 digits).
std::optional<PointerMatch> matchPointer(std::string_view pointer);

// Whether the pointer names a whole weights array (/nodes/{}/weights, /meshes/{}/weights): SCALAR
// output, one element per morph target per key, like a core weights channel.
bool isWeightsArray(std::string_view pointer);

// The unit of a deviation measured between two values of this target: "degrees" for quaternions (the
// angle between them), the target's own unit otherwise.
const char* deviationUnit(const PointerTarget& target);
// The same for a pointer; "units" for one the table does not list (values compared as stored).
const char* pointerDeviationUnit(std::string_view pointer);

}  // namespace retime
