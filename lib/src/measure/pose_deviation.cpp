// The whole-pose half of deviation.hpp: skins (vertex displacement after linear blend skinning) and
// props (node origin and shell points), source pose against output pose over time.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <map>
#include <memory>
#include <mutex>

#include "retime/impl/deviation.hpp"
#include "core/parallel.hpp"
#include "measure/pose_player.hpp"

namespace retime {

namespace {

// Per skinned mesh what the pruning bound needs, per joint: the farthest reach of the (unmorphed)
// vertices it moves in its own space, |inverseBind * p| (-1 where it moves none: a vertex at the
// joint's origin still moves with its translation), and the size of its inverse bind's 3x3 part (how
// far a morph offset reaches there); the largest weight sum; each morph target's longest offset.
// And, per joint, the vertices it moves (a nonzero weight): [jointVertexStart[j], jointVertexStart[j+1])
// of jointVertices, in vertex order (none for a mesh too big for 32-bit indices).
struct SkinReach {
    std::vector<double> jointReach, jointScale;
    double weightSum = 0.0;
    std::vector<double> targetReach;
    std::vector<std::uint32_t> jointVertexStart, jointVertices;
};

double frobenius3(const glm::dmat4& m);

SkinReach reachOf(const SkinnedMesh& m, const Skin& s, SkinWeights which) {
    const std::vector<std::array<float, 8>>& weights = m.weightsAs(which);
    SkinReach r;
    r.jointReach.assign(s.joints.size(), -1.0);  // no vertex weighted to it
    r.jointScale.assign(s.joints.size(), 0.0);
    r.targetReach.assign(m.targets.size(), 0.0);
    // (targets sharing one decoded array share its reach, found once)
    std::map<const std::vector<glm::dvec3>*, double> reachOfArray;
    for (std::size_t t = 0; t < m.targets.size(); ++t) {
        const std::vector<glm::dvec3>& d = *m.targets[t];
        auto [at, added] = reachOfArray.emplace(&d, 0.0);
        if (added)
            for (const glm::dvec3& offset : d) at->second = std::max(at->second, glm::length(offset));
        r.targetReach[t] = at->second;
    }
    for (std::size_t j = 0; j < s.joints.size(); ++j) r.jointScale[j] = frobenius3(s.inverseBind[j]);
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        double sum = 0.0;
        const glm::dvec4 p(m.positions[v], 1.0);
        for (int i = 0; i < m.influences; ++i) {
            const double w = weights[v][std::size_t(i)];
            if (w == 0.0) continue;
            sum += std::abs(w);
            const std::size_t j = m.joints[v][std::size_t(i)];
            r.jointReach[j] = std::max(r.jointReach[j], glm::length(glm::dvec3(s.inverseBind[j] * p)));
        }
        r.weightSum = std::max(r.weightSum, sum);
    }
    if (m.positions.size() > std::size_t(UINT32_MAX) / 8) return r;  // (no vertex lists: every vertex is skinned)
    r.jointVertexStart.assign(s.joints.size() + 1, 0);
    for (std::size_t v = 0; v < m.positions.size(); ++v)
        for (int i = 0; i < m.influences; ++i)
            if (weights[v][std::size_t(i)] != 0.0f) ++r.jointVertexStart[m.joints[v][std::size_t(i)] + 1u];
    for (std::size_t j = 0; j < s.joints.size(); ++j) r.jointVertexStart[j + 1] += r.jointVertexStart[j];
    r.jointVertices.resize(r.jointVertexStart.back());
    std::vector<std::uint32_t> next(r.jointVertexStart.begin(), r.jointVertexStart.end() - 1);
    for (std::size_t v = 0; v < m.positions.size(); ++v)
        for (int i = 0; i < m.influences; ++i)
            if (weights[v][std::size_t(i)] != 0.0f)
                r.jointVertices[next[m.joints[v][std::size_t(i)]]++] = std::uint32_t(v);
    return r;
}

double frobenius3(const glm::dmat4& m) {
    double f = 0.0;
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) f += m[c][k] * m[c][k];
    return std::sqrt(f);
}

struct Scene {
    const Rig& rig;
    const Skins& skins;
    SkinWeights weights;  // the set skinning uses (PoseModel)
    PosePlayer src, out;
    std::vector<std::size_t> skinIndex;  // meshes the animation moves
    std::vector<int> propNodes;
    std::vector<SkinReach> reach;
    std::vector<glm::dmat4> js, jo;  // joint matrices, scratch
    std::vector<double> noWeights;
    std::vector<double> jointTerms;                // skinBound's per joint, scratch
    std::vector<std::uint32_t> stamp, candidates;  // skinExact's vertices to skin, scratch
    std::uint32_t stampNow = 0;
    // Meshes without a skin the animation moves (PoseDeviation::meshes, in order): the node and sample of
    // each, and what meshBound needs: the farthest sampled vertex from the mesh's origin and each morph
    // target's longest sampled offset.
    struct RigidReach {
        double samples = 0.0;
        std::vector<double> targets;
    };
    std::vector<int> meshNodes;
    std::vector<const RigidMesh*> rigid;
    std::vector<RigidReach> rigidReach;
    std::vector<glm::dvec3> morphedSource, morphedOutput;  // meshExact's, scratch

