// `gltf-retime resample` end to end on the samples: values against the source, round trips through
// other rates and speeds, trims, hemispheres, the report's figures re-derived, the error gate.
#include <gtest/gtest.h>

#include <fstream>
#include <glm/gtc/quaternion.hpp>

#include "retime/impl/evaluate.hpp"
#include "retime/gltf_read.hpp"
#include "retime/impl/rate.hpp"
#include "retime/impl/rotation.hpp"
#include "support.hpp"

using namespace support;
using retime::Json;
using retime::Track;

namespace {

double angleDeg(const float* a, const float* b) {
    return retime::angleBetween(retime::fromXYZW(a), retime::fromXYZW(b)) * 180.0 / M_PI;
}

// Output of `gltf-retime resample INPUT -o OUT ARGS...`, validated, with the fidelity rule checked.
retime::Asset resample(const fs::path& input, const fs::path& out, std::vector<std::string> args) {
    std::vector<std::string> all = {"resample", input.string(), "-o", out.string(), "-q"};
    all.insert(all.end(), args.begin(), args.end());
    ToolRun r = runTool(all);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    std::string report;
    EXPECT_TRUE(validate({out}, &report)) << report;
    retime::Asset result = retime::readAsset(out);
    EXPECT_EQ(fidelityViolations(retime::readAsset(input), result), std::vector<std::string>{});
    return result;
}

// Output values at every output key equal the source evaluated there (time mapped by `toSource`).
void expectMatchesSource(const Track& src, const Track& out, const std::function<double(double)>& toSource,
                         const std::string& where) {
    std::vector<float> v(std::size_t(src.components));
    for (std::size_t k = 0; k < out.keyCount(); ++k) {
        retime::evaluate(src, toSource(out.times[k]), v.data());
        const float* o = out.value(k);
        if (src.rotation) {
            ASSERT_LT(angleDeg(v.data(), o), 2e-5) << where << " key " << k;
        } else {
            for (int c = 0; c < src.components; ++c)
                ASSERT_NEAR(o[c], v[std::size_t(c)], 1e-6 * std::max(1.0f, std::abs(v[std::size_t(c)])))
                    << where << " key " << k;
        }
    }
}

void expectAligned(const retime::Asset& a) {
    for (const auto& clip : a.clips)
        for (const Track& t : clip.tracks) {
            if (!t.rotation || t.interpolation == retime::Interpolation::CubicSpline) continue;
            for (std::size_t k = 1; k < t.keyCount(); ++k) {
                const float *p = t.value(k - 1), *q = t.value(k);
                ASSERT_GE(double(p[0]) * q[0] + double(p[1]) * q[1] + double(p[2]) * q[2] + double(p[3]) * q[3], 0.0)
                    << clip.name << " key " << k;
            }
        }
}

TEST(Resample, RatesHoldingEverySourceKeyReproduceThem) {
    fs::path dir = freshDir("rs-same");
    retime::Asset src = retime::readAsset(samplesDir() / "arm.gltf");
    for (const char* fps : {"60", "120"}) {
        retime::Asset out =
            resample(samplesDir() / "arm.gltf", dir / (std::string("arm") + fps + ".glb"), {"--fps", fps});
        expectAligned(out);
        for (std::size_t t = 0; t < src.clips[0].tracks.size(); ++t) {
            const Track &s = src.clips[0].tracks[t], &o = out.clips[0].tracks[t];
            EXPECT_EQ(o.keyCount(), std::string(fps) == "60" ? s.keyCount() : 2 * s.keyCount() - 1);
            EXPECT_EQ(o.times.front(), s.times.front());
            EXPECT_EQ(o.times.back(), s.times.back());
            // every source key is an output key with the same value (rotations up to sign)
            for (std::size_t k = 0; k < s.keyCount(); ++k) {
                auto it = std::find(o.times.begin(), o.times.end(), s.times[k]);
                ASSERT_NE(it, o.times.end()) << "source key " << k << " missing at " << fps;
                std::size_t ok = std::size_t(it - o.times.begin());
                if (s.rotation) EXPECT_LT(angleDeg(s.value(k), o.value(ok)), 2e-5);
                else
                    for (int c = 0; c < 3; ++c) EXPECT_EQ(s.value(k)[c], o.value(ok)[c]);
            }
            expectMatchesSource(
                s, o, [](double x) { return x; }, "arm@" + std::string(fps));
        }
    }
}

void expectReturnsSource(const retime::Clip& s, const retime::Clip& o) {
    ASSERT_EQ(s.tracks.size(), o.tracks.size());
    for (std::size_t t = 0; t < s.tracks.size(); ++t) {
        const Track &a = s.tracks[t], &b = o.tracks[t];
        ASSERT_EQ(a.keyCount(), b.keyCount()) << s.name << " channel " << t;
        for (std::size_t k = 0; k < a.keyCount(); ++k) {
            EXPECT_NEAR(a.times[k], b.times[k], 1e-6) << t;
            if (a.rotation) EXPECT_LT(angleDeg(a.value(k), b.value(k)), 2e-5);
            else
                for (int c = 0; c < a.components; ++c) EXPECT_NEAR(a.value(k)[c], b.value(k)[c], 1e-6);
        }
    }
}

TEST(Resample, UpAndDownReturnsTheSource) {
    fs::path dir = freshDir("rs-updown");
    // 30 fps clip: 30 -> 120 -> 30.
    retime::Asset src = retime::readAsset(samplesDir() / "multi_clip.glb");
    resample(samplesDir() / "multi_clip.glb", dir / "up.gltf", {"--fps", "120", "--animation", "idle"});
    retime::Asset back = resample(dir / "up.gltf", dir / "back.glb", {"--fps", "30", "--animation", "idle"});
    expectReturnsSource(src.clips[0], back.clips[0]);
    // 24 fps (Draco file): 24 -> 48 -> 24.
    retime::Asset draco = retime::readAsset(samplesDir() / "draco_arm.glb");
    resample(samplesDir() / "draco_arm.glb", dir / "d48.glb", {"--fps", "48"});
    retime::Asset d24 = resample(dir / "d48.glb", dir / "d24.gltf", {"--fps", "24"});
    expectReturnsSource(draco.clips[0], d24.clips[0]);
}

TEST(Resample, SpeedThenInverseSpeedReturnsTheSource) {
    fs::path dir = freshDir("rs-speed");
    retime::Asset src = retime::readAsset(samplesDir() / "multi_clip.glb");
    retime::Asset fast = resample(samplesDir() / "multi_clip.glb", dir / "fast.glb", {"--speed", "2"});
    for (std::size_t c = 0; c < src.clips.size(); ++c)
        for (std::size_t t = 0; t < src.clips[c].tracks.size(); ++t) {
            EXPECT_FLOAT_EQ(fast.clips[c].tracks[t].times.front(), float(src.clips[c].tracks[t].startTime() / 2));
            EXPECT_FLOAT_EQ(fast.clips[c].tracks[t].times.back(), float(src.clips[c].tracks[t].endTime() / 2));
        }
    retime::Asset back = resample(dir / "fast.glb", dir / "back.glb", {"--speed", "0.5"});
    for (std::size_t c = 0; c < src.clips.size(); ++c) expectReturnsSource(src.clips[c], back.clips[c]);
}

TEST(Resample, SpeedWithRateAndDuration) {
    fs::path dir = freshDir("rs-duration");
    retime::Asset src = retime::readAsset(samplesDir() / "arm.gltf");
    retime::Asset out = resample(samplesDir() / "arm.gltf", dir / "a.glb", {"--fps", "30", "--duration", "4"});
    for (std::size_t t = 0; t < src.clips[0].tracks.size(); ++t) {
        EXPECT_EQ(out.clips[0].tracks[t].times.back(), 4.0f);
        expectMatchesSource(
            src.clips[0].tracks[t], out.clips[0].tracks[t], [](double x) { return x / 2; }, "duration");
    }
}

TEST(Resample, TrimMatchesTheSourceOnTheKeptRange) {
    fs::path dir = freshDir("rs-trim");
    retime::Asset src = retime::readAsset(samplesDir() / "arm.gltf");
    retime::Asset out = resample(samplesDir() / "arm.gltf", dir / "t.glb", {"--trim", "0.5:1.25", "--fps", "24"});
    for (std::size_t t = 0; t < src.clips[0].tracks.size(); ++t) {
        const Track& o = out.clips[0].tracks[t];
        EXPECT_EQ(o.times.front(), 0.0f);
        EXPECT_EQ(o.times.back(), 0.75f);
        expectMatchesSource(
            src.clips[0].tracks[t], o, [](double x) { return x + 0.5; }, "trim");
    }
    retime::Asset kept =
        resample(samplesDir() / "arm.gltf", dir / "k.glb", {"--trim", "0.5:1.25", "--keep-trim-times"});
    EXPECT_EQ(kept.clips[0].tracks[0].times.front(), 0.5f);
    EXPECT_EQ(kept.clips[0].tracks[0].times.back(), 1.25f);
    expectMatchesSource(
        src.clips[0].tracks[0], kept.clips[0].tracks[0], [](double x) { return x; }, "trim keep");
}

TEST(Resample, EveryChannelKindAndSampleValidates) {
    fs::path dir = freshDir("rs-all");
    for (const Sample& s : samples()) {
        for (const char* fps : {"30", "29.97", "24000/1001"}) {
            retime::Asset src = retime::readAsset(s.path);
            std::string name = s.path.stem().string() + "-" + std::to_string(std::hash<std::string>{}(fps) % 1000);
            retime::Asset out = resample(s.path, dir / (name + ".glb"), {"--fps", fps});
            expectAligned(out);
            auto rate = *retime::parseFrameRate(fps);
            for (std::size_t c = 0; c < src.clips.size(); ++c)
                for (std::size_t t = 0; t < src.clips[c].tracks.size(); ++t) {
                    const Track &a = src.clips[c].tracks[t], &b = out.clips[c].tracks[t];
                    EXPECT_EQ(b.times.front(), a.times.front());
                    EXPECT_EQ(b.times.back(), a.times.back());
                    EXPECT_EQ(b.interpolation, a.interpolation == retime::Interpolation::Step
                                                   ? retime::Interpolation::Step
                                                   : retime::Interpolation::Linear);
                    for (std::size_t k = 1; k + 1 < b.keyCount(); ++k) {  // interior keys sit on frames
                        double f = double(b.times[k]) * rate.fps();
                        EXPECT_EQ(b.times[k], float(rate.frameTime(std::llround(f))));
                    }
                    expectMatchesSource(
                        a, b, [](double x) { return x; }, s.path.stem().string());
                }
        }
    }
}

TEST(Resample, UnselectedAnimationsStayIdenticalAndGridsShareInputs) {
    fs::path dir = freshDir("rs-select");
    retime::Asset src = retime::readAsset(samplesDir() / "multi_clip.glb");
    retime::Asset out =
        resample(samplesDir() / "multi_clip.glb", dir / "m.glb", {"--fps", "60", "--animation", "wave"});
    for (std::size_t c : {0u, 2u}) {
        const Json& a = src.document.json["animations"][c];
        const Json& b = out.document.json["animations"][c];
        EXPECT_EQ(a["channels"], b["channels"]);
        for (std::size_t s = 0; s < a["samplers"].size(); ++s)
            for (const char* k : {"input", "output"}) {
                const Json& xa = src.document.json["accessors"][a["samplers"][s][k].get<std::size_t>()];
                const Json& xb = out.document.json["accessors"][b["samplers"][s][k].get<std::size_t>()];
                EXPECT_EQ(viewBytes(src.document, xa["bufferView"]), viewBytes(out.document, xb["bufferView"]));
            }
        EXPECT_EQ(animationDifferences(retime::Asset{src.document, {src.clips[c]}},
                                       retime::Asset{out.document, {out.clips[c]}}),
                  std::vector<std::string>{});
    }
    // The arm's six channels all span 0..2 s: one shared input accessor after resampling.
    retime::Asset arm = resample(samplesDir() / "arm.gltf", dir / "arm.glb", {"--fps", "30"});
    std::set<int> inputs;
    for (const Json& s : arm.document.json["animations"][0]["samplers"]) inputs.insert(s["input"].get<int>());
    EXPECT_EQ(inputs.size(), 1u);
}

TEST(Resample, AnimationPointerChannels) {
    fs::path dir = freshDir("rs-pointer");
    retime::Asset src = retime::readAsset(samplesDir() / "pointer.gltf");
    retime::Asset out = resample(samplesDir() / "pointer.gltf", dir / "p.gltf", {"--fps", "12"});
    ASSERT_EQ(out.clips[0].tracks.size(), 4u);
    EXPECT_TRUE(out.clips[0].tracks[0].rotation);
    EXPECT_EQ(out.clips[0].tracks[0].pointer, "/nodes/0/rotation");
    EXPECT_EQ(out.clips[0].tracks[2].interpolation, retime::Interpolation::Step);
    expectAligned(out);
    for (std::size_t t = 0; t < 4; ++t)
        expectMatchesSource(
            src.clips[0].tracks[t], out.clips[0].tracks[t], [](double x) { return x; }, "pointer");
    EXPECT_EQ(out.document.json["animations"][0]["channels"], src.document.json["animations"][0]["channels"]);
}

// The report's max deviation, re-derived with glm's own slerp (not the library's) on the report's grid.
double independentDeviation(const Track& s, const Track& o) {
    auto at = [](const Track& t, double time, double* v) {
        if (t.rotation && t.interpolation == retime::Interpolation::Linear && time > t.times.front() &&
            time < t.times.back()) {
            std::size_t k =
                std::size_t(std::upper_bound(t.times.begin(), t.times.end(), float(time)) - t.times.begin());
            while (k > 0 && double(t.times[k - 1]) > time) --k;
            while (k < t.keyCount() && double(t.times[k]) <= time) ++k;
            const float *a = t.value(k - 1), *b = t.value(k);
            double u = (time - t.times[k - 1]) / (double(t.times[k]) - t.times[k - 1]);
            glm::dquat q = glm::slerp(glm::dquat(a[3], a[0], a[1], a[2]), glm::dquat(b[3], b[0], b[1], b[2]), u);
            v[0] = q.x, v[1] = q.y, v[2] = q.z, v[3] = q.w;
        } else {
            retime::evaluate(t, time, v);
        }
    };
    std::vector<double> grid;
    for (float x : s.times) grid.push_back(x);
    for (float x : o.times) grid.push_back(x);
    std::sort(grid.begin(), grid.end());
    grid.erase(std::unique(grid.begin(), grid.end()), grid.end());
    std::vector<double> dense;
    for (std::size_t i = 0; i + 1 < grid.size(); ++i)
        for (int k = 0; k < 4; ++k) dense.push_back(grid[i] + (grid[i + 1] - grid[i]) * k / 4);
    dense.push_back(grid.back());
    double worst = 0;
    std::vector<double> a(std::size_t(s.components)), b(std::size_t(s.components));
    for (double t : dense) {
        at(s, t, a.data()), at(o, t, b.data());
        double d = 0;
        if (s.rotation) {
            double dot = std::abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
            double na = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + a[3] * a[3]);
            double nb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2] + b[3] * b[3]);
            d = 2 * std::acos(std::min(1.0, dot / (na * nb))) * 180 / M_PI;
        } else {
            for (int c = 0; c < s.components; ++c)
                d += (a[std::size_t(c)] - b[std::size_t(c)]) * (a[std::size_t(c)] - b[std::size_t(c)]);
            d = std::sqrt(d);
        }
        worst = std::max(worst, d);
    }
    return worst;
}

