#include <gtest/gtest.h>

#include <random>

#include "core/euler_unwrap.hpp"
#include "retime/impl/rotation.hpp"
#include "test_util.hpp"

using namespace retime;
using namespace retime::test;

namespace {

// Angle between rotations in radians (q ~ -q), independent of the library's angleBetween.
double angleRef(const Quat& a, const Quat& bIn) {
    long double d =
        (long double)a.x * bIn.x + (long double)a.y * bIn.y + (long double)a.z * bIn.z + (long double)a.w * bIn.w;
    long double s = d < 0 ? -1.0L : 1.0L, diff = 0, sum = 0;
    for (int i = 0; i < 4; ++i) {
        long double x = a[i], y = s * bIn[i];
        diff += (x - y) * (x - y);
        sum += (x + y) * (x + y);
    }
    return double(4.0L * std::atan2(std::sqrt(diff), std::sqrt(sum)));
}

TEST(Slerp, ConstantSpeedAboutFixedAxis) {
    glm::dvec3 axis = glm::normalize(glm::dvec3(1, 2, 3));
    Quat a = fromAxisAngle(axis, 0.3), b = fromAxisAngle(axis, 2.1);
    for (int i = 0; i <= 20; ++i) {
        double u = i / 20.0;
        Quat expect = fromAxisAngle(axis, 0.3 + u * 1.8);
        EXPECT_LT(angleRef(slerp(a, b, u), expect), 1e-14) << u;
    }
}

TEST(Slerp, TakesShortArcWhenSignsOppose) {
    Quat a = fromAxisAngle({0, 0, 1}, 0.0), b = fromAxisAngle({0, 0, 1}, M_PI / 2);
    Quat mid = slerp(a, -b, 0.5);
    EXPECT_LT(angleRef(mid, fromAxisAngle({0, 0, 1}, M_PI / 4)), 1e-14);
    EXPECT_NEAR(glm::length(mid), 1.0, 1e-15);
}

TEST(Slerp, StepsOf179And181Degrees) {
    // 181 degrees one way is 179 degrees the other: the midpoint lies on the short side.
    glm::dvec3 z(0, 0, 1);
    for (double deg : {179.0, 181.0}) {
        Quat a(1, 0, 0, 0), b = fromAxisAngle(z, deg * M_PI / 180);
        double shortArc = deg < 180 ? deg : deg - 360;
        Quat expect = fromAxisAngle(z, shortArc / 2 * M_PI / 180);
        EXPECT_LT(angleRef(slerp(a, b, 0.5), expect), 1e-12) << deg;
    }
}

TEST(Slerp, IdenticalAndNearlyIdenticalKeys) {
    Quat a = fromAxisAngle(glm::normalize(glm::dvec3(1, 1, 0)), 1.0);
    for (double u : {0.0, 0.25, 1.0}) EXPECT_LT(angleRef(slerp(a, a, u), a), 1e-15);
    // Tiny arcs, and just below and above the switch from the series to trigonometry (a turn of twice
    // acos(1 - kSeriesReach)), compared with the analytic rotation.
    glm::dvec3 axis(0, 1, 0);
    const double turn = 2.0 * std::acos(1.0 - kSeriesReach);
    for (double angle : {1e-9, 1e-4, turn * 0.999, turn * 1.001, 2.5}) {
        Quat b = fromAxisAngle(axis, 1.0 + angle);
        Quat c = fromAxisAngle(axis, 1.0);
        for (double u : {0.2, 0.5, 0.77})
            EXPECT_LT(angleRef(slerp(c, b, u), fromAxisAngle(axis, 1.0 + u * angle)), 2e-15) << angle << " " << u;
    }
}

// Against slerp in long double from its definition, over arcs from 1e-8 rad to a half turn on both
// sides of the series' reach, and on the widest arcs each series length serves (1 - cos(theta) just
// below 5e-4, 5e-3 and kSeriesReach): the evaluation paths are exact to double precision.
TEST(Slerp, MatchesLongDoubleDefinitionOnEveryArcWidth) {
    std::mt19937 rng(11);
    double worst = 0.0;
    std::vector<double> turns;
    for (int i = 0; i < 400; ++i) turns.push_back(std::pow(10.0, -8.0 + 8.5 * (i / 399.0)));  // 1e-8 .. ~3.16 rad
    for (double reach : {5e-4, 5e-3, kSeriesReach})
        for (double f : {1.0 - 1e-9, 1.0 + 1e-9}) turns.push_back(2.0 * std::acos(1.0 - reach) * f);
    for (const double turn : turns) {
        if (turn >= M_PI) continue;
        const Quat a = randomQuat(rng);
        const glm::dvec3 axis = glm::normalize(glm::dvec3(randomQuat(rng).x, randomQuat(rng).y, randomQuat(rng).z));
        const Quat b = fromAxisAngle(axis, turn) * a;
        for (double u : {0.0, 0.1, 0.37, 0.5, 0.83, 1.0}) {
            long double th = (long double)turn / 2, s = std::sin(th);
            long double wa = std::sin((1 - u) * th) / s, wb = std::sin(u * th) / s;
            Quat ref(double(wa * a.w + wb * b.w), double(wa * a.x + wb * b.x), double(wa * a.y + wb * b.y),
                     double(wa * a.z + wb * b.z));
            worst = std::max(worst, angleRef(slerp(a, b, u), ref));
        }
    }
    EXPECT_LT(worst, 4e-15);
}

TEST(Slerp, EndpointsExact) {
    std::mt19937 rng(7);
    for (int i = 0; i < 100; ++i) {
        Quat a = randomQuat(rng), b = randomQuat(rng);
        EXPECT_LT(angleRef(slerp(a, b, 0.0), a), 1e-7);
        EXPECT_LT(angleRef(slerp(a, b, 1.0), b), 1e-7);
    }
}

TEST(Matrix, HalfTurnAboutEveryAxis) {
    for (glm::dvec3 axis : {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1),
                            glm::normalize(glm::dvec3(1, 1, 0)), glm::normalize(glm::dvec3(1, -1, 1))}) {
        Quat q = fromAxisAngle(axis, M_PI);
        Quat back = fromMatrix(toMatrix3(q));
        EXPECT_LT(angleRef(q, back), 1e-7) << axis.x << axis.y << axis.z;
        EXPECT_NEAR(glm::length(back), 1.0, 1e-12);
    }
}