    void at(double t) {
        src.evaluate(t);
        out.evaluate(t);
    }
    // Exact skinning needs, per joint, the difference of the two joint matrices (W_s - W_o) * inverseBind
    // when both poses morph alike, else both joint matrices.
    bool sameMorph(const SkinnedMesh& m) const {
        const std::vector<double>& ws = src.weights(m.node);
        const std::vector<double>& wo = out.weights(m.node);
        for (std::size_t t = 0; t < m.targets.size(); ++t)
            if ((t < ws.size() ? ws[t] : 0.0) != (t < wo.size() ? wo[t] : 0.0)) return false;
        return true;
    }
    void jointMatrices(const Skin& s, bool difference) {
        js.resize(s.joints.size()), jo.resize(s.joints.size());
        for (std::size_t i = 0; i < s.joints.size(); ++i) {
            if (difference) {
                js[i] = (src.world(s.joints[i]) - out.world(s.joints[i])) * s.inverseBind[i];
            } else {
                js[i] = src.world(s.joints[i]) * s.inverseBind[i];
                jo[i] = out.world(s.joints[i]) * s.inverseBind[i];
            }
        }
    }
    // Upper bound on any vertex's displacement at the current time. A vertex moves by the weighted sum
    // over its joints of (W_s - W_o) inverseBind p_s + W_o inverseBind (p_s - p_o), p_s and p_o its two
    // morphed positions: per joint, |W_s - W_o| (its reach, widened by the morph offsets, through the
    // inverse bind) plus the translation difference, plus the joint matrix times the morph difference.
    // `perJoint` (when given) gets each joint's term of the bound, what any vertex it moves can move
    // with it (by weight): skinExact skips the vertices whose terms cannot reach a figure.
    double skinBound(std::size_t which, std::vector<double>* perJoint = nullptr) {
        const SkinnedMesh& m = skins.meshes[skinIndex[which]];
        const Skin& s = skins.skins[std::size_t(m.skin)];
        const SkinReach& r = reach[which];
        double morphed = 0.0, morphDiff = 0.0;
        if (!m.targets.empty()) {
            const std::vector<double>& ws = src.weights(m.node);
            const std::vector<double>& wo = out.weights(m.node);
            for (std::size_t t = 0; t < m.targets.size(); ++t) {
                const double a = t < ws.size() ? ws[t] : 0.0, b = t < wo.size() ? wo[t] : 0.0;
                morphed += std::abs(a) * r.targetReach[t];
                morphDiff += std::abs(a - b) * r.targetReach[t];
            }
        }
        double worst = 0.0;
        if (perJoint) perJoint->assign(s.joints.size(), 0.0);
        for (std::size_t j = 0; j < s.joints.size(); ++j) {
            if (r.jointReach[j] < 0.0) continue;  // moves no vertex
            const glm::dmat4& ws = src.world(s.joints[j]);
            const glm::dmat4& wo = out.world(s.joints[j]);
            const glm::dmat4 d = ws - wo;
            double e = frobenius3(d) * (r.jointReach[j] + r.jointScale[j] * morphed) + glm::length(glm::dvec3(d[3]));
            if (morphDiff > 0.0) e += frobenius3(wo * s.inverseBind[j]) * morphDiff;
            worst = std::max(worst, e);
            if (perJoint) (*perJoint)[j] = e;
        }
        return r.weightSum * worst;
    }
    // Vertex v's bound from skinBound's terms: the sum over its influences of |w| times the joint's term.
    template <int kInfluences>
    double weightedTerms(const SkinnedMesh& m, std::size_t v, const std::vector<double>& perJoint) const {
        const std::array<float, 8>& w = m.weightsAs(weights)[v];
        const std::array<std::uint16_t, 8>& j = m.joints[v];
        double reach = 0.0;
        for (int i = 0; i < kInfluences; ++i)
            reach += std::abs(double(w[std::size_t(i)])) * perJoint[j[std::size_t(i)]];
        return reach;
    }
    // The exact largest displacement (and where) at the current time.
    // With `perJoint` (skinBound's terms at this time) and a mesh without morph targets, a vertex whose
    // weighted terms cannot reach `atLeast` is not skinned: the result is exact wherever it reaches
    // `atLeast`, and below it otherwise (where the sweep needs no more).
    double skinExact(std::size_t which, std::size_t* vertex, const std::vector<double>* perJoint = nullptr,
                     double atLeast = 0.0) {
        const SkinnedMesh& m = skins.meshes[skinIndex[which]];
        const bool same = sameMorph(m);
        jointMatrices(skins.skins[std::size_t(m.skin)], same);
        const ActiveMorph ws = activeMorph(src.weights(m.node), m.targets.size());
        const ActiveMorph wo = activeMorph(out.weights(m.node), m.targets.size());
        const bool prune = perJoint && atLeast > 0.0 && m.targets.empty() && !reach[which].jointVertexStart.empty();
        double best = -1.0;
        auto consider = [&](std::size_t v) {
            const double d = same ? glm::length(skinVertex(m, v, js, ws, weights))
                                  : glm::length(skinVertex(m, v, js, ws, weights) - skinVertex(m, v, jo, wo, weights));
            if (d > best) best = d, *vertex = v;
        };
        if (!prune) {
            for (std::size_t v = 0; v < m.positions.size(); ++v) consider(v);
            return std::max(best, 0.0);
        }
        // A vertex moves by at most the sum of |w| times its joints' terms, at most the largest weight sum
        // times its largest term: only the vertices of joints whose term reaches atLeast / weightSum (with
        // room for rounding) can reach atLeast. Those are taken in vertex order, each checked by its own sum
        // (branch-free: a zero weight adds nothing, its joint index being in range as decodeSkins makes it;
        // a NaN term makes the sum NaN, which skips nothing), so the first of equal maxima stays first.
        const SkinReach& r = reach[which];
        candidates.clear();
        if (stamp.size() < m.positions.size()) stamp.assign(m.positions.size(), 0);
        if (++stampNow == 0) std::fill(stamp.begin(), stamp.end(), 0), stampNow = 1;
        const double hot = atLeast / (r.weightSum * (1.0 + 1e-6));
        for (std::size_t j = 0; j + 1 < r.jointVertexStart.size(); ++j) {
            if (!((*perJoint)[j] >= hot)) continue;
            for (std::uint32_t k = r.jointVertexStart[j]; k < r.jointVertexStart[j + 1]; ++k) {
                const std::uint32_t v = r.jointVertices[k];
                if (stamp[v] != stampNow) stamp[v] = stampNow, candidates.push_back(v);
            }
        }
        std::sort(candidates.begin(), candidates.end());
        for (std::uint32_t v : candidates)
            if (!((m.influences == 4 ? weightedTerms<4>(m, v, *perJoint) : weightedTerms<8>(m, v, *perJoint)) *
                      (1.0 + 1e-9) <
                  atLeast))
                consider(v);
        return std::max(best, 0.0);
    }
    // Upper bound on any sampled vertex's displacement at the current time: a vertex moves by
    // (W_s - W_o) p_s + W_o (p_s - p_o), p_s and p_o its two morphed positions, |p_s| at most its reach
    // plus the source weights times the targets' reach, |p_s - p_o| the weight differences times it.
    double meshBound(std::size_t which) const {
        const int node = meshNodes[which];
        const RigidReach& r = rigidReach[which];
        const glm::dmat4& ws = src.world(node);
        const glm::dmat4& wo = out.world(node);
        const glm::dmat4 d = ws - wo;
        double morphed = r.samples, morphDiff = 0.0;
        if (!r.targets.empty()) {
            const std::vector<double>& a = src.weights(node);
            const std::vector<double>& b = out.weights(node);
            for (std::size_t t = 0; t < r.targets.size(); ++t) {
                const double x = t < a.size() ? a[t] : 0.0, y = t < b.size() ? b[t] : 0.0;
                morphed += std::abs(x) * r.targets[t];
                morphDiff += std::abs(x - y) * r.targets[t];
            }
        }
        return frobenius3(d) * morphed + glm::length(glm::dvec3(d[3])) + frobenius3(wo) * morphDiff;
    }
    // The largest displacement of a mesh's sampled vertices at the current time, and which sample (the
    // first of equal ones): each vertex morphed by each side's weights (missing ones count 0), placed by
    // each side's world matrix of the node.
    double meshExact(std::size_t which, std::size_t* sample) {
        const int node = meshNodes[which];
        const RigidMesh& m = *rigid[which];
        const glm::dmat4& ws = src.world(node);
        const glm::dmat4& wo = out.world(node);
        morphedSource.assign(m.samples.begin(), m.samples.end());
        morphedOutput.assign(m.samples.begin(), m.samples.end());
        const std::vector<double>& a = src.weights(node);
        const std::vector<double>& b = out.weights(node);
        for (std::size_t t = 0; t < m.targets.size(); ++t) {
            const double x = t < a.size() ? a[t] : 0.0, y = t < b.size() ? b[t] : 0.0;
            const std::vector<glm::dvec3>& offsets = m.targets[t];
            if (x != 0.0)
                for (std::size_t k = 0; k < offsets.size(); ++k) morphedSource[k] += x * offsets[k];
            if (y != 0.0)
                for (std::size_t k = 0; k < offsets.size(); ++k) morphedOutput[k] += y * offsets[k];
        }
        double best = -1.0;
        for (std::size_t k = 0; k < m.samples.size(); ++k) {
            const double d = glm::length(glm::dvec3(ws * glm::dvec4(morphedSource[k], 1.0)) -
                                         glm::dvec3(wo * glm::dvec4(morphedOutput[k], 1.0)));
            if (d > best) best = d, *sample = k;
        }
        return std::max(best, 0.0);
    }
    // The same over every vertex of a mesh whose sample is not all of them (RigidMesh::positions): one
    // pass, at a figure's worst time. Returns the vertex index over the mesh's primitives.
    double meshEveryVertex(std::size_t which, std::size_t* vertex) const {
        const int node = meshNodes[which];
        const RigidMesh& m = *rigid[which];
        const glm::dmat4& ws = src.world(node);
        const glm::dmat4& wo = out.world(node);
        const ActiveMorph a = activeMorph(src.weights(node), m.allTargets.size());
        const ActiveMorph b = activeMorph(out.weights(node), m.allTargets.size());
        double best = -1.0;
        for (std::size_t v = 0; v < m.positions.size(); ++v) {
            glm::dvec3 ps = m.positions[v], po = m.positions[v];
            for (const auto& [t, w] : a) ps += w * (*m.allTargets[t])[v];
            for (const auto& [t, w] : b) po += w * (*m.allTargets[t])[v];
            const double d = glm::length(glm::dvec3(ws * glm::dvec4(ps, 1.0)) - glm::dvec3(wo * glm::dvec4(po, 1.0)));
            if (d > best) best = d, *vertex = v;
        }
        return std::max(best, 0.0);
    }
    void prop(int node, double r, double* origin, double* shell) {
        const glm::dmat4 d = src.world(node) - out.world(node);
        const glm::dvec3 dt(d[3]);
        *origin = glm::length(dt);
        double s = 0.0;
        for (int axis = 0; axis < 3; ++axis) {
            const glm::dvec3 col(d[axis]);
            s = std::max({s, glm::length(dt + r * col), glm::length(dt - r * col)});
        }
        *shell = s;
    }
};

