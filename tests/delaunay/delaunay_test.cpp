// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Delaunay3D: empty circumspheres by brute force, combinatorial consistency, hull and volume,
// Euler characteristic, duplicates, degenerate inputs and errors.
#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <map>
#include <set>

#include <sphocc/delaunay/delaunay.h>
#include <sphocc/delaunay/delaunay_internal.h>
#include <sphocc/delaunay/predicates.h>
#include <sphocc/math/rng.h>

#include "delaunay_check.h"

namespace sphocc {
namespace {

using namespace sphocc::dtest;

TEST(Delaunay3D, SingleTetrahedron) {
    const std::vector<Vec3d> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    auto d = Delaunay3D(p);
    ASSERT_TRUE(d.ok()) << d.error().Message();
    ASSERT_EQ(d->tets.size(), 1u);
    for (uint32_t nb : d->neighbours[0]) EXPECT_EQ(nb, kNoTet);
    EXPECT_EQ(CheckTetrahedralization(p, *d), 4u);
    EXPECT_DOUBLE_EQ(TotalVolume(p, *d), 1.0 / 6.0);
}

TEST(Delaunay3D, RandomPointsMatchBruteForceHull) {
    // In general position the hull faces are exactly the triples with all other points strictly
    // on one side; their volume (against an interior point) must equal the tets' total.
    const std::vector<Vec3d> p = RandomPoints(60, 7);
    auto d = Delaunay3D(p);
    ASSERT_TRUE(d.ok()) << d.error().Message();
    const size_t nHull = CheckTetrahedralization(p, *d);
    std::set<Tri> hull;
    Vec3d centroid(0.0);
    for (const Vec3d& q : p) centroid += q / double(p.size());
    double hullVolume = 0.0;
    const uint32_t n = uint32_t(p.size());
    for (uint32_t a = 0; a < n; ++a)
        for (uint32_t b = a + 1; b < n; ++b)
            for (uint32_t c = b + 1; c < n; ++c) {
                int pos = 0, neg = 0;
                for (uint32_t q = 0; q < n; ++q) {
                    if (q == a || q == b || q == c) continue;
                    const int o = Orient3D(p[a], p[b], p[c], p[q]);
                    pos += o > 0;
                    neg += o < 0;
                }
                if (pos == 0 || neg == 0) {
                    hull.insert({a, b, c});
                    hullVolume += std::fabs(Orient3DNaive(p[a], p[b], p[c], centroid)) / 6.0;
                }
            }
    EXPECT_EQ(hull.size(), nHull);
    std::set<Tri> delHull;
    for (size_t t = 0; t < d->tets.size(); ++t)
        for (int i = 0; i < 4; ++i)
            if (d->neighbours[t][i] == kNoTet) delHull.insert(FaceOf(d->tets[t], i));
    EXPECT_EQ(delHull, hull);
    EXPECT_NEAR(TotalVolume(p, *d), hullVolume, 1e-12);
}

TEST(Delaunay3D, RandomPointsLarger) {
    const std::vector<Vec3d> p = RandomPoints(1500, 11);
    auto d = Delaunay3D(p);
    ASSERT_TRUE(d.ok()) << d.error().Message();
    CheckTetrahedralization(p, *d);
    // Random points in the unit cube: about 6.5 tetrahedra per point.
    EXPECT_GT(d->tets.size(), 5 * p.size());
    EXPECT_LT(d->tets.size(), 7 * p.size());
}

TEST(Delaunay3D, RegularGrid) {
    // Every unit cube of the grid is cospherical: the worst case for the tie-breaking.
    const std::vector<Vec3d> p = Grid(6);
    auto d = Delaunay3D(p);
    ASSERT_TRUE(d.ok()) << d.error().Message();
    CheckTetrahedralization(p, *d);
    EXPECT_NEAR(TotalVolume(p, *d), 125.0, 1e-9);
}

TEST(Delaunay3D, CubeCorners) {
    std::vector<Vec3d> p = Grid(2);
    auto d = Delaunay3D(p);
    ASSERT_TRUE(d.ok()) << d.error().Message();
    CheckTetrahedralization(p, *d);
    EXPECT_TRUE(d->tets.size() == 5 || d->tets.size() == 6) << d->tets.size();
    EXPECT_NEAR(TotalVolume(p, *d), 1.0, 1e-12);
    p.push_back(Vec3d(0.5, 0.5, 0.5));  // the centre: 12 tetrahedra around it
    auto c = Delaunay3D(p);
    ASSERT_TRUE(c.ok()) << c.error().Message();
    CheckTetrahedralization(p, *c);
    EXPECT_EQ(c->tets.size(), 12u);
}

TEST(Delaunay3D, CosphericalLatticePoints) {
    // x^2 + y^2 + z^2 = 81: 102 points exactly on one sphere, many coplanar subsets on the hull.
    std::vector<Vec3d> p = LatticeSphere(81);
    ASSERT_EQ(p.size(), 102u);
    auto d = Delaunay3D(p);
    ASSERT_TRUE(d.ok()) << d.error().Message();
    CheckTetrahedralization(p, *d);
    p.push_back(Vec3d(0, 0, 0));
    auto c = Delaunay3D(p);
    ASSERT_TRUE(c.ok()) << c.error().Message();
    CheckTetrahedralization(p, *c);
    // With the centre, every tetrahedron is a cone from it over a hull face.
    size_t withCentre = 0;
    for (const auto& t : c->tets) withCentre += std::count(t.begin(), t.end(), 102u);
    EXPECT_EQ(withCentre, c->tets.size());
}

TEST(Delaunay3D, CavityWithManyBoundaryVertices) {
    // The centre inserted last (input order) into the 102 cospherical lattice points: its cavity
    // is every tetrahedron, with all 102 points on its boundary, beyond the local-id table of the
    // linking (63 vertices): the hash-table linking makes that star; every other insertion uses
    // the table.
    std::vector<Vec3d> p = LatticeSphere(81);
    p.push_back(Vec3d(0, 0, 0));
    detail::DelaunayStats stats;
    auto d = detail::Delaunay3DTuned(p, {.spatialSort = false}, {}, &stats);
    ASSERT_TRUE(d.ok()) << d.error().Message();
    EXPECT_GE(stats.hashLinked, 1u);
    EXPECT_LT(stats.hashLinked, 10u);
    CheckTetrahedralization(p, *d);
    auto sorted = Delaunay3D(p);
    ASSERT_TRUE(sorted.ok());
    EXPECT_EQ(TetSet(*d), TetSet(*sorted));
}

TEST(Delaunay3D, NearlyDegenerateInputs) {
    // Points on a unit sphere rounded to doubles (almost cospherical: the filters fail often),
    // and a grid jittered by a few ulps.
    std::vector<Vec3d> s;
    const int n = 200;
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z);
        const double phi = 2.399963229728653 * i;
        s.push_back(Vec3d(r * std::cos(phi), r * std::sin(phi), z));
    }
    auto d = Delaunay3D(s);
    ASSERT_TRUE(d.ok()) << d.error().Message();
    CheckTetrahedralization(s, *d);
    std::vector<Vec3d> g = Grid(6);
    Rng rng(6);
    for (Vec3d& q : g)
        for (int c = 0; c < 3; ++c) q[c] = q[c] + (double(rng.UniformInt(9)) - 4.0) * 0x1p-50;
    auto e = Delaunay3D(g);
    ASSERT_TRUE(e.ok()) << e.error().Message();
    CheckTetrahedralization(g, *e);
}

