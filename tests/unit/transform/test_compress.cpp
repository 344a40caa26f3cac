// --compress meshopt: the animation data written through EXT_meshopt_compression, read back by the tool's
// own reader (meshoptimizer 0.18's decoder); three.js's loader reads the same outputs in threejs/run.mjs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <optional>

#include "transform/meshopt_encode.hpp"
#include "retime/impl/compact.hpp"
#include "retime/impl/decode.hpp"
#include "retime/impl/deviation.hpp"
#include "retime/impl/encode.hpp"
#include "retime/error.hpp"
#include "retime/gltf_read.hpp"
#include "retime/impl/hemisphere.hpp"
#include "retime/impl/json_text.hpp"
#include "retime/pipeline.hpp"
#include "retime/report.hpp"
#include "support.hpp"
#include "../../samples/builder.hpp"
#include "retime/gltf_write.hpp"
#include "test_util.hpp"

using namespace support;
using retime::Json;

namespace {

bool sameBits(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * 4) == 0);
}

// The channel as the writer had it: decoded for its target and interpolation, its values as stored (a
// normalized accessor's integers as a reader decodes them, not renormalized) and its storage.
retime::Track storedTrack(const retime::Document& doc, std::size_t a, std::size_t c) {
    retime::Track t = retime::decodeChannel(doc, a, c);
    const retime::SamplerAccessors s = retime::samplerAccessors(doc, int(a), t.sourceSampler);
    t.times = retime::readAccessor(doc, s.input);
    t.values = retime::readAccessor(doc, s.output);
    const Json& acc = doc.json["accessors"][std::size_t(s.output)];
    const int type = acc["componentType"].get<int>();
    t.storage = type == 5122   ? retime::ValueStorage::Short
                : type == 5120 ? retime::ValueStorage::Byte
                               : retime::ValueStorage::Float;
    return t;
}

const Json* meshoptOfAccessor(const Json& j, int accessor) {
    const Json& view = j["bufferViews"][j["accessors"][std::size_t(accessor)]["bufferView"].get<std::size_t>()];
    if (!view.contains("extensions") || !view["extensions"].contains("EXT_meshopt_compression")) return nullptr;
    return &view["extensions"]["EXT_meshopt_compression"];
}

std::vector<std::string> withCompress(std::vector<std::string> args) {
    args.insert(args.end(), {"--compress", "meshopt"});
    return args;
}

// Whether the decoded bytes of a view are what its filter decodes them to at some bit count (what the
// writer's values must be: a fixed point of encode-then-decode).
bool fixedPointOfItsFilter(retime::MeshoptFilter filter, const std::vector<std::uint8_t>& bytes, std::size_t stride) {
    if (filter == retime::MeshoptFilter::None) return true;
    for (int bits = 1; bits <= 23; ++bits) {
        if (filter == retime::MeshoptFilter::Quaternion && (bits < 4 || bits > 16)) continue;
        try {
            retime::meshoptFilterEncode(filter, bits, bytes.data(), bytes.size() / stride, stride);
            return true;
        } catch (const retime::Error&) {}
    }
    return false;
}

retime::MeshoptFilter filterNamed(const std::string& name) {
    return name == "QUATERNION"    ? retime::MeshoptFilter::Quaternion
           : name == "EXPONENTIAL" ? retime::MeshoptFilter::Exponential
                                   : retime::MeshoptFilter::None;
}