// Golden-section search for the largest f on [a, b] (f is evaluated at up to `iterations` + 2 points);
// returns the best point found, and its value through `value`.
template <class F>
double goldenMax(double a, double b, int iterations, F&& f, double* value) {
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = f(x1), f2 = f(x2);
    for (int i = 0; i < iterations; ++i) {
        if (f1 < f2) a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = f(x2);
        else b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = f(x1);
    }
    *value = std::max(f1, f2);
    return f1 >= f2 ? x1 : x2;
}

// The two players of one measurement, made alike for the whole-grid pass and for each chunk's own pair:
// the source by the plan's time map over its range, the output on its own timeline.
struct Players {
    const Rig& rig;
    const std::vector<const Track*>& sources;
    const std::vector<const Track*>& outputs;
    const RetimePlan& plan;
    const std::vector<StoredChannel>& storedSources;
    RotationPlayback sourceRotations, outputRotations;

    PosePlayer source() const {
        return PosePlayer(rig, sources, plan.map, plan.sourceStart, plan.sourceEnd, storedSources, sourceRotations);
    }
    PosePlayer output() const { return PosePlayer(rig, outputs, {}, -1e300, 1e300, {}, outputRotations); }
};

// What the animation moves: animated nodes and their descendants. Only what it moves can deviate: the
// skins it reaches (through a joint, or the mesh's own morph weights) go into the scene and the report,
// as do, given `rigidMeshes`, the meshes without a skin on the nodes it moves, and the animated nodes
// outside any skin with no such mesh at or below them (props); the rest is left out of both.
void selectMeasured(Scene& sc, const std::vector<double>& shellDistance, const RigidMeshSource& rigidMeshes,
                    PoseDeviation& result) {
    const Rig& rig = sc.rig;
    const Skins& skins = sc.skins;
    const std::size_t n = rig.nodes.size();
    std::vector<bool> direct(n, false), moved(n, false);
    for (std::size_t i = 0; i < n; ++i) direct[i] = sc.src.animated()[i] || sc.out.animated()[i];
    for (int i : rig.order) {
        const std::size_t k = std::size_t(i);
        moved[k] = direct[k] || (rig.nodes[k].parent >= 0 && moved[std::size_t(rig.nodes[k].parent)]);
    }
    std::vector<bool> joint(n, false);
    for (const Skin& s : skins.skins)
        for (int j : s.joints) joint[std::size_t(j)] = true;
    for (std::size_t m = 0; m < skins.meshes.size(); ++m) {
        const SkinnedMesh& mesh = skins.meshes[m];
        bool affected = direct[std::size_t(mesh.node)];  // its morph weights
        for (int j : skins.skins[std::size_t(mesh.skin)].joints) affected = affected || moved[std::size_t(j)];
        if (!affected) continue;
        sc.skinIndex.push_back(m);
        sc.reach.push_back(reachOf(mesh, skins.skins[std::size_t(mesh.skin)], sc.weights));
        SkinDeviation d;
        d.skin = mesh.skin, d.node = mesh.node, d.name = skins.skins[std::size_t(mesh.skin)].name,
        d.diagonal = mesh.diagonal;
        d.morphed = !mesh.targets.empty() &&
                    (sc.src.weighted()[std::size_t(mesh.node)] || sc.out.weighted()[std::size_t(mesh.node)]);
        result.skins.push_back(d);
    }
    // Meshes without a skin on moved nodes, in node order; `below`: a node with one at or below it.
    std::vector<bool> below(n, false);
    if (rigidMeshes) {
        std::vector<int> movedBy(n, -1);
        for (int i : rig.order) {
            const std::size_t k = std::size_t(i);
            const int parent = rig.nodes[k].parent;
            movedBy[k] = direct[k] ? i : parent >= 0 ? movedBy[std::size_t(parent)] : -1;
        }
        std::vector<glm::dmat4> restWorld;
        for (std::size_t i = 0; i < n; ++i) {
            const RestNode& node = rig.nodes[i];
            if (node.mesh < 0 || node.skin >= 0 || !moved[i]) continue;
            const RigidMesh& m = rigidMeshes(node.mesh);
            if (m.samples.empty()) continue;
            if (restWorld.empty()) restWorld = restWorldMatrices(rig);
            below[i] = true;
            sc.meshNodes.push_back(int(i));
            sc.rigid.push_back(&m);
            Scene::RigidReach r;
            for (const glm::dvec3& p : m.samples) r.samples = std::max(r.samples, glm::length(p));
            for (const std::vector<glm::dvec3>& offsets : m.targets) {
                double reach = 0.0;
                for (const glm::dvec3& o : offsets) reach = std::max(reach, glm::length(o));
                r.targets.push_back(reach);
            }
            sc.rigidReach.push_back(std::move(r));
            MeshDeviation d;
            d.node = int(i), d.mesh = node.mesh, d.name = node.name, d.movedBy = movedBy[i];
            d.morphed = !m.targets.empty() && (sc.src.weighted()[i] || sc.out.weighted()[i]);
            d.diagonal = glm::length(glm::dmat3(restWorld[i]) * (m.hi - m.lo));
            d.sampledVertices = m.samples.size(), d.vertices = m.vertexCount;
            result.meshes.push_back(d);
        }
        for (auto it = rig.order.rbegin(); it != rig.order.rend(); ++it) {
            const int parent = rig.nodes[std::size_t(*it)].parent;
            if (parent >= 0 && below[std::size_t(*it)]) below[std::size_t(parent)] = true;
        }
    }
    for (std::size_t i = 0; i < n; ++i)
        if (direct[i] && !joint[i] && !below[i]) {
            sc.propNodes.push_back(int(i));
            NodeDeviation d;
            d.node = int(i), d.name = rig.nodes[i].name, d.shellDistance = shellDistance[i];
            result.nodes.push_back(d);
        }
}

