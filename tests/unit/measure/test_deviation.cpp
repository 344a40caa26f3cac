// The error figures are true: reported maxima against a 200,001-point sweep of an independent float64
// evaluation (the spec's sampler formulas written out again here) on every sample, rate, trim and
// speed; the defects that once fooled them; skin and prop figures against known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <fstream>
#include <functional>

#include <glm/gtc/matrix_transform.hpp>

#include "retime/impl/decode.hpp"
#include "retime/impl/deviation.hpp"
#include "retime/gltf_read.hpp"
#include "retime/pipeline.hpp"
#include "retime/impl/pose.hpp"
#include "retime/impl/skin.hpp"
#include "measure/pose_player.hpp"
#include "support.hpp"

using namespace support;
using retime::Interpolation;
using retime::Json;
using retime::Track;

namespace {

// --- an independent evaluator: glTF's sampler formulas in float64 ------------------------------------

void specValue(const Track& t, double s, std::vector<double>& out) {
    const std::size_t n = t.keyCount(), nc = std::size_t(t.components);
    const bool cubic = t.interpolation == Interpolation::CubicSpline, quat = t.rotation && nc == 4;
    const std::size_t per = cubic ? 3 : 1;
    auto key = [&](std::size_t k, std::size_t element, std::size_t c) {
        return double(t.values[(k * per + element) * nc + c]);
    };
    const std::size_t valueAt = cubic ? 1 : 0;
    out.assign(nc, 0.0);
    std::size_t k = 0;
    if (s <= t.times[0]) {
        for (std::size_t c = 0; c < nc; ++c) out[c] = key(0, valueAt, c);
    } else if (s >= t.times[n - 1]) {
        for (std::size_t c = 0; c < nc; ++c) out[c] = key(n - 1, valueAt, c);
    } else {
        while (k + 1 < n && double(t.times[k + 1]) <= s) ++k;
        const double t0 = t.times[k], t1 = t.times[k + 1], td = t1 - t0, u = (s - t0) / td;
        if (t.interpolation == Interpolation::Step) {
            for (std::size_t c = 0; c < nc; ++c) out[c] = key(k, 0, c);
        } else if (!cubic && quat) {
            double a[4], b[4], dot = 0, na = 0, nb = 0;
            for (std::size_t c = 0; c < 4; ++c)
                a[c] = key(k, 0, c), b[c] = key(k + 1, 0, c), na += a[c] * a[c], nb += b[c] * b[c];
            for (std::size_t c = 0; c < 4; ++c) a[c] /= std::sqrt(na), b[c] /= std::sqrt(nb), dot += a[c] * b[c];
            if (dot < 0)
                for (double& x : b) x = -x;
            dot = std::abs(dot);
            const double theta = std::acos(std::min(1.0, dot));
            for (std::size_t c = 0; c < 4; ++c)
                out[c] = theta < 1e-9
                             ? a[c] + (b[c] - a[c]) * u
                             : (std::sin((1 - u) * theta) * a[c] + std::sin(u * theta) * b[c]) / std::sin(theta);
        } else if (!cubic) {
            for (std::size_t c = 0; c < nc; ++c) out[c] = key(k, 0, c) * (1 - u) + key(k + 1, 0, c) * u;
        } else {
            const double u2 = u * u, u3 = u2 * u;
            for (std::size_t c = 0; c < nc; ++c)
                out[c] = (2 * u3 - 3 * u2 + 1) * key(k, 1, c) + (u3 - 2 * u2 + u) * td * key(k, 2, c) +
                         (-2 * u3 + 3 * u2) * key(k + 1, 1, c) + (u3 - u2) * td * key(k + 1, 0, c);
        }
    }
    if (quat) {
        double len = 0;
        for (double x : out) len += x * x;
        for (double& x : out) x /= std::sqrt(len);
    }
}

// The difference in the report's units: degrees, distance, ratio, absolute.
double specDifference(const Track& t, const std::vector<double>& s, const std::vector<double>& o) {
    if (t.rotation && t.components == 4) {
        double dot = 0;
        for (int c = 0; c < 4; ++c) dot += s[std::size_t(c)] * o[std::size_t(c)];
        const double sign = dot < 0 ? -1 : 1;
        double minus = 0, plus = 0;
        for (std::size_t c = 0; c < 4; ++c)
            minus += (s[c] - sign * o[c]) * (s[c] - sign * o[c]), plus += (s[c] + sign * o[c]) * (s[c] + sign * o[c]);
        return 4.0 * std::atan2(std::sqrt(minus), std::sqrt(plus)) * 180.0 / M_PI;
    }
    double w = 0;
    for (std::size_t c = 0; c < s.size(); ++c) {
        if (t.path == retime::TargetPath::Scale)
            w = std::max(w, std::abs(s[c]) > 1e-12 ? std::abs(o[c] / s[c] - 1) : std::abs(o[c] - s[c]));
        else if (t.path == retime::TargetPath::Weights) w = std::max(w, std::abs(o[c] - s[c]));
        else w += (o[c] - s[c]) * (o[c] - s[c]);
    }
    return t.path == retime::TargetPath::Scale || t.path == retime::TargetPath::Weights ? w : std::sqrt(w);
}

struct Sweep {
    double max = 0, atTime = 0;
};

// 200,001 points over the output's range. Near a STEP key time of either curve (within 1e-6 s) a player
// cannot tell the two steps apart: those points are left out, as the report's rule says.
Sweep sweep(const Track& src, const Track& out, const retime::TimeMap& map, double at = NAN) {
    const double lo = out.startTime(), hi = out.endTime();
    const double slo = map.toSource(lo), shi = map.toSource(hi);
    std::vector<double> edges;
    if (src.interpolation == Interpolation::Step)
        for (float s : src.times) edges.push_back(map.toOutput(s));
    if (out.interpolation == Interpolation::Step) edges.insert(edges.end(), out.times.begin(), out.times.end());
    std::sort(edges.begin(), edges.end());
    Sweep r;
    std::vector<double> s, o;
    const int n = std::isnan(at) ? 200001 : 1;
    for (int i = 0; i < n; ++i) {
        const double t = std::isnan(at) ? (n == 1 ? lo : lo + (hi - lo) * i / (n - 1)) : at;
        auto e = std::lower_bound(edges.begin(), edges.end(), t - 1e-6);
        if (e != edges.end() && *e <= t + 1e-6) continue;
        specValue(src, std::clamp(map.toSource(t), std::min(slo, shi), std::max(slo, shi)), s);
        specValue(out, t, o);
        const double d = specDifference(src, s, o);
        if (d > r.max) r.max = d, r.atTime = t;
    }
    return r;
}

fs::path trimFor(const fs::path& sample) { return sample.filename() == "multi_clip.glb" ? "1.3:1.9" : "0.3:1.2"; }

struct Variant {
    std::string rate, trim;
    double speed = 0;
};

class SweepAgrees : public ::testing::TestWithParam<Sample> {};

TEST_P(SweepAgrees, AtEveryRateTrimAndSpeed) {
    const fs::path input = GetParam().path;
    const std::string name = input.stem().string();
    fs::path dir = freshDir("sweep-" + name);
    retime::Asset src = retime::readAsset(input);
    std::vector<fs::path> outputs;
    for (const char* rate : {"24", "30", "30000/1001", "60"})
        for (int variant = 0; variant < 3; ++variant) {
            retime::JobOptions job;
            job.retime = true;
            job.timing.rate = retime::parseFrameRate(rate);
            std::string trim = trimFor(input).string();
            if (variant == 1) {
                job.timing.trimStart = std::stod(trim.substr(0, trim.find(':')));
                job.timing.trimEnd = std::stod(trim.substr(trim.find(':') + 1));
            }
            if (variant == 2) job.timing.speed = 1.5;
            const fs::path out = dir / (std::to_string(outputs.size()) + ".glb");
            SCOPED_TRACE(std::string(rate) + " variant " + std::to_string(variant));
            retime::FileReport report = retime::processFile(input, out, job);
            outputs.push_back(out);
            retime::Asset result = retime::readAsset(out);
            for (std::size_t a = 0; a < src.clips.size(); ++a) {
                const retime::TimeMap map = retime::planRetime(src.clips[a], job.timing).map;
                for (std::size_t c = 0; c < src.clips[a].tracks.size(); ++c) {
                    const Track& s = src.clips[a].tracks[c];
                    const Track& o = result.clips[a].tracks[c];
                    const retime::Deviation& reported = *report.animations[a].channels[c].deviation;
                    const Sweep swept = sweep(s, o, map);
                    // Rotations: the report's tolerance. Other values: that, or the float32 resolution of the values,
                    // below which two curves that meet at a key within a rounding of its time are equal.
                    const double tol = s.rotation ? std::max(1e-3, 1e-3 * swept.max) : std::max(1e-6, 1e-3 * swept.max);
                    EXPECT_GE(reported.max, swept.max - tol) << "animation " << a << " channel " << c
                                                             << ": sweep finds " << swept.max << " at " << swept.atTime;
                    // The reported maximum is a real value of the difference, where it says.
                    if (s.interpolation != Interpolation::Step && o.interpolation != Interpolation::Step) {
                        const double there = sweep(s, o, map, reported.atTime).max;
                        EXPECT_NEAR(
                            there, reported.max,
                            s.rotation ? std::max(1e-4, 1e-6 * reported.max) : std::max(1e-6, 1e-6 * reported.max))
                            << "animation " << a << " channel " << c << " at " << reported.atTime;
                    }
                }
            }
        }
    // Valid in, valid out: no validator error, no animation warning the input lacks.
    std::vector<fs::path> all = outputs;
    all.push_back(input);
    Json codes = validationCodes(all);
    for (const fs::path& out : outputs)
        EXPECT_EQ(newValidationIssues(codes, input, out), std::vector<std::string>{}) << out;
}

INSTANTIATE_TEST_SUITE_P(Samples, SweepAgrees, ::testing::ValuesIn(samples()),
                         [](const auto& i) { return i.param.path.stem().string(); });

// --- the defects, one test each -----------------------------------------------------------------------

retime::FileReport run(const fs::path& input, const fs::path& out,
                       const std::function<void(retime::JobOptions&)>& set) {
    retime::JobOptions job;
    job.retime = true;
    set(job);
    return retime::processFile(input, out, job);
}

const retime::ChannelReport& channelOf(const retime::FileReport& r, const std::string& node) {
    for (const auto& c : r.animations[0].channels)
        if (c.nodeName == node) return c;
    throw std::runtime_error("no channel for " + node);
}

TEST(Defects, TrimOfACubicRotationStaysValid) {
    // Cut inside CUBICSPLINE segments: the split keys must be unit quaternions.
    fs::path dir = freshDir("defect-trim-cubic");
    const fs::path input = samplesDir() / "splines.gltf", out = dir / "t.gltf";
    retime::FileReport r =
        run(input, out, [](retime::JobOptions& j) { j.timing.trimStart = 0.3, j.timing.trimEnd = 1.2; });
    Json codes = validationCodes({input, out});
    EXPECT_EQ(newValidationIssues(codes, input, out), std::vector<std::string>{});
    retime::Asset a = retime::readAsset(out);
    for (const Track& t : a.clips[0].tracks) {
        if (t.interpolation != Interpolation::CubicSpline) continue;
        for (std::size_t k = 0; k < t.keyCount(); ++k) {
            const float* q = t.value(k);
            EXPECT_NEAR(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]), 1.0, 1e-6) << k;
        }
    }
    // What the renormalized cut segments cost is measured, and small.
    EXPECT_LT(channelOf(r, "cubic_slow").deviation->max, 0.01);
}