TEST(Matrix, RoundTripsRandomRotations) {
    std::mt19937 rng(11);
    for (int i = 0; i < 2000; ++i) {
        Quat q = randomQuat(rng);
        EXPECT_LT(angleRef(q, fromMatrix(toMatrix3(q))), 1e-6);
        EXPECT_LT(angleRef(q, fromMatrix(toMatrix4(q))), 1e-6);
    }
}

TEST(Matrix, ReorthonormalizesSkewedInput) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> noise(-1e-4, 1e-4);
    for (int i = 0; i < 200; ++i) {
        Quat q = randomQuat(rng);
        glm::dmat3 m = toMatrix3(q);
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 3; ++r) m[c][r] += noise(rng);
        Quat back = fromMatrix(m);
        EXPECT_NEAR(glm::length(back), 1.0, 1e-12);
        EXPECT_LT(degrees(angleRef(q, back)), 0.05);
    }
    // A uniformly scaled rotation gives the rotation itself.
    Quat q = fromAxisAngle({0, 1, 0}, 2.5);
    EXPECT_LT(angleRef(q, fromMatrix(toMatrix3(q) * 3.0)), 1e-9);
    EXPECT_THROW(fromMatrix(glm::dmat3(-1.0)), std::invalid_argument);
}

TEST(AxisAngle, RobustNearZeroAndHalfTurn) {
    for (double angle : {0.0, 1e-10, 1e-6, 0.5, M_PI - 1e-9, M_PI}) {
        glm::dvec3 axis = glm::normalize(glm::dvec3(0.3, -0.4, 0.5));
        AxisAngle aa = toAxisAngle(fromAxisAngle(axis, angle));
        EXPECT_NEAR(aa.angle, angle, 1e-12) << angle;
        if (angle > 1e-9) EXPECT_LT(glm::length(aa.axis - axis), 1e-6) << angle;
    }
    // -q is the same rotation: the angle stays in [0, pi].
    AxisAngle aa = toAxisAngle(-fromAxisAngle({1, 0, 0}, 0.5));
    EXPECT_NEAR(aa.angle, 0.5, 1e-14);
    EXPECT_NEAR(aa.axis.x, 1.0, 1e-14);
}