// Whether two channels' key times are the same array or equal bit for bit (equal times merge alike).
bool sameKeyTimes(const std::vector<float>* a, const std::vector<float>& b) {
    return a && (a == &b || (a->size() == b.size() && std::memcmp(a->data(), b.data(), b.size() * sizeof(float)) == 0));
}

// The time grid: every key time of both sides, on the output timeline, inside the output's span [lo, hi].
// Channels of one animation mostly share their time grids: each distinct grid is merged in once.
struct TimeGrid {
    double lo, hi;
    const TimeMap& map;
    std::vector<double> times, grid, merged;
    const std::vector<float>* last = nullptr;  // the key times merged in last

    // Merges in one channel's key times (a source's mapped to the output timeline); times closer than
    // 1e-9 (relative) count as one.
    void add(const std::vector<float>& keys, bool source) {
        if (sameKeyTimes(last, keys)) return;
        last = &keys;
        grid.clear();
        for (float s : keys) {
            const double o = source ? map.toOutput(s) : double(s);
            if (o >= lo && o <= hi) grid.push_back(o);
        }
        merged.clear();
        std::merge(times.begin(), times.end(), grid.begin(), grid.end(), std::back_inserter(merged));
        merged.erase(std::unique(merged.begin(), merged.end(),
                                 [](double a, double b) { return b - a <= 1e-9 * std::max(1.0, std::abs(b)); }),
                     merged.end());
        times.swap(merged);
    }

