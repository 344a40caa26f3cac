// Writes a large animation-heavy GLB for the benchmarks (generated at run time, never committed):
// JOINTS joints in chains of 10 under a skin, SECONDS of translation/rotation/scale keys at FPS on one
// shared time grid, rotations swinging past 180 degrees, odd joints stored with alternating signs.
// Usage: make_big_animation OUT.glb [JOINTS=100] [SECONDS=60] [FPS=120] [VERTICES_PER_JOINT=4]
// (a skinned "character" for the measuring benchmark: 50 joints, 10 s at 30 fps, 60 vertices per joint.)
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <string>

#include "../samples/builder.hpp"
#include "retime/gltf_write.hpp"
#include "retime/impl/rotation.hpp"

using namespace samples;

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s OUT.glb [JOINTS] [SECONDS] [FPS]\n", argv[0]);
        return 2;
    }
    const int joints = argc > 2 ? std::atoi(argv[2]) : 100;
    const double seconds = argc > 3 ? std::atof(argv[3]) : 60.0;
    const int fps = argc > 4 ? std::atoi(argv[4]) : 120;
    const int perJoint = std::max(4, argc > 5 ? std::atoi(argv[5]) : 4) / 2 * 2;
    const std::size_t keys = std::size_t(std::llround(seconds * fps)) + 1;

    Builder b;
    b.buffers[0].reserve(std::size_t(joints) * keys * 40 + keys * 4 + 4096);
    // A strip of quads per joint; vertices in the lower quarter of a joint blend with the joint below it.
    std::vector<float> pos, weights;
    std::vector<std::uint16_t> jointIds, idx;
    const int rows = perJoint / 2;
    for (int j = 0; j < joints; ++j) {
        float x = float(j / 10), y = float(j % 10);
        const std::uint16_t first = std::uint16_t(pos.size() / 3);
        for (int r = 0; r < rows; ++r) {
            const float h = rows > 1 ? float(r) / float(rows - 1) * 0.9f : 0.0f;
            for (int side = 0; side < 2; ++side) {
                pos.insert(pos.end(), {x + (side ? 0.4f : 0.0f), y + h, 0.0f});
                const bool blend = j % 10 != 0 && h < 0.25f;
                const float w = blend ? 0.5f + 2.0f * h : 1.0f;
                jointIds.insert(jointIds.end(), {std::uint16_t(j), std::uint16_t(blend ? j - 1 : 0), 0, 0});
                weights.insert(weights.end(), {w, blend ? 1.0f - w : 0.0f, 0.0f, 0.0f});
            }
        }
        for (int r = 0; r + 1 < rows; ++r) {
            std::uint16_t o = std::uint16_t(first + 2 * r);
            idx.insert(idx.end(), {o, std::uint16_t(o + 1), std::uint16_t(o + 3), o, std::uint16_t(o + 3), std::uint16_t(o + 2)});
        }
    }
    int p = b.floats(pos, "VEC3", true, kArrayBuffer);
    int ja = b.accessor(b.view(jointIds.data(), jointIds.size() * 2, kArrayBuffer), 0, kUShort, jointIds.size() / 4, "VEC4");
    int wa = b.floats(weights, "VEC4", false, kArrayBuffer);
    int ia = b.accessor(b.view(idx.data(), idx.size() * 2, kElementArrayBuffer), 0, kUShort, idx.size(), "SCALAR");
    b.push("meshes", {{"name", "quads"}, {"primitives", {{{"attributes", {{"POSITION", p}, {"JOINTS_0", ja}, {"WEIGHTS_0", wa}}}, {"indices", ia}}}}});
    b.push("nodes", {{"name", "body"}, {"mesh", 0}, {"skin", 0}});
    Json jointList = Json::array(), roots = Json::array({0});
    std::vector<float> ibm;
    for (int j = 0; j < joints; ++j) {
        Json node = {{"name", "joint" + std::to_string(j)}, {"translation", {j % 10 == 0 ? double(j / 10) : 0.0, j % 10 == 0 ? 0.0 : 1.0, 0.0}}};
        if (j % 10 != 9 && j + 1 < joints) node["children"] = {j + 2};
        int n = b.push("nodes", std::move(node));
        jointList.push_back(n);
        if (j % 10 == 0) roots.push_back(n);
        float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -float(j / 10), -float(j % 10), 0, 1};
        ibm.insert(ibm.end(), m, m + 16);
    }
    b.push("skins", {{"joints", jointList}, {"inverseBindMatrices", b.floats(ibm, "MAT4")}});
    b.json["scenes"] = {{{"nodes", roots}}};
    b.json["scene"] = 0;

    std::vector<float> times(keys);
    for (std::size_t k = 0; k < keys; ++k) times[k] = float(double(k) / fps);
    int in = b.floats(times, "SCALAR", true);
    Json anim = {{"name", "stress"}, {"channels", Json::array()}, {"samplers", Json::array()}};
    std::vector<float> t3(keys * 3), r4(keys * 4), s3(keys * 3);
    for (int j = 0; j < joints; ++j) {
        glm::dvec3 axis = glm::normalize(glm::dvec3(std::sin(j * 1.3), 1.0 + std::cos(j * 0.7), std::sin(j * 2.1)));
        for (std::size_t k = 0; k < keys; ++k) {
            double t = times[k];
            t3[3 * k] = float(0.1 * std::sin(t + j)), t3[3 * k + 1] = 1.0f, t3[3 * k + 2] = float(0.05 * std::cos(2 * t));
            double angle = (200.0 + 20.0 * (j % 5)) * std::sin(0.5 * t + 0.1 * j) * M_PI / 180.0;  // swings past 180
            retime::Quat q = retime::fromAxisAngle(axis, angle);
            if (j % 2 && k % 2) q = -q;
            retime::toXYZW(q, &r4[4 * k]);
            float s = float(1.0 + 0.1 * std::sin(3 * t + j));
            s3[3 * k] = s3[3 * k + 1] = s3[3 * k + 2] = s;
        }
        int node = j + 1;
        int base = int(anim["samplers"].size());
        for (auto [path, data, type] : {std::tuple{"translation", &t3, "VEC3"}, {"rotation", &r4, "VEC4"}, {"scale", &s3, "VEC3"}}) {
            anim["samplers"].push_back({{"input", in}, {"output", b.floats(*data, type)}, {"interpolation", "LINEAR"}});
            anim["channels"].push_back({{"sampler", int(anim["samplers"].size()) - 1}, {"target", {{"node", node}, {"path", path}}}});
        }
        (void)base;
    }
    b.push("animations", std::move(anim));
    retime::writeDocument(b.finish(""), argv[1], {true});
    std::printf("%s: %d joints, %zu keys per channel, %zu keys in all\n", argv[1], joints, keys, keys * 3 * std::size_t(joints));
    return 0;
}
