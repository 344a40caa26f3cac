// Writes the rigs of the compact-output benchmark (generated at run time, never committed), shaped like the
// public files the reduction targets were measured on:
//   walk.glb      a 24 fps walk cycle, 19 joints x T/R/S = 57 channels of which 37 hold one value
//                 (bone offsets and unit scales), rotations swinging as legs and arms do, 2 s
//   quadruped.glb three 24 fps clips (walk, trot, idle) on 21 joints x T/R/S = 63 channels
// With --skinned, the same rigs with a skinned mesh (a square tube of 12 vertices along each bone, its
// far ring blended with the next joint, and a ring around each leaf joint), as skinned_walk.glb and
// skinned_quadruped.glb instead: what a player shows of them can then be measured per vertex; and
//   skinned_walk_x200.glb  the skinned walk as a centimetre rig brought to metres at its root: its joints
//                 under a node scaled 200, their offsets and the hips' motion 1/200 of the walk's, the mesh
//                 and so every skinned vertex where the walk's are (translations small in their own units).
// Usage: make_rigs OUTPUT_DIR [--skinned]
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>

#include "../samples/builder.hpp"
#include "retime/gltf_write.hpp"
#include "retime/impl/rotation.hpp"

using namespace samples;
namespace fs = std::filesystem;

