#pragma once
// Helpers for building tracks in tests.
#include <cmath>
#include <random>
#include <vector>

#include "retime/impl/rotation.hpp"
#include "retime/impl/track.hpp"

namespace retime::test {

inline Track rotationTrack(const std::vector<float>& times, const std::vector<Quat>& qs,
                           Interpolation interp = Interpolation::Linear) {
    Track t;
    t.node = 0;
    t.path = TargetPath::Rotation;
    t.components = 4;
    t.rotation = true;
    t.interpolation = interp;
    t.times = times;
    for (const Quat& q : qs) {
        float v[4];
        toXYZW(q, v);
        t.values.insert(t.values.end(), v, v + 4);
    }
    return t;
}

inline Track vectorTrack(TargetPath path, int components, const std::vector<float>& times,
                         const std::vector<float>& values, Interpolation interp = Interpolation::Linear) {
    Track t;
    t.node = 0;
    t.path = path;
    t.components = components;
    t.interpolation = interp;
    t.times = times;
    t.values = values;
    return t;
}

inline Quat randomQuat(std::mt19937& rng) {
    std::normal_distribution<double> n;
    Quat q(n(rng), n(rng), n(rng), n(rng));
    return glm::normalize(q);
}

inline std::vector<Quat> randomQuats(std::size_t n, unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<Quat> qs;
    for (std::size_t i = 0; i < n; ++i) qs.push_back(randomQuat(rng));
    return qs;
}

inline double degrees(double rad) { return rad * 180.0 / M_PI; }

// Frame times k / fps as float, as a 60 fps exporter would write them.
inline std::vector<float> frameTimes(int count, double fps, double start = 0.0) {
    std::vector<float> t;
    for (int k = 0; k < count; ++k) t.push_back(float(start + k / fps));
    return t;
}

}  // namespace retime::test