// A skinned chain of `joints` joints one unit apart along +Y, each turning about an oblique axis of its
// own through 300 degrees and back over 4 s at 30 fps: every rotation channel's largest component changes
// sign (w ends largest and negative), so the QUATERNION filter would flip it. A ring of four vertices
// halfway along each bone, bound to that bone; a small translation wobble on the root.
void writeTwistingChain(const fs::path& path, int joints) {
    ::samples::Builder b;
    std::vector<float> positions, weights, ibm;
    std::vector<std::uint8_t> jointIndices;
    std::vector<std::uint16_t> indices;
    const float corners[4][2] = {{0.1f, 0.1f}, {-0.1f, 0.1f}, {-0.1f, -0.1f}, {0.1f, -0.1f}};
    for (int j = 0; j < joints; ++j) {
        for (const auto& c : corners) {
            positions.insert(positions.end(), {c[0], float(j) + 0.5f, c[1]});
            jointIndices.insert(jointIndices.end(), {std::uint8_t(j), 0, 0, 0});
            weights.insert(weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
        }
        if (j > 0)
            for (int s = 0; s < 4; ++s) {
                const std::uint16_t a = std::uint16_t((j - 1) * 4 + s), d = std::uint16_t((j - 1) * 4 + (s + 1) % 4);
                indices.insert(indices.end(),
                               {a, d, std::uint16_t(d + 4), a, std::uint16_t(d + 4), std::uint16_t(a + 4)});
            }
        const float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -float(j), 0, 1};
        ibm.insert(ibm.end(), m, m + 16);
    }
    const int pos = b.floats(positions, "VEC3", true, ::samples::kArrayBuffer);
    const int jv = b.view(jointIndices.data(), jointIndices.size(), ::samples::kArrayBuffer);
    const int jointsAccessor = b.accessor(jv, 0, ::samples::kUByte, jointIndices.size() / 4, "VEC4");
    const int weightsAccessor = b.floats(weights, "VEC4", false, ::samples::kArrayBuffer);
    const int iv = b.view(indices.data(), indices.size() * 2, ::samples::kElementArrayBuffer);
    const int idx = b.accessor(iv, 0, ::samples::kUShort, indices.size(), "SCALAR");
    b.push("meshes",
           {{"primitives",
             {{{"attributes", {{"POSITION", pos}, {"JOINTS_0", jointsAccessor}, {"WEIGHTS_0", weightsAccessor}}},
               {"indices", idx}}}}});
    b.push("nodes", {{"name", "chain_mesh"}, {"mesh", 0}, {"skin", 0}});
    Json jointList = Json::array();
    for (int j = 0; j < joints; ++j) {
        Json node = {{"name", "joint" + std::to_string(j)}};
        if (j > 0) node["translation"] = {0.0, 1.0, 0.0};
        if (j + 1 < joints) node["children"] = {j + 2};
        jointList.push_back(b.push("nodes", std::move(node)));
    }
    b.push("skins", {{"inverseBindMatrices", b.floats(ibm, "MAT4")}, {"joints", jointList}, {"skeleton", 1}});
    b.json["scenes"] = {{{"nodes", {0, 1}}}};
    b.json["scene"] = 0;
    std::vector<float> times;
    for (int k = 0; k <= 120; ++k) times.push_back(float(k / 30.0));
    const int in = b.floats(times, "SCALAR", true);
    Json samplers = Json::array(), channels = Json::array();
    auto channel = [&](int node, const char* path, int output) {
        channels.push_back({{"sampler", samplers.size()}, {"target", {{"node", node}, {"path", path}}}});
        samplers.push_back({{"input", in}, {"output", output}});
    };
    for (int j = 0; j < joints; ++j) {
        const glm::dvec3 axis = glm::normalize(glm::dvec3(1.0 + 0.3 * j, 0.7 - 0.2 * j, 0.4 * (j % 3) - 0.5));
        std::vector<float> quats;
        for (int k = 0; k <= 120; ++k) {
            const double s = k / 120.0,
                         angle = (j % 2 ? -1.0 : 1.0) * 5.24 * std::sin(M_PI * s) + 0.03 * std::sin(k * 0.9 + j);
            const glm::dvec3 v = std::sin(angle / 2) * axis;
            quats.insert(quats.end(), {float(v.x), float(v.y), float(v.z), float(std::cos(angle / 2))});
        }
        channel(jointList[std::size_t(j)].get<int>(), "rotation", b.floats(quats, "VEC4"));
    }
    std::vector<float> wobble;
    for (int k = 0; k <= 120; ++k) wobble.insert(wobble.end(), {0.0f, float(0.02 * std::sin(k * 0.2)), 0.0f});
    channel(1, "translation", b.floats(wobble, "VEC3"));
    b.push("animations", {{"name", "twist"}, {"samplers", std::move(samplers)}, {"channels", std::move(channels)}});
    retime::writeDocument(b.finish(""), path, {true});
}

}  // namespace

// The option sets of the round trip, as the command line would give them (resample --fps 30, convert,
// --quantize-rotations 16, --reduce, ...): each a job without compression and the same job with
// --compress meshopt, run in process (a CLI run per file and option set took 21 s).
struct CompressCase {
    const char* name;
    bool retime;
    const char* fps;
    int quantizeBits;
    bool reduce;
    std::optional<double> rotationTolerance;
    bool reduces;  // the keys change: values are compared with the plain output's only without reduction
};
void PrintTo(const CompressCase& c, std::ostream* os) { *os << c.name; }

