// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Mesh preparation: orientation repair, hole capping, BVH distance and winding number.
#include <cmath>
#include <gtest/gtest.h>
#include <limits>

#include <sphocc/math/rng.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/spheres/mesh_prep.h>

namespace sphocc {
namespace {

// A cube whose every triangle references its own copy of the vertices (STL-like).
TriangleMesh Unwelded(const TriangleMesh& m) {
    TriangleMesh out;
    for (const auto& t : m.triangles) {
        uint32_t base = uint32_t(out.positions.size());
        for (int k = 0; k < 3; ++k) out.positions.push_back(m.positions[t[k]]);
        out.triangles.push_back({base, base + 1, base + 2});
    }
    return out;
}

TEST(OrientOutward, RepairsFlippedTrianglesAndInsideOutMeshes) {
    TriangleMesh cube = Cube(3);
    const double volume = SignedVolume(cube);
    ASSERT_NEAR(volume, 1.0, 1e-5);
    // Flip every third triangle, then the whole mesh.
    TriangleMesh broken = cube;
    for (size_t t = 0; t < broken.triangles.size(); t += 3) {
        std::swap(broken.triangles[t][1], broken.triangles[t][2]);
    }
    for (bool insideOut : {false, true}) {
        if (insideOut) {
            for (auto& t : broken.triangles) std::swap(t[1], t[2]);
        }
        OrientationReport rep;
        TriangleMesh fixed = OrientOutward(broken, &rep);
        EXPECT_TRUE(rep.Closed());
        EXPECT_EQ(rep.nComponents, 1u);
        EXPECT_EQ(rep.nConflicts, 0u);
        EXPECT_GT(rep.nFlipped, 0u);
        EXPECT_NEAR(SignedVolume(fixed), volume, 1e-5);
        // Every triangle's winding now agrees with the original outward cube.
        for (size_t t = 0; t < cube.triangles.size(); ++t) {
            Vec3f n0 = Normalize(cube.GeometricNormal(t)), n1 = Normalize(fixed.GeometricNormal(t));
            EXPECT_GT(Dot(n0, n1), 0.99f) << t;
        }
    }
}

TEST(OrientOutward, WeldsUnweldedInput) {
    TriangleMesh soup = Unwelded(UvSphere(8, 16));
    for (size_t t = 0; t < soup.triangles.size(); t += 2) {
        std::swap(soup.triangles[t][1], soup.triangles[t][2]);
    }
    OrientationReport rep;
    TriangleMesh fixed = OrientOutward(soup, &rep);
    EXPECT_GT(rep.nWelded, 0u);
    EXPECT_EQ(rep.nBoundaryEdges, 0u);
    EXPECT_GT(SignedVolume(fixed), 0.0);
}

TEST(CapHoles, ClosesAnOpenCube) {
    TriangleMesh cube = Cube(2);
    // Drop the faces whose normal points +y (one face of the cube: 8 triangles).
    TriangleMesh open = cube;
    open.triangles.clear();
    for (size_t t = 0; t < cube.triangles.size(); ++t) {
        Vec3f n = Normalize(cube.GeometricNormal(t));
        if (n.y < 0.9f) open.triangles.push_back(cube.triangles[t]);
    }
    ASSERT_EQ(open.triangles.size(), cube.triangles.size() - 8);
    OrientationReport rep;
    TriangleMesh oriented = OrientOutward(open, &rep);
    EXPECT_FALSE(rep.Closed());
    EXPECT_EQ(rep.nBoundaryEdges, 8u);
    size_t nHoles = 0;
    TriangleMesh capped = CapHoles(oriented, &nHoles);
    EXPECT_EQ(nHoles, 1u);
    OrientationReport rep2;
    TriangleMesh again = OrientOutward(capped, &rep2);
    EXPECT_TRUE(rep2.Closed());
    EXPECT_EQ(rep2.nFlipped, 0u);  // the cap was wound to match
    EXPECT_NEAR(SignedVolume(capped), 1.0, 1e-5);
    // Inside the capped cube the winding number is 1; without the cap, near the hole it is not.
    TriangleBvh bvh(capped), openBvh(oriented);
    EXPECT_NEAR(bvh.WindingNumber({0, 0.45, 0}), 1.0, 1e-3);
    EXPECT_LT(openBvh.WindingNumber({0, 0.45, 0}), 0.8);
}

TEST(TriangleBvh, DistanceAndNearestTriangleMatchBruteForce) {
    TriangleMesh m = UvSphere(12, 24);
    ApplyTransform(m, Transform{{1.0f, 0.5f, 2.0f}, {10.0f, 20.0f, 30.0f}, {0.3f, 0, 0}});
    TriangleBvh bvh(m);
    Rng rng(5);
    for (int i = 0; i < 200; ++i) {
        Vec3d p(rng.UniformD() * 6 - 3, rng.UniformD() * 6 - 3, rng.UniformD() * 6 - 3);
        // Brute force: the distance to the closest of many points on each triangle is an upper
        // bound; the vertex-free check uses the BVH's own per-triangle routine via a one-triangle
        // BVH.
        double best = std::numeric_limits<double>::infinity();
        std::vector<double> each(m.triangles.size());
        for (size_t t = 0; t < m.triangles.size(); ++t) {
            TriangleMesh one;
            one.positions = {m.positions[m.triangles[t][0]], m.positions[m.triangles[t][1]],
                             m.positions[m.triangles[t][2]]};
            one.triangles = {{0, 1, 2}};
            each[t] = TriangleBvh(one).SquaredDistance(p);
            best = std::min(best, each[t]);
        }
        EXPECT_NEAR(bvh.SquaredDistance(p), best, 1e-9 * (1 + best));
        // NearestTriangle names a triangle at that distance.
        uint32_t nearest = bvh.NearestTriangle(p);
        ASSERT_LT(nearest, m.triangles.size());
        EXPECT_EQ(each[nearest], bvh.SquaredDistance(p)) << i;
        EXPECT_TRUE(bvh.AnyCloserThan(p, best * 1.001 + 1e-12));
        EXPECT_FALSE(bvh.AnyCloserThan(p, best * 0.999));
    }
}

TEST(FindComponents, SharedVerticesAfterWeldingJoin) {
    // Two spheres apart, unwelded (every triangle its own vertices): two components, numbered by
    // their first triangle, with their boxes.
    TriangleMesh a = UvSphere(6, 12), b = UvSphere(6, 12);
    ApplyTransform(b, Transform{{0.5f, 0.5f, 0.5f}, {0, 0, 0}, {5.0f, 0, 0}});
    TriangleMesh two = b;
    two.Append(a);
    two = Unwelded(two);
    MeshComponents c = FindComponents(two);
    ASSERT_EQ(c.count, 2u);
    ASSERT_EQ(c.ofTriangle.size(), two.triangles.size());
    for (size_t t = 0; t < two.triangles.size(); ++t) {
        EXPECT_EQ(c.ofTriangle[t], t < b.triangles.size() ? 0u : 1u) << t;
    }
    EXPECT_EQ(c.triangles[0], b.triangles.size());
    EXPECT_EQ(c.triangles[1], a.triangles.size());
    EXPECT_NEAR(c.bounds[0].lower.x, 4.5f, 1e-5f);
    EXPECT_NEAR(c.bounds[1].upper.x, 1.0f, 1e-5f);
    // Touching at one vertex is one component; a lone triangle is its own.
    TriangleMesh bow;
    bow.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0},
                     {9, 9, 9}, {9, 8, 9}, {8, 9, 9}, {0, 0, 0}};
    bow.triangles = {{0, 1, 2}, {8, 3, 4}, {5, 6, 7}};
    MeshComponents d = FindComponents(bow);
    EXPECT_EQ(d.count, 2u);
    EXPECT_EQ(d.ofTriangle, (std::vector<uint32_t>{0, 0, 1}));
    EXPECT_EQ(FindComponents(UvSphere(8, 16)).count, 1u);
}

