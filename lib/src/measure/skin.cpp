#include "retime/skin.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include <draco/compression/decode.h>

#include "retime/decode.hpp"
#include "retime/error.hpp"
#include "retime/pose.hpp"
#include "read/component_type.hpp"
#include "read/json_check.hpp"

namespace retime {

namespace {

// One attribute of a primitive as floats, `width` per vertex: from its accessor, or from the Draco mesh
// when the primitive is compressed and the extension maps the attribute.
struct PrimitiveSource {
    const Json* prim = nullptr;
    const Json* draco = nullptr;  // the KHR_draco_mesh_compression object, if any
    std::unique_ptr<draco::Mesh> mesh;
};

std::vector<float> attribute(const Document& doc, const PrimitiveSource& p, const std::string& name, std::size_t count,
                             int width, const std::string& where) {
    const Json& attrs = required(*p.prim, "attributes");
    if (!attrs.contains(name)) return {};
    const int accessor = required(attrs, name).get<int>();
    if (p.mesh && required(*p.draco, "attributes").contains(name)) {
        const int id = required(required(*p.draco, "attributes"), name).get<int>();
        const draco::PointAttribute* a = p.mesh->GetAttributeByUniqueId(std::uint32_t(id));
        if (!a) throw InputError(where + ": Draco attribute " + std::to_string(id) + " of " + name + " is missing");
        if (p.mesh->num_points() != count)
            throw InputError(where + ": the Draco mesh has " + std::to_string(p.mesh->num_points()) +
                             " points, the accessor " + std::to_string(count));
        const Json& acc = required(doc.json, "accessors")[std::size_t(accessor)];
        const bool normalize = acc.value("normalized", false) && !a->normalized();
        const int componentType = required(acc, "componentType").get<int>();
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
    int components = 0;
    std::vector<float> v = readAccessor(doc, accessor, &components);
    if (components != width || v.size() != count * std::size_t(width))
        throw InputError(where + ": " + name + " has " + std::to_string(components) +
                         " components or a count that differs from POSITION");
    return v;
}

void decodeDraco(const Document& doc, PrimitiveSource& p, const std::string& where) {
    auto ext = (*p.prim).find("extensions");
    if (ext == p.prim->end() || !ext->contains("KHR_draco_mesh_compression")) return;
    p.draco = &required(*ext, "KHR_draco_mesh_compression");
    const auto [data, length] = bufferViewBytes(doc, required(*p.draco, "bufferView").get<std::size_t>());
    draco::DecoderBuffer input;
    input.Init(reinterpret_cast<const char*>(data), length);
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&input);
    if (!decoded.ok())
        throw InputError(where + ": cannot decode the compressed mesh: " + decoded.status().error_msg_string());
    p.mesh = std::move(decoded).value();
}

// The integer range N of a normalized weights accessor, which reads c as c / N; 0 for floats (and for
// integers that are not normalized, which the spec does not allow for weights).
double weightGrid(const Document& doc, const Json& attrs, const char* name) {
    if (!attrs.contains(name)) return 0.0;
    const Json& a = required(doc.json, "accessors")[required(attrs, name).get<std::size_t>()];
    if (!a.value("normalized", false)) return 0.0;
    switch (a.value("componentType", kFloat)) {
        case kUByte: return 255.0;
        case kUShort: return 65535.0;
        case kByte: return 127.0;
        case kShort: return 32767.0;
        default: return 0.0;
    }
}

// Every node's world matrix at rest, parents before children.
std::vector<glm::dmat4> restWorld(const Rig& rig) {
    std::vector<glm::dmat4> world(rig.nodes.size(), glm::dmat4(1.0));
    for (int i : rig.order) {
        const RestNode& n = rig.nodes[std::size_t(i)];
        const glm::dmat4 local = n.matrix ? *n.matrix : composeTRS(n.translation, n.rotation, n.scale);
        world[std::size_t(i)] = n.parent >= 0 ? world[std::size_t(n.parent)] * local : local;
    }
    return world;
}

// The diagonal of the mesh's bounding box as it stands at rest, in scene units: each vertex skinned with
// its joints' rest world matrices times their inverse binds. Stored positions alone can be in any space
// the inverse binds undo: KHR_mesh_quantization files (gltfpack) keep integer positions and fold their
// dequantization into the inverse binds, so the stored box of a 1.9 m character spans some 20,000 units.
// Vertices without weight have no place at rest and are left out; with none left, the stored box.
double bindDiagonal(const SkinnedMesh& m, const Skin& skin, const std::vector<glm::dmat4>& world) {
    std::vector<glm::dmat4> joints(skin.joints.size(), glm::dmat4(1.0));
    for (std::size_t k = 0; k < skin.joints.size(); ++k)
        joints[k] = world[std::size_t(skin.joints[k])] * skin.inverseBind[k];
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        double total = 0.0;
        for (int i = 0; i < m.influences; ++i) total += double(m.weights[v][std::size_t(i)]);
        if (!(total > 0.0)) continue;
        const glm::dvec3 p = skinVertex(m, v, joints, {});
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
        lo = glm::min(lo, p), hi = glm::max(hi, p);
    }
    if (lo.x <= hi.x) return glm::length(hi - lo);
    lo = hi = m.positions[0];
    for (const glm::dvec3& q : m.positions) lo = glm::min(lo, q), hi = glm::max(hi, q);
    return glm::length(hi - lo);
}

}  // namespace