TEST(Delaunay3D, TwoConcentricLatticeSpheres) {
    std::vector<Vec3d> p = LatticeSphere(81);
    for (const Vec3d& q : LatticeSphere(25)) p.push_back(q);
    auto d = Delaunay3D(p);
    ASSERT_TRUE(d.ok()) << d.error().Message();
    CheckTetrahedralization(p, *d);
}

TEST(Delaunay3D, CubeFacesSampledOnGrid) {
    // The surface of [0, 6]^3 on the integer grid: coplanar and cospherical everywhere, nothing
    // inside; hull volume 216.
    std::vector<Vec3d> p;
    for (const Vec3d& q : Grid(7))
        if (q.x == 0 || q.x == 6 || q.y == 0 || q.y == 6 || q.z == 0 || q.z == 6) p.push_back(q);
    auto d = Delaunay3D(p);
    ASSERT_TRUE(d.ok()) << d.error().Message();
    CheckTetrahedralization(p, *d);
    EXPECT_NEAR(TotalVolume(p, *d), 216.0, 1e-9);
}

TEST(Delaunay3D, CoplanarSubsetsAndRandom) {
    // Random points plus a flat grid layer and a line of points: coplanar and collinear subsets.
    std::vector<Vec3d> p = RandomPoints(200, 3);
    for (int x = 0; x <= 8; ++x)
        for (int y = 0; y <= 8; ++y) p.push_back(Vec3d(x / 8.0, y / 8.0, 0.5));
    for (int k = 0; k <= 16; ++k) p.push_back(Vec3d(k / 16.0, 0.25, 0.75));
    auto d = Delaunay3D(p);
    ASSERT_TRUE(d.ok()) << d.error().Message();
    CheckTetrahedralization(p, *d);
}