TEST(TriangleBvh, PointToTriangleDistanceIsExactOnKnownCases) {
    TriangleMesh one;
    one.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    one.triangles = {{0, 1, 2}};
    TriangleBvh bvh(one);
    EXPECT_NEAR(bvh.SquaredDistance({0.2, 0.2, 3}), 9.0, 1e-12);  // face
    EXPECT_NEAR(bvh.SquaredDistance({-1, -1, 0}), 2.0, 1e-12);    // vertex
    EXPECT_NEAR(bvh.SquaredDistance({0.5, -2, 0}), 4.0, 1e-12);   // edge
    EXPECT_NEAR(bvh.SquaredDistance({1, 1, 0}), 0.5, 1e-12);      // hypotenuse
}

TEST(TriangleBvh, RayDistanceOnKnownCases) {
    TriangleMesh one;
    one.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    one.triangles = {{0, 1, 2}};
    TriangleBvh tri(one);
    EXPECT_NEAR(tri.RayDistance({0.2, 0.2, 3}, {0, 0, -1}, 1), 3.0, 1e-12);  // either side
    EXPECT_NEAR(tri.RayDistance({0.2, 0.2, -2}, {0, 0, 1}, 1), 2.0, 1e-12);
    EXPECT_TRUE(std::isinf(tri.RayDistance({0.2, 0.2, 3}, {0, 0, 1}, 1)));   // behind
    EXPECT_TRUE(std::isinf(tri.RayDistance({0.8, 0.8, 3}, {0, 0, -1}, 1)));  // beside
    EXPECT_TRUE(std::isinf(tri.RayDistance({0.2, 0.2, 3}, {0, 0, -1}, 0)));  // skipped
    // From inside a unit sphere every ray meets it after a distance within the tessellation's
    // sag (1 - cos(pi / 24) for 24 stacks and 48 slices) of 1, with the nearest of the crossings.
    TriangleMesh sphere = UvSphere(24, 48);
    TriangleBvh bvh(sphere);
    Rng rng(5, 0);
    for (int i = 0; i < 200; ++i) {
        Vec3d d(rng.UniformD() - 0.5, rng.UniformD() - 0.5, rng.UniformD() - 0.5);
        d = d / Length(d);
        Vec3d o = d * (-0.3 * rng.UniformD());  // behind the centre: a far hit ahead
        double t = bvh.RayDistance(o, d, uint32_t(-1)) - Length(o);
        EXPECT_LE(t, 1.0 + 1e-6) << i;
        EXPECT_GE(t, std::cos(kPiD / 24) - 1e-6) << i;
    }
}