    // Where the output plays one value just before a key and another at it (PosePlayer::oneSidedKeyTimes),
    // the grid holds the time just before the key as well: the value a player shows up to the key.
    // The output's own key times are kept as they are, too: merging them with source times less than
    // 1e-9 apart in add() may have kept the source's, which is on the key's other side. And inside lerped
    // intervals, where the lerp strays farthest from the slerp (PosePlayer::lerpPeakTimes): where the
    // other side slerps, or keeps to the exact curve as a resampled output does, the figure is there.
    // The source plays by the same rules on its keys as stored, mapped to the output timeline: its lerp
    // peaks (an output resampled or reduced keeps to the exact curve of the source's keys, which the
    // source's lerp strays from most there), and its one-sided keys where its keys are off unit length by
    // more than float rounding (the others jump by that rounding): a source key's two sides are the last
    // output time the source player maps before the key and the first it maps to the key or after (the
    // map rounds). Sources read from the file a window at a time (long clips, nothing compacting) give
    // neither: their keys are not held, and reading them all again would cost a pass over the file.
    void addPlayedTimes(const PosePlayer& out, const std::vector<const Track*>& outputs, const PosePlayer& src,
                        const RetimePlan& plan) {
        grid = out.lerpPeakTimes(lo, hi);
        for (double t : out.oneSidedKeyTimes(lo, hi)) grid.push_back(std::nextafter(t, -1e300));
        const double slo = std::min(plan.sourceStart, plan.sourceEnd), shi = std::max(plan.sourceStart, plan.sourceEnd);
        auto inside = [&](double t) {
            if (t >= lo && t <= hi) grid.push_back(t);
        };
        for (double s : src.lerpPeakTimes(slo, shi)) inside(map.toOutput(s));
        for (double s : src.oneSidedKeyTimes(slo, shi, kFloatUnit)) {
            double at = map.toOutput(s);
            for (int step = 0; step < 8 && map.toSource(at) < s; ++step) at = std::nextafter(at, 1e300);
            for (int step = 0; step < 8 && map.toSource(std::nextafter(at, -1e300)) >= s; ++step)
                at = std::nextafter(at, -1e300);
            inside(at);
            inside(std::nextafter(at, -1e300));
        }
        last = nullptr;
        for (const Track* t : outputs) {
            if (sameKeyTimes(last, t->times)) continue;
            last = &t->times;
            for (float s : t->times) grid.push_back(double(s));
        }
        std::sort(grid.begin(), grid.end());
        merged.clear();
        std::merge(times.begin(), times.end(), grid.begin(), grid.end(), std::back_inserter(merged));
        merged.erase(std::unique(merged.begin(), merged.end()), merged.end());
        times.swap(merged);
    }
};

// The grid over [lo, hi] for both sides' channels, with both players' one-sided key times and lerp peaks
// (both models play rotations as three.js does).
std::vector<double> timeGrid(double lo, double hi, const Players& players, const PosePlayer& out,
                             const PosePlayer& src) {
    TimeGrid g{lo, hi, players.plan.map, {}, {}, {}};
    for (const Track* t : players.outputs) g.add(t->times, false);
    g.last = nullptr;
    for (const Track* t : players.sources) g.add(t->times, true);
    for (const StoredChannel& c : players.storedSources) g.add(*c.times, true);
    g.addPlayedTimes(out, players.outputs, src, players.plan);
    return std::move(g.times);
}

