// Writes the sample assets into a folder, deterministically (same bytes every run). The committed
// copies in samples/ are this program's output; a test regenerates them and compares.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>

#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

#include "boundary/base64.hpp"
#include "builder.hpp"
#include "retime/gltf_write.hpp"
#include "retime/impl/rotation.hpp"

namespace fs = std::filesystem;
using namespace samples;
using retime::Quat;

namespace {

constexpr double kPi = 3.14159265358979323846;
double rad(double deg) { return deg * kPi / 180.0; }

std::vector<float> frameTimes(int count, double fps, double start = 0.0) {
    std::vector<float> t;
    for (int k = 0; k < count; ++k) t.push_back(float(start + double(k) / fps));
    return t;
}

void pushQuat(std::vector<float>& v, const Quat& q) {
    float f[4];
    retime::toXYZW(q, f);
    v.insert(v.end(), f, f + 4);
}

Quat axisAngle(double x, double y, double z, double deg) {
    return retime::fromAxisAngle(glm::normalize(glm::dvec3(x, y, z)), rad(deg));
}

// Rotation keys from a function of time; every odd key negated when `alternate` (same rotation, other sign).
std::vector<float> rotationKeys(const std::vector<float>& times, const std::function<Quat(double)>& f, bool alternate) {
    std::vector<float> v;
    for (std::size_t k = 0; k < times.size(); ++k) {
        Quat q = f(times[k]);
        pushQuat(v, alternate && k % 2 ? -q : q);
    }
    return v;
}

std::vector<float> vec3Keys(const std::vector<float>& times, const std::function<glm::dvec3(double)>& f) {
    std::vector<float> v;
    for (float t : times) {
        glm::dvec3 p = f(t);
        v.push_back(float(p.x)), v.push_back(float(p.y)), v.push_back(float(p.z));
    }
    return v;
}

void channel(Builder& b, Json& anim, int node, const char* path, int input, int output, const char* interp = "LINEAR") {
    int s = int(anim["samplers"].size());
    anim["samplers"].push_back({{"input", input}, {"output", output}, {"interpolation", interp}});
    anim["channels"].push_back({{"sampler", s}, {"target", {{"node", node}, {"path", path}}}});
    (void)b;
}

Json newAnimation(const char* name) {
    return {{"name", name}, {"channels", Json::array()}, {"samplers", Json::array()}};
}

// --- tiny deterministic PNG (stored deflate blocks), so the samples carry real image bytes -----------
std::uint32_t crc32(const std::uint8_t* p, std::size_t n, std::uint32_t c = 0xFFFFFFFFu) {
    for (std::size_t i = 0; i < n; ++i) {
        c ^= p[i];
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c;
}

std::vector<std::uint8_t> png(int w, int h, const std::function<std::array<std::uint8_t, 4>(int, int)>& pixel) {
    std::vector<std::uint8_t> raw;
    for (int y = 0; y < h; ++y) {
        raw.push_back(0);
        for (int x = 0; x < w; ++x) {
            auto p = pixel(x, y);
            raw.insert(raw.end(), p.begin(), p.end());
        }
    }
    std::vector<std::uint8_t> z = {0x78, 0x01, 0x01, std::uint8_t(raw.size()), std::uint8_t(raw.size() >> 8),
                                   std::uint8_t(~raw.size()), std::uint8_t(~raw.size() >> 8)};
    z.insert(z.end(), raw.begin(), raw.end());
    std::uint32_t a = 1, b2 = 0;
    for (std::uint8_t c : raw) a = (a + c) % 65521, b2 = (b2 + a) % 65521;
    std::uint32_t adler = (b2 << 16) | a;
    for (int s = 24; s >= 0; s -= 8) z.push_back(std::uint8_t(adler >> s));
    std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    auto chunk = [&](const char* type, const std::vector<std::uint8_t>& data) {
        for (int s = 24; s >= 0; s -= 8) out.push_back(std::uint8_t(data.size() >> s));
        std::vector<std::uint8_t> td(type, type + 4);
        td.insert(td.end(), data.begin(), data.end());
        out.insert(out.end(), td.begin(), td.end());
        std::uint32_t c = ~crc32(td.data(), td.size());
        for (int s = 24; s >= 0; s -= 8) out.push_back(std::uint8_t(c >> s));
    };
    std::vector<std::uint8_t> ihdr;
    for (int v : {w, h})
        for (int s = 24; s >= 0; s -= 8) ihdr.push_back(std::uint8_t(v >> s));
    ihdr.insert(ihdr.end(), {8, 6, 0, 0, 0});
    chunk("IHDR", ihdr);
    chunk("IDAT", z);
    chunk("IEND", {});
    return out;
}

void writeBytes(const fs::path& p, const std::vector<std::uint8_t>& bytes) {
    std::ofstream out(p, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// --- the arm: 4 joints along +Y, a square tube of 9 rings -------------------------------------------
struct ArmMesh {
    std::vector<float> positions, uvs, weights;
    std::vector<std::uint8_t> joints;
    std::vector<std::uint16_t> indices;
};

ArmMesh armMesh() {
    ArmMesh m;
    const float corners[4][2] = {{0.2f, 0.2f}, {-0.2f, 0.2f}, {-0.2f, -0.2f}, {0.2f, -0.2f}};
    for (int r = 0; r <= 8; ++r) {
        float y = 0.5f * float(r);
        for (int s = 0; s < 4; ++s) {
            m.positions.insert(m.positions.end(), {corners[s][0], y, corners[s][1]});
            m.uvs.insert(m.uvs.end(), {0.25f * float(s), y / 4.0f});
            int j = std::min(r / 2, 3);
            bool boundary = r % 2 == 0 && r > 0 && r < 8;  // at a joint: half and half
            if (boundary) {
                m.joints.insert(m.joints.end(), {std::uint8_t(j - 1), std::uint8_t(j), 0, 0});
                m.weights.insert(m.weights.end(), {0.5f, 0.5f, 0.0f, 0.0f});
            } else {
                m.joints.insert(m.joints.end(), {std::uint8_t(j), 0, 0, 0});
                m.weights.insert(m.weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
            }
        }
    }
    for (int r = 0; r < 8; ++r)
        for (int s = 0; s < 4; ++s) {
            std::uint16_t a = std::uint16_t(r * 4 + s), b = std::uint16_t(r * 4 + (s + 1) % 4);
            std::uint16_t c = std::uint16_t(a + 4), d = std::uint16_t(b + 4);
            m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
        }
    return m;
}

// Joint nodes shoulder/elbow/wrist/hand with a skin; returns the index of the first joint node.
int addArmRig(Builder& b, int meshNode) {
    int shoulder = b.push("nodes", {{"name", "shoulder"}, {"children", {meshNode + 2}}, {"extras", {{"rig", "arm"}}}});
    int elbow = b.push("nodes", {{"name", "elbow"}, {"translation", {0.0, 1.0, 0.0}}, {"children", {meshNode + 3}}});
    int wrist = b.push("nodes", {{"name", "wrist"}, {"translation", {0.0, 1.0, 0.0}}, {"children", {meshNode + 4}}});
    b.push("nodes", {{"name", "hand"}, {"translation", {0.0, 1.0, 0.0}}});
    (void)elbow, (void)wrist;
    std::vector<float> ibm;
    for (int j = 0; j < 4; ++j) {
        float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -float(j), 0, 1};
        ibm.insert(ibm.end(), m, m + 16);
    }
    int ibmAcc = b.floats(ibm, "MAT4");
    b.push("skins", {{"name", "arm_skin"}, {"inverseBindMatrices", ibmAcc}, {"joints", {shoulder, shoulder + 1, shoulder + 2, shoulder + 3}},
                     {"skeleton", shoulder}});
    return shoulder;
}

void arm(const fs::path& dir) {
    Builder b;
    ArmMesh m = armMesh();
    int pos = b.floats(m.positions, "VEC3", true, kArrayBuffer);
    int uv = b.floats(m.uvs, "VEC2", false, kArrayBuffer);
    int jv = b.view(m.joints.data(), m.joints.size(), kArrayBuffer);
    int joints = b.accessor(jv, 0, kUByte, m.joints.size() / 4, "VEC4");
    int weights = b.floats(m.weights, "VEC4", false, kArrayBuffer);
    int iv = b.view(m.indices.data(), m.indices.size() * 2, kElementArrayBuffer);
    int idx = b.accessor(iv, 0, kUShort, m.indices.size(), "SCALAR");
    b.push("meshes", {{"name", "arm"},
                      {"primitives", {{{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}, {"JOINTS_0", joints}, {"WEIGHTS_0", weights}}},
                                       {"indices", idx}, {"material", 0}}}}});
    b.push("materials", {{"name", "skin"},
                         {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0.0}}},
                         {"emissiveFactor", {0.0, 0.0, 0.0}}});
    b.push("textures", {{"sampler", 0}, {"source", 0}});
    b.push("samplers", {{"magFilter", 9729}});
    b.push("images", {{"uri", "arm_albedo.png"}, {"name", "albedo"}});
    b.push("nodes", {{"name", "arm_mesh"}, {"mesh", 0}, {"skin", 0}});
    int shoulder = addArmRig(b, 0);
    b.json["scenes"] = {{{"nodes", {0, shoulder}}}};
    b.json["scene"] = 0;