namespace {

struct Joint {
    std::string name;
    int parent;
    glm::dvec3 offset;
};

// A clip on a rig: every joint gets T, R and S channels on one 24 fps grid; `rotation` gives each
// joint's rotation at a time (the others hold the rest offset and unit scale, except the root's
// translation, which `root` moves).
// `unit`: the joints' translations in their own units are unit x the rig's (1/200 under a root scaled 200).
void addClip(Builder& b, const std::vector<Joint>& joints, const char* name, double seconds,
             const std::function<retime::Quat(std::size_t, double)>& rotation, const std::function<glm::dvec3(double)>& root,
             double unit = 1.0) {
    const int keys = int(std::lround(seconds * 24)) + 1;
    std::vector<float> times;
    for (int k = 0; k < keys; ++k) times.push_back(float(k / 24.0));
    const int in = b.floats(times, "SCALAR", true);
    Json anim = {{"name", name}, {"channels", Json::array()}, {"samplers", Json::array()}};
    for (std::size_t j = 0; j < joints.size(); ++j) {
        std::vector<float> t, r, s;
        for (float time : times) {
            const glm::dvec3 p = (j == 0 ? root(time) : joints[j].offset) * unit;
            t.insert(t.end(), {float(p.x), float(p.y), float(p.z)});
            float q[4];
            retime::toXYZW(rotation(j, time), q);
            r.insert(r.end(), q, q + 4);
            s.insert(s.end(), {1.0f, 1.0f, 1.0f});
        }
        for (auto [path, data, type] : {std::tuple{"translation", &t, "VEC3"}, {"rotation", &r, "VEC4"}, {"scale", &s, "VEC3"}}) {
            anim["samplers"].push_back({{"input", in}, {"output", b.floats(*data, type)}, {"interpolation", "LINEAR"}});
            anim["channels"].push_back({{"sampler", anim["samplers"].size() - 1}, {"target", {{"node", int(j)}, {"path", path}}}});
        }
    }
    b.push("animations", std::move(anim));
}

// A skinned mesh over the rig: per bone (joint -> child) three rings of four vertices at 10, 50 and 90 %
// of its length, weighted to the joint (the far ring 70/30 with the child), and per leaf joint a ring
// around it. Inverse binds from the rest pose (translations only; under a root scaled 1 / `unit`, that scale
// undone too).
void skinMesh(Builder& b, const std::vector<Joint>& joints, double unit = 1.0) {
    std::vector<glm::dvec3> world(joints.size());
    for (std::size_t j = 0; j < joints.size(); ++j) world[j] = joints[j].offset + (joints[j].parent >= 0 ? world[std::size_t(joints[j].parent)] : glm::dvec3(0.0));
    std::vector<float> pos, weights;
    std::vector<std::uint16_t> ids, idx;
    auto ring = [&](glm::dvec3 centre, glm::dvec3 axis, int j0, int j1, float w0) {
        glm::dvec3 u = glm::normalize(glm::cross(axis, std::abs(axis.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0)));
        const glm::dvec3 v = glm::normalize(glm::cross(axis, u));
        const double r = 0.03;
        const std::uint16_t first = std::uint16_t(pos.size() / 3);
        for (int k = 0; k < 4; ++k) {
            const double a = k * M_PI / 2;
            const glm::dvec3 p = centre + r * (std::cos(a) * u + std::sin(a) * v);
            pos.insert(pos.end(), {float(p.x), float(p.y), float(p.z)});
            ids.insert(ids.end(), {std::uint16_t(j0), std::uint16_t(w0 < 1.0f ? j1 : 0), 0, 0});
            weights.insert(weights.end(), {w0, 1.0f - w0, 0.0f, 0.0f});
        }
        return first;
    };
    for (std::size_t c = 0; c < joints.size(); ++c) {
        const int p = joints[c].parent;
        if (p < 0) continue;
        const glm::dvec3 a = world[std::size_t(p)], d = world[c] - a;
        if (glm::length(d) < 1e-9) continue;
        const glm::dvec3 axis = glm::normalize(d);
        std::uint16_t r0 = ring(a + 0.1 * d, axis, p, int(c), 1.0f), r1 = ring(a + 0.5 * d, axis, p, int(c), 1.0f);
        std::uint16_t r2 = ring(a + 0.9 * d, axis, p, int(c), 0.7f);
        for (auto [x, y] : {std::pair{r0, r1}, {r1, r2}})
            for (int k = 0; k < 4; ++k) {
                const std::uint16_t a0 = std::uint16_t(x + k), a1 = std::uint16_t(x + (k + 1) % 4), b0 = std::uint16_t(y + k), b1 = std::uint16_t(y + (k + 1) % 4);
                idx.insert(idx.end(), {a0, a1, b1, a0, b1, b0});
            }
    }
    for (std::size_t j = 0; j < joints.size(); ++j) {
        bool leaf = true;
        for (const Joint& c : joints) leaf = leaf && c.parent != int(j);
        if (!leaf) continue;
        const std::uint16_t r = ring(world[j] + glm::dvec3(0, 0, 0.05), glm::dvec3(0, 0, 1), int(j), int(j), 1.0f);
        idx.insert(idx.end(), {r, std::uint16_t(r + 1), std::uint16_t(r + 2), r, std::uint16_t(r + 2), std::uint16_t(r + 3)});
    }
    const int pa = b.floats(pos, "VEC3", true, kArrayBuffer);
    const int ja = b.accessor(b.view(ids.data(), ids.size() * 2, kArrayBuffer), 0, kUShort, ids.size() / 4, "VEC4");
    const int wa = b.floats(weights, "VEC4", false, kArrayBuffer);
    const int ia = b.accessor(b.view(idx.data(), idx.size() * 2, kElementArrayBuffer), 0, kUShort, idx.size(), "SCALAR");
    b.push("meshes", {{"name", "body"}, {"primitives", {{{"attributes", {{"POSITION", pa}, {"JOINTS_0", ja}, {"WEIGHTS_0", wa}}}, {"indices", ia}}}}});
    std::vector<float> ibm;
    Json list = Json::array();
    for (std::size_t j = 0; j < joints.size(); ++j) {
        const float u = float(unit);
        const float m[16] = {u, 0, 0, 0, 0, u, 0, 0, 0, 0, u, 0, -float(world[j].x * unit), -float(world[j].y * unit), -float(world[j].z * unit), 1};
        ibm.insert(ibm.end(), m, m + 16);
        list.push_back(int(j));
    }
    b.push("skins", {{"name", "body"}, {"joints", list}, {"inverseBindMatrices", b.floats(ibm, "MAT4")}});
    const int node = b.push("nodes", {{"name", "body"}, {"mesh", 0}, {"skin", 0}});
    b.json["scenes"][0]["nodes"].push_back(node);
}

// The joints as nodes 0.. (offsets times `unit`); with unit != 1 under one more node scaled 1 / unit.
void rig(Builder& b, const std::vector<Joint>& joints, double unit = 1.0) {
    for (std::size_t j = 0; j < joints.size(); ++j) {
        const glm::dvec3 t = joints[j].offset * unit;
        Json node = {{"name", joints[j].name}, {"translation", {t.x, t.y, t.z}}};
        Json children = Json::array();
        for (std::size_t c = 0; c < joints.size(); ++c)
            if (joints[c].parent == int(j)) children.push_back(int(c));
        if (!children.empty()) node["children"] = children;
        b.push("nodes", node);
    }
    int top = 0;
    if (unit != 1.0) top = b.push("nodes", {{"name", "centimetres"}, {"scale", {1 / unit, 1 / unit, 1 / unit}}, {"children", {0}}});
    b.json["scenes"] = {{{"nodes", {top}}}};
    b.json["scene"] = 0;
}

retime::Quat swing(double x, double y, double z, double degrees) {
    return retime::fromAxisAngle(glm::normalize(glm::dvec3(x, y, z)), degrees * M_PI / 180.0);
}

}  // namespace

