// Micro-benchmarks of the track engine: slerp, and resampling throughput in output keys per second.
#include <benchmark/benchmark.h>

#include <random>

#include "retime/impl/deviation.hpp"
#include "measure/pose_player.hpp"
#include "retime/impl/evaluate.hpp"
#include "retime/impl/hemisphere.hpp"
#include "retime/impl/pose.hpp"
#include "retime/impl/resample.hpp"
#include "retime/impl/rotation.hpp"

using namespace retime;

namespace {

Quat randomQuat(std::mt19937& rng) {
    std::normal_distribution<double> n;
    return glm::normalize(Quat(n(rng), n(rng), n(rng), n(rng)));
}

void BM_Slerp(benchmark::State& state) {
    std::mt19937 rng(1);
    std::vector<Quat> qs;
    for (int i = 0; i < 1024; ++i) qs.push_back(randomQuat(rng));
    std::size_t i = 0;
    for (auto _ : state) {
        Quat r = slerp(qs[i & 1023], qs[(i + 1) & 1023], 0.37);
        benchmark::DoNotOptimize(r);
        ++i;
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()));
}
BENCHMARK(BM_Slerp);

// A smoothly turning rotation track at `fps` for 60 s, resampled to `target` fps.
Track rotationTrack(int fps) {
    Track t;
    t.path = TargetPath::Rotation;
    t.rotation = true;
    t.components = 4;
    const int keys = 60 * fps + 1;
    for (int k = 0; k < keys; ++k) {
        double s = double(k) / fps;
        t.times.push_back(float(s));
        float v[4];
        toXYZW(fromAxisAngle(glm::normalize(glm::dvec3(0.3, 1, 0.2)), 3.5 * std::sin(s)), v);
        t.values.insert(t.values.end(), v, v + 4);
    }
    return t;
}

void BM_ResampleRotation(benchmark::State& state) {
    Track src = rotationTrack(int(state.range(0)));
    Clip clip;
    clip.tracks = {src};
    RetimeOptions o;
    o.rate = FrameRate{state.range(1), 1};
    RetimePlan plan = planRetime(clip, o);
    std::size_t keys = 0;
    for (auto _ : state) {
        Track out = retimeTrack(src, plan);
        alignHemispheres(out);
        keys += out.keyCount();
        benchmark::DoNotOptimize(out.values.data());
    }
    state.SetItemsProcessed(std::int64_t(keys));
    state.SetLabel("output rotation keys/s; " + std::to_string(state.range(0)) + " -> " + std::to_string(state.range(1)) + " fps");
}
BENCHMARK(BM_ResampleRotation)->Args({120, 30})->Args({60, 60})->Args({30, 120})->Args({24, 30})->Unit(benchmark::kMillisecond);

// The exact deviation of a 120 fps track resampled to 30 fps, in source keys per second (each source key
// splits an output interval: the work grows with them).
void measureAt30(benchmark::State& state, const Track& src, const char* label) {
    Clip clip;
    clip.tracks = {src};
    RetimeOptions o;
    o.rate = FrameRate{30, 1};
    RetimePlan plan = planRetime(clip, o);
    Track out = retimeTrack(src, plan);
    for (auto _ : state) {
        Deviation d = measureDeviation(src, out, plan.map);
        benchmark::DoNotOptimize(d.max);
    }
    state.SetItemsProcessed(std::int64_t(state.iterations() * src.keyCount()));
    state.SetLabel(label);
}

void BM_MeasureRotation(benchmark::State& state) { measureAt30(state, rotationTrack(120), "source rotation keys/s; 120 -> 30 fps"); }
BENCHMARK(BM_MeasureRotation)->Unit(benchmark::kMillisecond);

