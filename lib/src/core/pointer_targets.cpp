#include "core/pointer_targets.hpp"

#include <string>

namespace retime {

const char* toString(ValueKind kind) {
    switch (kind) {
        case ValueKind::Position: return "position";
        case ValueKind::Direction: return "direction";
        case ValueKind::Colour: return "colour";
        case ValueKind::Factor: return "factor";
        case ValueKind::Angle: return "angle";
        case ValueKind::Quaternion: return "quaternion";
        case ValueKind::Weights: return "weights";
    }
    return "unknown";
}

namespace {

constexpr ValueKind Pos = ValueKind::Position, Dir = ValueKind::Direction, Col = ValueKind::Colour,
                    Fac = ValueKind::Factor, Ang = ValueKind::Angle, Quat = ValueKind::Quaternion,
                    W = ValueKind::Weights;

struct Row {
    const char* pattern;
    int components;
    ValueKind kind;
    const char* unit;
};

// The Object Model's mutable properties (glTF 2.0 Asset Object Model, "Core Pointers" and "Extension
// Pointers"), except the KHR_texture_transform ones, which apply to every textureInfo below.
constexpr Row kProperties[] = {
    {"/cameras/{}/orthographic/xmag", 1, Pos, "units"},
    {"/cameras/{}/orthographic/ymag", 1, Pos, "units"},
    {"/cameras/{}/orthographic/zfar", 1, Pos, "units"},
    {"/cameras/{}/orthographic/znear", 1, Pos, "units"},
    {"/cameras/{}/perspective/aspectRatio", 1, Fac, "ratio"},
    {"/cameras/{}/perspective/yfov", 1, Ang, "radians"},
    {"/cameras/{}/perspective/zfar", 1, Pos, "units"},
    {"/cameras/{}/perspective/znear", 1, Pos, "units"},
    {"/materials/{}/alphaCutoff", 1, Fac, "unitless"},
    {"/materials/{}/emissiveFactor", 3, Col, "linear RGB"},
    {"/materials/{}/normalTexture/scale", 1, Fac, "unitless"},
    {"/materials/{}/occlusionTexture/strength", 1, Fac, "unitless"},
    {"/materials/{}/pbrMetallicRoughness/baseColorFactor", 4, Col, "linear RGBA"},
    {"/materials/{}/pbrMetallicRoughness/metallicFactor", 1, Fac, "unitless"},
    {"/materials/{}/pbrMetallicRoughness/roughnessFactor", 1, Fac, "unitless"},
    {"/meshes/{}/weights", 0, W, "absolute"},
    {"/meshes/{}/weights/{}", 1, W, "absolute"},
    {"/nodes/{}/translation", 3, Pos, "units"},
    {"/nodes/{}/rotation", 4, Quat, "unit quaternion"},
    {"/nodes/{}/scale", 3, Dir, "ratio"},
    {"/nodes/{}/weights", 0, W, "absolute"},
    {"/nodes/{}/weights/{}", 1, W, "absolute"},
    {"/extensions/KHR_lights_punctual/lights/{}/color", 3, Col, "linear RGB"},
    {"/extensions/KHR_lights_punctual/lights/{}/intensity", 1, Fac, "candela (point, spot) or lux (directional)"},
    {"/extensions/KHR_lights_punctual/lights/{}/range", 1, Pos, "units"},
    {"/extensions/KHR_lights_punctual/lights/{}/spot/innerConeAngle", 1, Ang, "radians"},
    {"/extensions/KHR_lights_punctual/lights/{}/spot/outerConeAngle", 1, Ang, "radians"},
    {"/materials/{}/extensions/KHR_materials_anisotropy/anisotropyStrength", 1, Fac, "unitless"},
    {"/materials/{}/extensions/KHR_materials_anisotropy/anisotropyRotation", 1, Ang, "radians"},
    {"/materials/{}/extensions/KHR_materials_clearcoat/clearcoatFactor", 1, Fac, "unitless"},
    {"/materials/{}/extensions/KHR_materials_clearcoat/clearcoatRoughnessFactor", 1, Fac, "unitless"},
    {"/materials/{}/extensions/KHR_materials_clearcoat/clearcoatNormalTexture/scale", 1, Fac, "unitless"},
    {"/materials/{}/extensions/KHR_materials_dispersion/dispersion", 1, Fac, "unitless"},
    {"/materials/{}/extensions/KHR_materials_emissive_strength/emissiveStrength", 1, Fac, "unitless"},
    {"/materials/{}/extensions/KHR_materials_ior/ior", 1, Fac, "unitless"},
    {"/materials/{}/extensions/KHR_materials_iridescence/iridescenceFactor", 1, Fac, "unitless"},
    {"/materials/{}/extensions/KHR_materials_iridescence/iridescenceIor", 1, Fac, "unitless"},
    {"/materials/{}/extensions/KHR_materials_iridescence/iridescenceThicknessMinimum", 1, Fac, "nanometres"},
    {"/materials/{}/extensions/KHR_materials_iridescence/iridescenceThicknessMaximum", 1, Fac, "nanometres"},
    {"/materials/{}/extensions/KHR_materials_sheen/sheenColorFactor", 3, Col, "linear RGB"},
    {"/materials/{}/extensions/KHR_materials_sheen/sheenRoughnessFactor", 1, Fac, "unitless"},
    {"/materials/{}/extensions/KHR_materials_specular/specularFactor", 1, Fac, "unitless"},
    {"/materials/{}/extensions/KHR_materials_specular/specularColorFactor", 3, Col, "linear RGB"},
    {"/materials/{}/extensions/KHR_materials_transmission/transmissionFactor", 1, Fac, "unitless"},
    {"/materials/{}/extensions/KHR_materials_volume/thicknessFactor", 1, Pos, "units"},
    {"/materials/{}/extensions/KHR_materials_volume/attenuationDistance", 1, Pos, "units"},
    {"/materials/{}/extensions/KHR_materials_volume/attenuationColor", 3, Col, "linear RGB"},
    {"/nodes/{}/extensions/EXT_lights_ies/multiplier", 1, Fac, "unitless"},
    {"/nodes/{}/extensions/EXT_lights_ies/color", 3, Col, "linear RGB"},
    {"/extensions/EXT_lights_image_based/lights/{}/rotation", 4, Quat, "unit quaternion"},
    {"/extensions/EXT_lights_image_based/lights/{}/intensity", 1, Fac, "unitless"},
};

// Every textureInfo of the core material and the extensions above: KHR_texture_transform's offset,
// rotation and scale are animatable on each.
constexpr const char* kTextures[] = {
    "/materials/{}/normalTexture",
    "/materials/{}/occlusionTexture",
    "/materials/{}/emissiveTexture",
    "/materials/{}/pbrMetallicRoughness/baseColorTexture",
    "/materials/{}/pbrMetallicRoughness/metallicRoughnessTexture",
    "/materials/{}/extensions/KHR_materials_anisotropy/anisotropyTexture",
    "/materials/{}/extensions/KHR_materials_clearcoat/clearcoatTexture",
    "/materials/{}/extensions/KHR_materials_clearcoat/clearcoatRoughnessTexture",
    "/materials/{}/extensions/KHR_materials_clearcoat/clearcoatNormalTexture",
    "/materials/{}/extensions/KHR_materials_iridescence/iridescenceTexture",
    "/materials/{}/extensions/KHR_materials_iridescence/iridescenceThicknessTexture",
    "/materials/{}/extensions/KHR_materials_sheen/sheenColorTexture",
    "/materials/{}/extensions/KHR_materials_sheen/sheenRoughnessTexture",
    "/materials/{}/extensions/KHR_materials_specular/specularTexture",
    "/materials/{}/extensions/KHR_materials_specular/specularColorTexture",
    "/materials/{}/extensions/KHR_materials_transmission/transmissionTexture",
    "/materials/{}/extensions/KHR_materials_volume/thicknessTexture",
};

struct Table {
    std::vector<std::string> patterns;  // owns the texture-transform patterns the entries view
    std::vector<PointerTarget> entries;
    Table() {
        for (const Row& r : kProperties) entries.push_back({r.pattern, r.components, r.kind, r.unit});
        patterns.reserve(std::size(kTextures) * 3);
        for (const char* t : kTextures)
            for (const char* p :
                 {"/extensions/KHR_texture_transform/offset", "/extensions/KHR_texture_transform/rotation",
                  "/extensions/KHR_texture_transform/scale"})
                patterns.push_back(std::string(t) + p);
        for (std::size_t i = 0; i < patterns.size(); ++i) {
            // offset, rotation, scale in turn: UV offset, radians about the UV origin, UV scale
            static constexpr Row kTransform[] = {{"", 2, Dir, "UV"}, {"", 1, Ang, "radians"}, {"", 2, Dir, "ratio"}};
            const Row& r = kTransform[i % 3];
            entries.push_back({patterns[i], r.components, r.kind, r.unit});
        }
    }
};

const Table& table() {
    static const Table t;
    return t;
}

// Matches `pointer` against `pattern`, collecting the numbers that stand for {}.
bool matches(std::string_view pattern, std::string_view pointer, std::vector<std::size_t>& indices) {
    indices.clear();
    std::size_t p = 0, q = 0;
    while (p < pattern.size()) {
        if (pattern.compare(p, 2, "{}") == 0) {
            std::size_t digits = 0, value = 0;
            while (q + digits < pointer.size() && pointer[q + digits] >= '0' && pointer[q + digits] <= '9' &&
                   digits < 10)
                value = value * 10 + std::size_t(pointer[q + digits] - '0'), ++digits;
            // RFC 6901 array indices: "0" or digits without a leading zero; more than 9 digits is no index a file has
            if (digits == 0 || digits > 9 || (digits > 1 && pointer[q] == '0')) return false;
            indices.push_back(value);
            q += digits, p += 2;
            continue;
        }
        if (q >= pointer.size() || pattern[p] != pointer[q]) return false;
        ++p, ++q;
    }
    return q == pointer.size();
}

}  // namespace

std::span<const PointerTarget> pointerTargets() { return table().entries; }

std::optional<PointerMatch> matchPointer(std::string_view pointer) {
    PointerMatch m;
    for (const PointerTarget& t : table().entries)
        if (matches(t.pattern, pointer, m.indices)) {
            m.target = &t;
            return m;
        }
    return std::nullopt;
}

bool isWeightsArray(std::string_view pointer) {
    const auto m = matchPointer(pointer);
    return m && m->target->components == 0;
}

const char* deviationUnit(const PointerTarget& target) {
    return target.kind == ValueKind::Quaternion ? "degrees" : target.unit;
}

const char* pointerDeviationUnit(std::string_view pointer) {
    const auto m = matchPointer(pointer);
    return m ? deviationUnit(*m->target) : "units";
}

}  // namespace retime