    // 60 fps for 2 s; twists pass 180 degrees; stored signs alternate key to key.
    std::vector<float> t = frameTimes(121, 60);
    int in = b.floats(t, "SCALAR", true);
    Json anim = newAnimation("twist");
    auto rot = [&](int node, const std::function<Quat(double)>& f) {
        channel(b, anim, node, "rotation", in, b.floats(rotationKeys(t, f, true), "VEC4"));
    };
    rot(shoulder, [](double s) { return axisAngle(0, 0, 1, 35.0 * std::sin(kPi * s)); });
    rot(shoulder + 1, [](double s) { return axisAngle(0, 1, 0, 270.0 * s / 2); });
    rot(shoulder + 2, [](double s) { return axisAngle(1, 0, 0, 200.0 * (s / 2) * (s / 2)); });
    rot(shoulder + 3, [](double s) { return axisAngle(1, 1, 0, -190.0 * s / 2); });
    channel(b, anim, shoulder, "translation", in,
            b.floats(vec3Keys(t, [](double s) { return glm::dvec3(0, 0.05 * std::sin(2 * kPi * s), 0); }), "VEC3"));
    channel(b, anim, shoulder + 3, "scale", in,
            b.floats(vec3Keys(t, [](double s) { double k = 1 + 0.2 * std::sin(kPi * s); return glm::dvec3(k, k, k); }), "VEC3"));
    b.push("animations", std::move(anim));
    writeBytes(dir / "arm_albedo.png", png(4, 4, [](int x, int y) {
                   return std::array<std::uint8_t, 4>{std::uint8_t(200 - 30 * y), std::uint8_t(140 + 20 * x), 120, 255};
               }));
    retime::writeDocument(b.finish("arm.bin"), dir / "arm.gltf", {true});
}