TEST(Defects, StepEdgesDoNotRaiseFalseAlarms) {
    // Trimmed STEP keys whose shifted times round across the source's step edges.
    fs::path dir = freshDir("defect-step");
    retime::FileReport r = run(samplesDir() / "splines.gltf", dir / "s.glb", [](retime::JobOptions& j) {
        j.timing.trimStart = 0.3, j.timing.trimEnd = 1.2;
        j.maxErrorDegrees = 1.0;
    });
    EXPECT_TRUE(r.written);
    EXPECT_LT(channelOf(r, "stepper").deviation->max, 1e-4);
}

TEST(Defects, CubicRotationWithAlternatingSignsIsNotUnderstated) {
    fs::path dir = freshDir("defect-cubic-flip");
    const fs::path input = samplesDir() / "splines.gltf";
    retime::FileReport r =
        run(input, dir / "c.glb", [](retime::JobOptions& j) { j.timing.rate = retime::parseFrameRate("24"); });
    retime::Asset src = retime::readAsset(input), out = retime::readAsset(dir / "c.glb");
    const Sweep swept = sweep(src.clips[0].tracks[1], out.clips[0].tracks[1], retime::TimeMap{});
    const double reported = channelOf(r, "cubic_flip").deviation->max;
    EXPECT_GE(reported, swept.max - std::max(1e-3, 1e-3 * swept.max))
        << "sweep " << swept.max << " at " << swept.atTime;
}

