#pragma once
// Internal: what the panel renderer (panel.cpp, drawn for `plot` and the report page) turns curves into
// pictures with: rotation components as drawn (Euler unwrapped), and a curve reduced to a panel's pixel
// columns.
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "retime/impl/rotation.hpp"
#include "retime/table.hpp"
#include "core/euler_unwrap.hpp"

namespace retime {

constexpr double kDeg = 180.0 / M_PI;

// A rotation's components as a plot shows them, continuous with `previous` (when given): quaternions on
// its side, Euler angles (degrees) by nearestEuler, as `tracks export` writes them, so a curve never
// jumps by 360 degrees or flips through gimbal.
inline std::vector<double> components(const Quat& qIn, const TableFormat& f, const std::vector<double>* previous) {
    Quat q = qIn;
    if (f.representation != Representation::Euler) {
        if (previous && previous->size() == 4 &&
            q.x * (*previous)[0] + q.y * (*previous)[1] + q.z * (*previous)[2] + q.w * (*previous)[3] < 0)
            q = -q;
        return {q.x, q.y, q.z, q.w};
    }
    const Euler e = toEuler(q, f.order);
    std::array<double, 3> a = e.angles;
    if (previous && previous->size() == 3)
        a = nearestEuler(q, e, f.order, {(*previous)[0] / kDeg, (*previous)[1] / kDeg, (*previous)[2] / kDeg});
    return {a[0] * kDeg, a[1] * kDeg, a[2] * kDeg};
}

struct Point {
    double t, v;
};

// The pixel column of a plot area `columns` wide that time `t` falls in, on a panel spanning [t0, t1].
inline int pixelColumn(double t, double t0, double t1, int columns) {
    return std::clamp(int(std::floor((t - t0) / (t1 - t0) * columns)), 0, columns - 1);
}

// One curve reduced to what a polyline across the panel's pixel columns can show: per column its lowest and
// highest sample, in time order, plus a pinned point that must be drawn where it is (the strip's measured
// maximum, so the curve passes through its marker). Samples arrive in time order, so one column is open
// at a time and a curve of any length costs at most three points a column.
class ColumnCurve {
public:
    ColumnCurve(double t0, double t1, int columns) : t0_(t0), t1_(t1), columns_(columns) {}

    void add(double t, double v) {
        const int c = pixelColumn(t, t0_, t1_, columns_);
        if (c != open_) flush(), open_ = c, min_ = max_ = {t, v};
        if (v < min_.v) min_ = {t, v};
        if (v > max_.v) max_ = {t, v};
        lo_ = std::min(lo_, v), hi_ = std::max(hi_, v);
    }
    void pin(double t, double v) {
        add(t, v);
        pinned_ = {t, v}, hasPin_ = true;
    }
    const std::vector<Point>& points() {
        flush();
        return points_;
    }
    double lo() const { return lo_; }
    double hi() const { return hi_; }
    // The pinned point, if any: where it is in points().
    bool hasPinned() const { return pinnedKept_; }
    Point pinned() const { return pinned_; }

private:
    void flush() {
        if (open_ < 0) return;
        Point kept[3] = {min_, max_, pinned_};
        const int n = hasPin_ ? 3 : 2;
        std::sort(kept, kept + n, [](const Point& a, const Point& b) { return a.t < b.t; });
        for (int i = 0; i < n; ++i)
            if (points_.empty() || points_.back().t != kept[i].t || points_.back().v != kept[i].v)
                points_.push_back(kept[i]);
        if (hasPin_) pinnedKept_ = true;
        open_ = -1, hasPin_ = false;
    }

    double t0_, t1_;
    int columns_;
    int open_ = -1;
    Point min_{}, max_{}, pinned_{};
    bool hasPin_ = false, pinnedKept_ = false;
    double lo_ = 1e300, hi_ = -1e300;
    std::vector<Point> points_;
};

}  // namespace retime