void dracoArm(const fs::path& dir) {
    Builder b;
    ArmMesh m = armMesh();
    const int n = int(m.positions.size() / 3);
    draco::Mesh mesh;
    mesh.set_num_points(std::uint32_t(n));
    auto add = [&](draco::GeometryAttribute::Type type, int comps, draco::DataType dt, int bytes, const void* data) {
        draco::GeometryAttribute ga;
        ga.Init(type, nullptr, std::uint8_t(comps), dt, false, bytes * comps, 0);
        int id = mesh.AddAttribute(ga, true, std::uint32_t(n));
        for (int i = 0; i < n; ++i)
            mesh.attribute(id)->SetAttributeValue(draco::AttributeValueIndex(i), static_cast<const std::uint8_t*>(data) + i * bytes * comps);
        return int(mesh.attribute(id)->unique_id());
    };
    int dPos = add(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32, 4, m.positions.data());
    int dJoints = add(draco::GeometryAttribute::GENERIC, 4, draco::DT_UINT8, 1, m.joints.data());
    int dWeights = add(draco::GeometryAttribute::GENERIC, 4, draco::DT_FLOAT32, 4, m.weights.data());
    for (std::size_t i = 0; i < m.indices.size(); i += 3)
        mesh.AddFace({draco::PointIndex(m.indices[i]), draco::PointIndex(m.indices[i + 1]), draco::PointIndex(m.indices[i + 2])});
    draco::Encoder enc;
    enc.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);  // lossless: no quantization set
    draco::EncoderBuffer encoded;
    if (!enc.EncodeMeshToBuffer(mesh, &encoded).ok()) throw std::runtime_error("draco encoding failed");
    int dracoView = b.view(encoded.data(), encoded.size());

    Json mn = Json::array({-0.2, 0.0, -0.2}), mx = Json::array({0.2, 4.0, 0.2});
    int pos = b.accessor(-1, 0, kFloat, std::size_t(n), "VEC3", false, mn, mx);
    int joints = b.accessor(-1, 0, kUByte, std::size_t(n), "VEC4");
    int weights = b.accessor(-1, 0, kFloat, std::size_t(n), "VEC4");
    int idx = b.accessor(-1, 0, kUShort, m.indices.size(), "SCALAR");
    b.push("meshes", {{"name", "arm_draco"},
                      {"primitives", {{{"attributes", {{"POSITION", pos}, {"JOINTS_0", joints}, {"WEIGHTS_0", weights}}},
                                       {"indices", idx},
                                       {"extensions", {{"KHR_draco_mesh_compression", {{"bufferView", dracoView},
                                                                                      {"attributes", {{"POSITION", dPos}, {"JOINTS_0", dJoints}, {"WEIGHTS_0", dWeights}}}}}}}}}}});
    b.json["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    b.json["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    b.push("nodes", {{"name", "arm_mesh"}, {"mesh", 0}, {"skin", 0}});
    int shoulder = addArmRig(b, 0);
    b.json["scenes"] = {{{"nodes", {0, shoulder}}}};
    b.json["scene"] = 0;

    std::vector<float> t = frameTimes(49, 24);  // 24 fps, 2 s
    int in = b.floats(t, "SCALAR", true);
    Json anim = newAnimation("bend");
    channel(b, anim, shoulder + 1, "rotation", in,
            b.floats(rotationKeys(t, [](double s) { return axisAngle(0, 0, 1, 120.0 * s / 2); }, false), "VEC4"));
    channel(b, anim, shoulder + 2, "rotation", in,
            b.floats(rotationKeys(t, [](double s) { return axisAngle(0, 1, 0, 200.0 * s / 2); }, false), "VEC4"));
    b.push("animations", std::move(anim));
    retime::writeDocument(b.finish(""), dir / "draco_arm.glb", {true});
}

