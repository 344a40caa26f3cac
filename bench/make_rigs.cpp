// Writes the rigs of the compact-output benchmark (generated at run time, never committed), shaped like the
// public files the reduction targets were measured on:
//   walk.glb      a 24 fps walk cycle, 19 joints x T/R/S = 57 channels of which 37 hold one value
//                 (bone offsets and unit scales), rotations swinging as legs and arms do, 2 s
//   quadruped.glb three 24 fps clips (walk, trot, idle) on 21 joints x T/R/S = 63 channels
// Usage: make_rigs OUTPUT_DIR
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>

#include "../samples/builder.hpp"
#include "retime/gltf_write.hpp"
#include "retime/rotation.hpp"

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
void addClip(Builder& b, const std::vector<Joint>& joints, const char* name, double seconds,
             const std::function<retime::Quat(std::size_t, double)>& rotation, const std::function<glm::dvec3(double)>& root) {
    const int keys = int(std::lround(seconds * 24)) + 1;
    std::vector<float> times;
    for (int k = 0; k < keys; ++k) times.push_back(float(k / 24.0));
    const int in = b.floats(times, "SCALAR", true);
    Json anim = {{"name", name}, {"channels", Json::array()}, {"samplers", Json::array()}};
    for (std::size_t j = 0; j < joints.size(); ++j) {
        std::vector<float> t, r, s;
        for (float time : times) {
            const glm::dvec3 p = j == 0 ? root(time) : joints[j].offset;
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

void rig(Builder& b, const std::vector<Joint>& joints) {
    for (std::size_t j = 0; j < joints.size(); ++j) {
        Json node = {{"name", joints[j].name}, {"translation", {joints[j].offset.x, joints[j].offset.y, joints[j].offset.z}}};
        Json children = Json::array();
        for (std::size_t c = 0; c < joints.size(); ++c)
            if (joints[c].parent == int(j)) children.push_back(int(c));
        if (!children.empty()) node["children"] = children;
        b.push("nodes", node);
    }
    b.json["scenes"] = {{{"nodes", {0}}}};
    b.json["scene"] = 0;
}

retime::Quat swing(double x, double y, double z, double degrees) {
    return retime::fromAxisAngle(glm::normalize(glm::dvec3(x, y, z)), degrees * M_PI / 180.0);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s OUTPUT_DIR\n", argv[0]);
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
        Builder b;
        rig(b, j);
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
                [&](double t) { return glm::dvec3(0, 1 + 0.03 * std::cos(2 * w * t), 0.8 * t); });
        retime::writeDocument(b.finish(""), dir / "walk.glb", {true});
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
        retime::writeDocument(b.finish(""), dir / "quadruped.glb", {true});
    }
    return 0;
}