// A figure's largest value in one chunk of the grid, the time and grid index of it (the first of equal
// ones) and, for a skin, the vertex; for a prop, its origin's largest displacement.
struct Best {
    double value = -1.0, time = 0.0, origin = 0.0;
    std::size_t at = 0, vertex = 0;
};
struct Chunk {
    std::vector<Best> skins, props, meshes;
};

// Raises a skin's shared "largest known" figure to v: a lock-free maximum, so chunks on other threads
// skip skinning at times whose bound cannot reach it.
void raiseKnown(std::atomic<double>& k, double v) {
    for (double seen = k.load(std::memory_order_relaxed);
         v > seen && !k.compare_exchange_weak(seen, v, std::memory_order_relaxed);) {}
}

// One grid time of a chunk: props are cheap to measure exactly, at every grid time. A skin is skinned
// exactly only where its bound reaches the largest displacement known, found so far in any chunk. The
// maximum always reaches it, so it is never skipped: what is skipped depends on timing, the figures do not.
void measureGridTime(Scene& scene, Chunk& ch, std::vector<std::atomic<double>>& known, const PoseDeviation& result,
                     std::size_t ti, double t) {
    for (std::size_t w = 0; w < result.skins.size(); ++w) {
        Best& b = ch.skins[w];
        const double toBeat = std::max(b.value, known[w].load(std::memory_order_relaxed));
        if (scene.skinBound(w, &scene.jointTerms) * (1.0 + 1e-9) < toBeat) continue;
        std::size_t vertex = 0;
        const double v = scene.skinExact(w, &vertex, &scene.jointTerms, toBeat);
        if (v > b.value) b.value = v, b.time = t, b.at = ti, b.vertex = vertex, raiseKnown(known[w], v);
    }
    for (std::size_t p = 0; p < result.nodes.size(); ++p) {
        double origin, shell;
        scene.prop(result.nodes[p].node, result.nodes[p].shellDistance, &origin, &shell);
        Best& b = ch.props[p];
        b.origin = std::max(b.origin, origin);
        if (shell > b.value) b.value = shell, b.time = t, b.at = ti;
    }
    // Meshes: each sampled exactly where its bound reaches its largest displacement in this chunk.
    for (std::size_t m = 0; m < result.meshes.size(); ++m) {
        Best& b = ch.meshes[m];
        if (b.value >= 0.0 && scene.meshBound(m) * (1.0 + 1e-9) < b.value) continue;
        std::size_t sample = 0;
        const double v = scene.meshExact(m, &sample);
        if (v > b.value) b.value = v, b.time = t, b.at = ti, b.vertex = sample;
    }
}

// Pairs of players for the tasks of one measurement (sweep chunks, refinements). A pair is costly to
// make (a window of keys per stored channel, read on first use), so each serves one task after another,
// on whichever thread takes it. What a pair was left at changes no value (PosePlayer plays any order of
// times), only what it reads again.
class ScenePool {
public:
    ScenePool(const Scene& model, const Players& players) : model_(model), players_(players) {}
    std::unique_ptr<Scene> take() {
        {
            std::lock_guard<std::mutex> g(lock_);
            if (!free_.empty()) {
                std::unique_ptr<Scene> s = std::move(free_.back());
                free_.pop_back();
                return s;
            }
        }
        std::unique_ptr<Scene> made(new Scene{model_.rig,
                                              model_.skins,
                                              model_.weights,
                                              players_.source(),
                                              players_.output(),
                                              model_.skinIndex,
                                              model_.propNodes,
                                              model_.reach,
                                              {},
                                              {},
                                              {},
                                              {},
                                              {},
                                              {},
                                              0,
                                              model_.meshNodes,
                                              model_.rigid,
                                              model_.rigidReach,
                                              {},
                                              {}});
        return made;
    }
    void give(std::unique_ptr<Scene> s) {
        std::lock_guard<std::mutex> g(lock_);
        free_.push_back(std::move(s));
    }

private:
    const Scene& model_;
    const Players& players_;
    std::mutex lock_;
    std::vector<std::unique_ptr<Scene>> free_;
};

// The grid is swept in chunks, each by its own pair of players (a player's cursors are its own), the
// channels evaluated for a block of grid times in one pass.
std::vector<Chunk> sweepChunks(ScenePool& pool, const std::vector<double>& times, const PoseDeviation& result,
                               int threads) {
    std::vector<std::atomic<double>> known(result.skins.size());
    for (std::atomic<double>& k : known) k.store(-1.0, std::memory_order_relaxed);
    const std::size_t chunkCount = std::min<std::size_t>(times.size(), std::size_t(std::max(threads, 1)) * 4);
    std::vector<Chunk> chunks(chunkCount);
    parallelFor(chunkCount, threads, [&](std::size_t c) {
        std::unique_ptr<Scene> held = pool.take();
        Scene& scene = *held;
        Chunk& ch = chunks[c];
        ch.skins.assign(result.skins.size(), Best{});
        ch.props.assign(result.nodes.size(), Best{});
        ch.meshes.assign(result.meshes.size(), Best{});
        const std::size_t begin = times.size() * c / chunkCount, end = times.size() * (c + 1) / chunkCount;
        constexpr std::size_t kBlock = 32;  // grid times each channel is evaluated for in one pass
        for (std::size_t ti = begin; ti < end; ++ti) {
            const std::size_t j = (ti - begin) % kBlock;
            if (j == 0) {
                const std::size_t n = std::min(kBlock, end - ti);
                scene.src.prepare(&times[ti], n);
                scene.out.prepare(&times[ti], n);
            }
            scene.src.pose(j);
            scene.out.pose(j);
            measureGridTime(scene, ch, known, result, ti, times[ti]);
        }
        pool.give(std::move(held));
    });
    return chunks;
}