void interpolation(const fs::path& dir) {
    Builder b;
    // A quad with two morph targets, shared by three weight-animated nodes.
    std::vector<float> quad = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    std::vector<float> t0 = {0, 0, 0, 0, 0, 0, 0, 0.5f, 0, 0, 0.5f, 0}, t1 = {0, 0, 0.3f, 0, 0, 0.3f, 0, 0, 0, 0, 0, 0};
    std::vector<std::uint16_t> idx = {0, 1, 2, 0, 2, 3};
    int pos = b.floats(quad, "VEC3", true, kArrayBuffer);
    int m0 = b.floats(t0, "VEC3", true, kArrayBuffer), m1 = b.floats(t1, "VEC3", true, kArrayBuffer);
    int ia = b.accessor(b.view(idx.data(), 12, kElementArrayBuffer), 0, kUShort, 6, "SCALAR");
    b.push("meshes", {{"name", "morph_quad"},
                      {"primitives", {{{"attributes", {{"POSITION", pos}}}, {"indices", ia},
                                       {"targets", {{{"POSITION", m0}}, {{"POSITION", m1}}}}}}},
                      {"weights", {0.0, 0.0}}});
    for (const char* name : {"step", "linear", "cubic"}) b.push("nodes", {{"name", name}});
    for (const char* name : {"morph_step", "morph_linear", "morph_cubic"}) b.push("nodes", {{"name", name}, {"mesh", 0}});
    b.json["scenes"] = {{{"nodes", {0, 1, 2, 3, 4, 5}}}};
    b.json["scene"] = 0;

    std::vector<float> t = {0.0f, 0.25f, 0.6f, 1.0f, 1.5f};
    int in = b.floats(t, "SCALAR", true);
    std::vector<glm::dvec3> tr = {{0, 0, 0}, {1, 0.5, 0}, {1.5, 2, -1}, {0, 1, 1}, {-1, 0, 0}};
    std::vector<glm::dvec3> sc = {{1, 1, 1}, {1.5, 1, 1}, {2, 2, 0.5}, {1, 1.2, 1}, {0.8, 0.8, 0.8}};
    std::vector<Quat> rq = {axisAngle(0, 1, 0, 0), axisAngle(0, 1, 0, 60), axisAngle(0.3, 1, 0, 150),
                            axisAngle(0.3, 1, 0.2, 200), axisAngle(0, 1, 0.2, 300)};
    std::vector<std::array<float, 2>> w = {{0, 0}, {1, 0}, {0.5f, 0.5f}, {0, 1}, {0.2f, 0.1f}};
    std::vector<float> T, S, R, W;
    for (int k = 0; k < 5; ++k) {
        T.insert(T.end(), {float(tr[k].x), float(tr[k].y), float(tr[k].z)});
        S.insert(S.end(), {float(sc[k].x), float(sc[k].y), float(sc[k].z)});
        pushQuat(R, rq[std::size_t(k)]);
        W.insert(W.end(), {w[k][0], w[k][1]});
    }
    Json anim = newAnimation("all_interpolations");
    for (const char* interp : {"STEP", "LINEAR"}) {
        int node = std::string(interp) == "STEP" ? 0 : 1;
        channel(b, anim, node, "translation", in, b.floats(T, "VEC3"), interp);
        channel(b, anim, node, "rotation", in, b.floats(R, "VEC4"), interp);
        channel(b, anim, node, "scale", in, b.floats(S, "VEC3"), interp);
        channel(b, anim, node + 3, "weights", in, b.floats(W, "SCALAR"), interp);
    }
    // CUBICSPLINE: Catmull-Rom-like tangents (d/dt), zero at the ends; (in, value, out) per key.
    auto cubic = [&](const std::vector<float>& v, int comps) {
        std::vector<float> out;
        for (int k = 0; k < 5; ++k) {
            std::vector<float> tan(std::size_t(comps), 0.0f);
            if (k > 0 && k < 4)
                for (int c = 0; c < comps; ++c)
                    tan[std::size_t(c)] = (v[std::size_t((k + 1) * comps + c)] - v[std::size_t((k - 1) * comps + c)]) / (t[std::size_t(k + 1)] - t[std::size_t(k - 1)]);
            out.insert(out.end(), tan.begin(), tan.end());
            out.insert(out.end(), v.begin() + k * comps, v.begin() + (k + 1) * comps);
            out.insert(out.end(), tan.begin(), tan.end());
        }
        return out;
    };
    channel(b, anim, 2, "translation", in, b.floats(cubic(T, 3), "VEC3"), "CUBICSPLINE");
    channel(b, anim, 2, "rotation", in, b.floats(cubic(R, 4), "VEC4"), "CUBICSPLINE");
    channel(b, anim, 2, "scale", in, b.floats(cubic(S, 3), "VEC3"), "CUBICSPLINE");
    channel(b, anim, 5, "weights", in, b.floats(cubic(W, 2), "SCALAR"), "CUBICSPLINE");
    b.push("animations", std::move(anim));
    b.buffers[0].resize((b.buffers[0].size() + 3) & ~std::size_t(3), 0);
    retime::Document doc = b.finish("data:application/octet-stream;base64," + retime::encodeBase64(b.buffers[0]));
    retime::writeDocument(doc, dir / "interpolation.gltf", {true});
}