TEST(Defects, TheGateNamesTheWorstChannel) {
    fs::path dir = freshDir("defect-gate-message");
    ToolRun r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "a.glb").string(), "--fps",
                         "10", "--max-error", "0.1"});
    EXPECT_EQ(r.exitCode, 3);
    EXPECT_NE(
        r.err.find(
            "exceeds --max-error 0.1: animation 0 'twist', node 1 'shoulder' rotation at 0.45 s (2 channels exceed)"),
        std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "a.glb"));
}

// --- skins and props ------------------------------------------------------------------------------------

// A two-bone arm along +Y (bones of length 1) with a vertex at the tip (y = 2) bound fully to the second
// bone, and one at the elbow bound to the first.
struct TwoBone {
    retime::Rig rig;
    retime::Skins skins;
    TwoBone() {
        rig.nodes.resize(3);
        rig.nodes[0].name = "mesh";
        rig.nodes[1].name = "upper";
        rig.nodes[2].name = "lower", rig.nodes[2].translation = {0, 1, 0}, rig.nodes[2].parent = 1;
        rig.order = {0, 1, 2};
        retime::Skin s;
        s.joints = {1, 2};
        s.inverseBind = {glm::dmat4(1.0), glm::translate(glm::dmat4(1.0), glm::dvec3(0, -1, 0))};
        skins.skins.push_back(s);
        retime::SkinnedMesh m;
        m.node = 0, m.skin = 0;
        m.positions = {{0, 2, 0}, {0, 1, 0}};
        m.joints = {{1, 0, 0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0}};
        m.weights = {{1, 0, 0, 0, 0, 0, 0, 0}, {1, 0, 0, 0, 0, 0, 0, 0}};
        m.diagonal = 1.0;
        skins.meshes.push_back(m);
    }
};

Track rotationZ(int node, std::vector<float> times, std::vector<double> degrees) {
    Track t;
    t.node = node, t.path = retime::TargetPath::Rotation, t.components = 4, t.rotation = true;
    t.times = std::move(times);
    for (double d : degrees) {
        float q[4];
        retime::toXYZW(retime::fromAxisAngle({0, 0, 1}, d * M_PI / 180), q);
        t.values.insert(t.values.end(), q, q + 4);
    }
    return t;
}

