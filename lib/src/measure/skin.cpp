#include "retime/impl/skin.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <unordered_set>

#include "retime/impl/decode.hpp"
#include "retime/error.hpp"
#include "retime/impl/pose.hpp"
#include "read/component_type.hpp"
#include "read/draco.hpp"
#include "read/json_check.hpp"

namespace retime {

namespace {

// One attribute of a primitive as floats, `width` per vertex: from its accessor, or from the Draco mesh
// when the primitive is compressed and the extension maps the attribute.
struct PrimitiveSource {
    const Json* prim = nullptr;
    const Json* draco = nullptr;  // the KHR_draco_mesh_compression object, if any
    std::optional<DracoMesh> mesh;
};

std::vector<float> attribute(const Document& doc, const PrimitiveSource& p, const std::string& name, std::size_t count,
                             int width, const std::string& where) {
    const Json& attrs = required(*p.prim, "attributes");
    if (!attrs.contains(name)) return {};
    const int accessor = required(attrs, name).get<int>();
    if (p.mesh && required(*p.draco, "attributes").contains(name)) {
        const int id = required(required(*p.draco, "attributes"), name).get<int>();
        return p.mesh->attributeFloats(std::uint32_t(id), name, required(doc.json, "accessors")[std::size_t(accessor)],
                                       count, width, where);
    }
    int components = 0;
    std::vector<float> v = readAccessor(doc, accessor, &components);
    if (components != width || v.size() != count * std::size_t(width))
        throw InputError(where + ": " + name + " has " + std::to_string(components) +
                         " components or a count that differs from POSITION");
    return v;
}

// A primitive as decodeSkins and decodeRigidMesh both start reading it: its Draco stream decoded where it
// has one, its vertex count (POSITION's) and its POSITION floats, checked one vertex at a time as the
// caller reaches it (so that each vertex's other attributes are checked in the same pass).
struct PrimitiveRead {
    PrimitiveSource source;
    std::string where;
    std::size_t count = 0;
    std::vector<float> positions;

    // Vertex v's position; throws InputError for a non-finite one.
    glm::dvec3 position(std::size_t v) const {
        const glm::dvec3 q(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
        if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
            throw InputError(where + ": POSITION " + std::to_string(v) + " is not finite");
        return q;
    }
};

// Primitive `pi` of a mesh; nullopt for one without POSITION, which neither decoder reads.
std::optional<PrimitiveRead> readPrimitive(const Document& doc, const Json& mesh, std::size_t pi,
                                           const std::string& meshWhere) {
    PrimitiveRead out;
    PrimitiveSource& p = out.source;
    p.prim = &required(mesh, "primitives")[pi];
    out.where = meshWhere + " primitive " + std::to_string(pi);
    const Json& attrs = required(*p.prim, "attributes");
    if (!attrs.contains("POSITION")) return std::nullopt;
    if (auto ext = p.prim->find("extensions"); ext != p.prim->end() && ext->contains("KHR_draco_mesh_compression")) {
        p.draco = &required(*ext, "KHR_draco_mesh_compression");
        p.mesh.emplace(doc, required(*p.draco, "bufferView").get<std::size_t>(), out.where);
    }
    out.count = required(required(doc.json, "accessors")[required(attrs, "POSITION").get<std::size_t>()], "count")
                    .get<std::size_t>();
    out.positions = attribute(doc, p, "POSITION", out.count, 3, out.where);
    return out;
}

// A mesh's morph targets: their POSITION displacements gathered per target over the primitives read (primitives
// of a mesh have the same number of targets), then decoded once the mesh is read.
struct MorphTargetAccessors {
    std::vector<std::vector<int>> perTarget;  // per target, per primitive read (-1: none)
    std::vector<std::size_t> counts;          // per primitive read, its vertices