TEST(AxisAngle, RoundTripsRandomRotations) {
    std::mt19937 rng(5);
    for (int i = 0; i < 2000; ++i) {
        Quat q = randomQuat(rng);
        AxisAngle aa = toAxisAngle(q);
        EXPECT_LT(angleRef(q, fromAxisAngle(aa.axis, aa.angle)), 1e-6);
    }
}

const EulerOrder kOrders[] = {EulerOrder::XYZ, EulerOrder::XZY, EulerOrder::YXZ,
                              EulerOrder::YZX, EulerOrder::ZXY, EulerOrder::ZYX};

TEST(Euler, IntrinsicConventionMatchesMatrixProduct) {
    // XYZ intrinsic: R = Rx(a) Ry(b) Rz(c); the Z rotation is applied to a vector first.
    std::array<double, 3> ang{0.3, -0.7, 1.1};
    Quat q = fromEuler(ang, EulerOrder::XYZ);
    glm::dmat3 expect = toMatrix3(fromAxisAngle({1, 0, 0}, 0.3)) * toMatrix3(fromAxisAngle({0, 1, 0}, -0.7)) *
                        toMatrix3(fromAxisAngle({0, 0, 1}, 1.1));
    glm::dmat3 got = toMatrix3(q);
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) EXPECT_NEAR(got[c][r], expect[c][r], 1e-14);
    Euler e = toEuler(q, EulerOrder::XYZ);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(e.angles[i], ang[i], 1e-12);
    EXPECT_FALSE(e.gimbalLock);
}

TEST(Euler, RoundTripsRandomRotationsInEveryOrder) {
    std::mt19937 rng(13);
    for (EulerOrder order : kOrders)
        for (int i = 0; i < 1000; ++i) {
            Quat q = randomQuat(rng);
            Euler e = toEuler(q, order);
            EXPECT_LE(std::abs(e.angles[1]), M_PI / 2 + 1e-12);
            EXPECT_LT(angleRef(q, fromEuler(e.angles, order)), 1e-6) << toString(order);
        }
}

TEST(Euler, GimbalLockPoses) {
    for (EulerOrder order : kOrders)
        for (double mid : {M_PI / 2, -M_PI / 2})
            for (double first : {0.0, 0.4, -2.0}) {
                Quat q = fromEuler({first, mid, 0.9}, order);
                Euler e = toEuler(q, order);
                EXPECT_TRUE(e.gimbalLock) << toString(order);
                EXPECT_EQ(e.angles[2], 0.0);
                EXPECT_NEAR(e.angles[1], mid, 1e-6);
                EXPECT_LT(angleRef(q, fromEuler(e.angles, order)), 1e-6) << toString(order) << " " << first;
            }
}

// A rotation sampled along a path, each triple taken nearest the one before, as a table's rows are.
std::vector<std::array<double, 3>> unwrapped(const std::vector<Quat>& path, EulerOrder order) {
    std::vector<std::array<double, 3>> rows;
    for (const Quat& q : path) {
        const Euler e = toEuler(q, order);
        rows.push_back(rows.empty() ? e.angles : nearestEuler(q, e, order, rows.back()));
    }
    return rows;
}

