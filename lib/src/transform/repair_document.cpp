#include "transform/repair_document.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <set>

#include "retime/error.hpp"
#include "retime/impl/skin.hpp"
#include "read/component_type.hpp"
#include "read/json_check.hpp"

namespace retime {

namespace {

// An IBM's last row off (0, 0, 0, 1) by this much at most is float rounding (1.0000001) and is made
// exact; further off it is a different (projective) transform, listed but left as stored.
constexpr double kAffineRowTolerance = 1e-4;

const Json* find(const Json& object, const char* key) {
    if (!object.is_object()) return nullptr;
    const auto it = object.find(key);
    return it == object.end() ? nullptr : &*it;
}

std::string label(const char* kind, std::size_t index, const Json& object) {
    const Json* name = find(object, "name");
    return std::string(kind) + " " + std::to_string(index) +
           (name && name->is_string() ? " '" + literalText(name->get<std::string>()) + "'" : "");
}

// One primitive's weight sets (WEIGHTS_0, WEIGHTS_1, ...), read as floats, 4 per vertex per set.
struct PrimitiveWeights {
    std::size_t mesh = 0, primitive = 0;
    std::vector<int> accessors;
    std::vector<std::vector<float>> values;
    std::size_t count = 0;
    bool draco = false;                  // the weights are in a Draco stream (the accessors have no data)
    std::vector<std::size_t> offending;  // vertices whose weights break the rule
};

bool compressedByDraco(const Json& prim) {
    const Json* ext = find(prim, "extensions");
    const Json* draco = ext ? find(*ext, "KHR_draco_mesh_compression") : nullptr;
    const Json* attrs = draco ? find(*draco, "attributes") : nullptr;
    return attrs && find(*attrs, "WEIGHTS_0");
}

// Every primitive with weights whose data reads; Draco ones from their decoded skin (only those of a
// skinned node play, and only those can be told).
std::vector<PrimitiveWeights> primitiveWeights(const Document& doc) {
    std::vector<PrimitiveWeights> out;
    const Json* meshes = find(doc.json, "meshes");
    if (!meshes || !meshes->is_array()) return out;
    bool anyDraco = false;
    for (std::size_t m = 0; m < meshes->size(); ++m) {
        const Json* prims = find((*meshes)[m], "primitives");
        if (!prims || !prims->is_array()) continue;
        for (std::size_t p = 0; p < prims->size(); ++p) {
            const Json* attrs = find((*prims)[p], "attributes");
            if (!attrs || !find(*attrs, "WEIGHTS_0")) continue;
            PrimitiveWeights w;
            w.mesh = m, w.primitive = p;
            w.draco = compressedByDraco((*prims)[p]);
            anyDraco |= w.draco;
            try {
                for (int s = 0;; ++s) {
                    const Json* a = find(*attrs, ("WEIGHTS_" + std::to_string(s)).c_str());
                    if (!a) break;
                    w.accessors.push_back(a->get<int>());
                    if (w.draco) continue;
                    int components = 0;
                    w.values.push_back(readAccessor(doc, a->get<int>(), &components));
                    if (components != 4) throw InputError("WEIGHTS is not VEC4");
                    const std::size_t count = w.values.back().size() / 4;
                    if (s > 0 && count != w.count) throw InputError("WEIGHTS sets differ in count");
                    w.count = count;
                }
            } catch (const InputError&) {
                continue;  // unreadable: the commands that read it say why
            } catch (const Json::exception&) {
                continue;
            }
            if (!w.draco)
                for (std::size_t v = 0; v < w.count; ++v) {
                    std::vector<float> all;
                    for (const auto& set : w.values) all.insert(all.end(), &set[4 * v], &set[4 * v] + 4);
                    if (!weightsSumToOne(all.data(), all.size())) w.offending.push_back(v);
                }
            out.push_back(std::move(w));
        }
    }
    if (!anyDraco) return out;
    // Draco: the skinned meshes' decoded weights, a mesh's primitives one after the other (decodeSkins'
    // order: those with POSITION, each with its POSITION count).
    Skins skins;
    try {
        skins = decodeSkins(doc);
    } catch (const InputError&) {
        return out;
    }
    std::set<int> seen;
    for (const SkinnedMesh& sm : skins.meshes) {
        if (!seen.insert(sm.mesh).second) continue;
        const Json& prims = required((*meshes)[std::size_t(sm.mesh)], "primitives");
        std::size_t base = 0;
        for (std::size_t p = 0; p < prims.size(); ++p) {
            const Json& attrs = required(prims[p], "attributes");
            if (!attrs.contains("POSITION")) continue;
            const std::size_t count =
                required(required(doc.json, "accessors")[required(attrs, "POSITION").get<std::size_t>()], "count")
                    .get<std::size_t>();
            for (PrimitiveWeights& w : out)
                if (w.draco && int(w.mesh) == sm.mesh && w.primitive == p) {
                    w.count = count;
                    for (std::size_t v = 0; v < count && base + v < sm.weights.size(); ++v)
                        if (!weightsSumToOne(sm.weights[base + v].data(), std::size_t(sm.influences)))
                            w.offending.push_back(v);
                }
            base += count;
        }
    }
    return out;
}

// The integer range N a weights accessor's values are stored in (c / N), 0 for floats; -1 for a type
// the spec does not allow for weights (it is left as stored).
double gridOf(const Json& accessor) {
    const int type = accessor.value("componentType", 0);
    if (type == kFloat) return 0.0;
    if (!accessor.value("normalized", false)) return -1.0;
    if (type == kUByte) return 255.0;
    if (type == kUShort) return 65535.0;
    return -1.0;
}

// One vertex's weights (4 per set) normalized as GLTFLoader does; for integer weights, where its
// rounding misses a sum of exactly N units, the largest remainders of w / sum * N take the missing units
// (the validator sums integers exactly). False when they cannot be (a negative weight).
bool normalizeVertex(std::vector<float>& w, double grid) {
    for (float x : w)
        if (x < 0.0f) return false;
    std::array<float, 8> stored{};
    std::copy(w.begin(), w.end(), stored.begin());
    const std::array<float, 8> loaded = loadedSkinWeights(stored, int(w.size()), {grid, grid});
    std::copy_n(loaded.begin(), w.size(), w.begin());
    if (grid <= 0.0) return true;
    std::vector<long> units(w.size());
    long total = 0;
    for (std::size_t i = 0; i < w.size(); ++i) total += units[i] = std::lround(double(w[i]) * grid);
    const long n = long(grid);
    if (total != n) {
        const double sum = std::accumulate(stored.begin(), stored.begin() + std::ptrdiff_t(w.size()), 0.0);
        std::vector<double> exact(w.size());
        total = 0;
        for (std::size_t i = 0; i < w.size(); ++i) {
            exact[i] = sum > 0.0 ? double(stored[i]) / sum * grid : (i == 0 ? grid : 0.0);
            total += units[i] = long(std::floor(exact[i]));
        }
        std::vector<std::size_t> order(w.size());
        std::iota(order.begin(), order.end(), std::size_t(0));
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
            return exact[a] - std::floor(exact[a]) > exact[b] - std::floor(exact[b]);
        });
        for (std::size_t k = 0; total < n; ++k, ++total) ++units[order[k % order.size()]];
    }
    for (std::size_t i = 0; i < w.size(); ++i) w[i] = float(double(units[i]) / grid);
    return true;
}