TEST(SkinDeviation, TipOfATwoBoneArmMovesByTheChordOfTheAngle) {
    TwoBone arm;
    // The shoulder turns 10 degrees in the source and stays still in the output: the tip (2 from the
    // shoulder) moves by the chord 2 * 2 sin(5 degrees), the elbow vertex by 2 * 1 sin(5 degrees).
    Track src = rotationZ(1, {0, 1}, {0, 10}), out = rotationZ(1, {0, 1}, {0, 0});
    retime::RetimePlan plan;
    plan.sourceStart = 0, plan.sourceEnd = 1;
    retime::PoseDeviation d = retime::measurePoseDeviation(arm.rig, arm.skins, {1, 1, 1}, {&src}, {&out}, plan);
    ASSERT_EQ(d.skins.size(), 1u);
    EXPECT_NEAR(d.skins[0].max, 4.0 * std::sin(5 * M_PI / 180), 1e-6);
    EXPECT_EQ(d.skins[0].vertex, 0u);
    EXPECT_EQ(d.skins[0].joint, 2);
    EXPECT_NEAR(d.skins[0].atTime, 1.0, 1e-9);
    // The elbow's own rotation moves only the tip, by 2 * 1 * sin(angle / 2), largest mid-way for an
    // error that peaks there: 20 degrees at t = 0.5 against a straight 0 -> 0.
    Track bent = rotationZ(2, {0, 0.5f, 1}, {0, 20, 0}), straight = rotationZ(2, {0, 1}, {0, 0});
    d = retime::measurePoseDeviation(arm.rig, arm.skins, {1, 1, 1}, {&bent}, {&straight}, plan);
    EXPECT_NEAR(d.skins[0].max, 2.0 * std::sin(10 * M_PI / 180), 1e-6);
    EXPECT_NEAR(d.skins[0].atTime, 0.5, 1e-6);
}

TEST(SkinDeviation, DracoAndPlainMeshesGiveTheSameFigure) {
    retime::Document draco = retime::readDocument(samplesDir() / "draco_arm.glb");
    retime::Document plain = retime::readDocument(samplesDir() / "arm.gltf");
    retime::Skins ds = retime::decodeSkins(draco), ps = retime::decodeSkins(plain);
    ASSERT_EQ(ds.meshes.size(), 1u);
    ASSERT_EQ(ps.meshes.size(), 1u);
    // Draco orders its points its own way: compare as sets of (position, joints, weights).
    auto rows = [](const retime::SkinnedMesh& m) {
        std::vector<std::tuple<double, double, double, int, float>> r;
        for (std::size_t v = 0; v < m.positions.size(); ++v)
            r.emplace_back(m.positions[v].x, m.positions[v].y, m.positions[v].z, m.joints[v][0], m.weights[v][0]);
        std::sort(r.begin(), r.end());
        return r;
    };
    EXPECT_EQ(rows(ds.meshes[0]), rows(ps.meshes[0]));
    // Same tracks (the Draco file's own animation) over both: the same figure.
    std::vector<retime::Clip> clips = retime::decodeAnimations(draco);
    std::vector<const Track*> src;
    for (const Track& t : clips[0].tracks) src.push_back(&t);
    std::vector<Track> stillTracks;
    for (const Track& t : clips[0].tracks) {
        Track s = t;  // the first pose held over the whole clip
        s.times = {t.times.front(), t.times.back()};
        s.values.assign(t.value(0), t.value(0) + 4);
        s.values.insert(s.values.end(), t.value(0), t.value(0) + 4);
        stillTracks.push_back(s);
    }
    std::vector<const Track*> still;
    for (const Track& t : stillTracks) still.push_back(&t);
    retime::RetimePlan plan;
    plan.sourceStart = 0, plan.sourceEnd = 2;
    retime::Rig dr = retime::rigOf(draco), pr = retime::rigOf(plain);
    std::vector<double> shells(dr.nodes.size(), 1.0);
    auto a = retime::measurePoseDeviation(dr, ds, shells, src, still, plan);
    auto b = retime::measurePoseDeviation(pr, ps, shells, src, still, plan);
    ASSERT_EQ(a.skins.size(), 1u);
    ASSERT_EQ(b.skins.size(), 1u);
    EXPECT_GT(a.skins[0].max, 0.1);
    EXPECT_NEAR(a.skins[0].max, b.skins[0].max, 1e-9);
    EXPECT_NEAR(a.skins[0].atTime, b.skins[0].atTime, 1e-9);
}