// Quantized rotation outputs (normalized SHORT and BYTE) and a sparse output accessor.
void quantized(const fs::path& dir) {
    Builder b;
    for (const char* name : {"short_rotation", "byte_rotation", "sparse_translation"}) b.push("nodes", {{"name", name}});
    b.json["scenes"] = {{{"nodes", {0, 1, 2}}}};
    b.json["scene"] = 0;
    std::vector<float> t = frameTimes(31, 30);
    int in = b.floats(t, "SCALAR", true);
    Json anim = newAnimation("quantized");

    std::vector<std::int16_t> shorts;
    for (std::size_t k = 0; k < t.size(); ++k) {
        float q[4];
        retime::toXYZW(axisAngle(0, 0, 1, 240.0 * t[k]), q);
        for (float c : q) shorts.push_back(std::int16_t(std::lround(c * 32767.0f)));
    }
    int sv = b.view(shorts.data(), shorts.size() * 2);
    channel(b, anim, 0, "rotation", in, b.accessor(sv, 0, kShort, t.size(), "VEC4", true));

    // int8: pick each key's angle near the wanted one so the dequantized quaternion is unit to 1e-3.
    std::vector<std::int8_t> bytes;
    for (std::size_t k = 0; k < t.size(); ++k) {
        double wanted = 200.0 * t[k], best = 1e9;
        std::array<std::int8_t, 4> pick{};
        for (int m = -200; m <= 200; ++m) {
            float q[4];
            retime::toXYZW(axisAngle(1, 0, 0, wanted + m * 0.02), q);
            std::array<std::int8_t, 4> c;
            double len = 0;
            for (int i = 0; i < 4; ++i) c[std::size_t(i)] = std::int8_t(std::lround(q[i] * 127.0f)), len += (c[std::size_t(i)] / 127.0) * (c[std::size_t(i)] / 127.0);
            double err = std::abs(std::sqrt(len) - 1.0) + std::abs(m) * 1e-7;
            if (err < best) best = err, pick = c;
        }
        bytes.insert(bytes.end(), pick.begin(), pick.end());
    }
    int bv = b.view(bytes.data(), bytes.size());
    channel(b, anim, 1, "rotation", in, b.accessor(bv, 0, kByte, t.size(), "VEC4", true));

    // Sparse: a constant base with three keys substituted.
    std::vector<float> base;
    for (std::size_t k = 0; k < 11; ++k) base.insert(base.end(), {0.0f, 1.0f, 0.0f});
    std::vector<float> t11 = frameTimes(11, 10);
    int in11 = b.floats(t11, "SCALAR", true);
    int baseView = b.view(base.data(), base.size() * 4);
    std::vector<std::uint8_t> sparseIdx = {2, 5, 9};
    std::vector<float> sparseVal = {0.5f, 2.0f, 0.0f, -1.0f, 1.0f, 0.25f, 0.0f, 0.0f, 3.0f};
    int siv = b.view(sparseIdx.data(), sparseIdx.size());
    int svv = b.view(sparseVal.data(), sparseVal.size() * 4);
    int out = b.accessor(baseView, 0, kFloat, 11, "VEC3");
    b.json["accessors"][std::size_t(out)]["sparse"] = {{"count", 3},
                                                       {"indices", {{"bufferView", siv}, {"componentType", kUByte}}},
                                                       {"values", {{"bufferView", svv}}}};
    channel(b, anim, 2, "translation", in11, out);
    b.push("animations", std::move(anim));
    retime::writeDocument(b.finish("quantized.bin"), dir / "quantized.gltf", {true});
}

