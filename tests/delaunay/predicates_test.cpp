// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Exact predicates: signs against exact integer arithmetic, exact zeros where plain doubles fail,
// the symbolic perturbation's consistency.
#include <cmath>
#include <gtest/gtest.h>
#include <vector>

#include <sphocc/delaunay/predicates.h>
#include <sphocc/math/rng.h>

namespace sphocc {
namespace {

using I128 = __int128;

int SignOf(I128 v) { return v > 0 ? 1 : (v < 0 ? -1 : 0); }

// Our Orient3D determinant det[b - a; c - a; d - a] in exact integers.
I128 Det3(I128 a0, I128 a1, I128 a2, I128 b0, I128 b1, I128 b2, I128 c0, I128 c1, I128 c2) {
    return a0 * (b1 * c2 - b2 * c1) - a1 * (b0 * c2 - b2 * c0) + a2 * (b0 * c1 - b1 * c0);
}
int OrientInt(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d) {
    auto D = [&](const Vec3d& p, int k) { return I128(int64_t(p[k])) - I128(int64_t(a[k])); };
    return SignOf(
        Det3(D(b, 0), D(b, 1), D(b, 2), D(c, 0), D(c, 1), D(c, 2), D(d, 0), D(d, 1), D(d, 2)));
}
// InSphere in exact integers: for positive abcd, +1 when e is inside (checked on a unit example).
int InSphereInt(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d, const Vec3d& e) {
    const Vec3d* p[4] = {&a, &b, &c, &d};
    I128 q[4][3];
    for (int i = 0; i < 4; ++i)
        for (int k = 0; k < 3; ++k) q[i][k] = I128(int64_t((*p[i])[k])) - I128(int64_t(e[k]));
    I128 det = 0;
    for (int i = 0; i < 4; ++i) {
        int o[3], m = 0;
        for (int k = 0; k < 4; ++k)
            if (k != i) o[m++] = k;
        const I128 minor = Det3(q[o[0]][0], q[o[0]][1], q[o[0]][2], q[o[1]][0], q[o[1]][1],
                                q[o[1]][2], q[o[2]][0], q[o[2]][1], q[o[2]][2]);
        const I128 lift = q[i][0] * q[i][0] + q[i][1] * q[i][1] + q[i][2] * q[i][2];
        det += (i % 2 == 0 ? -1 : 1) * lift * minor;
    }
    // det is the 4x4 [q | lift] determinant expanded along the lift column (Shewchuk's
    // insphere); ours is its negation.
    return -SignOf(det);
}

TEST(Predicates, UnitConventions) {
    const Vec3d o(0, 0, 0), x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
    EXPECT_EQ(Orient3D(o, x, y, z), 1);
    EXPECT_EQ(Orient3D(o, y, x, z), -1);
    EXPECT_EQ(Orient3D(o, x, y, Vec3d(3, 7, 0)), 0);
    EXPECT_EQ(InSphere(o, x, y, z, Vec3d(0.25, 0.25, 0.25)), 1);
    EXPECT_EQ(InSphere(o, x, y, z, Vec3d(5, 5, 5)), -1);
    EXPECT_EQ(InSphere(o, x, y, z, Vec3d(1, 1, 1)), 0);  // the cube's far corner: cospherical
    EXPECT_EQ(InSphere(o, y, x, z, Vec3d(0.25, 0.25, 0.25)), -1);  // sign flips with orientation
    EXPECT_EQ(InSphereInt(o, x * 2.0, y * 2.0, z * 2.0, Vec3d(0, 0, 1)), 1);
    EXPECT_EQ(InSphereInt(o, x * 2.0, y * 2.0, z * 2.0, Vec3d(0, 0, 3)), -1);
}

TEST(Predicates, AgreeWithIntegerArithmetic) {
    // Small integer coordinates with offsets that make many configurations degenerate.
    Rng rng(42);
    auto rnd = [&](int range) {
        return double(int(rng.UniformInt(uint32_t(2 * range + 1))) - range);
    };
    int zeros = 0;
    for (int it = 0; it < 20000; ++it) {
        const int range = it % 2 ? 3 : 1 << 18;
        Vec3d p[5];
        for (auto& q : p) q = Vec3d(rnd(range), rnd(range), rnd(range));
        const int o = OrientInt(p[0], p[1], p[2], p[3]);
        ASSERT_EQ(Orient3D(p[0], p[1], p[2], p[3]), o);
        ASSERT_EQ(Orient3DExact(p[0], p[1], p[2], p[3]), o);
        const int s = InSphereInt(p[0], p[1], p[2], p[3], p[4]);
        ASSERT_EQ(InSphere(p[0], p[1], p[2], p[3], p[4]), s);
        ASSERT_EQ(InSphereExact(p[0], p[1], p[2], p[3], p[4]), s);
        zeros += s == 0;
    }
    EXPECT_GT(zeros, 100);  // the small range really produced degenerate cases
}

TEST(Predicates, ExactWhereDoublesFail) {
    // Points on the plane x + y + z = 1 far from the origin, with coordinates whose differences
    // and products round: the plain evaluation is noisy, the exact one is exactly 0.
    const double big = 1 << 26;
    int naiveNonZero = 0;
    Rng rng(3);
    for (int it = 0; it < 2000; ++it) {
        Vec3d p[4];
        for (auto& q : p) {
            const double u = std::floor(rng.UniformD() * big) * 0.125 + big;
            const double v = std::floor(rng.UniformD() * big) * 0.0625 - big;
            q = Vec3d(u, v, 1.0 - u - v);  // exact: all values are multiples of 1/16 below 2^30
        }
        ASSERT_EQ(Orient3D(p[0], p[1], p[2], p[3]), 0);
        naiveNonZero += Orient3DNaive(p[0], p[1], p[2], p[3]) != 0.0;
    }
    EXPECT_GT(naiveNonZero, 0);
}

TEST(Predicates, RawExpansionPath) {
    // Coordinates of mixed magnitude make the coordinate differences inexact, forcing the raw
    // determinant expansion. (1) signs agree with plain doubles where these are far from zero;
    Rng rng(5);
    int checked = 0;
    for (int it = 0; it < 5000; ++it) {
        Vec3d p[5];
        for (auto& q : p) q = Vec3d(rng.UniformD(), rng.UniformD() * 1e-3, rng.UniformD() + 1e-9);
        const double o = Orient3DNaive(p[0], p[1], p[2], p[3]);
        if (std::fabs(o) > 1e-12) {
            ASSERT_EQ(Orient3DExact(p[0], p[1], p[2], p[3]), o > 0 ? 1 : -1);
        }
        const double s = InSphereNaive(p[0], p[1], p[2], p[3], p[4]);
        if (std::fabs(s) > 1e-12) {
            ASSERT_EQ(InSphereExact(p[0], p[1], p[2], p[3], p[4]), s > 0 ? 1 : -1);
            ++checked;
        }
    }
    EXPECT_GT(checked, 1000);
    // (2) five exactly cospherical points with inexact differences: a and c reflected through
    // z = 0 lie on every sphere through a, b = refl(a) with its centre on z = 0.
    for (int it = 0; it < 200; ++it) {
        const Vec3d a(1e10 + rng.UniformD(), rng.UniformD() * 1e-7, 0.3 + rng.UniformD());
        const Vec3d b(a.x, a.y, -a.z);
        const Vec3d c(rng.UniformD() * 1e5, 3.0 + rng.UniformD(), 1e-3 * rng.UniformD());
        const Vec3d e(c.x, c.y, -c.z);
        const Vec3d d(rng.UniformD(), 1e8 * rng.UniformD(), 7.0 * rng.UniformD());
        ASSERT_EQ(InSphereExact(a, b, c, d, e), 0);
        ASSERT_EQ(InSphere(a, b, c, d, e), 0);
        ASSERT_NE(InSphereSoS(a, b, c, d, e), 0);
    }
}

// Nearly cospherical inputs: the adaptive stages behind the stage-A filter (a double-double
// evaluation with an error bound, Shewchuk's stage C) must give the exact sign every time.
TEST(Predicates, AdaptiveStagesAgreeWithExact) {
    constexpr int kN = 3000;
    std::vector<Vec3d> fib(kN);
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < kN; ++i) {
        const double z = 1.0 - 2.0 * (i + 0.5) / kN;
        const double r = std::sqrt(1.0 - z * z);
        fib[i] = Vec3d(r * std::cos(golden * i), r * std::sin(golden * i), z);
    }
    auto exactDiffs = [](const Vec3d* p) {
        for (int k = 0; k < 4; ++k)
            for (int c = 0; c < 3; ++c) {
                const double x = p[k][c] - p[4][c];
                if (x + p[4][c] != p[k][c] || p[k][c] - x != p[4][c]) return false;
            }
        return true;
    };
    Rng rng(11);
    int nExact = 0, nInexact = 0, nFilterFails = 0;
    const double scales[] = {1.0, 1e-38, 1e38, 3.0};
    const double shifts[] = {0.0, 0.0, 0.0, 1.0 / 3.0};
    for (int it = 0; it < 40000; ++it) {
        // Five neighbours on the sphere: nearby indices and the adjacent spiral turns (~sqrt(N)
        // apart), scaled and shifted (the shift rounds, making the differences inexact).
        const int i = 60 + int(rng.UniformInt(kN - 120));
        const int offs[] = {0, 1, 2, 21, 34, 55, -21, -34, -1, 13, -13};
        Vec3d p[5];
        const double sc = scales[it % 4], sh = shifts[it % 4];
        for (int k = 0; k < 5; ++k) {
            const Vec3d& q = fib[i + offs[rng.UniformInt(11)]];
            p[k] = Vec3d(q.x * sc + sh, q.y * sc + sh, q.z * sc + sh);
        }
        if (Orient3D(p[0], p[1], p[2], p[3]) == 0) continue;
        const int s = InSphereExact(p[0], p[1], p[2], p[3], p[4]);
        ASSERT_EQ(InSphereAdaptive(p[0], p[1], p[2], p[3], p[4]), s) << it;
        ASSERT_EQ(InSphere(p[0], p[1], p[2], p[3], p[4]), s) << it;
        (exactDiffs(p) ? nExact : nInexact) += 1;
        const double naive = InSphereNaive(p[0], p[1], p[2], p[3], p[4]);
        nFilterFails += naive == 0.0 || (naive > 0) != (s > 0) ||
                        std::fabs(naive) < 1e-13 * sc * sc * sc * sc * sc;
    }
    EXPECT_GT(nExact, 2000);
    EXPECT_GT(nInexact, 2000);
    EXPECT_GT(nFilterFails, 1000);  // many of them are beyond a plain double evaluation
    // Exactly cospherical (reflection through z = 0, see RawExpansionPath) and one ulp off.
    for (int it = 0; it < 2000; ++it) {
        const double sc = it % 2 ? 1.0 : 1e-20;
        const Vec3d a = fib[rng.UniformInt(kN)] * sc, c = fib[rng.UniformInt(kN)] * sc;
        const Vec3d d = fib[rng.UniformInt(kN)] * sc;
        const Vec3d b(a.x, a.y, -a.z), e(c.x, c.y, -c.z);
        if (Orient3D(a, b, c, d) == 0) continue;
        ASSERT_EQ(InSphereAdaptive(a, b, c, d, e), 0);
        const Vec3d e1(e.x, e.y, std::nextafter(e.z, it % 4 < 2 ? 2.0 : -2.0));
        const Vec3d e2(std::nextafter(e.x, 2.0), e.y, e.z);
        for (const Vec3d& q : {e1, e2}) {
            const int s = InSphereExact(a, b, c, d, q);
            ASSERT_EQ(InSphereAdaptive(a, b, c, d, q), s);
            ASSERT_EQ(InSphere(a, b, c, d, q), s);
        }
    }
    // General position: the adaptive stages alone agree with the exact sign.
    for (int it = 0; it < 5000; ++it) {
        Vec3d p[5];
        for (auto& q : p) q = Vec3d(rng.UniformD(), rng.UniformD(), rng.UniformD() * 1e-6);
        ASSERT_EQ(InSphereAdaptive(p[0], p[1], p[2], p[3], p[4]),
                  InSphereExact(p[0], p[1], p[2], p[3], p[4]));
    }
}

TEST(Predicates, SymbolicPerturbationIsConsistent) {
    // For 5 cospherical points in convex position, SoS must pick one of the two triangulations:
    // of the two tets on either side of any inner face, exactly the right ones see the fifth
    // point outside. Check the defining property: the result depends only on the point set,
    // not on the argument order (each permutation normalised by orientation).
    const Vec3d p[5] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
    int perm[5] = {0, 1, 2, 3, 4};
    // sign(abcd) * SoS(a, b, c, d; e) for each choice of e, over all orders of the other four.
    for (int e = 0; e < 5; ++e) {
        int ref = 0;
        int idx[4], m = 0;
        for (int k = 0; k < 5; ++k)
            if (k != e) idx[m++] = k;
        std::sort(idx, idx + 4);
        do {
            const Vec3d &a = p[idx[0]], &b = p[idx[1]], &c = p[idx[2]], &d = p[idx[3]];
            const int o = Orient3D(a, b, c, d);
            if (o == 0) continue;
            const int s = o * InSphereSoS(a, b, c, d, p[e]);
            ASSERT_NE(s, 0);
            if (ref == 0) ref = s;
            ASSERT_EQ(s, ref) << "e = " << e;
        } while (std::next_permutation(idx, idx + 4));
    }
    (void)perm;
}

TEST(Predicates, ExactDifferencesBeyondTheIntegerPath) {
    // Integer coordinates up to 2^40: differences exact but too wide for the 128-bit integer
    // shortcut, so the expansion arithmetic on differences decides. Exact zeros by construction
    // (reflection through z = 0 keeps a sphere centred on that plane; a plane x + y + z = K),
    // signs against plain doubles where those are far from zero.
    Rng rng(8);
    auto big = [&] { return std::floor(rng.UniformD() * 0x1p40) - 0x1p39; };
    int signs = 0;
    for (int it = 0; it < 500; ++it) {
        const Vec3d a(big(), big(), big()), c(big(), big(), big()), d(big(), big(), big());
        const Vec3d b(a.x, a.y, -a.z), e(c.x, c.y, -c.z);
        ASSERT_EQ(InSphereExact(a, b, c, d, e), 0);
        ASSERT_EQ(InSphere(a, b, c, d, e), 0);
        Vec3d p[4];
        for (auto& q : p) {
            const double u = big(), v = big();
            q = Vec3d(u, v, 0x1p41 - u - v);
        }
        ASSERT_EQ(Orient3DExact(p[0], p[1], p[2], p[3]), 0);
        ASSERT_EQ(Orient3D(p[0], p[1], p[2], p[3]), 0);
        const Vec3d f(big(), big(), big());
        const double o = Orient3DNaive(a, c, d, f);
        if (std::fabs(o) > 1e30) {
            ASSERT_EQ(Orient3DExact(a, c, d, f), o > 0 ? 1 : -1);
            ++signs;
        }
    }
    EXPECT_GT(signs, 100);
    // In-sphere signs: e moved off the sphere along z by a whole unit changes the exact sign the
    // same way for every configuration: inside when it moves towards the centre's plane.
    for (int it = 0; it < 200; ++it) {
        const Vec3d a(big(), big(), big()), c(big(), big(), big()), d(big(), big(), big());
        const Vec3d b(a.x, a.y, -a.z);
        if (std::fabs(c.z) < 4.0) continue;
        const double towards = c.z > 0 ? 1.0 : -1.0;  // e = refl(c) has z = -c.z
        const Vec3d eIn(c.x, c.y, -c.z + towards), eOut(c.x, c.y, -c.z - towards);
        const int o = Orient3D(a, b, c, d);
        if (o == 0) continue;
        ASSERT_EQ(o * InSphereExact(a, b, c, d, eIn), 1);
        ASSERT_EQ(o * InSphereExact(a, b, c, d, eOut), -1);
    }
}

TEST(Predicates, CollinearAndCoordinateRange) {
    EXPECT_TRUE(Collinear({0, 0, 0}, {1, 2, 3}, {2, 4, 6}));
    EXPECT_TRUE(Collinear({1, 1, 1}, {1, 1, 1}, {5, 0, 2}));
    EXPECT_FALSE(Collinear({0, 0, 0}, {1, 2, 3}, {2, 4, 6.000000000000001}));
    EXPECT_TRUE(PredicateCoordinateOk(0.0));
    EXPECT_TRUE(PredicateCoordinateOk(-1e40));
    EXPECT_FALSE(PredicateCoordinateOk(1e41));
    EXPECT_FALSE(PredicateCoordinateOk(1e-41));
    EXPECT_FALSE(PredicateCoordinateOk(std::nan("")));
}

}  // namespace
}  // namespace sphocc