// New data the repaired accessors point at: one buffer, a view per accessor, added at the end.
struct NewBuffer {
    std::vector<std::uint8_t> bytes;
    std::vector<Json> views;
    std::size_t firstView = 0, index = 0;

    // Appends `data` as a bufferView and points `accessor` at it, tightly packed, sparse part dropped,
    // min and max (if it has them) recomputed from `values` (in stored units, as the spec keeps them).
    void repoint(Json& accessor, const std::vector<std::uint8_t>& data, const std::vector<double>& values,
                 std::size_t components, int target) {
        while (bytes.size() % 4) bytes.push_back(0);
        Json view = Json::object();
        view["buffer"] = index;
        view["byteOffset"] = bytes.size();
        view["byteLength"] = data.size();
        if (target) view["target"] = target;
        bytes.insert(bytes.end(), data.begin(), data.end());
        accessor["bufferView"] = firstView + views.size();
        views.push_back(std::move(view));
        accessor.erase("byteOffset");
        accessor.erase("sparse");
        if (accessor.contains("min") || accessor.contains("max")) {
            std::vector<double> lo(components, INFINITY), hi(components, -INFINITY);
            for (std::size_t i = 0; i < values.size(); ++i)
                lo[i % components] = std::min(lo[i % components], values[i]),
                       hi[i % components] = std::max(hi[i % components], values[i]);
            if (accessor.contains("min")) accessor["min"] = lo;
            if (accessor.contains("max")) accessor["max"] = hi;
        }
    }