Skins decodeSkins(const Document& doc) {
    Skins out;
    const Json& j = doc.json;
    if (j.contains("skins"))
        for (std::size_t s = 0; s < required(j, "skins").size(); ++s) {
            const Json& js = required(j, "skins")[s];
            Skin skin;
            skin.name = js.value("name", std::string());
            for (const Json& n : required(js, "joints")) skin.joints.push_back(n.get<int>());
            skin.inverseBind.assign(skin.joints.size(), glm::dmat4(1.0));
            if (js.contains("inverseBindMatrices")) {
                int components = 0;
                std::vector<float> m = readAccessor(doc, required(js, "inverseBindMatrices").get<int>(), &components);
                if (components != 16 || m.size() < skin.joints.size() * 16)
                    throw InputError("skin " + std::to_string(s) + ": inverseBindMatrices has fewer MAT4 than joints");
                for (std::size_t k = 0; k < skin.joints.size(); ++k)
                    for (int e = 0; e < 16; ++e) skin.inverseBind[k][e / 4][e % 4] = m[k * 16 + std::size_t(e)];
            }
            out.skins.push_back(std::move(skin));
        }
    if (!j.contains("nodes")) return out;
    for (std::size_t n = 0; n < required(j, "nodes").size(); ++n) {
        const Json& node = required(j, "nodes")[n];
        if (!node.contains("mesh") || !node.contains("skin")) continue;
        SkinnedMesh sm;
        sm.node = int(n);
        sm.mesh = required(node, "mesh").get<int>();
        sm.skin = required(node, "skin").get<int>();
        const std::size_t jointCount = out.skins[std::size_t(sm.skin)].joints.size();
        const Json& mesh = required(j, "meshes")[std::size_t(sm.mesh)];
        const std::string meshWhere = "mesh " + std::to_string(sm.mesh);
        for (std::size_t pi = 0; pi < required(mesh, "primitives").size(); ++pi) {
            PrimitiveSource p;
            p.prim = &required(mesh, "primitives")[pi];
            const std::string where = meshWhere + " primitive " + std::to_string(pi);
            const Json& attrs = required(*p.prim, "attributes");
            if (!attrs.contains("POSITION")) continue;
            decodeDraco(doc, p, where);
            const std::size_t count =
                required(required(j, "accessors")[required(attrs, "POSITION").get<std::size_t>()], "count")
                    .get<std::size_t>();
            std::vector<float> pos = attribute(doc, p, "POSITION", count, 3, where);
            std::vector<float> j0 = attribute(doc, p, "JOINTS_0", count, 4, where),
                               w0 = attribute(doc, p, "WEIGHTS_0", count, 4, where);
            std::vector<float> j1 = attribute(doc, p, "JOINTS_1", count, 4, where),
                               w1 = attribute(doc, p, "WEIGHTS_1", count, 4, where);
            if (!j1.empty() && !w1.empty()) sm.influences = 8;
            const std::array<double, 2> grid{weightGrid(doc, attrs, "WEIGHTS_0"), weightGrid(doc, attrs, "WEIGHTS_1")};
            const std::size_t base = sm.positions.size();
            for (std::size_t v = 0; v < count; ++v) {
                glm::dvec3 q(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]);
                if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
                    throw InputError(where + ": POSITION " + std::to_string(v) + " is not finite");
                sm.positions.push_back(q);
                std::array<std::uint16_t, 8> jv{};
                std::array<float, 8> wv{};
                for (int c = 0; c < 8; ++c) {
                    const std::vector<float>& js = c < 4 ? j0 : j1;
                    const std::vector<float>& ws = c < 4 ? w0 : w1;
                    if (js.empty() || ws.empty()) continue;
                    const float jf = js[4 * v + std::size_t(c % 4)], wf = ws[4 * v + std::size_t(c % 4)];
                    if (!std::isfinite(wf))
                        throw InputError(where + ": WEIGHTS of vertex " + std::to_string(v) + " are not finite");
                    if (wf != 0.0f && !(jf >= 0 && double(jf) < double(jointCount)))
                        throw InputError(where + ": vertex " + std::to_string(v) + " names joint " +
                                         std::to_string(jf) + ", but the skin has " + std::to_string(jointCount));
                    jv[std::size_t(c)] = std::uint16_t(jf >= 0 && double(jf) < double(jointCount) ? jf : 0);
                    wv[std::size_t(c)] = wf;
                }
                sm.joints.push_back(jv);
                sm.weights.push_back(wv);
                // Held only from the first vertex whose loaded weights differ (the stored ones up to it
                // copied then), and from there one per vertex, as `weights` is.
                const std::array<float, 8> loaded = loadedSkinWeights(wv, sm.influences, grid);
                if (!sm.loadedWeights.empty()) {
                    sm.loadedWeights.push_back(loaded);
                } else if (loaded != wv) {
                    sm.loadedWeights = sm.weights;
                    sm.loadedWeights.back() = loaded;
                }
            }
            // Morph targets: POSITION displacements (primitives of a mesh have the same number of them).
            if (p.prim->contains("targets")) {
                const Json& targets = required(*p.prim, "targets");
                if (sm.targets.size() < targets.size())
                    sm.targets.resize(targets.size(), std::vector<glm::dvec3>(base, glm::dvec3(0.0)));
                for (std::size_t t = 0; t < sm.targets.size(); ++t) {
                    std::vector<glm::dvec3>& dst = sm.targets[t];
                    dst.resize(base, glm::dvec3(0.0));
                    if (t < targets.size() && targets[t].contains("POSITION")) {
                        int components = 0;
                        std::vector<float> d =
                            readAccessor(doc, required(targets[t], "POSITION").get<int>(), &components);
                        if (components != 3 || d.size() != count * 3)
                            throw InputError(where + ": morph target " + std::to_string(t) + " has the wrong count");
                        for (std::size_t v = 0; v < count; ++v) dst.emplace_back(d[3 * v], d[3 * v + 1], d[3 * v + 2]);
                    } else {
                        dst.resize(base + count, glm::dvec3(0.0));
                    }
                }
            } else {
                for (auto& dst : sm.targets) dst.resize(base + count, glm::dvec3(0.0));
            }
        }
        if (sm.positions.empty()) continue;
        out.meshes.push_back(std::move(sm));
    }
    if (!out.meshes.empty()) {
        const Rig rig = rigOf(doc);
        const std::vector<glm::dmat4> world = restWorld(rig);
        for (SkinnedMesh& sm : out.meshes) sm.diagonal = bindDiagonal(sm, out.skins[std::size_t(sm.skin)], world);
    }
    return out;
}