// The pruning bound must hold whatever the inverse binds do: here the mesh is in centimetres (inverse
// binds scale by 0.01, with an offset) and the error grows over the clip, so a bound that counted the
// inverse bind wrongly would skip the later, larger displacements. Reference: every vertex skinned at
// 2001 times, through the same players.
TEST(SkinDeviation, PruningHoldsForScaledInverseBinds) {
    TwoBone arm;
    const glm::dmat4 cm = glm::scale(glm::dmat4(1.0), glm::dvec3(0.01));
    arm.skins.skins[0].inverseBind = {cm, glm::translate(glm::dmat4(1.0), glm::dvec3(0, -1, 0)) * cm};
    arm.skins.meshes[0].positions = {{0, 200, 0}, {30, 150, 0}, {0, 100, 0}};
    arm.skins.meshes[0].joints = {{0, 0, 0, 0, 0, 0, 0, 0}, {1, 0, 0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0}};
    arm.skins.meshes[0].weights = {{1, 0, 0, 0, 0, 0, 0, 0}, {1, 0, 0, 0, 0, 0, 0, 0}, {1, 0, 0, 0, 0, 0, 0, 0}};
    std::vector<float> times;
    std::vector<double> degrees;
    for (int k = 0; k <= 40; ++k)
        times.push_back(float(k / 40.0)), degrees.push_back(40.0 * k / 40.0 + 6.0 * std::sin(k * 0.9));
    Track src = rotationZ(1, times, degrees), out = rotationZ(1, {0, 1}, {0, 0});
    retime::RetimePlan plan;
    plan.sourceStart = 0, plan.sourceEnd = 1;
    for (int threads : {1, 2}) {
        auto d = retime::measurePoseDeviation(arm.rig, arm.skins, {1, 1, 1}, {&src}, {&out}, plan, threads);
        ASSERT_EQ(d.skins.size(), 1u);
        retime::PosePlayer ps(arm.rig, {&src}), po(arm.rig, {&out});
        const retime::Skin& skin = arm.skins.skins[0];
        double reference = 0.0;
        for (int i = 0; i <= 2000; ++i) {
            const double t = i / 2000.0;
            ps.evaluate(t), po.evaluate(t);
            std::vector<glm::dmat4> js, jo;
            for (std::size_t j = 0; j < skin.joints.size(); ++j) {
                js.push_back(ps.world(skin.joints[j]) * skin.inverseBind[j]);
                jo.push_back(po.world(skin.joints[j]) * skin.inverseBind[j]);
            }
            for (std::size_t v = 0; v < 3; ++v)
                reference = std::max(reference, glm::length(retime::skinVertex(arm.skins.meshes[0], v, js, {}) -
                                                            retime::skinVertex(arm.skins.meshes[0], v, jo, {})));
        }
        EXPECT_GT(reference, 0.5);
        EXPECT_GE(d.skins[0].max, reference - 1e-9) << threads << " threads";
        EXPECT_LE(d.skins[0].max, reference * (1 + 1e-6)) << threads << " threads";
    }
}

// A vertex at its joint's very origin (|inverseBind * p| = 0) still moves with that joint's translation:
// the pruning bound must count the joint. Here the first grid times find a small figure (the shoulder
// turns 1 degree at t = 0.1), and the large one comes late (the elbow slides 0.5 at t = 0.8), away from
// the refinement around the early maximum.
TEST(SkinDeviation, PruningCountsAVertexAtItsJointsOrigin) {
    TwoBone arm;
    arm.skins.meshes[0].joints = {{0, 0, 0, 0, 0, 0, 0, 0}, {1, 0, 0, 0, 0, 0, 0, 0}};  // the elbow vertex on "lower"
    std::vector<float> grid;
    std::vector<double> still;
    for (int k = 0; k <= 10; ++k) grid.push_back(float(k / 10.0)), still.push_back(0.0);
    Track turn = rotationZ(1, {0, 0.1f, 0.2f, 1}, {0, 1, 0, 0}), straight = rotationZ(1, grid, still);
    Track slide, rest;
    slide.node = rest.node = 2;
    slide.path = rest.path = retime::TargetPath::Translation;
    slide.times = {0, 0.8f, 1};
    slide.values = {0, 1, 0, 0.5f, 1, 0, 0, 1, 0};
    rest.times = grid;
    for (std::size_t k = 0; k < grid.size(); ++k) rest.values.insert(rest.values.end(), {0, 1, 0});
    retime::RetimePlan plan;
    plan.sourceStart = 0, plan.sourceEnd = 1;
    for (int threads : {1, 2}) {
        const retime::PoseDeviation d = retime::measurePoseDeviation(arm.rig, arm.skins, {1, 1, 1}, {&turn, &slide},
                                                                     {&straight, &rest}, plan, threads);
        ASSERT_EQ(d.skins.size(), 1u);
        EXPECT_NEAR(d.skins[0].max, 0.5, 1e-7) << threads << " threads";
        EXPECT_EQ(d.skins[0].vertex, 1u);
        EXPECT_NEAR(d.skins[0].atTime, 0.8, 1e-6);
    }
}