int main(int argc, char** argv) {
    const bool skinned = argc == 3 && std::string(argv[2]) == "--skinned";
    if (argc != 2 && !skinned) {
        std::fprintf(stderr, "usage: %s OUTPUT_DIR [--skinned]\n", argv[0]);
        return 2;
    }
    const fs::path dir = argv[1];
    fs::create_directories(dir);
    {
        const std::vector<Joint> j = {
            {"hips", -1, {0, 1, 0}},         {"spine", 0, {0, 0.1, 0}},      {"chest", 1, {0, 0.15, 0}},     {"neck", 2, {0, 0.2, 0}},
            {"head", 3, {0, 0.1, 0}},        {"l_shoulder", 2, {0.15, 0.15, 0}}, {"l_elbow", 5, {0.25, 0, 0}}, {"l_wrist", 6, {0.25, 0, 0}},
            {"r_shoulder", 2, {-0.15, 0.15, 0}}, {"r_elbow", 8, {-0.25, 0, 0}}, {"r_wrist", 9, {-0.25, 0, 0}}, {"l_hip", 0, {0.1, -0.05, 0}},
            {"l_knee", 11, {0, -0.45, 0}},   {"l_ankle", 12, {0, -0.45, 0}}, {"l_toe", 13, {0, -0.05, 0.12}}, {"r_hip", 0, {-0.1, -0.05, 0}},
            {"r_knee", 15, {0, -0.45, 0}},   {"r_ankle", 16, {0, -0.45, 0}}, {"r_toe", 17, {0, -0.05, 0.12}}};
        for (const double unit : {1.0, 1.0 / 200}) {
        if (unit != 1.0 && !skinned) continue;
        Builder b;
        rig(b, j, unit);
        if (skinned) skinMesh(b, j, unit);
        const double w = 2 * M_PI;  // one stride a second
        addClip(b, j, "walk", 2.0,
                [&](std::size_t k, double t) {
                    const double side = j[k].name[0] == 'l' ? 1 : -1, phase = w * t;
                    if (j[k].name.find("hip") != std::string::npos && k != 0) return swing(1, 0, 0, 30 * side * std::sin(phase));
                    if (j[k].name.find("knee") != std::string::npos) return swing(1, 0, 0, 25 + 25 * side * std::sin(phase + 1.2));
                    if (j[k].name.find("ankle") != std::string::npos) return swing(1, 0, 0, 12 * side * std::sin(phase - 0.6));
                    if (j[k].name.find("toe") != std::string::npos) return swing(1, 0, 0, 8 * std::max(0.0, side * std::sin(phase)));
                    if (j[k].name.find("shoulder") != std::string::npos) return swing(1, 0, 0.2, -20 * side * std::sin(phase));
                    if (j[k].name.find("elbow") != std::string::npos) return swing(0, 1, 0, 15 + 10 * side * std::sin(phase));
                    if (j[k].name.find("wrist") != std::string::npos) return swing(0, 0, 1, 5 * std::sin(phase + side));
                    if (k == 0) return swing(0, 1, 0, 4 * std::sin(phase));
                    return swing(0, 0, 1, 2 * std::sin(2 * phase + double(k)));
                },
                [&](double t) { return glm::dvec3(0, 1 + 0.03 * std::cos(2 * w * t), 0.8 * t); }, unit);
        retime::writeDocument(b.finish(""), dir / (!skinned ? "walk.glb" : unit == 1.0 ? "skinned_walk.glb" : "skinned_walk_x200.glb"),
                              {true});
        }
    }
    {
        std::vector<Joint> j = {{"root", -1, {0, 0.8, 0}}, {"spine", 0, {0, 0, 0.3}}, {"neck", 1, {0, 0.1, 0.3}}, {"head", 2, {0, 0.1, 0.2}},
                                {"tail", 0, {0, 0, -0.3}}};
        for (const char* leg : {"fl", "fr", "bl", "br"})
            for (int s = 0; s < 4; ++s) {
                const std::string n = std::string(leg) + std::to_string(s);
                const int parent = s == 0 ? (leg[0] == 'f' ? 1 : 0) : int(j.size()) - 1;
                j.push_back({n, parent, s == 0 ? glm::dvec3(leg[1] == 'l' ? 0.15 : -0.15, -0.1, 0) : glm::dvec3(0, -0.2, 0)});
            }
        Builder b;
        rig(b, j);
        if (skinned) skinMesh(b, j);
        auto gait = [&](double rate, double amplitude) {
            return [&, rate, amplitude](std::size_t k, double t) {
                if (k < 5) return swing(0, 1, 0.3, amplitude * 0.1 * std::sin(rate * t + double(k)));
                const double phase = rate * t + (j[k].name[1] == 'l' ? 0 : M_PI) + (j[k].name[0] == 'b' ? M_PI / 2 : 0);
                return swing(1, 0, 0, amplitude * std::sin(phase + 0.4 * double(j[k].name[2] - '0')));
            };
        };
        addClip(b, j, "walk", 1.5, gait(2 * M_PI / 1.5, 25), [](double t) { return glm::dvec3(0, 0.8, 0.6 * t); });
        addClip(b, j, "trot", 1.0, gait(2 * M_PI, 35), [](double t) { return glm::dvec3(0, 0.8 + 0.02 * std::sin(4 * M_PI * t), 1.4 * t); });
        addClip(b, j, "idle", 2.0, gait(M_PI / 2, 3), [](double) { return glm::dvec3(0, 0.8, 0); });
        retime::writeDocument(b.finish(""), dir / (skinned ? "skinned_quadruped.glb" : "quadruped.glb"), {true});
    }
    return 0;
}