// A translation track: straight segments, whose differences peak at key times.
void BM_MeasureTranslation(benchmark::State& state) {
    Track src;
    src.components = 3;
    for (int k = 0; k <= 60 * 120; ++k) {
        const double s = k / 120.0;
        src.times.push_back(float(s));
        src.values.insert(src.values.end(), {float(std::sin(s)), float(0.5 * std::cos(2 * s)), float(s)});
    }
    measureAt30(state, src, "source translation keys/s; 120 -> 30 fps");
}
BENCHMARK(BM_MeasureTranslation)->Unit(benchmark::kMillisecond);

void BM_ResampleTranslation(benchmark::State& state) {
    Track t;
    t.components = 3;
    for (int k = 0; k <= 60 * 120; ++k) t.times.push_back(float(k / 120.0)), t.values.insert(t.values.end(), {float(k), 1.0f, 2.0f});
    Clip clip;
    clip.tracks = {t};
    RetimeOptions o;
    o.rate = FrameRate{30, 1};
    RetimePlan plan = planRetime(clip, o);
    std::size_t keys = 0;
    for (auto _ : state) {
        Track out = retimeTrack(t, plan);
        keys += out.keyCount();
        benchmark::DoNotOptimize(out.values.data());
    }
    state.SetItemsProcessed(std::int64_t(keys));
}
BENCHMARK(BM_ResampleTranslation)->Unit(benchmark::kMillisecond);

// The pose pass's inner loop: a 100-joint rig (ten chains of ten, as in the file benchmark) with every
// joint's translation, rotation and scale keyed at 120 fps for 10 s, played in blocks of 32 key times
// as the skin measure does. Nodes posed per second (channel evaluation and forward kinematics).
void BM_PoseSweep(benchmark::State& state) {
    Rig rig;
    rig.nodes.resize(100);
    for (int i = 0; i < 100; ++i) {
        rig.nodes[std::size_t(i)].parent = i % 10 ? i - 1 : -1;
        rig.nodes[std::size_t(i)].translation = {0.0, 0.1, 0.0};
    }
    for (int chain = 0; chain < 10; ++chain)
        for (int i = 0; i < 10; ++i) rig.order.push_back(chain * 10 + i);
    std::vector<Track> tracks;
    const int keys = 10 * 120 + 1;
    for (int j = 0; j < 100; ++j)
        for (TargetPath path : {TargetPath::Translation, TargetPath::Rotation, TargetPath::Scale}) {
            Track t;
            t.node = j, t.path = path;
            t.rotation = path == TargetPath::Rotation;
            t.components = t.rotation ? 4 : 3;
            for (int k = 0; k < keys; ++k) {
                const double s = double(k) / 120, phase = 0.1 * j;
                t.times.push_back(float(s));
                if (t.rotation) {
                    float v[4];
                    toXYZW(fromAxisAngle(glm::normalize(glm::dvec3(0.3, 1, 0.2 + 0.01 * j)), 0.8 * std::sin(s + phase)), v);
                    t.values.insert(t.values.end(), v, v + 4);
                } else {
                    const double base = path == TargetPath::Scale ? 1.0 : 0.1;
                    t.values.insert(t.values.end(), {float(base + 0.01 * std::sin(2 * s + phase)), float(base), float(base + 0.01 * std::cos(s))});
                }
            }
            tracks.push_back(std::move(t));
        }
    std::vector<const Track*> played;
    for (const Track& t : tracks) played.push_back(&t);
    std::vector<double> times;
    for (int k = 0; k < keys; ++k) times.push_back(double(tracks[0].times[std::size_t(k)]));
    PosePlayer player(rig, played);
    for (auto _ : state) {
        for (std::size_t at = 0; at < times.size(); at += 32) {
            const std::size_t n = std::min<std::size_t>(32, times.size() - at);
            player.prepare(&times[at], n);
            for (std::size_t j = 0; j < n; ++j) {
                player.pose(j);
                benchmark::DoNotOptimize(player.world(99)[3][0]);
            }
        }
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(times.size()) * 100);
    state.SetLabel("nodes posed/s; 100 joints, T, R and S keyed at 120 fps");
}
BENCHMARK(BM_PoseSweep)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
