// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// SupportingPlanes against brute force: which triangles support the mesh, and that a light it
// clears is never blocked by the mesh (exact rays).
#include <cmath>
#include <gtest/gtest.h>

#include <sphocc/exact/exact_scene.h>
#include <sphocc/math/rng.h>
#include <sphocc/visibility/supporting_planes.h>

namespace sphocc {
namespace {

// The largest height of a vertex above triangle t's plane (through its highest corner), in
// double, over every vertex.
double MaxHeight(const TriangleMesh& m, size_t t) {
    const Vec3d g(m.GeometricNormal(t));
    const Vec3d n = g / Length(g);
    double d = -1e300;
    for (uint32_t v : m.triangles[t]) d = std::max(d, Dot(n, Vec3d(m.positions[v])));
    double h = -1e300;
    for (const Vec3f& p : m.positions) h = std::max(h, Dot(n, Vec3d(p)) - d);
    return h;
}

TEST(SupportingPlanes, ConvexMeshesSupportEveryTriangle) {
    TriangleMesh cube = Cube(4);  // coplanar vertices on every face
    Transform t;
    t.scale = Vec3f(3.0f, 0.5f, 1.0f);  // non-uniform: still convex
    t.rotateDeg = Vec3f(20, 30, 40);
    t.translate = Vec3f(100, -50, 7);
    ApplyTransform(cube, t);
    for (const TriangleMesh& m : {Cube(1), cube, UvSphere(24, 48), Quad()}) {
        const SupportingPlanes sp = SupportingPlanes::Build(m);
        EXPECT_TRUE(sp.Convex()) << m.NumTriangles() << " triangles";
        EXPECT_EQ(sp.NumSupporting(), m.NumTriangles());
    }
}

// On the torus knot some triangles lie on the hull and most do not: the flags agree with brute
// force wherever a vertex stands clearly off the plane (more than 10 tolerances either way).
TEST(SupportingPlanes, AgreeWithBruteForceOnANonConvexMesh) {
    TorusKnotParams kp;
    kp.segments = 96;
    kp.sides = 12;
    TriangleMesh knot = TorusKnot(kp);
    TriangleMesh l =
        Cube(2);  // and two overlapping boxes: their outer faces support, not the inner
    Transform t;
    t.translate = Vec3f(0.6f, 0.0f, 0.0f);
    TriangleMesh l2 = Cube(2);
    ApplyTransform(l2, t);
    l.Append(l2);
    for (const TriangleMesh& m : {knot, l}) {
        const SupportingPlanes sp = SupportingPlanes::Build(m);
        EXPECT_FALSE(sp.Convex());
        EXPECT_GT(sp.NumSupporting(), 0u);
        EXPECT_LT(sp.NumSupporting(), m.NumTriangles());
        const double tol = sp.Margin() / 3.0;
        size_t checked = 0;
        for (size_t i = 0; i < m.NumTriangles(); ++i) {
            const double h = MaxHeight(m, i);
            // Supporting iff Clear can clear a light straight in front of the triangle.
            const Vec3f n = Normalize(m.GeometricNormal(i));
            const Vec3f c = (m.positions[m.triangles[i][0]] + m.positions[m.triangles[i][1]] +
                             m.positions[m.triangles[i][2]]) /
                            3.0f;
            const Vec3f from = c + n * 0.01f, to = c + n * 10.0f;
            uint8_t mark = 0;
            const bool supporting = sp.Clear(uint32_t(i), from, std::span(&to, 1), {&mark, 1}, 7);
            if (h > 10 * tol) {
                EXPECT_FALSE(supporting) << "triangle " << i << " has a vertex " << h << " above";
                ++checked;
            } else if (h < 0.1 * tol) {
                EXPECT_TRUE(supporting) << "triangle " << i << " supports the mesh (" << h << ")";
                EXPECT_EQ(mark, 7);
                ++checked;
            }
        }
        EXPECT_GT(checked, m.NumTriangles() * 9 / 10);
    }
}

// From points on the knot's supporting triangles (offset along the normal as the renderer
// offsets them) to random lights: every light that Clear marks is unblocked by exact rays, and
// Clear marks about the half of the lights in front of the plane.
TEST(SupportingPlanes, ClearedLightsAreNeverBlocked) {
    TriangleMesh knot = TorusKnot();
    const SupportingPlanes sp = SupportingPlanes::Build(knot);
    const TriangleMesh* meshes[] = {&knot};
    auto exact = ExactScene::Build(meshes);
    ASSERT_TRUE(exact.ok());
    const float eps = 1e-4f * Length(knot.Bounds().Diagonal());
    Rng rng(3);
    size_t cleared = 0, blocked = 0, queries = 0;
    size_t triangles = 0;
    for (size_t t = 0; t < knot.NumTriangles(); ++t) {
        const auto& tri = knot.triangles[t];
        const Vec3f n = Normalize(knot.GeometricNormal(t));
        const Vec3f ahead = knot.positions[tri[0]] + n * 10.0f;
        uint8_t probe = 0;
        if (sp.Clear(uint32_t(t), knot.positions[tri[0]] + n * 0.01f, std::span(&ahead, 1),
                     {&probe, 1}, 1) == 0) {
            continue;  // not supporting
        }
        ++triangles;
        const float a = rng.Uniform(), b = rng.Uniform() * (1 - a);
        const Vec3f p = knot.positions[tri[0]] * (1 - a - b) + knot.positions[tri[1]] * a +
                        knot.positions[tri[2]] * b;
        const Vec3f org = p + Normalize(knot.GeometricNormal(t)) * eps;
        std::vector<Vec3f> lights;
        for (int k = 0; k < 32; ++k) {
            // Near the knot and far from it, and one on the plane's far side.
            const float r = k < 16 ? 2.0f : 50.0f;
            lights.push_back(Vec3f(r * (2 * rng.Uniform() - 1), r * (2 * rng.Uniform() - 1),
                                   r * (2 * rng.Uniform() - 1)));
        }
        lights.push_back(Vec3f(std::nanf("")));
        std::vector<uint8_t> mark(lights.size(), 0);
        sp.Clear(uint32_t(t), org, lights, mark, 1);
        for (size_t j = 0; j + 1 < lights.size(); ++j) {
            const Vec3f d = lights[j] - org;
            const float tfar = 1.0f - eps / Length(d);
            uint8_t ray = 0;
            exact->OccludedBatch(org, std::span(&d, 1), std::span(&tfar, 1), 0.0f,
                                 std::span(&ray, 1));
            ++queries;
            blocked += ray;
            if (mark[j]) {
                ++cleared;
                EXPECT_EQ(ray, 0) << "triangle " << t << ", light " << j;
            }
        }
        EXPECT_EQ(mark.back(), 0) << "a NaN light is never cleared";
    }
    EXPECT_GT(triangles, 20u);
    EXPECT_GT(cleared, queries / 4);  // about half the lights lie in front
    EXPECT_GT(blocked, 0u);
}

// The planes of a mesh moved by a similarity (Moved) on the moved mesh, against exact rays: a
// light they clear is never blocked, under a rotation with scale and translation and under a
// mirror; about the same triangles support as a Build on the moved mesh finds.
TEST(SupportingPlanes, MovedPlanesClearOnlyUnblockedLights) {
    TorusKnotParams kp;
    kp.segments = 96;
    kp.sides = 12;
    TriangleMesh boxes = Cube(2);
    Transform shift;
    shift.translate = Vec3f(0.6f, 0.0f, 0.0f);
    TriangleMesh b2 = Cube(2);
    ApplyTransform(b2, shift);
    boxes.Append(b2);
    Transform similar, mirror;
    similar.scale = Vec3f(2.5f);
    similar.rotateDeg = Vec3f(20, 30, 40);
    similar.translate = Vec3f(100, -50, 7);
    mirror.scale = Vec3f(-0.4f, 0.4f, 0.4f);
    mirror.rotateDeg = Vec3f(0, 75, 0);
    mirror.translate = Vec3f(-3, 1, 2);
    Rng rng(11);
    for (const TriangleMesh& local : {TorusKnot(kp), boxes}) {
        const SupportingPlanes base = SupportingPlanes::Build(local);
        for (const Transform& t : {similar, mirror}) {
            const bool mirrored = t.scale.x < 0;
            TriangleMesh m = local;
            ApplyTransform(m, t);
            const double s = std::abs(t.scale.y);
            const SupportingPlanes sp = SupportingPlanes::Moved(base, t.RowMajor(), s, m);
            const SupportingPlanes built = SupportingPlanes::Build(m);
            EXPECT_EQ(sp.NumSupporting(), base.NumSupporting());
            EXPECT_GE(sp.Margin(), built.Margin());
            EXPECT_GE(sp.Margin(), float(s) * base.Margin());
            const double diff =
                std::abs(double(built.NumSupporting()) - double(sp.NumSupporting()));
            EXPECT_LE(diff, 0.01 * double(m.NumTriangles()));
            const TriangleMesh* meshes[] = {&m};
            auto exact = ExactScene::Build(meshes);
            ASSERT_TRUE(exact.ok());
            const float eps = 1e-4f * Length(m.Bounds().Diagonal());
            const float far = 10.0f * Length(m.Bounds().Diagonal());
            size_t found = 0, cleared = 0;
            for (size_t i = 0; i < m.NumTriangles(); ++i) {
                const auto& tri = m.triangles[i];
                const Vec3f g = Normalize(m.GeometricNormal(i));
                for (const float side : {1.0f, -1.0f}) {
                    const Vec3f n = g * side;
                    const Vec3f ahead = m.positions[tri[0]] + n * far;
                    uint8_t probe = 0;
                    if (sp.Clear(uint32_t(i), m.positions[tri[0]] + n * (100 * eps),
                                 std::span(&ahead, 1), {&probe, 1}, 1) == 0) {
                        continue;
                    }
                    ++found;
                    const float a = rng.Uniform(), b = rng.Uniform() * (1 - a);
                    const Vec3f p = m.positions[tri[0]] * (1 - a - b) + m.positions[tri[1]] * a +
                                    m.positions[tri[2]] * b;
                    const Vec3f org = p + n * eps;
                    std::vector<Vec3f> lights;
                    const Vec3f c = m.Bounds().Centre();
                    for (int k = 0; k < 16; ++k) {
                        const float r = (k < 8 ? 1.0f : 20.0f) * Length(m.Bounds().Diagonal());
                        lights.push_back(c + Vec3f(r * (2 * rng.Uniform() - 1),
                                                   r * (2 * rng.Uniform() - 1),
                                                   r * (2 * rng.Uniform() - 1)));
                    }
                    std::vector<uint8_t> mark(lights.size(), 0);
                    sp.Clear(uint32_t(i), org, lights, mark, 1);
                    for (size_t j = 0; j < lights.size(); ++j) {
                        if (!mark[j]) continue;
                        ++cleared;
                        const Vec3f d = lights[j] - org;
                        const float tfar = 1.0f - eps / Length(d);
                        uint8_t ray = 0;
                        exact->OccludedBatch(org, std::span(&d, 1), std::span(&tfar, 1), 0.0f,
                                             std::span(&ray, 1));
                        EXPECT_EQ(ray, 0) << "triangle " << i << ", light " << j;
                    }
                }
            }
            // Every moved supporting plane is found on one side of its triangle.
            EXPECT_EQ(found, sp.NumSupporting()) << (mirrored ? "mirror" : "similarity");
            EXPECT_GT(cleared, found);
        }
    }
}

}  // namespace
}  // namespace sphocc