    void addTo(Document& doc) {
        if (views.empty()) return;
        Json& j = doc.json;
        Json buffer = Json::object();
        buffer["byteLength"] = bytes.size();
        j["buffers"].push_back(std::move(buffer));
        for (Json& v : views) j["bufferViews"].push_back(std::move(v));
        doc.buffers.emplace_back(std::move(bytes));
        doc.bufferUnavailable.resize(doc.buffers.size());
        doc.bufferDecoded.resize(doc.buffers.size(), false);
    }
};

// Values (floats, or integers in c / grid) as the accessor's component type stores them.
std::vector<std::uint8_t> packed(const std::vector<float>& values, double grid, std::vector<double>& stored) {
    stored.resize(values.size());
    const int size = grid == 255.0 ? 1 : grid == 65535.0 ? 2 : 4;
    std::vector<std::uint8_t> out(values.size() * std::size_t(size));
    for (std::size_t i = 0; i < values.size(); ++i) {
        if (size == 4) {
            std::memcpy(&out[4 * i], &values[i], 4);
            stored[i] = values[i];
            continue;
        }
        const long c = std::lround(double(values[i]) * grid);
        stored[i] = double(c);
        if (size == 1) out[i] = std::uint8_t(c);
        else {
            const std::uint16_t u = std::uint16_t(c);
            std::memcpy(&out[2 * i], &u, 2);
        }
    }
    return out;
}

// Inverse bind matrices: accessor index -> its floats, for each skin that has one.
struct BindMatrices {
    std::size_t skin = 0;
    int accessor = -1;
    std::vector<float> values;
    std::size_t offRow = 0, farOff = 0;  // matrices off the affine row; of them, beyond rounding
};

std::vector<BindMatrices> bindMatrices(const Document& doc) {
    std::vector<BindMatrices> out;
    const Json* skins = find(doc.json, "skins");
    if (!skins || !skins->is_array()) return out;
    std::set<int> seen;
    for (std::size_t s = 0; s < skins->size(); ++s) {
        const Json* ibm = find((*skins)[s], "inverseBindMatrices");
        if (!ibm || !ibm->is_number_unsigned() || !seen.insert(ibm->get<int>()).second) continue;
        BindMatrices b;
        b.skin = s, b.accessor = ibm->get<int>();
        try {
            int components = 0;
            b.values = readAccessor(doc, b.accessor, &components);
            if (components != 16) continue;
        } catch (const InputError&) {
            continue;
        }
        for (std::size_t m = 0; m + 16 <= b.values.size(); m += 16) {
            const float* e = &b.values[m];
            if (e[3] == 0.0f && e[7] == 0.0f && e[11] == 0.0f && e[15] == 1.0f) continue;
            ++b.offRow;
            if (std::abs(e[3]) > kAffineRowTolerance || std::abs(e[7]) > kAffineRowTolerance ||
                std::abs(e[11]) > kAffineRowTolerance || std::abs(e[15] - 1.0f) > kAffineRowTolerance)
                ++b.farOff;
        }
        if (b.offRow) out.push_back(std::move(b));
    }
    return out;
}