// Input and output interleaved in one strided bufferView: forbidden by the spec, found in the wild.
void strided(const fs::path& dir) {
    Builder b;
    b.push("nodes", {{"name", "interleaved"}});
    b.json["scenes"] = {{{"nodes", {0}}}};
    b.json["scene"] = 0;
    std::vector<float> t = frameTimes(26, 25);
    std::vector<float> tv, rv;
    for (std::size_t k = 0; k < t.size(); ++k) {
        tv.insert(tv.end(), {t[k], float(std::sin(t[k] * 3.0)), float(t[k]), 0.5f});
        Quat q = axisAngle(0, 1, 0, 300.0 * t[k]);
        float f[4];
        retime::toXYZW(k % 2 ? -q : q, f);
        rv.insert(rv.end(), {t[k], f[0], f[1], f[2], f[3]});
    }
    Json anim = newAnimation("interleaved");
    int v1 = b.view(tv.data(), tv.size() * 4, {}, 16);
    int in1 = b.accessor(v1, 0, kFloat, t.size(), "SCALAR", false, Json::array({0.0}), Json::array({double(t.back())}));
    channel(b, anim, 0, "translation", in1, b.accessor(v1, 4, kFloat, t.size(), "VEC3"));
    int v2 = b.view(rv.data(), rv.size() * 4, {}, 20);
    int in2 = b.accessor(v2, 0, kFloat, t.size(), "SCALAR", false, Json::array({0.0}), Json::array({double(t.back())}));
    channel(b, anim, 0, "rotation", in2, b.accessor(v2, 4, kFloat, t.size(), "VEC4"));
    b.push("animations", std::move(anim));
    retime::writeDocument(b.finish(""), dir / "strided.glb", {true});
}