std::array<float, 8> loadedSkinWeights(const std::array<float, 8>& stored, int influences,
                                       const std::array<double, 2>& grid) {
    // The values three's attribute reads (a normalized integer c as c / N in double: the stored float
    // is that rounded, so c comes back as round(w * N)), summed as Vector4.manhattanLength does.
    std::array<double, 8> w{};
    double sum = 0.0;
    for (int i = 0; i < influences; ++i) {
        const double n = grid[std::size_t(i / 4)];
        const double x = stored[std::size_t(i)];
        w[std::size_t(i)] = n > 0.0 ? std::max(std::floor(x * n + 0.5) / n, -1.0) : x;
        sum += std::abs(w[std::size_t(i)]);
    }
    std::array<float, 8> out{};
    const double scale = 1.0 / sum;
    if (std::isinf(scale)) {
        out[0] = 1.0f;  // "do something reasonable", as three.js puts it
        return out;
    }
    for (int i = 0; i < influences; ++i) {
        const double n = grid[std::size_t(i / 4)], x = w[std::size_t(i)] * scale;
        // setXYZW: float32, or Math.round(x * N) into the integer array, read back as / N
        out[std::size_t(i)] = float(n > 0.0 ? std::max(std::floor(x * n + 0.5) / n, -1.0) : x);
    }
    return out;
}