retime::JobOptions jobOf(const CompressCase& c, bool compress) {
    retime::JobOptions job;
    job.retime = c.retime;
    if (c.fps) job.timing.rate = retime::parseFrameRate(c.fps);
    job.reduce.quantizeBits = c.quantizeBits;
    job.reduce.enabled = c.reduce;
    if (c.rotationTolerance)
        job.reduce.tolerances.rotationDegrees = *c.rotationTolerance, job.reduce.given.rotation = true,
        job.reduce.enabled = true;
    if (compress) job.reduce.compression = retime::Compression::Meshopt;
    return job;
}

class CompressRoundTrip : public ::testing::TestWithParam<CompressCase> {};

// Every sample at each option set: each animation accessor in an ATTRIBUTES view of the extension
// whose decoded size is count x byteStride and whose values are a fixed point of its filter, the decoded
// rotations have no hemisphere flip, mesh data is as it was, and the validator finds nothing. Without
// reduction the values are exactly what the plain output's tracks get from applyMeshoptFilter (times
// exactly as written plain; quantized rotations as the plain output has them). Over the samples, rotations
// go through the QUATERNION filter (where they are not quantized) and translations through EXPONENTIAL.
TEST_P(CompressRoundTrip, GivesTheFilteredValuesWithoutFlips) {
    const CompressCase& set = GetParam();
    const bool reduces = set.reduces;
    const fs::path dir = freshDir(std::string("compress-roundtrip-") + set.name);
    std::vector<fs::path> outputs;
    int n = 0, filtered[3] = {0, 0, 0};
    for (const Sample& sample : support::samples()) {
        const std::string what = sample.path.filename().string() + " " + set.name;
        const fs::path plain = dir / ("plain" + std::to_string(n) + ".glb"),
                       packed = dir / ("packed" + std::to_string(n) + ".glb");
        ++n;
        try {
            retime::processFile(sample.path, plain, jobOf(set, false));
            retime::processFile(sample.path, packed, jobOf(set, true));
        } catch (const retime::Error& e) {
            FAIL() << what << ": " << e.what();
        }
        outputs.push_back(packed);

        const retime::Asset src = retime::readAsset(sample.path), out = retime::readAsset(packed);
        const retime::Document p = retime::readDocument(plain);
        const Json& j = out.document.json;
        ASSERT_EQ(retime::animationCount(p), retime::animationCount(out.document)) << what;
        for (std::size_t a = 0; a < retime::animationCount(p); ++a) {
            ASSERT_EQ(retime::channelCount(p, a), retime::channelCount(out.document, a)) << what;
            for (std::size_t c = 0; c < retime::channelCount(p, a); ++c) {
                const retime::Track got = storedTrack(out.document, a, c);
                const retime::SamplerAccessors s = retime::samplerAccessors(out.document, int(a), got.sourceSampler);
                const std::string where = what + ": animation " + std::to_string(a) + " channel " + std::to_string(c);
                const retime::MeshoptFilter f = filterNamed(meshoptOfAccessor(j, s.output)->value("filter", "NONE"));
                ++filtered[int(f)];
                if (!reduces) {
                    retime::Track expect = storedTrack(p, a, c);
                    EXPECT_EQ(int(retime::applyMeshoptFilter(expect)), int(f)) << where;
                    EXPECT_TRUE(sameBits(got.times, expect.times)) << where;
                    EXPECT_TRUE(sameBits(got.values, expect.values))
                        << where << " (" << retime::meshoptFilterName(f) << ")";
                    EXPECT_EQ(int(got.storage), int(expect.storage)) << where;
                }
                for (int accessor : {s.input, s.output}) {
                    const Json* m = meshoptOfAccessor(j, accessor);
                    ASSERT_NE(m, nullptr) << where << ": accessor " << accessor << " is not compressed";
                    EXPECT_EQ((*m)["mode"], "ATTRIBUTES") << where;
                    EXPECT_EQ((*m)["byteStride"].get<int>() % 4, 0) << where;
                    const Json& view =
                        j["bufferViews"][j["accessors"][std::size_t(accessor)]["bufferView"].get<std::size_t>()];
                    EXPECT_EQ(view["byteLength"].get<std::size_t>(),
                              (*m)["count"].get<std::size_t>() * (*m)["byteStride"].get<std::size_t>())
                        << where;
                    EXPECT_FALSE(view.contains("byteStride")) << where;
                }
                // each accessor at its own bits: a view holds accessors of one filter at any precision
                const Json& acc = j["accessors"][std::size_t(s.output)];
                const Json& view = j["bufferViews"][acc["bufferView"].get<std::size_t>()];
                const std::size_t stride = (*meshoptOfAccessor(j, s.output))["byteStride"].get<std::size_t>();
                const std::vector<std::uint8_t> all = viewBytes(out.document, acc["bufferView"].get<std::size_t>());
                const std::size_t from = acc.value("byteOffset", std::size_t(0)),
                                  length = acc["count"].get<std::size_t>() * stride;
                ASSERT_LE(from + length, all.size()) << where;
                EXPECT_TRUE(
                    fixedPointOfItsFilter(f,
                                          std::vector<std::uint8_t>(all.begin() + std::ptrdiff_t(from),
                                                                    all.begin() + std::ptrdiff_t(from + length)),
                                          stride))
                    << where << " (" << retime::meshoptFilterName(f) << ", " << view.dump() << ")";
                if (got.rotation && got.interpolation != retime::Interpolation::CubicSpline)
                    for (std::size_t k = 1; k < got.keyCount(); ++k) {
                        const float *q0 = got.value(k - 1), *q1 = got.value(k);
                        EXPECT_GE(double(q0[0]) * q1[0] + double(q0[1]) * q1[1] + double(q0[2]) * q1[2] +
                                      double(q0[3]) * q1[3],
                                  0.0)
                            << where << ": hemisphere flip at key " << k;
                    }
            }
        }
        // The extension is required (its fallback buffer has no data), and everything else is as the source had it.
        for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
            ASSERT_TRUE(j.contains(key)) << what;
            EXPECT_NE(std::find(j[key].begin(), j[key].end(), "EXT_meshopt_compression"), j[key].end()) << what;
        }
        bool fallback = false;
        for (const Json& b : j["buffers"])
            if (b.contains("extensions") && b["extensions"].contains("EXT_meshopt_compression")) {
                EXPECT_TRUE(b["extensions"]["EXT_meshopt_compression"]["fallback"].get<bool>()) << what;
                EXPECT_FALSE(b.contains("uri")) << what;
                fallback = true;
            }
        EXPECT_TRUE(fallback) << what;
        retime::Asset restored{out.document, out.clips};
        for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
            if (src.document.json.contains(key)) restored.document.json[key] = src.document.json[key];
            else restored.document.json.erase(key);
        }
        EXPECT_EQ(fidelityViolations(src, restored), std::vector<std::string>{}) << what;
    }
    EXPECT_GT(filtered[int(retime::MeshoptFilter::Exponential)], 0);
    if (!set.quantizeBits) EXPECT_GT(filtered[int(retime::MeshoptFilter::Quaternion)], 0);
    std::string report;
    EXPECT_TRUE(validate(outputs, &report)) << report;
}