// Several animations with channels of different ranges, one clip starting late, two buffers in a GLB.
void multiClip(const fs::path& dir) {
    Builder b;
    b.buffers.emplace_back();
    b.push("nodes", {{"name", "root"}, {"children", {1, 2}}});
    b.push("nodes", {{"name", "a"}, {"translation", {1.0, 0.0, 0.0}}});
    b.push("nodes", {{"name", "b"}, {"children", {3}}});
    b.push("nodes", {{"name", "c"}, {"translation", {0.0, 1.0, 0.0}}});
    b.json["scenes"] = {{{"nodes", {0}}}};
    b.json["scene"] = 0;
    auto keysOn = [&](int count, double fps, double start, int buffer) {
        std::vector<float> t = frameTimes(count, fps, start);
        int v = b.view(t.data(), t.size() * 4, {}, {}, buffer);
        Json mn = Json::array({double(t.front())}), mx = Json::array({double(t.back())});
        return std::make_pair(t, b.accessor(v, 0, kFloat, t.size(), "SCALAR", false, mn, mx));
    };
    auto floatsOn = [&](const std::vector<float>& v, const char* type, int buffer) {
        return b.accessor(b.view(v.data(), v.size() * 4, {}, {}, buffer), 0, kFloat, v.size() / std::size_t(Builder::width(type)), type);
    };
    {
        Json anim = newAnimation("idle");
        auto [t, in] = keysOn(61, 30, 0.0, 0);
        channel(b, anim, 1, "translation", in, b.floats(vec3Keys(t, [](double s) { return glm::dvec3(1, 0.1 * std::sin(kPi * s), 0); }), "VEC3"));
        channel(b, anim, 2, "rotation", in, b.floats(rotationKeys(t, [](double s) { return axisAngle(0, 1, 0, 90 * s); }, false), "VEC4"));
        b.push("animations", std::move(anim));
    }
    {
        Json anim = newAnimation("wave");
        auto [t1, in1] = keysOn(61, 60, 0.5, 1);
        channel(b, anim, 3, "rotation", in1, floatsOn(rotationKeys(t1, [](double s) { return axisAngle(0, 0, 1, 60 * std::sin(4 * s)); }, true), "VEC4", 1));
        auto [t2, in2] = keysOn(31, 10, 0.0, 1);
        channel(b, anim, 1, "scale", in2, floatsOn(vec3Keys(t2, [](double s) { return glm::dvec3(1 + 0.1 * s, 1, 1); }), "VEC3", 1));
        b.push("animations", std::move(anim));
    }
    {
        Json anim = newAnimation("late_start");
        auto [t1, in1] = keysOn(37, 24, 1.25, 0);
        channel(b, anim, 1, "rotation", in1, b.floats(rotationKeys(t1, [](double s) { return axisAngle(1, 0, 0, 190 * (s - 1.25)); }, false), "VEC4"));
        auto [t2, in2] = keysOn(16, 30, 1.5, 0);
        channel(b, anim, 3, "translation", in2, b.floats(vec3Keys(t2, [](double s) { return glm::dvec3(0, 1, s - 1.5); }), "VEC3"));
        b.push("animations", std::move(anim));
    }
    b.json["buffers"] = Json::array({Json::object(), Json::object()});
    while (b.buffers[1].size() % 4) b.buffers[1].push_back(0);
    b.json["buffers"][1]["uri"] = "data:application/octet-stream;base64," + retime::encodeBase64(b.buffers[1]);
    retime::writeDocument(b.finish(""), dir / "multi_clip.glb", {true});
}

// KHR_animation_pointer: a node rotation, a material color and a material scalar.
void pointer(const fs::path& dir) {
    Builder b;
    b.json["extensionsUsed"] = {"KHR_animation_pointer"};
    std::vector<float> tri = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    int pos = b.floats(tri, "VEC3", true, kArrayBuffer);
    b.push("meshes", {{"primitives", {{{"attributes", {{"POSITION", pos}}}, {"material", 0}}}}});
    b.push("materials", {{"name", "glow"}, {"pbrMetallicRoughness", {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}}, {"roughnessFactor", 0.5}}}});
    b.push("nodes", {{"name", "spinner"}, {"mesh", 0}});
    b.json["scenes"] = {{{"nodes", {0}}}};
    b.json["scene"] = 0;
    std::vector<float> t = frameTimes(31, 30);
    int in = b.floats(t, "SCALAR", true);
    Json anim = newAnimation("pointer_anim");
    auto pointerChannel = [&](const char* ptr, int output, const char* interp) {
        int s = int(anim["samplers"].size());
        anim["samplers"].push_back({{"input", in}, {"output", output}, {"interpolation", interp}});
        anim["channels"].push_back({{"sampler", s}, {"target", {{"path", "pointer"}, {"extensions", {{"KHR_animation_pointer", {{"pointer", ptr}}}}}}}});
    };
    pointerChannel("/nodes/0/rotation", b.floats(rotationKeys(t, [](double s) { return axisAngle(0, 0, 1, 360 * s); }, true), "VEC4"), "LINEAR");
    std::vector<float> color, rough;
    for (float s : t) color.insert(color.end(), {1.0f, float(0.5 + 0.5 * std::cos(kPi * s)), 0.2f, 1.0f}), rough.push_back(s < 0.5f ? 0.2f : 0.9f);
    pointerChannel("/materials/0/pbrMetallicRoughness/baseColorFactor", b.floats(color, "VEC4"), "LINEAR");
    pointerChannel("/materials/0/pbrMetallicRoughness/roughnessFactor", b.floats(rough, "SCALAR"), "STEP");
    channel(b, anim, 0, "translation", in, b.floats(vec3Keys(t, [](double s) { return glm::dvec3(s, 0, 0); }), "VEC3"));
    b.push("animations", std::move(anim));
    retime::writeDocument(b.finish("pointer.bin"), dir / "pointer.gltf", {true});
}