TEST(Delaunay3D, InsertionOrderDoesNotMatter) {
    // The symbolic perturbation makes the result the unique Delaunay tetrahedralisation of the
    // perturbed points, whatever the order.
    for (const auto& p : {Grid(5), LatticeSphere(81), RandomPoints(300, 5)}) {
        auto a = Delaunay3D(p, {.spatialSort = true});
        auto b = Delaunay3D(p, {.spatialSort = false});
        std::vector<Vec3d> r(p.rbegin(), p.rend());
        auto c = Delaunay3D(r, {.spatialSort = false});
        ASSERT_TRUE(a.ok() && b.ok() && c.ok());
        EXPECT_EQ(TetSet(*a), TetSet(*b));
        // Map the reversed run's indices back.
        const uint32_t n = uint32_t(p.size());
        Tetrahedralization back = *c;
        for (auto& t : back.tets)
            for (uint32_t& v : t) v = n - 1 - v;
        EXPECT_EQ(TetSet(*a), TetSet(back));
    }
}

TEST(Delaunay3D, Duplicates) {
    // 150 distinct points, each appearing three times in scrambled order.
    const std::vector<Vec3d> base = RandomPoints(150, 9);
    std::vector<Vec3d> p;
    for (int k = 0; k < 3; ++k)
        for (size_t i = 0; i < base.size(); ++i) p.push_back(base[(i * 37 + size_t(k) * 11) % 150]);
    auto d = Delaunay3D(p);
    ASSERT_TRUE(d.ok()) << d.error().Message();
    EXPECT_EQ(d->nDuplicates, 300u);
    CheckTetrahedralization(p, *d);
    // Same tetrahedra as without the copies, up to the index map.
    auto ref = Delaunay3D(base);
    ASSERT_TRUE(ref.ok());
    EXPECT_EQ(d->tets.size(), ref->tets.size());
    // Duplicates of a grid (cospherical) too.
    std::vector<Vec3d> g = Grid(4);
    const std::vector<Vec3d> g0 = g;
    g.insert(g.end(), g0.begin(), g0.end());
    auto dg = Delaunay3D(g);
    ASSERT_TRUE(dg.ok()) << dg.error().Message();
    EXPECT_EQ(dg->nDuplicates, 64u);
    CheckTetrahedralization(g, *dg);
}

TEST(Delaunay3D, DuplicatesOfTheFirstPoints) {
    std::vector<Vec3d> p = {{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 1, 0},
                            {0, 0, 1}, {0, 1, 0}, {0, 0, 0}, {0, 0, 1}};
    auto d = Delaunay3D(p);
    ASSERT_TRUE(d.ok()) << d.error().Message();
    EXPECT_EQ(d->nDuplicates, 5u);
    EXPECT_EQ(d->tets.size(), 1u);
    CheckTetrahedralization(p, *d);
}

TEST(Delaunay3D, LargeAndSmallCoordinates) {
    // Far from the origin (differences inexact) and tiny scales: still exact.
    for (const Vec3d& offset : {Vec3d(0.0), Vec3d(1.0, 2.0, 3.0)}) {
        std::vector<Vec3d> p = Grid(4);
        const double scale = offset.x == 0.0 ? 1e-30 : 1e-9;
        for (Vec3d& q : p) q = q * scale + offset;
        auto d = Delaunay3D(p);
        ASSERT_TRUE(d.ok()) << d.error().Message();
        CheckTetrahedralization(p, *d);
    }
    std::vector<Vec3d> r = RandomPoints(200, 4);
    for (Vec3d& q : r) q = q * 1e30 - Vec3d(1e29);
    auto e = Delaunay3D(r);
    ASSERT_TRUE(e.ok()) << e.error().Message();
    CheckTetrahedralization(r, *e);
}