// Nodes with a `matrix` that a channel moves (translation, rotation or scale, by path or by pointer).
std::set<std::size_t> animatedMatrixNodes(const Json& j) {
    std::set<std::size_t> out;
    const Json* nodes = find(j, "nodes");
    const Json* animations = find(j, "animations");
    if (!nodes || !animations || !animations->is_array()) return out;
    auto consider = [&](std::size_t n) {
        if (n < nodes->size() && find((*nodes)[n], "matrix")) out.insert(n);
    };
    for (const Json& a : *animations) {
        const Json* channels = find(a, "channels");
        if (!channels || !channels->is_array()) continue;
        for (const Json& c : *channels) {
            const Json* target = find(c, "target");
            const Json* path = target ? find(*target, "path") : nullptr;
            if (!path || !path->is_string()) continue;
            const std::string p = path->get<std::string>();
            const Json* node = find(*target, "node");
            if ((p == "translation" || p == "rotation" || p == "scale") && node && node->is_number_unsigned())
                consider(node->get<std::size_t>());
            const Json* ext = find(*target, "extensions");
            const Json* ptr = ext ? find(*ext, "KHR_animation_pointer") : nullptr;
            const Json* pointer = ptr ? find(*ptr, "pointer") : nullptr;
            if (p != "pointer" || !pointer || !pointer->is_string()) continue;
            // "/nodes/N/translation" and the like
            const std::string s = pointer->get<std::string>();
            const std::size_t slash = s.find('/', 7);
            if (s.rfind("/nodes/", 0) != 0 || slash == std::string::npos || slash == 7) continue;
            const std::string index = s.substr(7, slash - 7), prop = s.substr(slash + 1);
            if (index.size() > 9 || index.find_first_not_of("0123456789") != std::string::npos) continue;
            if (prop == "translation" || prop == "rotation" || prop == "scale") consider(std::stoul(index));
        }
    }
    return out;
}

// A node matrix (column-major, as glTF stores it) as three.js's Matrix4.decompose takes it apart: the
// columns' lengths as scale (the first negated for a negative determinant), the last column as
// translation, and Quaternion.setFromRotationMatrix of the scaled-out rotation. False for a zero scale.
bool decomposeAsThree(const std::array<double, 16>& te, std::array<double, 3>& t, std::array<double, 4>& q,
                      std::array<double, 3>& s) {
    auto length = [&](int c) { return std::sqrt(te[c] * te[c] + te[c + 1] * te[c + 1] + te[c + 2] * te[c + 2]); };
    s = {length(0), length(4), length(8)};
    const double det = te[0] * (te[5] * te[10] - te[9] * te[6]) - te[4] * (te[1] * te[10] - te[9] * te[2]) +
                       te[8] * (te[1] * te[6] - te[5] * te[2]);
    if (det < 0) s[0] = -s[0];
    t = {te[12], te[13], te[14]};
    for (double x : s)
        if (!(x != 0.0) || !std::isfinite(x)) return false;
    const double m11 = te[0] / s[0], m12 = te[4] / s[1], m13 = te[8] / s[2];
    const double m21 = te[1] / s[0], m22 = te[5] / s[1], m23 = te[9] / s[2];
    const double m31 = te[2] / s[0], m32 = te[6] / s[1], m33 = te[10] / s[2];
    const double trace = m11 + m22 + m33;
    double x, y, z, w;
    if (trace > 0) {
        const double k = 0.5 / std::sqrt(trace + 1.0);
        w = 0.25 / k, x = (m32 - m23) * k, y = (m13 - m31) * k, z = (m21 - m12) * k;
    } else if (m11 > m22 && m11 > m33) {
        const double k = 2.0 * std::sqrt(1.0 + m11 - m22 - m33);
        w = (m32 - m23) / k, x = 0.25 * k, y = (m12 + m21) / k, z = (m13 + m31) / k;
    } else if (m22 > m33) {
        const double k = 2.0 * std::sqrt(1.0 + m22 - m11 - m33);
        w = (m13 - m31) / k, x = (m12 + m21) / k, y = 0.25 * k, z = (m23 + m32) / k;
    } else {
        const double k = 2.0 * std::sqrt(1.0 + m33 - m11 - m22);
        w = (m21 - m12) / k, x = (m13 + m31) / k, y = (m23 + m32) / k, z = 0.25 * k;
    }
    // (unit to double precision for a rotation matrix; glTF wants a unit quaternion stored)
    const double n = std::sqrt(x * x + y * y + z * z + w * w);
    if (!(n > 0.0) || !std::isfinite(n)) return false;
    q = {x / n, y / n, z / n, w / n};
    return std::isfinite(t[0]) && std::isfinite(t[1]) && std::isfinite(t[2]);
}