TEST(Report, DeviationsMatchAnIndependentEvaluation) {
    fs::path dir = freshDir("rs-report");
    fs::path report = dir / "report.json";
    retime::Asset src = retime::readAsset(samplesDir() / "arm.gltf");
    ToolRun r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "a.glb").string(), "--fps",
                         "20", "--report", report.string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("max rotation deviation"), std::string::npos) << r.err;  // the summary stays with --report
    retime::Asset out = retime::readAsset(dir / "a.glb");
    Json j = Json::parse(std::ifstream(report));
    EXPECT_EQ(j["tool"], "gltf-retime");
    EXPECT_EQ(j["options"]["fps"], "20");
    const Json& f = j["files"][0];
    EXPECT_EQ(f["status"], "written");
    const Json& channels = f["animations"][0]["channels"];
    ASSERT_EQ(channels.size(), 6u);
    double worstRotation = 0;
    for (std::size_t t = 0; t < 6; ++t) {
        const Track &s = src.clips[0].tracks[t], &o = out.clips[0].tracks[t];
        const Json& c = channels[t];
        EXPECT_EQ(c["keys"]["in"], s.keyCount());
        EXPECT_EQ(c["keys"]["out"], o.keyCount());
        EXPECT_EQ(c["node"], s.node);
        EXPECT_EQ(c["path"], retime::toString(s.path));
        EXPECT_EQ(c["interpolation"]["out"], "LINEAR");
        EXPECT_DOUBLE_EQ(c["end"]["out"].get<double>(), o.endTime());
        // 41 output keys on every third source key: stored signs alternate, so every pair needed a flip
        if (s.rotation) EXPECT_EQ(c["hemisphereFlipsFixed"].get<int>(), 40) << t;
        if (s.path != retime::TargetPath::Scale) {
            double mine = independentDeviation(s, o), theirs = c["maxDeviation"]["value"];
            EXPECT_NEAR(theirs, mine, 1e-4 * std::max(1.0, mine)) << "channel " << t;
            if (mine > 1e-3) EXPECT_GT(theirs, 0.0);  // below the tolerance (1e-4 deg) a figure may be 0
        }
        if (s.rotation) worstRotation = std::max(worstRotation, c["maxDeviation"]["value"].get<double>());
    }
    EXPECT_DOUBLE_EQ(f["totals"]["maxDeviation"]["degrees"].get<double>(), worstRotation);
    std::string validation;
    EXPECT_TRUE(validate({dir / "a.glb"}, &validation)) << validation;
}

TEST(Report, MaxErrorGateExitsThreeAndWritesNothing) {
    fs::path dir = freshDir("rs-gate");
    fs::path out = dir / "a.glb";
    ToolRun r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", out.string(), "--fps", "10",
                         "--max-error", "0.01", "--report", "-"});
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_FALSE(fs::exists(out));
    Json j = Json::parse(r.out);
    EXPECT_EQ(j["files"][0]["status"], "max-error-exceeded");
    int failing = 0;
    for (const Json& c : j["files"][0]["animations"][0]["channels"]) failing += c.value("exceedsMaxError", false);
    EXPECT_GT(failing, 0);
    r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", out.string(), "--fps", "60", "--max-error",
                 "0.001", "-q"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(fs::exists(out));
    std::string validation;
    EXPECT_TRUE(validate({out}, &validation)) << validation;
}

}  // namespace