// Chunk results are merged in chunk order keeping the earliest of equal maxima, so the figures do not
// depend on the thread count. Returns, per skin and per prop, the grid index of its worst time.
struct WorstAt {
    std::vector<std::size_t> skins, props, meshes;
};
WorstAt mergeChunks(const std::vector<Chunk>& chunks, const std::vector<double>& times, PoseDeviation& result) {
    WorstAt at{std::vector<std::size_t>(result.skins.size(), 0), std::vector<std::size_t>(result.nodes.size(), 0),
               std::vector<std::size_t>(result.meshes.size(), 0)};
    for (SkinDeviation& d : result.skins) d.max = -1.0, d.atTime = times[0];
    for (NodeDeviation& d : result.nodes) d.shell = -1.0, d.atTime = times[0];
    for (MeshDeviation& d : result.meshes) d.max = -1.0, d.atTime = times[0];
    for (const Chunk& ch : chunks) {
        for (std::size_t w = 0; w < result.skins.size(); ++w) {
            SkinDeviation& d = result.skins[w];
            const Best& b = ch.skins[w];
            if (b.value > d.max) d.max = b.value, d.atTime = b.time, d.vertex = b.vertex, at.skins[w] = b.at;
        }
        for (std::size_t p = 0; p < result.nodes.size(); ++p) {
            NodeDeviation& d = result.nodes[p];
            const Best& b = ch.props[p];
            d.origin = std::max(d.origin, b.origin);
            if (b.value > d.shell) d.shell = b.value, d.atTime = b.time, at.props[p] = b.at;
        }
        for (std::size_t m = 0; m < result.meshes.size(); ++m) {
            MeshDeviation& d = result.meshes[m];
            const Best& b = ch.meshes[m];
            if (b.value > d.max) d.max = b.value, d.atTime = b.time, d.vertex = b.vertex, at.meshes[m] = b.at;
        }
    }
    for (MeshDeviation& d : result.meshes) d.max = std::max(d.max, 0.0);
    for (SkinDeviation& d : result.skins) d.max = std::max(d.max, 0.0);
    for (NodeDeviation& d : result.nodes) d.shell = std::max(d.shell, 0.0);
    return at;
}

// The grid only samples: the worst of a figure may lie between grid times. Golden-section search on the
// two grid gaps beside its worst grid time ti raises it (and moves its time) where it finds more.
template <class F>
void refineBeside(const std::vector<double>& times, std::size_t ti, F&& f, double* bestValue, double* bestTime) {
    for (int side : {-1, 1}) {
        const std::size_t other = side < 0 ? (ti ? ti - 1 : ti) : std::min(ti + 1, times.size() - 1);
        if (other == ti) continue;
        double v;
        const double t = goldenMax(std::min(times[ti], times[other]), std::max(times[ti], times[other]), 24, f, &v);
        if (v > *bestValue) *bestValue = v, *bestTime = t;
    }
}

// Every skin's figure refined beside its worst grid time, as refineBeside does (the gap before it, then
// the one after), the gaps searched at once, each by a pair of players from the pool; then the joint
// weighing most on its worst vertex, which names where to look.
void refineSkins(Scene& sc, ScenePool& pool, const std::vector<double>& times, const std::vector<std::size_t>& worstAt,
                 PoseDeviation& result, int threads) {
    struct Found {
        bool searched = false;
        double value = 0.0, time = 0.0;
    };
    std::vector<Found> found(result.skins.size() * 2);  // per skin, the gap before and the gap after
    parallelFor(found.size(), threads, [&](std::size_t task) {
        const std::size_t w = task / 2, ti = worstAt[w];
        const std::size_t other = task % 2 == 0 ? (ti ? ti - 1 : ti) : std::min(ti + 1, times.size() - 1);
        if (other == ti) return;
        std::unique_ptr<Scene> scene = pool.take();
        std::size_t vertex = 0;
        Found& f = found[task];
        f.time = goldenMax(
            std::min(times[ti], times[other]), std::max(times[ti], times[other]), 24,
            [&](double t) {
                scene->at(t);
                return scene->skinExact(w, &vertex);
            },
            &f.value);
        f.searched = true;
        pool.give(std::move(scene));
    });
    for (std::size_t w = 0; w < result.skins.size(); ++w) {
        SkinDeviation& d = result.skins[w];
        double bestTime = d.atTime, bestValue = d.max;
        for (const Found& f : {found[2 * w], found[2 * w + 1]})
            if (f.searched && f.value > bestValue) bestValue = f.value, bestTime = f.time;
        if (bestValue > d.max) {
            d.max = bestValue, d.atTime = bestTime;
            sc.at(bestTime);
            sc.skinExact(w, &d.vertex);
        }
        const SkinnedMesh& m = sc.skins.meshes[sc.skinIndex[w]];
        const std::array<float, 8>& weights = m.weightsAs(sc.weights)[d.vertex];
        int heaviest = 0;
        for (int i = 1; i < m.influences; ++i)
            if (weights[std::size_t(i)] > weights[std::size_t(heaviest)]) heaviest = i;
        d.joint = sc.skins.skins[std::size_t(m.skin)].joints[m.joints[d.vertex][std::size_t(heaviest)]];
    }
}