glm::dvec3 skinVertex(const SkinnedMesh& m, std::size_t v, const std::vector<glm::dmat4>& joints,
                      const std::vector<double>& morph, SkinWeights which) {
    glm::dvec3 p = m.positions[v];
    for (std::size_t t = 0; t < m.targets.size() && t < morph.size(); ++t)
        if (morph[t] != 0.0) p += morph[t] * m.targets[t][v];
    const glm::dvec4 h(p, 1.0);
    glm::dvec3 out(0.0);
    const std::array<float, 8>& weights = m.weightsAs(which)[v];
    for (int i = 0; i < m.influences; ++i) {
        const float w = weights[std::size_t(i)];
        if (w != 0.0f) out += double(w) * glm::dvec3(joints[m.joints[v][std::size_t(i)]] * h);
    }
    return out;
}

std::vector<glm::dvec3> positionCorners(const Document& doc, int mesh) {
    std::vector<glm::dvec3> corners;
    if (mesh < 0) return corners;
    for (const Json& prim : required(required(doc.json, "meshes")[std::size_t(mesh)], "primitives")) {
        if (!required(prim, "attributes").contains("POSITION")) continue;
        const Json& a =
            required(doc.json, "accessors")[required(required(prim, "attributes"), "POSITION").get<std::size_t>()];
        if (!a.contains("min") || !a.contains("max") || required(a, "min").size() < 3 || required(a, "max").size() < 3)
            continue;
        // min and max hold the stored integers even for a normalized accessor (KHR_mesh_quantization).
        const bool normalized = a.value("normalized", false);
        const int componentType = a.value("componentType", kFloat);
        for (int corner = 0; corner < 8; ++corner) {
            glm::dvec3 c;
            for (int k = 0; k < 3; ++k) {
                const double raw =
                    (corner >> k & 1 ? required(a, "max") : required(a, "min"))[std::size_t(k)].get<double>();
                c[k] = normalized ? normalizedValue(raw, componentType) : raw;
            }
            corners.push_back(c);
        }
    }
    return corners;
}

double meshRadius(const Document& doc, int mesh) {
    double r = 0.0;
    for (const glm::dvec3& c : positionCorners(doc, mesh)) r = std::max(r, glm::length(c));
    return r;
}

}  // namespace retime