// Pruning never skips the maximum: on random rigs (chains and branches, scaled inverse binds, vertices
// on up to eight joints, some at a joint's very origin, morph targets with animated weights, every
// path animated), the reported figure is at least the exact displacement at every grid time, found
// by skinning every vertex there, and no more than a fine sweep finds (the refinement between grid
// times can only come closer to the true maximum).
TEST(SkinDeviation, PruningNeverSkipsTheMaximumOnRandomRigs) {
    std::mt19937 rng(20261214);
    auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
    auto pick = [&](int n) { return int(std::uniform_int_distribution<int>(0, n - 1)(rng)); };
    for (int trial = 0; trial < 60; ++trial) {
        const int joints = 2 + pick(5);
        retime::Rig rig;
        rig.nodes.resize(std::size_t(joints) + 1);  // node 0: the mesh, 1..joints: the joints
        rig.order.push_back(0);
        retime::Skin skin;
        for (int j = 1; j <= joints; ++j) {
            retime::RestNode& n = rig.nodes[std::size_t(j)];
            n.parent = j == 1 ? -1 : 1 + pick(j - 1);
            n.translation = {uniform(-1, 1), uniform(0.5, 2), uniform(-1, 1)};
            n.scale = glm::dvec3(uniform(0.5, 2));
            rig.order.push_back(j);
            skin.joints.push_back(j);
            skin.inverseBind.push_back(glm::scale(glm::translate(glm::dmat4(1.0), glm::dvec3(0, -uniform(0, 3), 0)),
                                                  glm::dvec3(uniform(0.01, 1))));
        }
        retime::Skins skins;
        skins.skins.push_back(skin);
        retime::SkinnedMesh m;
        m.node = 0, m.skin = 0, m.influences = 8, m.diagonal = 1.0;
        const bool morph = trial % 3 == 0;
        const std::size_t vertices = 3 + std::size_t(pick(9));
        std::vector<std::vector<glm::dvec3>> targets(morph ? 2 : 0);
        for (std::size_t v = 0; v < vertices; ++v) {
            std::array<std::uint16_t, 8> jv{};
            std::array<float, 8> wv{};
            // Joints of odd index move only such vertices.
            const bool atOrigin = v % 3 == 0;
            const int used = atOrigin ? 1 : 1 + pick(8);
            for (int i = 0; i < used; ++i) {
                const int j = atOrigin ? 1 + 2 * pick(joints / 2) : 2 * pick((joints + 1) / 2);
                jv[std::size_t(i)] = std::uint16_t(j), wv[std::size_t(i)] = float(uniform(0, 1));
            }
            const retime::Skin& s = skins.skins[0];
            // A third of the vertices sit at the origin of their only joint (|inverseBind * p| = 0).
            const glm::dvec3 p = atOrigin ? glm::dvec3(glm::inverse(s.inverseBind[jv[0]]) * glm::dvec4(0, 0, 0, 1))
                                          : glm::dvec3(uniform(-3, 3), uniform(-3, 3), uniform(-3, 3));
            m.positions.push_back(p), m.joints.push_back(jv), m.weights.push_back(wv);
            for (auto& target : targets) target.push_back({uniform(-0.5, 0.5), uniform(-0.5, 0.5), uniform(-0.5, 0.5)});
        }
        for (auto& target : targets)
            m.targets.push_back(std::make_shared<const std::vector<glm::dvec3>>(std::move(target)));
        skins.meshes.push_back(m);
        // Sources with keys every 0.1 on [0, 1]; outputs with keys every 0.25 (other values).
        std::vector<Track> src, out;
        auto add = [&](std::vector<Track>& to, int node, retime::TargetPath path, double step, double amplitude) {
            Track t;
            t.node = node, t.path = path;
            t.components = path == retime::TargetPath::Rotation ? 4 : path == retime::TargetPath::Weights ? 2 : 3;
            t.rotation = path == retime::TargetPath::Rotation;
            for (int k = 0; k * step <= 1.0 + 1e-9; ++k) {
                t.times.push_back(float(k * step));
                if (t.rotation) {
                    float q[4];
                    retime::toXYZW(retime::fromAxisAngle(
                                       glm::normalize(glm::dvec3(uniform(-1, 1), uniform(-1, 1), uniform(0.1, 1))),
                                       amplitude * uniform(-1, 1)),
                                   q);
                    t.values.insert(t.values.end(), q, q + 4);
                } else {
                    const retime::RestNode& r = rig.nodes[std::size_t(node)];
                    for (int c = 0; c < t.components; ++c)
                        t.values.push_back(float(
                            path == retime::TargetPath::Translation ? r.translation[c] + amplitude * uniform(-1, 1)
                            : path == retime::TargetPath::Scale ? r.scale[c] * (1 + 0.3 * amplitude * uniform(-1, 1))
                                                                : uniform(0, 1)));
                }
            }
            to.push_back(std::move(t));
        };
        for (int j = 1; j <= joints; ++j) {
            const double size = trial % 2 ? 0.05 : 0.5;  // small and large errors
            for (auto path :
                 {retime::TargetPath::Rotation, retime::TargetPath::Translation, retime::TargetPath::Scale}) {
                if (pick(3) == 0) continue;  // not every joint animates every path
                add(src, j, path, 0.1, size), add(out, j, path, 0.25, size);
            }
        }
        if (morph) add(src, 0, retime::TargetPath::Weights, 0.1, 1), add(out, 0, retime::TargetPath::Weights, 0.25, 1);
        if (src.empty()) continue;
        std::vector<const Track*> sp, op;
        for (const Track& t : src) sp.push_back(&t);
        for (const Track& t : out) op.push_back(&t);
        retime::RetimePlan plan;
        plan.sourceStart = 0, plan.sourceEnd = 1;
        // The exact largest displacement at a time, every vertex skinned (rotations as three.js plays them,
        // as both pose models do).
        retime::PosePlayer ps(rig, sp, {}, -1e300, 1e300, {}, retime::RotationPlayback::Player),
            po(rig, op, {}, -1e300, 1e300, {}, retime::RotationPlayback::Player);
        auto exact = [&](double t) {
            ps.evaluate(t), po.evaluate(t);
            std::vector<glm::dmat4> js, jo;
            for (std::size_t j = 0; j < skin.joints.size(); ++j) {
                js.push_back(ps.world(skin.joints[j]) * skin.inverseBind[j]);
                jo.push_back(po.world(skin.joints[j]) * skin.inverseBind[j]);
            }
            double worst = 0.0;
            for (std::size_t v = 0; v < vertices; ++v)
                worst = std::max(worst, glm::length(retime::skinVertex(m, v, js, ps.weights(0)) -
                                                    retime::skinVertex(m, v, jo, po.weights(0))));
            return worst;
        };
        double grid = 0.0, sweep = 0.0;
        for (const auto* side : {&src, &out})
            for (const Track& t : *side)
                for (float k : t.times) grid = std::max(grid, exact(k));  // every key time of both sides
        for (int i = 0; i <= 4000; ++i) sweep = std::max(sweep, exact(i / 4000.0));
        for (int threads : {1, 2}) {
            const retime::PoseDeviation d = retime::measurePoseDeviation(
                rig, skins, std::vector<double>(rig.nodes.size(), 1.0), sp, op, plan, threads, {},
                retime::PoseModel::Compaction);  // the model `exact` plays by: the weights as stored
            ASSERT_EQ(d.skins.size(), 1u);
            EXPECT_GE(d.skins[0].max, grid * (1 - 1e-12)) << "trial " << trial << ", " << threads << " threads";
            EXPECT_LE(d.skins[0].max, std::max(sweep, grid) * (1 + 1e-3) + 1e-12)
                << "trial " << trial << ", " << threads << " threads";
        }
    }
}