// Props: the eight worst refined, which are the ones a reader looks at (the others keep their grid maxima).
void refineProps(Scene& sc, const std::vector<double>& times, const std::vector<std::size_t>& worstAt,
                 PoseDeviation& result) {
    std::vector<std::size_t> order(result.nodes.size());
    for (std::size_t p = 0; p < order.size(); ++p) order[p] = p;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return result.nodes[a].shell > result.nodes[b].shell; });
    for (std::size_t k = 0; k < order.size() && k < 8; ++k) {
        NodeDeviation& d = result.nodes[order[k]];
        double bestTime = d.atTime, bestValue = d.shell;
        refineBeside(
            times, worstAt[order[k]],
            [&](double t) {
                sc.at(t);
                double origin, shell;
                sc.prop(d.node, d.shellDistance, &origin, &shell);
                d.origin = std::max(d.origin, origin);
                return shell;
            },
            &bestValue, &bestTime);
        d.shell = bestValue, d.atTime = bestTime;
    }
}

// Meshes: the kRefinedMeshes worst refined as props are (the others keep their grid maxima); then each
// figure's sample named by its vertex index over the mesh's primitives, and a mesh sampled short of every
// vertex measured at all of them at its worst time.
void refineMeshes(Scene& sc, const std::vector<double>& times, const std::vector<std::size_t>& worstAt,
                  PoseDeviation& result) {
    constexpr std::size_t kRefinedMeshes = 64;
    std::vector<std::size_t> order(result.meshes.size());
    for (std::size_t m = 0; m < order.size(); ++m) order[m] = m;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return result.meshes[a].max > result.meshes[b].max; });
    for (std::size_t k = 0; k < order.size() && k < kRefinedMeshes; ++k) {
        const std::size_t m = order[k];
        MeshDeviation& d = result.meshes[m];
        double bestTime = d.atTime, bestValue = d.max;
        std::size_t sample = 0;
        refineBeside(
            times, worstAt[m],
            [&](double t) {
                sc.at(t);
                return sc.meshExact(m, &sample);
            },
            &bestValue, &bestTime);
        if (bestValue > d.max) {
            d.max = bestValue, d.atTime = bestTime;
            sc.at(bestTime);
            sc.meshExact(m, &d.vertex);
        }
    }
    for (std::size_t m = 0; m < result.meshes.size(); ++m) {
        MeshDeviation& d = result.meshes[m];
        d.vertex = sc.rigid[m]->vertex[d.vertex];
        // A sample short of every vertex: at its worst time, every vertex (only more than the sample).
        if (sc.rigid[m]->positions.empty()) continue;
        sc.at(d.atTime);
        std::size_t vertex = 0;
        if (const double all = sc.meshEveryVertex(m, &vertex); all > d.max) d.max = all, d.vertex = vertex;
    }
}

}  // namespace

PoseDeviation measurePoseDeviation(const Rig& rig, const Skins& skins, const std::vector<double>& shellDistance,
                                   const std::vector<const Track*>& sources, const std::vector<const Track*>& outputs,
                                   const RetimePlan& plan, int threads) {
    return measurePoseDeviation(rig, skins, shellDistance, sources, outputs, plan, threads, {}, PoseModel::Played);
}

PoseDeviation measurePoseDeviation(const Rig& rig, const Skins& skins, const std::vector<double>& shellDistance,
                                   const std::vector<const Track*>& sources, const std::vector<const Track*>& outputs,
                                   const RetimePlan& plan, int threads, const std::vector<StoredChannel>& storedSources,
                                   PoseModel model, const RigidMeshSource& rigidMeshes) {
    PoseDeviation result;
    // PoseModel (pose_player.hpp): both sides' rotations as three.js plays them, in either model (the
    // compaction check bounds what a player shows too: a reduced output's stored keys, a few 1e-5 off unit,
    // play normalized where three.js lerps from them); skinned with the weights as GLTFLoader loads them
    // (the report's figures) or as stored (the compaction check's).
    const bool played = model == PoseModel::Played;
    const Players players{
        rig, sources, outputs, plan, storedSources, RotationPlayback::Player, RotationPlayback::Player};
    Scene sc{rig,
             skins,
             played ? SkinWeights::Loaded : SkinWeights::Stored,
             players.source(),
             players.output(),
             {},
             {},
             {},
             {},
             {},
             {},
             {},
             {},
             {},
             0,
             {},
             {},
             {},
             {},
             {}};
    selectMeasured(sc, shellDistance, rigidMeshes, result);
    if (result.skins.empty() && result.nodes.empty() && result.meshes.empty()) return result;
    double lo = 1e300, hi = -1e300;  // the output's span
    for (const Track* t : outputs)
        if (t->keyCount()) lo = std::min(lo, t->startTime()), hi = std::max(hi, t->endTime());
    if (lo > hi) return result;
    const std::vector<double> times = timeGrid(lo, hi, players, sc.out, sc.src);
    ScenePool pool(sc, players);
    const WorstAt worst = mergeChunks(sweepChunks(pool, times, result, threads), times, result);
    refineSkins(sc, pool, times, worst.skins, result, threads);
    refineProps(sc, times, worst.props, result);
    refineMeshes(sc, times, worst.meshes, result);
    return result;
}

}  // namespace retime
