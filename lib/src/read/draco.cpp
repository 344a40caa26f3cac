#include "read/draco.hpp"

#include <algorithm>

#include <draco/compression/decode.h>

#include "retime/error.hpp"
#include "retime/impl/decode.hpp"
#include "read/component_type.hpp"
#include "read/json_check.hpp"
#include "read/refs.hpp"

namespace retime {

DracoMesh::DracoMesh(const Document& doc, std::size_t view, const std::string& where) {
    const auto [data, length] = bufferViewBytes(doc, view);
    draco::DecoderBuffer input;
    input.Init(reinterpret_cast<const char*>(data), length);
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&input);
    if (!decoded.ok())
        throw InputError(where + ": cannot decode the compressed mesh: " + decoded.status().error_msg_string());
    mesh_ = std::move(decoded).value();
}

DracoMesh::DracoMesh(DracoMesh&&) noexcept = default;
DracoMesh& DracoMesh::operator=(DracoMesh&&) noexcept = default;
DracoMesh::~DracoMesh() = default;

std::size_t DracoMesh::faceCount() const { return mesh_->num_faces(); }

std::optional<int> DracoMesh::components(std::uint64_t id) const {
    // Draco's unique ids are 32-bit; a larger one in the file names no attribute.
    const draco::PointAttribute* a = id <= 0x7fffffffu ? mesh_->GetAttributeByUniqueId(std::uint32_t(id)) : nullptr;
    if (!a) return std::nullopt;
    return a->num_components();
}

std::vector<float> DracoMesh::attributeFloats(std::uint32_t id, const std::string& name, const Json& accessor,
                                              std::size_t count, int width, const std::string& where) const {
    const draco::PointAttribute* a = mesh_->GetAttributeByUniqueId(id);
    if (!a) throw InputError(where + ": Draco attribute " + std::to_string(id) + " of " + name + " is missing");
    if (mesh_->num_points() != count)
        throw InputError(where + ": the Draco mesh has " + std::to_string(mesh_->num_points()) +
                         " points, the accessor " + std::to_string(count));
    const bool normalize = accessor.value("normalized", false) && !a->normalized();
    const int componentType = required(accessor, "componentType").get<int>();
    std::vector<float> out(count * std::size_t(width), 0.0f);
    std::vector<double> v(std::size_t(std::max<int>(width, a->num_components())));
    for (std::size_t i = 0; i < count; ++i) {
        if (!a->ConvertValue<double>(a->mapped_index(draco::PointIndex(std::uint32_t(i))),
                                     std::int8_t(a->num_components()), v.data()))
            throw InputError(where + ": cannot read Draco attribute " + name);
        for (int c = 0; c < width && c < a->num_components(); ++c)
            out[i * std::size_t(width) + std::size_t(c)] =
                float(normalize ? normalizedValue(v[std::size_t(c)], componentType) : v[std::size_t(c)]);
    }
    return out;
}

void checkDracoPrimitives(const Document& doc) {
    const Json& j = doc.json;
    if (!j.contains("meshes")) return;
    for (std::size_t m = 0; m < required(j, "meshes").size(); ++m) {
        const Json& mesh = required(j, "meshes")[m];
        for (std::size_t p = 0; p < required(mesh, "primitives").size(); ++p) {
            const Json& prim = required(mesh, "primitives")[p];
            const Json* exts = member(prim, "extensions");
            const Json* ext = exts ? member(*exts, "KHR_draco_mesh_compression") : nullptr;
            if (!ext) continue;
            const std::string where =
                "mesh " + std::to_string(m) + " primitive " + std::to_string(p) + " KHR_draco_mesh_compression";
            const std::size_t view = required(*ext, "bufferView").get<std::size_t>();
            if (!viewReadable(doc, view)) continue;  // only an error where something reads it (skin.cpp)
            const DracoMesh decoded(doc, view, where);
            for (auto& [name, id] : required(*ext, "attributes").items()) {
                if (!required(prim, "attributes").contains(name))
                    throw InputError(where + " compresses attribute " + name + ", which the primitive does not have");
                const std::optional<int> dracoComponents = decoded.components(id.get<std::uint64_t>());
                if (!dracoComponents)
                    throw InputError(where + " attribute " + name + " refers to Draco attribute " + id.dump() +
                                     ", which the compressed mesh does not have");
                const Json& acc =
                    required(j, "accessors")[required(required(prim, "attributes"), name).get<std::size_t>()];
                const int components = typeComponents(required(acc, "type").get<std::string>());
                if (components < 1 || components > 4 || *dracoComponents != components)
                    throw InputError(where + " attribute " + name + " has " + std::to_string(*dracoComponents) +
                                     " components in the compressed mesh, its accessor is " +
                                     required(acc, "type").get<std::string>());
            }
            if (const Json* indices = member(prim, "indices")) {
                const int type =
                    required(required(j, "accessors")[indices->get<std::size_t>()], "componentType").get<int>();
                if (type != kUByte && type != kUShort && type != kUInt)
                    throw InputError(where + ": the indices accessor has componentType " + std::to_string(type) +
                                     ", not UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
                if (decoded.faceCount() == 0)
                    throw InputError(where + ": the compressed mesh has no faces for its indices");
            }
        }
    }
}

}  // namespace retime