std::optional<std::array<double, 16>> matrixOf(const Json& node) {
    const Json* m = find(node, "matrix");
    if (!m || !m->is_array() || m->size() != 16) return std::nullopt;
    std::array<double, 16> te{};
    for (std::size_t k = 0; k < 16; ++k) {
        if (!(*m)[k].is_number()) return std::nullopt;
        te[k] = (*m)[k].get<double>();
    }
    return te;
}

}  // namespace

bool weightsSumToOne(const float* weights, std::size_t count) {
    // glTF-Validator's check: a float32 running sum, a tolerance of 2e-7 for each weight added
    float sum = 0.0f;
    double tolerance = 0.0;
    for (std::size_t i = 0; i < count; ++i)
        if (weights[i] > 0.0f) sum += weights[i], tolerance += 2e-7;
    return std::abs(double(sum) - 1.0) <= tolerance;
}

std::vector<DocumentProblem> documentProblems(const Document& doc) {
    std::vector<DocumentProblem> out;
    for (const PrimitiveWeights& w : primitiveWeights(doc)) {
        if (w.offending.empty()) continue;
        const Json& mesh = required(doc.json, "meshes")[w.mesh];
        out.push_back({"ACCESSOR_WEIGHTS_NON_NORMALIZED",
                       "/meshes/" + std::to_string(w.mesh) + "/primitives/" + std::to_string(w.primitive) +
                           "/attributes/WEIGHTS_0",
                       label("mesh", w.mesh, mesh) + " primitive " + std::to_string(w.primitive) + ": " +
                           std::to_string(w.offending.size()) + " of its " + std::to_string(w.count) +
                           " vertices have skin weights that do not sum to 1 (vertex " +
                           std::to_string(w.offending[0]) + " the first)" +
                           (w.draco ? "; they are Draco-compressed, which `repair` does not rewrite"
                                    : "; players normalize them on load, `repair` writes them normalized"),
                       !w.draco});
    }
    for (const BindMatrices& b : bindMatrices(doc)) {
        const Json& skin = required(doc.json, "skins")[b.skin];
        out.push_back(
            {"ACCESSOR_INVALID_IBM", "/skins/" + std::to_string(b.skin) + "/inverseBindMatrices",
             label("skin", b.skin, skin) + ": " + std::to_string(b.offRow) +
                 " inverse bind matrices have a last row that is not exactly (0, 0, 0, 1)" +
                 (b.farOff ? " (" + std::to_string(b.farOff) + " of them far from it: projective, left as stored)"
                           : "; `repair` writes the exact row"),
             b.farOff < b.offRow});
    }
    const Json* nodes = find(doc.json, "nodes");
    for (std::size_t n : animatedMatrixNodes(doc.json)) {
        std::array<double, 3> t, s;
        std::array<double, 4> q;
        const auto m = matrixOf((*nodes)[n]);
        const bool decomposes = m && decomposeAsThree(*m, t, q, s);
        out.push_back({"ANIMATION_CHANNEL_TARGET_NODE_MATRIX", "/nodes/" + std::to_string(n) + "/matrix",
                       label("node", n, (*nodes)[n]) +
                           " is animated but has a matrix, which glTF forbids; players take the matrix apart into "
                           "translation, rotation and scale and animate those" +
                           (decomposes ? ", as `repair` writes it" : " (this one has a zero scale: left as stored)"),
                       decomposes});
    }
    return out;
}