// The deviation sweep plays blocks of grid times (prepare, then pose); each pose must be exactly the one
// evaluate() gives at that time, also for a source player with a time map and clamping.
TEST(PosePlayer, PreparedBlocksEqualOneTimeAtATime) {
    TwoBone arm;
    std::vector<float> times;
    std::vector<double> degrees;
    for (int k = 0; k <= 30; ++k) times.push_back(float(0.2 + k / 24.0)), degrees.push_back(50.0 * std::sin(k * 0.7));
    Track a = rotationZ(0, times, degrees), b = rotationZ(1, times, degrees);
    retime::TimeMap map;
    map.shift = 0.1, map.speed = 1.3;
    retime::PosePlayer block(arm.rig, {&a, &b}, map, 0.25, 1.2), single(arm.rig, {&a, &b}, map, 0.25, 1.2);
    std::vector<double> grid;
    for (int i = 0; i <= 100; ++i) grid.push_back(i / 90.0);
    for (std::size_t begin = 0; begin < grid.size(); begin += 7) {
        const std::size_t n = std::min<std::size_t>(7, grid.size() - begin);
        block.prepare(&grid[begin], n);
        for (std::size_t j = 0; j < n; ++j) {
            block.pose(j);
            single.evaluate(grid[begin + j]);
            for (int node = 0; node < int(arm.rig.nodes.size()); ++node)
                for (int c = 0; c < 4; ++c)
                    for (int r = 0; r < 4; ++r)
                        ASSERT_EQ(block.world(node)[c][r], single.world(node)[c][r]) << grid[begin + j];
        }
    }
}

// A stored channel (read from the file a window of keys at a time) plays exactly as the decoded track:
// in sweeps of blocks, at single times going back and forth, and beyond both ends; and the pose figures
// from stored sources equal those from decoded ones.
TEST(PosePlayer, StoredChannelsPlayAsTheirDecodedTracks) {
    TwoBone arm;
    std::vector<float> times;
    std::vector<double> degrees;
    for (int k = 0; k < 3000; ++k)
        times.push_back(float(0.5 + k / 120.0)),
            degrees.push_back(70.0 * std::sin(k * 0.01) + 5.0 * std::sin(k * 0.37));
    Track rot = rotationZ(1, times, degrees);
    Track move;
    move.node = 2, move.path = retime::TargetPath::Translation, move.components = 3,
    move.interpolation = retime::Interpolation::CubicSpline;
    for (std::size_t k = 0; k < 1000; ++k) {
        move.times.push_back(float(0.3 + k / 40.0));
        for (int e = 0; e < 9; ++e) move.values.push_back(float(std::sin(0.05 * double(k) + e)));
    }
    auto bytesOf = [](const Track& t) {
        std::vector<std::uint8_t> b(t.values.size() * 4);
        std::memcpy(b.data(), t.values.data(), b.size());
        return retime::Bytes(std::move(b));
    };
    const retime::Bytes rotBytes = bytesOf(rot), moveBytes = bytesOf(move);
    Track rotDesc = rot, moveDesc = move;
    rotDesc.times.clear(), rotDesc.values.clear(), moveDesc.times.clear(), moveDesc.values.clear();
    const std::vector<retime::StoredChannel> stored = {
        {&rotDesc, std::make_shared<const std::vector<float>>(rot.times), {&rotBytes, 0, 4, rot.keyCount()}},
        {&moveDesc, std::make_shared<const std::vector<float>>(move.times), {&moveBytes, 0, 9, move.keyCount()}}};
    retime::TimeMap map;
    map.shift = 0.2, map.speed = 1.1;
    retime::PosePlayer held(arm.rig, {&rot, &move}, map, 0.1, 30.0), read(arm.rig, {}, map, 0.1, 30.0, stored);
    auto same = [&](double t) {
        for (int node = 0; node < int(arm.rig.nodes.size()); ++node)
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r) ASSERT_EQ(read.world(node)[c][r], held.world(node)[c][r]) << "at " << t;
    };
    std::vector<double> grid;
    for (int i = 0; i <= 6000; ++i) grid.push_back(-1.0 + i / 200.0);
    for (std::size_t begin = 0; begin < grid.size(); begin += 32) {
        const std::size_t n = std::min<std::size_t>(32, grid.size() - begin);
        held.prepare(&grid[begin], n), read.prepare(&grid[begin], n);
        for (std::size_t j = 0; j < n; ++j) {
            held.pose(j), read.pose(j);
            same(grid[begin + j]);
        }
    }
    for (int i = 0; i < 2000; ++i) {
        const double t = -2.0 + 34.0 * std::fmod(i * 0.618034, 1.0);
        held.evaluate(t), read.evaluate(t);
        same(t);
        held.evaluate(double(times[std::size_t(i)])), read.evaluate(double(times[std::size_t(i)]));
        same(times[std::size_t(i)]);
    }
    retime::RetimePlan plan;
    plan.map = map, plan.sourceStart = 0.1, plan.sourceEnd = 30.0;
    Track out = rotationZ(1, {0, 10, 27}, {0, 40, -30});
    for (int threads : {1, 2}) {
        // (the report's model, which the stored overload plays by unless told otherwise)
        const retime::PoseDeviation a = retime::measurePoseDeviation(
            arm.rig, arm.skins, {1, 1, 1}, {&rot, &move}, {&out}, plan, threads, {}, retime::PoseModel::Played);
        const retime::PoseDeviation b =
            retime::measurePoseDeviation(arm.rig, arm.skins, {1, 1, 1}, {}, {&out}, plan, threads, stored);
        ASSERT_EQ(a.skins.size(), 1u);
        ASSERT_EQ(b.skins.size(), 1u);
        EXPECT_GT(a.skins[0].max, 0.1);
        EXPECT_EQ(a.skins[0].max, b.skins[0].max);
        EXPECT_EQ(a.skins[0].atTime, b.skins[0].atTime);
        EXPECT_EQ(a.skins[0].vertex, b.skins[0].vertex);
    }
}

