// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The exact Visibility back-end against a brute-force double-precision ray-triangle test.
#include <gtest/gtest.h>

#include <sphocc/math/rng.h>
#include <sphocc/render/exact_visibility.h>
#include <sphocc/render/render.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/scene/builtin_scenes.h>

namespace sphocc {
namespace {

// Moller-Trumbore in double: does the open segment o + t d, t in (0, 1), cross the triangle?
bool SegmentHitsTriangle(const Vec3d& o, const Vec3d& d, const Vec3d& a, const Vec3d& b,
                         const Vec3d& c) {
    Vec3d e1 = b - a, e2 = c - a;
    Vec3d p = Cross(d, e2);
    double det = Dot(e1, p);
    if (det == 0) return false;
    double inv = 1 / det;
    Vec3d s = o - a;
    double u = Dot(s, p) * inv;
    if (u < 0 || u > 1) return false;
    Vec3d q = Cross(s, e1);
    double v = Dot(d, q) * inv;
    if (v < 0 || u + v > 1) return false;
    double t = Dot(e2, q) * inv;
    return t > 0 && t < 1;
}

struct SurfacePoint {
    Vec3f p, n;
    uint32_t object;
};

// Uniform points on every triangle of the scene (by area), with unit geometric normals.
std::vector<SurfacePoint> RandomSurfacePoints(const Scene& scene, int n, Rng& rng) {
    std::vector<double> w;
    std::vector<std::pair<uint32_t, uint32_t>> tris;
    for (uint32_t o = 0; o < scene.objects.size(); ++o) {
        for (uint32_t t = 0; t < scene.objects[o].mesh.triangles.size(); ++t) {
            w.push_back(scene.objects[o].mesh.TriangleArea(t));
            tris.push_back({o, t});
        }
    }
    Distribution1D dist(w);
    std::vector<SurfacePoint> out;
    for (int i = 0; i < n; ++i) {
        auto [o, t] = tris[dist.Sample(rng.UniformD())];
        const TriangleMesh& m = scene.objects[o].mesh;
        Vec2f b = SampleUniformTriangle(rng.Uniform(), rng.Uniform());
        const auto& tri = m.triangles[t];
        Vec3f p = m.positions[tri[0]] * b.x + m.positions[tri[1]] * b.y +
                  m.positions[tri[2]] * (1 - b.x - b.y);
        out.push_back({p, Normalize(m.GeometricNormal(t)), o});
    }
    return out;
}

// Brute force on the same segment the back-end tests: origin offset along n by the offset of x
// (its object's largest: x is given without its triangle), end pulled back by the same.
bool BruteForceBlocked(const Scene& scene, const RenderScene& rs, const SurfacePoint& x,
                       const Vec3f& y) {
    const double eps = rs.ObjectOffset(x.object);
    Vec3d o = Vec3d(x.p) + Vec3d(x.n) * eps;
    Vec3d d = Vec3d(y) - o;
    double len = Length(d);
    if (len <= 2 * eps) return false;
    d *= 1 - eps / len;
    for (const SceneObject& obj : scene.objects) {
        for (const auto& t : obj.mesh.triangles) {
            if (SegmentHitsTriangle(o, d, Vec3d(obj.mesh.positions[t[0]]),
                                    Vec3d(obj.mesh.positions[t[1]]),
                                    Vec3d(obj.mesh.positions[t[2]]))) {
                return true;
            }
        }
    }
    return false;
}

TEST(ExactVisibility, AgreesWithBruteForceOnSurfaceToSurfaceSegments) {
    CornellSceneOptions co;
    co.torusKnot = true;
    Scene scene = MakeCornellScene(co);
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    auto vis = MakeExactVisibility(*rs);
    EXPECT_STREQ(vis->Name(), "exact");
    Rng rng(11);
    const int nPoints = 300, nLights = 20;
    std::vector<SurfacePoint> xs = RandomSurfacePoints(scene, nPoints, rng);
    std::vector<SurfacePoint> ys = RandomSurfacePoints(scene, nLights, rng);
    std::vector<Vec3f> lights;
    for (const auto& y : ys) lights.push_back(y.p);
    int total = 0, mismatches = 0, blocked = 0;
    std::vector<uint8_t> result(lights.size());
    for (SurfacePoint x : xs) {
        for (int side = 0; side < 2; ++side) {
            // Both sides of the surface: the offset goes to the side the normal gives.
            if (side == 1) x.n = -x.n;
            vis->Occluded({x.p, x.n, x.object}, lights, LightKind::Indirect, result);
            for (size_t i = 0; i < lights.size(); ++i) {
                bool expected = BruteForceBlocked(scene, **rs, x, lights[i]);
                mismatches += expected != bool(result[i]);
                blocked += expected;
                ++total;
            }
        }
    }
    // Embree is single precision: only segments grazing an edge may differ.
    EXPECT_LE(mismatches, total / 1000) << mismatches << " of " << total;
    EXPECT_GT(blocked, total / 5);
    EXPECT_LT(blocked, total * 9 / 10);
}

TEST(ExactVisibility, BlockerBetweenTwoPlanes) {
    // A unit quad at y = 1 between a point at y = 0 and points at y = 2.
    Scene scene;
    SceneObject o;
    o.name = "blocker";
    o.mesh = Quad();
    Transform t;
    t.translate = Vec3f(0.0f, 1.0f, 0.0f);
    ApplyTransform(o.mesh, t);
    scene.objects.push_back(o);
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    auto vis = MakeExactVisibility(*rs);
    std::vector<Vec3f> lights = {Vec3f(0.0f, 2.0f, 0.0f), Vec3f(0.4f, 2.0f, 0.0f),
                                 Vec3f(1.2f, 2.0f, 0.0f), Vec3f(0.0f, 0.5f, 0.0f),
                                 Vec3f(0.0f, 1.0f, 0.0f)};
    std::vector<uint8_t> blocked(lights.size());
    vis->Occluded({Vec3f(0.0f), Vec3f(0.0f, 1.0f, 0.0f), 0}, lights, LightKind::Direct, blocked);
    EXPECT_EQ(blocked[0], 1);
    EXPECT_EQ(blocked[1], 1);
    EXPECT_EQ(blocked[2], 0);  // passes beside the quad
    EXPECT_EQ(blocked[3], 0);  // ends before it
    EXPECT_EQ(blocked[4], 0);  // ends on it: the far end is a surface point, not a blocker
    // The shading point on the quad itself is not blocked by its own surface.
    std::vector<Vec3f> above = {Vec3f(0.3f, 3.0f, 0.2f)};
    std::vector<uint8_t> b1(1);
    vis->Occluded({Vec3f(0.1f, 1.0f, 0.1f), Vec3f(0.0f, 1.0f, 0.0f), 0}, above, LightKind::Direct,
                  b1);
    EXPECT_EQ(b1[0], 0);
}

}  // namespace
}  // namespace sphocc