TEST(TriangleBvh, WindingNumberInsideAndOutside) {
    TriangleMesh sphere = UvSphere(24, 48);
    TriangleBvh bvh(sphere);
    Rng rng(7);
    for (int i = 0; i < 300; ++i) {
        Vec3d p(rng.UniformD() * 4 - 2, rng.UniformD() * 4 - 2, rng.UniformD() * 4 - 2);
        double r = Length(p);
        if (std::fabs(r - 1.0) < 0.05) continue;
        // The default far-field (dipole) approximation is within a few percent; a larger
        // opening distance converges to the exact solid-angle sum.
        double w = bvh.WindingNumber(p);
        double wFine = bvh.WindingNumber(p, 8.0);
        double want = r < 1.0 ? 1.0 : 0.0;
        EXPECT_NEAR(w, want, 0.05) << r;
        EXPECT_NEAR(wFine, want, 0.005) << r;
    }
    // A reversed mesh gives -1 inside.
    TriangleMesh inv = sphere;
    for (auto& t : inv.triangles) std::swap(t[1], t[2]);
    EXPECT_NEAR(TriangleBvh(inv).WindingNumber({0.1, 0.2, 0.1}), -1.0, 0.02);
}

// Brute-force inside test: the majority of the parities of rays in `nRays` random directions
// (Moeller-Trumbore against every triangle).
bool RayParityVote(const TriangleMesh& m, const Vec3d& p, Rng& rng, int nRays = 7) {
    int inside = 0;
    for (int r = 0; r < nRays; ++r) {
        Vec3d dir = Normalize(
            Vec3d(rng.UniformD() * 2 - 1, rng.UniformD() * 2 - 1, rng.UniformD() * 2 - 1));
        int crossings = 0;
        for (const auto& t : m.triangles) {
            Vec3d a(m.positions[t[0]]), b(m.positions[t[1]]), c(m.positions[t[2]]);
            Vec3d e1 = b - a, e2 = c - a, pv = Cross(dir, e2);
            double det = Dot(e1, pv);
            if (std::fabs(det) < 1e-14) continue;
            Vec3d tv = p - a;
            double u = Dot(tv, pv) / det;
            if (u < 0 || u > 1) continue;
            Vec3d qv = Cross(tv, e1);
            double v = Dot(dir, qv) / det;
            if (v < 0 || u + v > 1) continue;
            if (Dot(e2, qv) / det > 0) crossings++;
        }
        inside += crossings & 1;
    }
    return 2 * inside > nRays;
}

// The inside test of the sphere filters (winding number >= 0.5 of the oriented mesh with its
// holes capped) on a sphere with holes, flipped triangles and duplicate faces agrees with a
// ray-parity vote on the intact sphere it stands for.
TEST(TriangleBvh, WindingNumberOfARepairedMeshAgreesWithRayParity) {
    const TriangleMesh intact = UvSphere(16, 32);
    TriangleMesh broken = intact;
    broken.triangles.clear();
    Rng pick(3);
    size_t nHoles = 0, nFlipped = 0, nDuplicated = 0;
    for (size_t i = 0; i < intact.triangles.size(); ++i) {
        auto t = intact.triangles[i];
        const double u = pick.UniformD();
        if (i % 97 == 5) {
            nHoles++;  // a missing triangle: a small hole
            continue;
        }
        if (u < 0.15) {
            std::swap(t[1], t[2]);
            nFlipped++;
        }
        broken.triangles.push_back(t);
        if (u > 0.95) {
            broken.triangles.push_back(t);  // a duplicate face
            nDuplicated++;
        }
    }
    ASSERT_GT(nHoles, 2u);
    ASSERT_GT(nFlipped, 20u);
    ASSERT_GT(nDuplicated, 5u);
    OrientationReport report;
    TriangleMesh oriented = OrientOutward(broken, &report);
    EXPECT_FALSE(report.Closed());
    size_t holes = 0;
    TriangleBvh bvh(CapHoles(oriented, &holes));
    Rng rng(11);
    int checked = 0, agree = 0;
    for (int i = 0; i < 400; ++i) {
        Vec3d p(rng.UniformD() * 3 - 1.5, rng.UniformD() * 3 - 1.5, rng.UniformD() * 3 - 1.5);
        if (std::fabs(Length(p) - 1.0) < 0.05) continue;  // the facets are within 0.02 of r = 1
        const bool vote = RayParityVote(intact, p, rng);
        checked++;
        agree += (bvh.WindingNumber(p) >= 0.5) == vote;
    }
    EXPECT_GT(checked, 300);
    EXPECT_EQ(agree, checked);
}

}  // namespace
}  // namespace sphocc