INSTANTIATE_TEST_SUITE_P(
    OptionSets, CompressRoundTrip,
    ::testing::Values(CompressCase{"fps30", true, "30", 0, false, {}, false},
                      CompressCase{"convert", false, nullptr, 0, false, {}, false},
                      CompressCase{"fps24_quantize16", true, "24", 16, false, {}, false},
                      CompressCase{"fps30_reduce", true, "30", 0, true, {}, true},
                      CompressCase{"fps30_reduce_quantize16", true, "30", 16, true, {}, true},
                      CompressCase{"convert_quantize8_tolerance1", false, nullptr, 8, false, 1.0, true}),
    [](const ::testing::TestParamInfo<CompressCase>& info) { return std::string(info.param.name); });

// Rotations whose largest component changes sign would decode with flips through the QUATERNION filter:
// they go through EXPONENTIAL instead, and still decode without one.
TEST(Compress, RotationsPastAQuarterTurnKeepTheirHemispheres) {
    retime::Track t;
    t.path = retime::TargetPath::Rotation;
    t.rotation = true;
    t.components = 4;
    for (int k = 0; k <= 40; ++k) {
        const double angle = -3.0 * k / 40.0;  // 0 to -172 degrees about x: w positive, then x negative and largest
        t.times.push_back(float(k / 30.0));
        t.values.insert(t.values.end(), {float(std::sin(angle / 2)), 0.0f, 0.0f, float(std::cos(angle / 2))});
    }
    retime::Track q = t;
    // Signs kept: plain SHORT components or the EXPONENTIAL filter, whichever the codec stores smaller,
    // from 13 bits, as many more as it takes every key to have a grid point unit within the slack near
    // it: a rotation about x has two zero components, so its grid holds fewer such points than an oblique one's.
    const retime::MeshoptFilter kept = retime::applyMeshoptFilter(q);
    EXPECT_NE(kept, retime::MeshoptFilter::Quaternion);
    if (kept == retime::MeshoptFilter::Exponential) {
        EXPECT_GE(q.meshoptBits, 13);
        EXPECT_LE(q.meshoptBits, 16);
    }
    for (std::size_t k = 0; k < q.keyCount(); ++k) {
        const float* v = q.value(k);
        EXPECT_LE(
            std::abs(std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2] + double(v[3]) * v[3]) -
                     1.0),
            retime::kMeshoptUnitSlack)
            << k;
    }
    EXPECT_EQ(int(q.storage), int(kept == retime::MeshoptFilter::Exponential ? retime::ValueStorage::Float
                                                                             : retime::ValueStorage::Short));
    retime::Track twice = q;
    EXPECT_EQ(retime::applyMeshoptFilter(twice), kept);
    EXPECT_TRUE(sameBits(twice.values, q.values));
    for (std::size_t k = 1; k < q.keyCount(); ++k) {
        const float *a = q.value(k - 1), *b = q.value(k);
        EXPECT_GE(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3], 0.0f) << k;
    }
    // A swing that stays on one side keeps the QUATERNION filter; the values are SHORT values now.
    retime::Track small = t;
    small.values.resize(4 * 15), small.times.resize(15);  // up to -60 degrees
    EXPECT_EQ(retime::applyMeshoptFilter(small), retime::MeshoptFilter::Quaternion);
    EXPECT_EQ(small.meshoptBits, 12);
    EXPECT_EQ(int(small.storage), int(retime::ValueStorage::Short));
    for (float v : small.values) EXPECT_EQ(v, std::max(float(std::lround(double(v) * 32767.0)) / 32767.0f, -1.0f));
    // Again: nothing changes.
    retime::Track again = small;
    retime::applyMeshoptFilter(again);
    EXPECT_TRUE(sameBits(again.values, small.values));
}