TEST(EulerUnwrap, TurnsPastAHalfTurnWithoutJumping) {
    for (EulerOrder order : kOrders) {
        // three whole turns about the first axis, then the last, in small steps
        std::vector<Quat> path;
        for (int k = 0; k <= 600; ++k) path.push_back(fromEuler({k * 0.0314159, 0.2, 0.1}, order));
        for (int k = 0; k <= 600; ++k) path.push_back(fromEuler({600 * 0.0314159, 0.2, 0.1 - k * 0.0314159}, order));
        const auto rows = unwrapped(path, order);
        for (std::size_t k = 0; k < rows.size(); ++k) {
            EXPECT_LT(angleRef(path[k], fromEuler(rows[k], order)), 1e-9) << toString(order) << " row " << k;
            if (k)
                for (int i = 0; i < 3; ++i)
                    EXPECT_LT(std::abs(rows[k][i] - rows[k - 1][i]), 0.04) << toString(order) << " row " << k;
        }
        EXPECT_NEAR(rows[600][0], 600 * 0.0314159, 1e-9) << "the first angle counts its turns";
        EXPECT_NEAR(rows.back()[2], 0.1 - 600 * 0.0314159, 1e-9);
    }
}

TEST(EulerUnwrap, GoesThroughTheMiddleAnglesQuarterTurn) {
    // The middle angle past 90 degrees: toEuler folds it back and turns the others by half a turn; the
    // unwrapped rows keep going.
    for (EulerOrder order : kOrders) {
        std::vector<Quat> path;
        for (int k = 0; k <= 200; ++k) path.push_back(fromEuler({0.3, 1.0 + k * 0.0052, -0.4}, order));
        const auto rows = unwrapped(path, order);
        for (std::size_t k = 0; k < rows.size(); ++k) {
            // near the quarter turn toEuler's own triple is within 1e-7 of the rotation
            EXPECT_LT(angleRef(path[k], fromEuler(rows[k], order)), 1e-6) << toString(order) << " row " << k;
            if (k)
                for (int i = 0; i < 3; ++i)
                    EXPECT_LT(std::abs(rows[k][i] - rows[k - 1][i]), 0.02) << toString(order) << " row " << k;
        }
        EXPECT_NEAR(rows.back()[1], 1.0 + 200 * 0.0052, 1e-9);
    }
}

TEST(EulerUnwrap, KeepsToEulersTripleOnATieAndAtGimbalLock) {
    // (0, 0, 0) and (pi, pi, pi) are equally far from (pi/2, pi/2, pi/2): rounding must not pick the other
    const Quat identity(1, 0, 0, 0);
    const auto tie =
        nearestEuler(identity, toEuler(identity, EulerOrder::XYZ), EulerOrder::XYZ, {M_PI / 2, M_PI / 2, M_PI / 2});
    for (double a : tie) EXPECT_NEAR(a, 0.0, 1e-15);
    // within 1e-7 of gimbal lock toEuler's triple is not exactly the rotation, and neither is its twin:
    // the rows stay on toEuler's, even beside a reference at the twin
    for (EulerOrder order : kOrders) {
        const Quat q = fromEuler({0.4, M_PI / 2 - 3e-8, 0.9}, order);
        const Euler e = toEuler(q, order);
        ASSERT_TRUE(e.gimbalLock);
        const std::array<double, 3> twin = {e.angles[0] + M_PI, M_PI - e.angles[1], e.angles[2] + M_PI};
        const auto got = nearestEuler(q, e, order, twin);
        for (int i = 0; i < 3; ++i)
            EXPECT_NEAR(std::remainder(got[i] - e.angles[i], 2 * M_PI), 0.0, 1e-12) << toString(order);
    }
}

TEST(Order, GltfXYZWAgainstGlmWXYZ) {
    float xyzw[4] = {0.1f, 0.2f, 0.3f, 0.9f};
    Quat q = fromXYZW(xyzw);
    EXPECT_FLOAT_EQ(float(q.w), 0.9f);
    EXPECT_FLOAT_EQ(float(q.x), 0.1f);
    float back[4];
    toXYZW(q, back);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(back[i], xyzw[i]);
}

}  // namespace