    void add(const Json& prim, std::size_t count) {
        const std::size_t targetCount = prim.contains("targets") ? required(prim, "targets").size() : 0;
        if (perTarget.size() < targetCount) perTarget.resize(targetCount, std::vector<int>(counts.size(), -1));
        for (std::size_t t = 0; t < perTarget.size(); ++t) {
            const Json* target = t < targetCount ? &required(prim, "targets")[t] : nullptr;
            perTarget[t].push_back(target && target->contains("POSITION") ? required(*target, "POSITION").get<int>()
                                                                          : -1);
        }
        counts.push_back(count);
    }

    std::vector<std::shared_ptr<const std::vector<glm::dvec3>>> decode(const Document& doc, MorphTargetCache& cache,
                                                                       const std::string& meshWhere) const {
        std::vector<std::shared_ptr<const std::vector<glm::dvec3>>> out;
        for (std::size_t t = 0; t < perTarget.size(); ++t)
            out.push_back(cache.get(doc, perTarget[t], counts, meshWhere + " morph target " + std::to_string(t)));
        return out;
    }
};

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
    MorphTargetCache cache;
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
        MorphTargetAccessors targets;
        for (std::size_t pi = 0; pi < required(mesh, "primitives").size(); ++pi) {
            const std::optional<PrimitiveRead> read = readPrimitive(doc, mesh, pi, meshWhere);
            if (!read) continue;
            const PrimitiveSource& p = read->source;
            const std::string& where = read->where;
            const std::size_t count = read->count;
            std::vector<float> j0 = attribute(doc, p, "JOINTS_0", count, 4, where),
                               w0 = attribute(doc, p, "WEIGHTS_0", count, 4, where);
            std::vector<float> j1 = attribute(doc, p, "JOINTS_1", count, 4, where),
                               w1 = attribute(doc, p, "WEIGHTS_1", count, 4, where);
            if (!j1.empty() && !w1.empty()) sm.influences = 8;
            const Json& attrs = required(*p.prim, "attributes");
            const std::array<double, 2> grid{weightGrid(doc, attrs, "WEIGHTS_0"), weightGrid(doc, attrs, "WEIGHTS_1")};
            for (std::size_t v = 0; v < count; ++v) {
                sm.positions.push_back(read->position(v));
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
            targets.add(*p.prim, count);
        }
        sm.targets = targets.decode(doc, cache, meshWhere);
        if (sm.positions.empty()) continue;
        out.meshes.push_back(std::move(sm));
    }
    if (!out.meshes.empty()) {
        const Rig rig = rigOf(doc);
        const std::vector<glm::dmat4> world = restWorldMatrices(rig);
        for (SkinnedMesh& sm : out.meshes) sm.diagonal = bindDiagonal(sm, out.skins[std::size_t(sm.skin)], world);
    }
    return out;
}

std::shared_ptr<const std::vector<glm::dvec3>> MorphTargetCache::get(const Document& doc,
                                                                     const std::vector<int>& accessors,
                                                                     const std::vector<std::size_t>& counts,
                                                                     const std::string& where) {
    if (auto it = decoded_.find(accessors); it != decoded_.end()) return it->second;
    auto out = std::make_shared<std::vector<glm::dvec3>>();
    std::size_t total = 0;
    for (std::size_t c : counts) total += c;
    out->reserve(total);
    for (std::size_t p = 0; p < accessors.size() && p < counts.size(); ++p) {
        if (accessors[p] < 0) {
            out->resize(out->size() + counts[p], glm::dvec3(0.0));
            continue;
        }
        int components = 0;
        const std::vector<float> d = readAccessor(doc, accessors[p], &components);
        if (components != 3 || d.size() != counts[p] * 3)
            throw InputError(where + " has the wrong count (primitive " + std::to_string(p) + ")");
        for (std::size_t v = 0; v < counts[p]; ++v) out->emplace_back(d[3 * v], d[3 * v + 1], d[3 * v + 2]);
    }
    decoded_.emplace(accessors, out);
    return out;
}

namespace {

// kRigidDirections directions spread evenly over the sphere (a Fibonacci lattice), the six axes first,
// so that the sample holds the vertices on every face of the bounding box.
const std::vector<glm::dvec3>& sampleDirections() {
    static const std::vector<glm::dvec3> directions = [] {
        std::vector<glm::dvec3> d = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
        const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
        const std::size_t lattice = kRigidDirections - d.size();
        for (std::size_t i = 0; i < lattice; ++i) {
            const double z = 1.0 - (2.0 * double(i) + 1.0) / double(lattice), r = std::sqrt(1.0 - z * z);
            d.emplace_back(r * std::cos(golden * double(i)), r * std::sin(golden * double(i)), z);
        }
        return d;
    }();
    return directions;
}

// The first index of each distinct position, in index order; stops (returning `cap` + 1 of them) once there
// are more than `cap`, so that a large mesh costs no more than its first few hundred distinct vertices.
std::vector<std::size_t> distinctPositions(const std::vector<glm::dvec3>& positions, std::size_t cap) {
    struct Hash {
        std::size_t operator()(const glm::dvec3& p) const {
            std::size_t h = 0;
            for (int k = 0; k < 3; ++k) {
                std::uint64_t bits = 0;
                const double c = p[k] == 0.0 ? 0.0 : p[k];  // -0 and 0 are one position
                std::memcpy(&bits, &c, sizeof bits);
                h = (h ^ std::size_t(bits)) * 0x100000001b3ull;
            }
            return h;
        }
    };
    std::unordered_set<glm::dvec3, Hash> seen;
    std::vector<std::size_t> firsts;
    for (std::size_t v = 0; v < positions.size() && firsts.size() <= cap; ++v)
        if (seen.insert(positions[v]).second) firsts.push_back(v);
    return firsts;
}

}  // namespace

RigidMesh decodeRigidMesh(const Document& doc, int mesh) {
    RigidMesh out;
    out.mesh = mesh;
    const Json& j = doc.json;
    const Json& jm = required(j, "meshes")[std::size_t(mesh)];
    const std::string meshWhere = "mesh " + std::to_string(mesh);
    std::vector<glm::dvec3> positions;
    MorphTargetAccessors targetAccessors;
    for (std::size_t pi = 0; pi < required(jm, "primitives").size(); ++pi) {
        const std::optional<PrimitiveRead> read = readPrimitive(doc, jm, pi, meshWhere);
        if (!read) continue;
        for (std::size_t v = 0; v < read->count; ++v) positions.push_back(read->position(v));
        targetAccessors.add(*read->source.prim, read->count);
    }
    out.vertexCount = positions.size();
    if (positions.empty()) return out;
    out.lo = out.hi = positions[0];
    for (const glm::dvec3& q : positions) out.lo = glm::min(out.lo, q), out.hi = glm::max(out.hi, q);

    // The targets, each decoded once per distinct list of accessors, with the vertex each moves farthest
    // and how far (found once per distinct array).
    MorphTargetCache cache;
    const std::vector<std::shared_ptr<const std::vector<glm::dvec3>>> targets =
        targetAccessors.decode(doc, cache, meshWhere);
    struct Farthest {
        std::size_t vertex = 0;
        double reach = 0.0;
    };
    std::map<const std::vector<glm::dvec3>*, Farthest> farthest;
    for (const auto& target : targets) {
        const std::vector<glm::dvec3>& d = *target;
        if (farthest.count(&d)) continue;
        Farthest f;
        for (std::size_t v = 0; v < d.size(); ++v)
            if (const double r = glm::length(d[v]); r > f.reach) f.reach = r, f.vertex = v;
        farthest[&d] = f;
    }

    std::vector<std::size_t> chosen;
    if (targets.empty()) {
        chosen = distinctPositions(positions, kRigidSampleCap);
        out.everyVertex = chosen.size() <= kRigidSampleCap;
    } else if (positions.size() <= kRigidSampleCap) {
        for (std::size_t v = 0; v < positions.size(); ++v) chosen.push_back(v);
        out.everyVertex = true;
    }
    if (!out.everyVertex) {
        // The vertex farthest along each direction (the first of equal ones).
        const std::vector<glm::dvec3>& directions = sampleDirections();
        std::vector<double> best(directions.size(), -INFINITY);
        std::vector<std::size_t> at(directions.size(), 0);
        for (std::size_t v = 0; v < positions.size(); ++v)
            for (std::size_t k = 0; k < directions.size(); ++k)
                if (const double e = glm::dot(directions[k], positions[v]); e > best[k]) best[k] = e, at[k] = v;
        chosen.assign(at.begin(), at.end());
        // Then the vertex each morph target moves farthest, the farthest-reaching targets first.
        std::vector<std::size_t> byReach(targets.size());
        for (std::size_t t = 0; t < byReach.size(); ++t) byReach[t] = t;
        std::stable_sort(byReach.begin(), byReach.end(), [&](std::size_t a, std::size_t b) {
            return farthest[targets[a].get()].reach > farthest[targets[b].get()].reach;
        });
        std::sort(chosen.begin(), chosen.end());
        chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
        for (std::size_t t : byReach) {
            if (chosen.size() >= kRigidSampleCap) break;
            const Farthest& f = farthest[targets[t].get()];
            if (f.reach > 0.0 && !std::binary_search(chosen.begin(), chosen.end(), f.vertex))
                chosen.insert(std::lower_bound(chosen.begin(), chosen.end(), f.vertex), f.vertex);
        }
    }
    for (std::size_t v : chosen) out.samples.push_back(positions[v]), out.vertex.push_back(v);
    if (!out.everyVertex) out.positions = positions, out.allTargets = targets;
    out.targets.resize(targets.size());
    for (std::size_t t = 0; t < targets.size(); ++t)
        for (std::size_t v : chosen) out.targets[t].push_back((*targets[t])[v]);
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

namespace {

glm::dvec3 skinMorphed(const SkinnedMesh& m, std::size_t v, const glm::dvec3& p, const std::vector<glm::dmat4>& joints,
                       SkinWeights which) {
    const glm::dvec4 h(p, 1.0);
    glm::dvec3 out(0.0);
    const std::array<float, 8>& weights = m.weightsAs(which)[v];
    for (int i = 0; i < m.influences; ++i) {
        const float w = weights[std::size_t(i)];
        if (w != 0.0f) out += double(w) * glm::dvec3(joints[m.joints[v][std::size_t(i)]] * h);
    }
    return out;
}

}  // namespace

glm::dvec3 skinVertex(const SkinnedMesh& m, std::size_t v, const std::vector<glm::dmat4>& joints,
                      const std::vector<double>& morph, SkinWeights which) {
    glm::dvec3 p = m.positions[v];
    for (std::size_t t = 0; t < m.targets.size() && t < morph.size(); ++t)
        if (morph[t] != 0.0) p += morph[t] * (*m.targets[t])[v];
    return skinMorphed(m, v, p, joints, which);
}

ActiveMorph activeMorph(const std::vector<double>& morph, std::size_t targets) {
    ActiveMorph active;
    for (std::size_t t = 0; t < targets && t < morph.size(); ++t)
        if (morph[t] != 0.0) active.emplace_back(t, morph[t]);
    return active;
}

glm::dvec3 skinVertex(const SkinnedMesh& m, std::size_t v, const std::vector<glm::dmat4>& joints,
                      const ActiveMorph& morph, SkinWeights which) {
    glm::dvec3 p = m.positions[v];
    for (const auto& [t, w] : morph) p += w * (*m.targets[t])[v];
    return skinMorphed(m, v, p, joints, which);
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
