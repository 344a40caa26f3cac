// The report's vertex figure is what three.js plays of both files (lib/src/measure/pose_player.hpp): the source's
// rotation keys as stored, not normalized (a key of length L scales its node by L^2), and the skin
// weights as GLTFLoader loads them (normalized per vertex), checked end to end through the tool against
// a model of three.js 0.187 written out again here from its sources (Quaternion.slerpFlat,
// QuaternionLinearInterpolant, Matrix4.compose, SkinnedMesh.normalizeSkinWeights).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "../../../samples/builder.hpp"
#include "retime/impl/decode.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/impl/skin.hpp"
#include "support.hpp"

using namespace support;
using retime::Json;

namespace {

// --- three.js as it plays a LINEAR rotation channel and skins a vertex, in double precision ---------

using Quat4 = std::array<double, 4>;  // x, y, z, w

// Quaternion.slerpFlat: keys as they are; equal keys give the first; the second negated for a negative
// dot; below dot 0.9995 a slerp with theta = acos(dot) (no normalizing), from it a normalized lerp.
Quat4 slerpFlat(Quat4 a, Quat4 b, double u) {
    if (a == b) return a;
    double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    if (dot < 0) {
        for (double& c : b) c = -c;
        dot = -dot;
    }
    double wa = 1 - u, wb = u;
    if (dot < 0.9995) {
        const double theta = std::acos(dot), sine = std::sin(theta);
        wa = std::sin(wa * theta) / sine, wb = std::sin(wb * theta) / sine;
    }
    Quat4 q;
    for (int c = 0; c < 4; ++c) q[std::size_t(c)] = a[std::size_t(c)] * wa + b[std::size_t(c)] * wb;
    if (dot >= 0.9995) {
        const double f = 1 / std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        for (double& c : q) c *= f;
    }
    return q;
}

// The interpolant: the first key before the first time, the last from the last time on, else the
// interval [t_k, t_k+1) that holds t.
Quat4 played(const std::vector<float>& times, const std::vector<float>& values, double t) {
    auto key = [&](std::size_t k) {
        return Quat4{values[4 * k], values[4 * k + 1], values[4 * k + 2], values[4 * k + 3]};
    };
    const std::size_t n = times.size();
    if (t < times[0]) return key(0);
    if (t >= times[n - 1]) return key(n - 1);
    std::size_t k = 0;
    while (double(times[k + 1]) <= t) ++k;
    return slerpFlat(key(k), key(k + 1), (t - times[k]) / (double(times[k + 1]) - times[k]));
}

// Matrix4.compose's rotation part from the quaternion as it is (for length L: (1 - L^2) I + L^2 R),
// applied to p.
std::array<double, 3> rotate(const Quat4& q, const std::array<double, 3>& p) {
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    const double m[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                            {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                            {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
    std::array<double, 3> r{};
    for (int i = 0; i < 3; ++i) r[std::size_t(i)] = m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2];
    return r;
}

// --- the file: a static root joint and an animated bone joint at the origin, three vertices ---------

struct Vertex {
    std::array<float, 3> position;
    float bone, root;    // weights on joint 1 (the bone) and joint 0 (the root)
    int firstJoint = 1;  // JOINTS_0[0], where the bone's weight goes
};

// Rotation keys about Z at `degrees`, each scaled to its length in `lengths`, as float32.
std::vector<float> keysAboutZ(const std::vector<double>& degrees, const std::vector<double>& lengths) {
    std::vector<float> v;
    for (std::size_t k = 0; k < degrees.size(); ++k) {
        const double h = degrees[k] * M_PI / 360;
        v.insert(v.end(), {0.0f, 0.0f, float(std::sin(h) * lengths[k]), float(std::cos(h) * lengths[k])});
    }
    return v;
}

// `ubyteWeights`: WEIGHTS_0 as normalized UNSIGNED_BYTE (weights given in 255ths).
fs::path skinnedFile(const fs::path& path, const std::vector<Vertex>& vertices, const std::vector<float>& times,
                     const std::vector<float>& keys, bool ubyteWeights = false) {
    samples::Builder b;
    b.push("nodes", {{"name", "root"}, {"children", {1, 2}}});
    b.push("nodes", {{"name", "bone"}});
    b.push("nodes", {{"name", "skinned"}, {"mesh", 0}, {"skin", 0}});
    b.json["scenes"] = {{{"nodes", {0}}}};
    b.json["scene"] = 0;
    b.push("skins", {{"name", "two_joints"}, {"joints", {0, 1}}});
    std::vector<float> positions, weights;
    std::vector<std::uint8_t> joints, byteWeights;
    for (const Vertex& v : vertices) {
        positions.insert(positions.end(), v.position.begin(), v.position.end());
        const int other = v.firstJoint == 1 ? 0 : 1;
        joints.insert(joints.end(), {std::uint8_t(v.firstJoint), std::uint8_t(other), 0, 0});
        const float first = v.firstJoint == 1 ? v.bone : v.root, second = v.firstJoint == 1 ? v.root : v.bone;
        weights.insert(weights.end(), {first, second, 0.0f, 0.0f});
        byteWeights.insert(byteWeights.end(), {std::uint8_t(first), std::uint8_t(second), 0, 0});
    }
    Json attributes = {{"POSITION", b.floats(positions, "VEC3", true)}};
    attributes["JOINTS_0"] =
        b.accessor(b.view(joints.data(), joints.size()), 0, samples::kUByte, vertices.size(), "VEC4");
    attributes["WEIGHTS_0"] = ubyteWeights ? b.accessor(b.view(byteWeights.data(), byteWeights.size()), 0,
                                                        samples::kUByte, vertices.size(), "VEC4", true)
                                           : b.floats(weights, "VEC4");
    b.push("meshes", {{"primitives", {{{"attributes", attributes}, {"mode", 0}}}}});
    Json anim = {{"name", "turn"}, {"channels", Json::array()}, {"samplers", Json::array()}};
    anim["samplers"].push_back({{"input", b.floats(times, "SCALAR", true)}, {"output", b.floats(keys, "VEC4")}});
    anim["channels"].push_back({{"sampler", 0}, {"target", {{"node", 1}, {"path", "rotation"}}}});
    b.push("animations", anim);
    retime::writeDocument(b.finish(""), path, {true});
    return path;
}

// The weights three.js skins vertex v with: normalizeSkinWeights (the sum of the four, a zero sum
// becoming (1, 0, 0, 0) on JOINTS_0[0]), per joint (root, bone).
std::array<double, 2> loaded(const Vertex& v, bool ubyte) {
    const double scale = ubyte ? 255.0 : 1.0;
    const double bone = v.bone / scale, root = v.root / scale, sum = bone + root;
    if (sum == 0.0) return v.firstJoint == 1 ? std::array<double, 2>{0.0, 1.0} : std::array<double, 2>{1.0, 0.0};
    const double f = 1.0 / sum;  // multiplyScalar(1 / manhattanLength())
    if (!ubyte) return {double(float(root * f)), double(float(bone * f))};
    return {std::floor(root * f * 255 + 0.5) / 255, std::floor(bone * f * 255 + 0.5) / 255};  // written back as bytes
}

// The largest distance three.js shows between a vertex of the source and the same vertex of the output,
// the bone playing each file's rotation channel, over a dense sweep of the output's range and at every
// key time of either file and the instant before it (where a player can jump).
double threeJsDisplacement(const fs::path& source, const fs::path& output, const std::vector<Vertex>& vertices,
                           bool ubyte) {
    auto channel = [](const fs::path& f) {
        const retime::Document d = retime::readDocument(f);
        const Json& s = d.json["animations"][0]["samplers"][0];
        return std::make_pair(retime::readAccessor(d, s["input"].get<int>()),
                              retime::readAccessor(d, s["output"].get<int>()));
    };
    const auto [st, sv] = channel(source);
    const auto [ot, ov] = channel(output);
    std::vector<double> times;
    const double lo = ot.front(), hi = ot.back();
    for (int i = 0; i <= 200000; ++i) times.push_back(lo + (hi - lo) * i / 200000);
    for (const std::vector<float>* keys : {&st, &ot})
        for (float t : *keys) times.push_back(t), times.push_back(std::nextafter(double(t), -1e300));
    double worst = 0.0;
    for (double t : times) {
        if (t < lo || t > hi) continue;
        const Quat4 qs = played(st, sv, t), qo = played(ot, ov, t);
        for (const Vertex& v : vertices) {
            const std::array<double, 3> p = {v.position[0], v.position[1], v.position[2]};
            const std::array<double, 3> ps = rotate(qs, p), po = rotate(qo, p);
            // the root joint is at rest on both sides: only the bone's part differs
            const double w = loaded(v, ubyte)[1];
            const double dx = w * (ps[0] - po[0]), dy = w * (ps[1] - po[1]), dz = w * (ps[2] - po[2]);
            worst = std::max(worst, std::sqrt(dx * dx + dy * dy + dz * dz));
        }
    }
    return worst;
}

struct Reported {
    double value = -1.0, normalizedRotations = 0.0;
};

Reported run(const std::vector<std::string>& args) {
    ToolRun r = runTool(args);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    Reported out;
    if (r.exitCode != 0) return out;
    const Json j = Json::parse(r.out)["files"][0]["animations"][0];
    if (!j.contains("skins") || j["skins"].empty()) return out;
    out.value = j["skins"][0]["maxDisplacement"]["value"].get<double>();
    if (j["channels"][0].contains("repairs"))
        out.normalizedRotations = j["channels"][0]["repairs"]["normalizedRotations"].get<double>();
    return out;
}

// Keys at 0, 60, 100 and 101 degrees, off unit length by up to 2e-3: [0, 1] and [1, 2] slerp (three
// keeps their lengths), [2, 3] lerps (three normalizes, so keys 2 and 3 play one length on one side and
// another on the other).
const std::vector<float> kTimes = {0, 1, 2, 3};
const std::vector<float> kKeys = keysAboutZ({0, 60, 100, 101}, {1.0005, 0.998, 1.002, 1.0015});

TEST(PlayedSource, NonUnitSourceKeysAreMeasuredAsThreeJsPlaysThem) {
    const fs::path dir = freshDir("played-source-keys");
    const std::vector<Vertex> vertices = {{{2, 0, 0}, 1, 0}, {{0, 1, 0}, 1, 0}, {{0, 0, 0}, 1, 0}};
    const fs::path in = skinnedFile(dir / "in.glb", vertices, kTimes, kKeys);
    for (const std::vector<std::string>& options : {std::vector<std::string>{"convert"},
                                                    {"convert", "--reduce"},
                                                    {"resample", "--fps", "10"},
                                                    {"convert", "--repair"}}) {
        std::vector<std::string> args = {options[0], in.string(), "-o", (dir / "out.glb").string(),
                                         "--report", "-",         "-q"};
        args.insert(args.end(), options.begin() + 1, options.end());
        const Reported r = run(args);
        const double three = threeJsDisplacement(in, dir / "out.glb", vertices, false);
        SCOPED_TRACE(options.back());
        // the keys' own scaling: |1 - L^2| |p - R p| at the 2e-3 keys, some 5e-3 for the vertex 2 out
        EXPECT_GT(three, 4e-3);
        EXPECT_NEAR(r.value, three, 1e-6 * three);
        EXPECT_EQ(r.normalizedRotations, 4);  // the report says the output's keys were normalized
    }
}

TEST(PlayedSource, SkinWeightsAreNormalizedAsGltfLoaderLoadsThem) {
    const fs::path dir = freshDir("played-source-weights");
    // Weights summing to 0.8 and to 1.3, and none (three.js: all on JOINTS_0[0], here the bone).
    for (const std::vector<Vertex>& vertices :
         {std::vector<Vertex>{{{2, 0, 0}, 0.5f, 0.3f}}, std::vector<Vertex>{{{2, 0, 0}, 0.9f, 0.4f}},
          std::vector<Vertex>{{{2, 0, 0}, 0.0f, 0.0f}},
          // several vertices, the first already summing to 1: the loaded weights start at the second
          std::vector<Vertex>{{{2, 0, 0}, 0.75f, 0.25f},
                              {{3, 0, 0}, 0.5f, 0.3f},
                              {{1, 0, 0}, 0.9f, 0.4f},
                              {{2.5, 0, 0}, 0.6f, 0.6f}}}) {
        const fs::path in = skinnedFile(dir / "in.glb", vertices, kTimes, kKeys);
        const Reported r = run({"convert", in.string(), "-o", (dir / "out.glb").string(), "--report", "-", "-q"});
        const double three = threeJsDisplacement(in, dir / "out.glb", vertices, false);
        SCOPED_TRACE(vertices[0].bone + vertices[0].root);
        EXPECT_GT(three, 4e-3);
        EXPECT_NEAR(r.value, three, 1e-6 * three);
    }
    // Normalized bytes: 100 and 60 of 255 sum to 160, and are written back as round(255 * w / sum).
    const std::vector<Vertex> bytes = {{{2, 0, 0}, 100.0f, 60.0f}};
    const fs::path in = skinnedFile(dir / "bytes.glb", bytes, kTimes, kKeys, true);
    const Reported r = run({"convert", in.string(), "-o", (dir / "out.glb").string(), "--report", "-", "-q"});
    const double three = threeJsDisplacement(in, dir / "out.glb", bytes, true);
    EXPECT_NEAR(r.value, three, 1e-6 * three);
}

TEST(LoadedSkinWeights, FollowNormalizeSkinWeights) {
    using W = std::array<float, 8>;
    // floats: divided by the sum of absolute values, rounded to float32
    const double f = 1.0 / (0.5 + double(0.3f));
    EXPECT_EQ(retime::loadedSkinWeights(W{0.5f, 0.3f}, 4, {0, 0}), (W{float(0.5 * f), float(double(0.3f) * f)}));
    EXPECT_EQ(retime::loadedSkinWeights(W{0.5f, 0.5f}, 4, {0, 0}), (W{0.5f, 0.5f}));
    // a zero sum: (1, 0, 0, 0)
    EXPECT_EQ(retime::loadedSkinWeights(W{}, 4, {0, 0}), (W{1.0f}));
    // normalized bytes: back on the 255 grid (100 and 50 of 150 are 170 and 85 of 255)
    EXPECT_EQ(retime::loadedSkinWeights(W{100 / 255.0f, 50 / 255.0f}, 4, {255, 0}), (W{170 / 255.0f, 85 / 255.0f}));
    // eight influences: the eight together; four: WEIGHTS_1 left out
    EXPECT_EQ(retime::loadedSkinWeights(W{0.25f, 0, 0, 0, 0.25f}, 8, {0, 0}), (W{0.5f, 0, 0, 0, 0.5f}));
    EXPECT_EQ(retime::loadedSkinWeights(W{0.25f, 0, 0, 0, 0.25f}, 4, {0, 0}), (W{1.0f}));
}

}  // namespace