// Splines and steps at the shapes that once fooled the error figures: a slow CUBICSPLINE rotation (keys
// every 0.42 s, so a trim cuts inside segments), a CUBICSPLINE rotation whose stored keys alternate sign
// with tangents taken from the stored components (the spline swings near the origin between keys), and a
// STEP rotation keyed every 0.1 s (a trim shifts its key times onto float32 rounding edges).
void splines(const fs::path& dir) {
    Builder b;
    for (const char* name : {"cubic_slow", "cubic_flip", "stepper"}) b.push("nodes", {{"name", name}});
    b.json["scenes"] = {{{"nodes", {0, 1, 2}}}};
    b.json["scene"] = 0;
    Json anim = newAnimation("splines");
    // Hermite tangents as an exporter computes them: central differences of the stored components.
    auto cubicKeys = [](const std::vector<float>& t, const std::vector<Quat>& q) {
        std::vector<float> out;
        const std::size_t n = t.size();
        for (std::size_t k = 0; k < n; ++k) {
            float cur[4], prev[4], next[4];
            retime::toXYZW(q[k], cur);
            retime::toXYZW(q[k ? k - 1 : k], prev);
            retime::toXYZW(q[k + 1 < n ? k + 1 : k], next);
            const double dt = double(t[k + 1 < n ? k + 1 : k]) - double(t[k ? k - 1 : k]);
            float tan[4];
            for (int c = 0; c < 4; ++c) tan[c] = dt > 0 ? float((next[c] - prev[c]) / dt) : 0.0f;
            out.insert(out.end(), tan, tan + 4);
            out.insert(out.end(), cur, cur + 4);
            out.insert(out.end(), tan, tan + 4);
        }
        return out;
    };
    {
        std::vector<float> t = {0.0f, 0.42f, 0.84f, 1.26f, 1.68f, 2.1f};
        std::vector<double> deg = {0, 40, 95, 130, 150, 180};
        std::vector<Quat> q;
        for (double d : deg) q.push_back(axisAngle(0.3, 1, 0.2, d));
        // one call per statement: the order of a call's arguments is the compiler's choice, the bytes must not be
        const int input = b.floats(t, "SCALAR", true);
        const int output = b.floats(cubicKeys(t, q), "VEC4");
        channel(b, anim, 0, "rotation", input, output, "CUBICSPLINE");
    }
    {
        std::vector<float> t;
        std::vector<Quat> q;
        for (int k = 0; k <= 7; ++k) {
            t.push_back(float(0.3 * k));
            Quat r = axisAngle(1, 0, 0, 30.0 * k);
            q.push_back(k % 2 ? -r : r);
        }
        const int input = b.floats(t, "SCALAR", true);
        const int output = b.floats(cubicKeys(t, q), "VEC4");
        channel(b, anim, 1, "rotation", input, output, "CUBICSPLINE");
    }
    {
        std::vector<float> t = frameTimes(22, 10);
        std::vector<float> v;
        for (std::size_t k = 0; k < t.size(); ++k) pushQuat(v, axisAngle(0, 0, 1, 10.0 * double(k)));
        const int input = b.floats(t, "SCALAR", true);
        const int output = b.floats(v, "VEC4");
        channel(b, anim, 2, "rotation", input, output, "STEP");
    }
    b.push("animations", std::move(anim));
    retime::writeDocument(b.finish("splines.bin"), dir / "splines.gltf", {true});
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s OUTPUT_DIR\n", argv[0]);
        return 2;
    }
    fs::path dir = argv[1];
    fs::create_directories(dir);
    try {
        arm(dir);
        dracoArm(dir);
        interpolation(dir);
        quantized(dir);
        strided(dir);
        multiClip(dir);
        pointer(dir);
        splines(dir);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "generate_samples: %s\n", e.what());
        return 1;
    }
    return 0;
}