TEST(SkinDeviation, MorphWeightsCount) {
    TwoBone arm;
    // target 0 moves the tip 1 along +X
    arm.skins.meshes[0].targets = {
        std::make_shared<const std::vector<glm::dvec3>>(std::vector<glm::dvec3>{{1, 0, 0}, {0, 0, 0}})};
    Track w;
    w.node = 0, w.path = retime::TargetPath::Weights, w.components = 1;
    w.times = {0, 1};
    w.values = {0, 0.5f};
    Track flat = w;
    flat.values = {0, 0};
    retime::RetimePlan plan;
    plan.sourceStart = 0, plan.sourceEnd = 1;
    auto d = retime::measurePoseDeviation(arm.rig, arm.skins, {1, 1, 1}, {&w}, {&flat}, plan);
    ASSERT_EQ(d.skins.size(), 1u);
    EXPECT_NEAR(d.skins[0].max, 0.5, 1e-9);
    EXPECT_EQ(d.skins[0].vertex, 0u);
}

TEST(SkinDeviation, PropsReportOriginAndShell) {
    retime::Rig rig;
    rig.nodes.resize(1);
    rig.order = {0};
    Track src = rotationZ(0, {0, 1}, {0, 90}), out = rotationZ(0, {0, 1}, {0, 0});
    Track moved;
    moved.node = 0, moved.path = retime::TargetPath::Translation, moved.components = 3;
    moved.times = {0, 1};
    moved.values = {0, 0, 0, 0, 0, 0};
    retime::RetimePlan plan;
    plan.sourceStart = 0, plan.sourceEnd = 1;
    auto d = retime::measurePoseDeviation(rig, retime::Skins{}, {2.0}, {&src, &moved}, {&out, &moved}, plan);
    ASSERT_EQ(d.nodes.size(), 1u);
    EXPECT_NEAR(d.nodes[0].origin, 0.0, 1e-12);
    EXPECT_NEAR(d.nodes[0].shell, 2.0 * std::sqrt(2.0), 1e-6);  // a point 2 from the origin turned 90 degrees
}

TEST(SkinDeviation, VertexGateExitsThreeAndNamesTheSkin) {
    fs::path dir = freshDir("vertex-gate");
    ToolRun r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "a.glb").string(), "--fps",
                         "10", "--max-vertex-error", "0.001"});
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_NE(r.err.find("vertex deviation"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("skin 0 'arm_skin'"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "a.glb"));
    r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "a.glb").string(), "--fps", "10",
                 "--max-vertex-error", "50%", "-q"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "a.glb").string(), "--fps", "10",
                 "--report", "-", "-q"});
    Json j = Json::parse(r.out);
    const Json& skin = j["files"][0]["animations"][0]["skins"][0];
    EXPECT_EQ(skin["name"], "arm_skin");
    EXPECT_GT(skin["maxDisplacement"]["value"].get<double>(), 0.001);
    EXPECT_NEAR(skin["maxDisplacement"]["relative"].get<double>(),
                skin["maxDisplacement"]["value"].get<double>() / skin["maxDisplacement"]["diagonal"].get<double>(),
                1e-12);
    EXPECT_TRUE(j["files"][0]["totals"].contains("maxVertexDeviation"));
}

}  // namespace