Repairs repairDocument(Document& doc) {
    Repairs r;
    NewBuffer added;
    added.index = arraySize(doc.json, "buffers");
    added.firstView = arraySize(doc.json, "bufferViews");
    std::set<int> rewritten;
    for (PrimitiveWeights& w : primitiveWeights(doc)) {
        if (w.offending.empty()) continue;
        if (w.draco) {
            r.unrepairedWeights += w.offending.size();
            continue;
        }
        // an accessor another primitive shares was rewritten with that primitive's sets already
        bool done = false;
        for (int a : w.accessors) done |= rewritten.count(a) > 0;
        if (done) continue;
        std::vector<double> grids;
        for (int a : w.accessors) grids.push_back(gridOf(required(doc.json, "accessors")[std::size_t(a)]));
        const bool oneGrid = std::all_of(grids.begin(), grids.end(), [&](double g) { return g == grids[0]; });
        if (!oneGrid || grids[0] < 0.0 || w.accessors.size() > 2) {
            r.unrepairedWeights += w.offending.size();  // mixed or invalid types, or more sets than players read
            continue;
        }
        std::size_t fixed = 0;
        for (std::size_t v : w.offending) {
            std::vector<float> all;
            for (const auto& set : w.values) all.insert(all.end(), &set[4 * v], &set[4 * v] + 4);
            if (!normalizeVertex(all, grids[0]) || !weightsSumToOne(all.data(), all.size())) {
                ++r.unrepairedWeights;
                continue;
            }
            for (std::size_t s = 0; s < w.values.size(); ++s) std::copy_n(&all[4 * s], 4, &w.values[s][4 * v]);
            ++fixed;
        }
        if (!fixed) continue;
        r.normalizedWeights += fixed;
        for (std::size_t s = 0; s < w.accessors.size(); ++s) {
            std::vector<double> stored;
            const std::vector<std::uint8_t> bytes = packed(w.values[s], grids[0], stored);
            added.repoint(doc.json["accessors"][std::size_t(w.accessors[s])], bytes, stored, 4, 34962);
            rewritten.insert(w.accessors[s]);
        }
    }
    for (BindMatrices& b : bindMatrices(doc)) {
        if (b.farOff) continue;  // not float rounding: a transform of its own, left as stored
        for (std::size_t m = 0; m + 16 <= b.values.size(); m += 16)
            b.values[m + 3] = b.values[m + 7] = b.values[m + 11] = 0.0f, b.values[m + 15] = 1.0f;
        std::vector<double> stored;
        const std::vector<std::uint8_t> bytes = packed(b.values, 0.0, stored);
        added.repoint(doc.json["accessors"][std::size_t(b.accessor)], bytes, stored, 16, 0);
        r.inverseBindRows += b.offRow;
    }
    added.addTo(doc);
    for (std::size_t n : animatedMatrixNodes(doc.json)) {
        Json& node = doc.json["nodes"][n];
        std::array<double, 3> t, s;
        std::array<double, 4> q;
        const auto m = matrixOf(node);
        if (!m || !decomposeAsThree(*m, t, q, s)) continue;
        node.erase("matrix");
        if (t != std::array<double, 3>{0, 0, 0}) node["translation"] = t;
        if (q != std::array<double, 4>{0, 0, 0, 1}) node["rotation"] = q;
        if (s != std::array<double, 3>{1, 1, 1}) node["scale"] = s;
        ++r.matrixNodes;
    }
    return r;
}

}  // namespace retime
