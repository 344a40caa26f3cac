#include "retime/impl/hemisphere.hpp"

namespace retime {

static bool alignable(const Track& t) {
    return t.rotation && t.components == 4 && t.interpolation != Interpolation::CubicSpline;
}

static double dot4(const float* a, const float* b) {
    return double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2] + double(a[3]) * b[3];
}

int countHemisphereFlips(const Track& t) {
    if (!(t.rotation && t.components == 4)) return 0;
    int flips = 0;
    for (std::size_t k = 1; k < t.keyCount(); ++k)
        if (dot4(t.value(k - 1), t.value(k)) < 0.0) ++flips;
    return flips;
}

int alignHemispheres(Track& t) {
    if (!alignable(t)) return 0;
    int flips = 0;
    bool negate = false;           // whether source key k is being negated
    float* cur = t.values.data();  // alignable tracks hold 4 floats a key
    for (std::size_t k = 1; k < t.keyCount(); ++k) {
        // Compare source signs: key k-1 as stored before any change, so a run of alternating keys counts
        // each discontinuity once.
        const float* prev = cur;
        cur += 4;
        double d = dot4(prev, cur) * (negate ? -1.0 : 1.0);
        if (d < 0.0) ++flips, negate = !negate;
        if (negate)
            for (int c = 0; c < 4; ++c) cur[c] = -cur[c];
    }
    return flips;
}

}  // namespace retime
