#pragma once
// KHR_draco_mesh_compression (internal): the one place a Draco stream is decoded, for the reader's check of
// every compressed primitive and for measuring, which reads positions and skin weights from the stream.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "retime/document.hpp"

namespace draco {
class Mesh;
}

namespace retime {

// The decoded Draco mesh of one primitive.
class DracoMesh {
public:
    // The mesh stored in bufferView `view`. Throws InputError "<where>: cannot decode the compressed mesh:
    // <Draco's reason>" for a stream Draco refuses.
    DracoMesh(const Document& doc, std::size_t view, const std::string& where);
    DracoMesh(DracoMesh&&) noexcept;
    DracoMesh& operator=(DracoMesh&&) noexcept;
    ~DracoMesh();

    std::size_t faceCount() const;
    // The components of the attribute with unique id `id`; nullopt where the mesh has no such attribute.
    std::optional<int> components(std::uint64_t id) const;
    // Attribute `id` (the primitive's attribute `name`, read by `accessor`) as `count` vertices of `width`
    // floats, missing components 0, a normalized accessor over an attribute Draco does not normalize
    // decoded as the spec decodes it. Throws InputError naming `where` for a missing attribute, a point
    // count other than `count` or a value Draco cannot convert.
    std::vector<float> attributeFloats(std::uint32_t id, const std::string& name, const Json& accessor,
                                       std::size_t count, int width, const std::string& where) const;

private:
    std::unique_ptr<draco::Mesh> mesh_;
};

// Decodes each compressed primitive whose stream has bytes and checks it against the primitive's accessors
// (the extension requires them to agree; tinygltf 2.7 trusts them, see gltf_read.cpp). Throws InputError
// naming the mesh and primitive.
void checkDracoPrimitives(const Document& doc);

}  // namespace retime
