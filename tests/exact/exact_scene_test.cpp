// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// ExactScene agrees with a brute-force ray-triangle test on random segments.
#include <gtest/gtest.h>

#include <sphocc/exact/exact_scene.h>
#include <sphocc/math/rng.h>

namespace sphocc {
namespace {

// Moller-Trumbore in double: t of the hit in (tnear, tfar), or -1.
double BruteForceHit(const TriangleMesh& m, const Vec3d& o, const Vec3d& d, double tnear,
                     double tfar) {
    double best = -1;
    for (const auto& tri : m.triangles) {
        Vec3d a(m.positions[tri[0]]), b(m.positions[tri[1]]), c(m.positions[tri[2]]);
        Vec3d e1 = b - a, e2 = c - a, p = Cross(d, e2);
        double det = Dot(e1, p);
        if (det == 0) continue;
        Vec3d s = o - a;
        double u = Dot(s, p) / det;
        if (u < 0 || u > 1) continue;
        Vec3d q = Cross(s, e1);
        double v = Dot(d, q) / det;
        if (v < 0 || u + v > 1) continue;
        double t = Dot(e2, q) / det;
        if (t > tnear && t < tfar && (best < 0 || t < best)) best = t;
    }
    return best;
}

TEST(ExactScene, AgreesWithBruteForceOnRandomSegments) {
    TriangleMesh knot = TorusKnot();
    TriangleMesh cube = Cube(2);
    Transform t;
    t.translate = {0.0f, 0.0f, 2.0f};
    ApplyTransform(cube, t);
    const TriangleMesh* meshes[] = {&knot, &cube};
    auto scene = ExactScene::Build(meshes);
    ASSERT_TRUE(scene.ok()) << scene.error().Message();
    EXPECT_EQ(scene->NumGeometries(), 2u);

    Rng rng(42);
    int agree = 0, hits = 0, n = 4000;
    for (int i = 0; i < n; ++i) {
        Vec3f a(rng.Uniform() * 4 - 2, rng.Uniform() * 4 - 2, rng.Uniform() * 4 - 1);
        Vec3f b(rng.Uniform() * 4 - 2, rng.Uniform() * 4 - 2, rng.Uniform() * 4 - 1);
        Vec3f d = b - a;
        double bk = BruteForceHit(knot, Vec3d(a), Vec3d(d), 1e-4, 1.0);
        double bc = BruteForceHit(cube, Vec3d(a), Vec3d(d), 1e-4, 1.0);
        bool brute = bk >= 0 || bc >= 0;
        bool embree = scene->Occluded(a, d, 1e-4f, 1.0f);
        agree += brute == embree;
        hits += brute;
        RayHit h = scene->Intersect(a, d, 1e-4f, 1.0f);
        if (brute && h.Hit()) {
            double tb = bk < 0 ? bc : (bc < 0 ? bk : std::min(bk, bc));
            EXPECT_NEAR(h.t, tb, 1e-3);
            EXPECT_EQ(h.geomId, (bk >= 0 && (bc < 0 || bk < bc)) ? 0u : 1u);
        }
        // Against a single geometry.
        EXPECT_EQ(scene->OccludedGeometry(1, a, d, 1e-4f, 1.0f), bc >= 0) << i;
    }
    EXPECT_GT(hits, n / 10);
    // Grazing rays along shared edges may differ; all others must agree.
    EXPECT_GE(agree, n - 4);
}

TEST(ExactScene, BatchMatchesSingleRays) {
    TriangleMesh knot = TorusKnot();
    const TriangleMesh* meshes[] = {&knot};
    auto scene = ExactScene::Build(meshes);
    ASSERT_TRUE(scene.ok());
    Rng rng(3);
    Vec3f org(0.1f, 0.2f, 2.0f);
    std::vector<Vec3f> dirs(37);
    std::vector<float> tfar(37);
    for (size_t i = 0; i < dirs.size(); ++i) {
        Vec3f target(rng.Uniform() * 3 - 1.5f, rng.Uniform() * 3 - 1.5f, -1.0f);
        dirs[i] = target - org;
        tfar[i] = rng.Uniform() < 0.3f ? 0.5f : 1.0f;
    }
    std::vector<uint8_t> blocked(dirs.size());
    scene->OccludedBatch(org, dirs, tfar, 1e-4f, blocked);
    int nBlocked = 0;
    for (size_t i = 0; i < dirs.size(); ++i) {
        EXPECT_EQ(blocked[i] != 0, scene->Occluded(org, dirs[i], 1e-4f, tfar[i])) << i;
        nBlocked += blocked[i];
    }
    EXPECT_GT(nBlocked, 0);
}

TEST(ExactScene, EmptySceneBuildsAndBlocksNothing) {
    auto scene = ExactScene::Build({});
    ASSERT_TRUE(scene.ok());
    EXPECT_FALSE(scene->Occluded({0, 0, 0}, {1, 0, 0}, 0.0f, 10.0f));
}

}  // namespace
}  // namespace sphocc
