// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// ExactScene agrees with a brute-force ray-triangle test on random segments.
#include <cmath>
#include <gtest/gtest.h>
#include <memory>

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

std::shared_ptr<const ExactScene> Shared(std::span<const TriangleMesh* const> meshes) {
    Result<ExactScene> s = ExactScene::Build(meshes);
    return s ? std::make_shared<const ExactScene>(std::move(*s)) : nullptr;
}

// An instance of the knot's scene under a similarity (and under a mirror) answers like a scene
// built on the moved mesh: occlusion, closest-hit t and the world triangle's normal; 16-ray
// batches like single rays.
TEST(ExactScene, InstanceAgreesWithTheMovedMesh) {
    const TriangleMesh knot = TorusKnot();
    const TriangleMesh* one[] = {&knot};
    const std::shared_ptr<const ExactScene> base = Shared(one);
    Transform similar, mirror;
    similar.scale = Vec3f(0.6f);
    similar.rotateDeg = Vec3f(10, -40, 25);
    similar.translate = Vec3f(3, -1, 0.5f);
    mirror.scale = Vec3f(1.3f, -1.3f, 1.3f);
    mirror.rotateDeg = Vec3f(0, 0, 90);
    mirror.translate = Vec3f(-2, 0, 0);
    for (const Transform& t : {similar, mirror}) {
        // The same triangles, each corner moved (ApplyTransform would also swap two corners
        // of each triangle under the mirror, which turns the normal round).
        TriangleMesh moved = TorusKnot();
        for (Vec3f& p : moved.positions) p = t.Apply(p);
        const TriangleMesh* meshes[] = {&moved};
        auto ref = ExactScene::Build(meshes);
        ASSERT_TRUE(ref.ok());
        auto inst = ExactScene::Instance(base, t.RowMajor());
        ASSERT_TRUE(inst.ok()) << inst.error().Message();
        EXPECT_EQ(inst->NumGeometries(), 1u);
        const Bounds3f box = moved.Bounds();
        const Vec3f lo = box.lower - box.Diagonal() * 0.2f, ext = box.Diagonal() * 1.4f;
        Rng rng(5);
        const int n = 3000;
        int agree = 0, hits = 0;
        auto random = [&] {
            return lo + Vec3f(rng.Uniform() * ext.x, rng.Uniform() * ext.y, rng.Uniform() * ext.z);
        };
        for (int i = 0; i < n; ++i) {
            const Vec3f a = random(), d = random() - a;
            const bool r = ref->Occluded(a, d, 1e-4f, 1.0f);
            agree += r == inst->Occluded(a, d, 1e-4f, 1.0f);
            hits += r;
            const RayHit hr = ref->Intersect(a, d, 1e-4f, 1.0f);
            const RayHit hi = inst->Intersect(a, d, 1e-4f, 1.0f);
            if (hr.Hit() && hi.Hit() && hr.primId == hi.primId) {
                EXPECT_NEAR(hi.t, hr.t, 1e-4f);
                EXPECT_NEAR(Length(hi.ng), Length(hr.ng), 1e-3f * Length(hr.ng));
                EXPECT_GT(Dot(Normalize(hi.ng), Normalize(hr.ng)), 0.9999f) << i;
            }
        }
        EXPECT_GT(hits, n / 10);
        EXPECT_GE(agree, n - 6);  // grazing rays along edges may differ
        const Vec3f org = box.Centre() + Vec3f(0, 0, 3);
        std::vector<Vec3f> dirs(37);
        std::vector<float> tfar(37, 1.0f);
        for (Vec3f& d : dirs) d = random() - org;
        std::vector<uint8_t> blocked(dirs.size());
        inst->OccludedBatch(org, dirs, tfar, 1e-4f, blocked);
        for (size_t i = 0; i < dirs.size(); ++i) {
            EXPECT_EQ(blocked[i] != 0, inst->Occluded(org, dirs[i], 1e-4f, 1.0f)) << i;
        }
    }
}

TEST(ExactScene, InstanceRefusesWhatItCannotMove) {
    TriangleMesh knot = TorusKnot(), cube = Cube(1);
    const TriangleMesh* one[] = {&knot};
    const TriangleMesh* two[] = {&knot, &cube};
    const std::shared_ptr<const ExactScene> single = Shared(one), pair = Shared(two);
    const std::array<double, 12> identity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    EXPECT_FALSE(ExactScene::Instance(nullptr, identity).ok());
    EXPECT_FALSE(ExactScene::Instance(pair, identity).ok());
    std::array<double, 12> flat = identity;
    flat[10] = 0;  // z collapses
    EXPECT_FALSE(ExactScene::Instance(single, flat).ok());
    std::array<double, 12> nan = identity;
    nan[3] = std::nan("");
    const auto refused = ExactScene::Instance(single, nan);
    ASSERT_FALSE(refused.ok());
    EXPECT_NE(refused.error().Message().find("transform"), std::string::npos);
    EXPECT_TRUE(ExactScene::Instance(single, identity).ok());
}

}  // namespace
}  // namespace sphocc