TEST(Delaunay3D, RandomDegenerateSmallSets) {
    // Many small sets drawn from a 3^3 or 4^3 lattice (duplicates, coplanar hull faces, points
    // coplanar with and on the circumcircle of hull faces), or a plane plus a few points off it:
    // the cases where a hull face and the sphere through it must agree.
    Rng rng(2024);
    int built = 0;
    for (int it = 0; it < 400; ++it) {
        std::vector<Vec3d> p;
        const int n = 4 + int(rng.UniformInt(40));
        const int side = it % 3 == 0 ? 4 : 3;
        for (int i = 0; i < n; ++i) {
            if (it % 5 == 4 && i >= 3) {
                // Mostly on the plane z = 1, a few points above or below.
                const double z = rng.UniformInt(6) == 0 ? double(rng.UniformInt(3)) : 1.0;
                p.push_back(Vec3d(rng.UniformInt(5), rng.UniformInt(5), z));
            } else {
                p.push_back(
                    Vec3d(rng.UniformInt(side), rng.UniformInt(side), rng.UniformInt(side)));
            }
        }
        auto d = Delaunay3D(p);
        if (!d.ok()) {
            // Only for truly degenerate sets: check by brute force that no 4 points span space.
            bool spans = false;
            for (size_t a = 0; a < p.size() && !spans; ++a)
                for (size_t b = 0; b < p.size() && !spans; ++b)
                    for (size_t c = 0; c < p.size() && !spans; ++c)
                        for (size_t e = 0; e < p.size() && !spans; ++e)
                            spans = Orient3D(p[a], p[b], p[c], p[e]) != 0;
            EXPECT_FALSE(spans) << "iteration " << it << ": " << d.error().Message();
            continue;
        }
        ++built;
        CheckTetrahedralization(p, *d);
        if (::testing::Test::HasFailure()) {
            ADD_FAILURE() << "iteration " << it;
            return;
        }
    }
    EXPECT_GT(built, 300);
}

TEST(Delaunay3D, WildMagnitudes) {
    // What a fuzzer would send: coordinates spread over the whole supported range (1e-40 .. 1e40),
    // random signs, zeros and repeats. Must be valid, not just not crash.
    Rng rng(77);
    for (int it = 0; it < 12; ++it) {
        std::vector<Vec3d> p;
        for (int i = 0; i < 40; ++i) {
            Vec3d q;
            for (int c = 0; c < 3; ++c) {
                const uint32_t kind = rng.UniformInt(8);
                const double mag = std::pow(10.0, -39.0 + 78.0 * rng.UniformD());
                q[c] = kind == 0 ? 0.0 : (kind < 4 ? -mag : mag);
            }
            p.push_back(q);
            if (rng.UniformInt(5) == 0) p.push_back(p[rng.UniformInt(uint32_t(p.size()))]);
        }
        auto d = Delaunay3D(p);
        ASSERT_TRUE(d.ok()) << d.error().Message();
        CheckTetrahedralization(p, *d);
        if (::testing::Test::HasFailure()) {
            ADD_FAILURE() << "iteration " << it;
            return;
        }
    }
}

TEST(Delaunay3D, DegenerateInputIsAnError) {
    auto expectError = [](const std::vector<Vec3d>& p, const std::string& needle) {
        auto d = Delaunay3D(p);
        ASSERT_FALSE(d.ok());
        EXPECT_NE(d.error().Message().find(needle), std::string::npos) << d.error().Message();
    };
    expectError({}, "fewer than four");
    expectError({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, "fewer than four");
    expectError({{1, 1, 1}, {1, 1, 1}, {1, 1, 1}, {1, 1, 1}, {1, 1, 1}}, "coincide");
    std::vector<Vec3d> line, plane;
    for (int i = 0; i < 20; ++i) line.push_back(Vec3d(i, 2 * i, 3 * i));
    expectError(line, "collinear");
    for (int i = 0; i < 10; ++i)
        for (int j = 0; j < 10; ++j) plane.push_back(Vec3d(i, j, i + j));
    expectError(plane, "coplanar");
    // Coplanar plus duplicates of the plane's points only.
    plane.insert(plane.end(), plane.begin(), plane.begin() + 5);
    expectError(plane, "coplanar");
}

TEST(Delaunay3D, BadCoordinatesAreAnError) {
    const double bad[] = {std::nan(""), INFINITY, -INFINITY, 1e300, -1e41, 1e-300, 4.9e-324};
    for (double b : bad) {
        std::vector<Vec3d> p = RandomPoints(10, 1);
        p[6].y = b;
        auto d = Delaunay3D(p);
        ASSERT_FALSE(d.ok()) << b;
        EXPECT_NE(d.error().Message().find("point 6"), std::string::npos) << d.error().Message();
    }
}

}  // namespace
}  // namespace sphocc