// Data that does not decode to the values it was made from is the tool's own bug: an internal error.
TEST(Compress, WhatDoesNotDecodeToItsValuesIsAnInternalError) {
    // Shorts that are no fixed point of the filter (not unit length).
    const std::int16_t junk[4] = {1000, 2000, 3000, 20000};
    try {
        retime::meshoptFilterEncode(retime::MeshoptFilter::Quaternion, 12, reinterpret_cast<const std::uint8_t*>(junk),
                                    1, 8);
        ADD_FAILURE() << "no error";
    } catch (const retime::Error& e) {
        EXPECT_EQ(e.code, retime::ExitCode::Internal);
        EXPECT_NE(std::string(e.what()).find("EXT_meshopt_compression"), std::string::npos) << e.what();
    }
    const std::uint8_t a[8] = {1, 2, 3, 4, 5, 6, 7, 8}, b[8] = {1, 2, 3, 4, 5, 6, 7, 9};
    try {
        retime::meshoptEncodeAttributes(a, b, 2, 4, retime::MeshoptFilter::None);
        ADD_FAILURE() << "no error";
    } catch (const retime::Error& e) {
        EXPECT_EQ(e.code, retime::ExitCode::Internal);
    }
    EXPECT_EQ(retime::meshoptEncodeAttributes(a, a, 2, 4, retime::MeshoptFilter::None).empty(), false);
}

// The same bytes on every run and with any number of threads.
TEST(Compress, OutputIsTheSameAcrossRunsAndThreads) {
    const fs::path dir = freshDir("compress-deterministic");
    writeLongRotation(dir / "long.glb", 3000);
    for (const fs::path& input : {samplesDir() / "multi_clip.glb", samplesDir() / "arm.gltf", dir / "long.glb"}) {
        std::vector<std::vector<std::uint8_t>> bytes;
        for (const char* jobs : {"1", "1", "3"}) {
            const fs::path out = dir / ("o" + std::to_string(bytes.size()) + ".glb");
            ToolRun r = runTool({"resample", input.string(), "-o", out.string(), "--fps", "30", "--reduce",
                                 "--compress", "meshopt", "-j", jobs, "-q"});
            ASSERT_EQ(r.exitCode, 0) << r.err;
            bytes.push_back(readBytes(out));
        }
        EXPECT_EQ(bytes[0], bytes[1]) << input;
        EXPECT_EQ(bytes[0], bytes[2]) << input;
        std::string issues;
        EXPECT_TRUE(validate({dir / "o0.glb"}, &issues)) << input << ": " << issues;
    }
}

TEST(Compress, TheOptionTakesNoneOrMeshopt) {
    const fs::path dir = freshDir("compress-option");
    const std::string in = (samplesDir() / "arm.gltf").string();
    ToolRun r = runTool({"resample", in, "-o", (dir / "a.glb").string(), "--fps", "30", "--compress", "zip"});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    r = runTool({"convert", in, "-o", (dir / "b.glb").string(), "--compress", "none", "--report",
                 (dir / "b.json").string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const retime::Document plain = retime::readDocument(dir / "b.glb");
    EXPECT_FALSE(plain.json.contains("extensionsUsed")) << "--compress none writes plain accessors";
    const std::vector<std::uint8_t> text = readBytes(dir / "b.json");
    const Json report = retime::parseJsonText(std::string(text.begin(), text.end()));
    // the options of a run without compression are those of the versions before it (their manifests' keys)
    EXPECT_FALSE(report["options"].contains("compress")) << report["options"].dump();
    r = runTool({"convert", in, "-o", (dir / "c.glb").string(), "--compress", "meshopt", "--report",
                 (dir / "c.json").string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::vector<std::uint8_t> packed = readBytes(dir / "c.json");
    EXPECT_EQ(retime::parseJsonText(std::string(packed.begin(), packed.end()))["options"]["compress"], "meshopt");
    std::string issues;
    EXPECT_TRUE(validate({dir / "b.glb", dir / "c.glb"}, &issues)) << issues;
}

// The report's figures are those of the values a reader decodes: the compact stage rounds the tracks
// to their filters before anything is measured, and the writer stores exactly those values. Plain
// compression and compression within tolerances, one of them given (and checked: a gate).
TEST(Compress, TheReportMeasuresTheDecodedValues) {
    const fs::path dir = freshDir("compress-report");
    // resample --fps 30 --compress meshopt, alone, with --reduce, and with --reduce --rotation-tolerance 0.05
    // --translation-tolerance 0.0005, in process; the figures as --report writes them (fileReportJson)
    struct OptionSet {
        bool reduce, tolerances;
        std::size_t size() const { return reduce + tolerances; }
    };
    const std::vector<OptionSet> optionSets = {{false, false}, {true, false}, {true, true}};
    std::vector<fs::path> outputs;
    int n = 0;
    for (const char* name : {"arm.gltf", "multi_clip.glb"})
        for (const OptionSet& set : optionSets) {
            const fs::path in = samplesDir() / name, out = dir / ("o" + std::to_string(n++) + ".glb");
            retime::JobOptions job;
            job.retime = true;
            job.timing.rate = retime::parseFrameRate("30");
            job.reduce.compression = retime::Compression::Meshopt;
            job.reduce.enabled = set.reduce;
            if (set.tolerances) {
                job.reduce.tolerances.rotationDegrees = 0.05, job.reduce.given.rotation = true;
                job.reduce.tolerances.translation = 0.0005, job.reduce.given.translation = true;
            }
            retime::FileReport file;
            try {
                file = retime::processFile(in, out, job);
            } catch (const retime::Error& e) {
                FAIL() << name << ": " << e.what();
            }
            outputs.push_back(out);
            const Json report = {{"files", Json::array({retime::fileReportJson(file)})}};
            const retime::Document src = retime::readDocument(in), dec = retime::readDocument(out);
            for (std::size_t a = 0; a < retime::animationCount(src); ++a) {
                const Json& channels = report["files"][0]["animations"][a]["channels"];
                for (std::size_t c = 0; c < retime::channelCount(src, a); ++c) {
                    const retime::Track s = retime::decodeChannel(src, a, c), o = storedTrack(dec, a, c);
                    // --fps alone keeps the clip's times: the output plays against the source's own
                    const retime::Deviation d = retime::measureDeviation(s, o, retime::TimeMap{});
                    const double reported = channels[c]["maxDeviation"]["value"].get<double>();
                    EXPECT_NEAR(reported, d.max, 1e-9 * std::max(1.0, d.max))
                        << name << " " << set.size() << ": animation " << a << " channel " << c;
                }
            }
        }
    std::string report;
    EXPECT_TRUE(validate(outputs, &report)) << report;
}

// The compact stage with compression, on plain tracks: every filtered track is a fixed point of its
// filter (filtering again changes nothing), within its tolerance of the unreduced track with the
// filter's rounding included, without a hemisphere flip; a looser tolerance takes fewer bits; without
// reduction, gltfpack's precision.
TEST(Compress, CompactionRoundsTracksWithinTheirTolerances) {
    using namespace retime;
    using namespace retime::test;
    Rig rig;
    rig.nodes.resize(1);
    rig.order = {0};
    const std::vector<float> times = frameTimes(91, 30);
    std::vector<Quat> swing, turn;
    for (int k = 0; k <= 90; ++k) {
        swing.push_back(fromAxisAngle({0, 1, 0}, 0.6 * std::sin(k / 90.0 * 2 * M_PI)));
        turn.push_back(fromAxisAngle(glm::normalize(glm::dvec3(1, 0.3, 0)), -3.0 * k / 90.0));  // past a quarter turn
    }
    std::vector<float> tv;
    for (int k = 0; k <= 90; ++k)
        tv.insert(tv.end(), {float(0.3 * std::sin(k * 0.1)), float(1.0 + 0.05 * k / 90.0), 0.0f});
    std::vector<Track> unreduced = {rotationTrack(times, swing), rotationTrack(times, turn),
                                    vectorTrack(TargetPath::Translation, 3, times, tv)};
    for (Track& t : unreduced) alignHemispheres(t);
    int bitsAt[2][3] = {};
    for (int loose = 0; loose < 2; ++loose) {
        ReduceOptions o;
        o.enabled = true;
        o.compression = Compression::Meshopt;
        o.given.rotation = o.given.translation = true;
        o.tolerances.rotationDegrees = loose ? 0.5 : 0.02;
        o.tolerances.translation = loose ? 1e-3 : 2e-5;
        std::vector<Track> out;
        compactTracks(unreduced, out, o, CompactScene{&rig, nullptr, 0.0, {}, compressedBytes});
        ASSERT_EQ(out.size(), 3u);
        for (std::size_t i = 0; i < out.size(); ++i) {
            const Track& t = out[i];
            const std::string where = std::string(loose ? "loose" : "tight") + " track " + std::to_string(i);
            // the turn past a quarter turn keeps its signs: plain SHORT or EXPONENTIAL
            if (i == 1)
                EXPECT_TRUE(t.meshoptFilter == MeshoptFilter::Exponential ||
                            (t.meshoptFilter == MeshoptFilter::None && t.storage == ValueStorage::Short))
                    << where;
            else
                EXPECT_EQ(int(t.meshoptFilter), int(i == 0 ? MeshoptFilter::Quaternion : MeshoptFilter::Exponential))
                    << where;
            bitsAt[loose][i] = t.meshoptBits & ~kMeshoptExpNonZero;
            // a fixed point of its filter: encoded as the writer encodes it, it decodes to the same values
            std::vector<std::uint8_t> raw;
            std::size_t stride = 4 * std::size_t(t.components);
            if (t.storage == ValueStorage::Short) {
                stride /= 2;
                for (float v : t.values) {
                    const std::int16_t c = std::int16_t(std::lround(double(v) * 32767.0));
                    EXPECT_EQ(std::max(float(c) / 32767.0f, -1.0f), v) << where;
                    raw.insert(raw.end(), {std::uint8_t(c & 0xff), std::uint8_t((c >> 8) & 0xff)});
                }
            } else {
                raw.resize(t.values.size() * 4);
                std::memcpy(raw.data(), t.values.data(), raw.size());
            }
            EXPECT_NO_THROW(meshoptFilterEncode(t.meshoptFilter, t.meshoptBits, raw.data(), t.keyCount(), stride))
                << where;
            const double tolerance = t.rotation ? o.tolerances.rotationDegrees : o.tolerances.translation;
            EXPECT_LE(measureDeviation(unreduced[i], t, TimeMap{}).max, tolerance * 1.0005) << where;
            if (loose) EXPECT_LT(t.keyCount(), unreduced[i].keyCount()) << where;
            if (t.rotation)
                for (std::size_t k = 1; k < t.keyCount(); ++k) {
                    const float *a = t.value(k - 1), *b = t.value(k);
                    EXPECT_GE(double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2] + double(a[3]) * b[3],
                              0.0)
                        << where << " key " << k;
                }
        }
    }
    for (int i = 0; i < 3; ++i) EXPECT_LT(bitsAt[1][i], bitsAt[0][i]) << "track " << i;
    // Not reducing: gltfpack's 12 bits for rotations (EXPONENTIAL: from 13), 16 for the others' mantissas.
    ReduceOptions plain;
    plain.compression = Compression::Meshopt;
    std::vector<Track> out;
    compactTracks(unreduced, out, plain, CompactScene{&rig, nullptr, 0.0, {}, compressedBytes});
    EXPECT_EQ(out[0].meshoptBits, 12);
    EXPECT_GE(out[1].meshoptBits, 13);  // 13, or more where its grid has no point unit enough near a key
    EXPECT_LE(out[1].meshoptBits, 16);
    EXPECT_EQ(out[2].meshoptBits & ~kMeshoptExpNonZero, 16);  // either exponent rule
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(out[i].keyCount(), unreduced[i].keyCount());
}

// No rotation key of a compressed output decodes off unit length by more than kMeshoptUnitSlack (three.js
// composes the node matrix from the raw quaternion: a longer key scales its node, down the chain). On a
// skinned chain whose channels change the sign of their largest component (so they go through the
// EXPONENTIAL filter or are stored as plain SHORT), converted with and without reduction, at the default bound and at a loose vertex
// tolerance (where the fewest bits are coarsest), and on the samples; read back by the tool's own reader
// (meshoptimizer's decoder), each channel without a hemisphere flip.
TEST(Compress, NoRotationKeyDecodesOffUnitLength) {
    const fs::path dir = freshDir("compress-unit-keys");
    writeTwistingChain(dir / "chain.glb", 6);
    // convert --compress meshopt with --reduce, nothing, --reduce --vertex-tolerance 1% and 0.01%, in process
    struct OptionSet {
        const char* name;
        bool reduce;
        std::optional<double> vertexFraction;
    };
    const std::vector<OptionSet> optionSets = {
        {"--reduce", true, {}}, {"", false, {}}, {"--reduce 1%", true, 0.01}, {"--reduce 0.01%", true, 0.0001}};
    std::vector<fs::path> inputs = {dir / "chain.glb", samplesDir() / "arm.gltf", samplesDir() / "draco_arm.glb",
                                    samplesDir() / "multi_clip.glb"};
    int n = 0, exponential = 0;
    std::vector<fs::path> outputs;
    for (const fs::path& in : inputs)
        for (const OptionSet& set : optionSets) {
            const fs::path out = dir / ("o" + std::to_string(n++) + ".glb");
            retime::JobOptions job;
            job.reduce.compression = retime::Compression::Meshopt;
            job.reduce.enabled = set.reduce;
            if (set.vertexFraction) job.reduce.vertexTolerance = set.vertexFraction, job.reduce.vertexRelative = true;
            const std::string what = in.filename().string() + " " + set.name;
            try {
                retime::processFile(in, out, job);
            } catch (const retime::Error& e) {
                FAIL() << what << ": " << e.what();
            }
            outputs.push_back(out);
            const retime::Document doc = retime::readDocument(out);
            for (std::size_t a = 0; a < retime::animationCount(doc); ++a)
                for (std::size_t c = 0; c < retime::channelCount(doc, a); ++c) {
                    const retime::Track t = storedTrack(doc, a, c);
                    if (!t.rotation || t.interpolation == retime::Interpolation::CubicSpline) continue;
                    const retime::SamplerAccessors s = retime::samplerAccessors(doc, int(a), t.sourceSampler);
                    // signs kept: through the EXPONENTIAL filter, or as plain SHORT components (no filter)
                    const std::string filter = meshoptOfAccessor(doc.json, s.output)->value("filter", "NONE");
                    exponential +=
                        filter == "EXPONENTIAL" || (filter == "NONE" && t.storage == retime::ValueStorage::Short);
                    double worst = 0.0;
                    for (std::size_t k = 0; k < t.keyCount(); ++k) {
                        const float* q = t.value(k);
                        worst = std::max(worst, std::abs(std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] +
                                                                   double(q[2]) * q[2] + double(q[3]) * q[3]) -
                                                         1.0));
                        if (k > 0) {
                            const float* p = t.value(k - 1);
                            EXPECT_GE(
                                double(p[0]) * q[0] + double(p[1]) * q[1] + double(p[2]) * q[2] + double(p[3]) * q[3],
                                0.0)
                                << what << ": channel " << c << " flips at key " << k;
                        }
                    }
                    EXPECT_LE(worst, retime::kMeshoptUnitSlack) << what << ": animation " << a << " channel " << c;
                }
        }
    EXPECT_GE(exponential, 6 * int(optionSets.size()))
        << "the chain's channels go through the EXPONENTIAL filter or are stored as SHORT";
    std::string report;
    EXPECT_TRUE(validate(outputs, &report)) << report;
}
