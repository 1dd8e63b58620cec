// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Renderer tests against closed-form radiance, and determinism across thread counts.
#include <cmath>
#include <cstring>
#include <gtest/gtest.h>
#include <limits>

#include <sphocc/render/exact_visibility.h>
#include <sphocc/render/path_tracer.h>
#include <sphocc/render/render.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/scene/builtin_scenes.h>

#include "test_scenes.h"

namespace sphocc {
namespace {

using test::FurnaceBox;
using test::MakeObject;

Image RenderOrDie(const Scene& scene, int threads = 2, RenderStats* stats = nullptr,
                  BuildQuality quality = BuildQuality::High) {
    auto rs = PrepareScene(scene, quality);
    EXPECT_TRUE(rs.ok()) << (rs.ok() ? "" : rs.error().Message());
    auto vis = MakeExactVisibility(*rs);
    RenderOptions options;
    options.threads = threads;
    auto image = Render(scene, *rs, *vis, options, stats);
    EXPECT_TRUE(image.ok()) << (image.ok() ? "" : image.error().Message());
    return std::move(image).value();
}

double MeanRgb(const Image& image) {
    double sum = 0;
    for (float v : image.rgb) sum += v;
    return sum / double(image.rgb.size());
}

// A diffuse plane (albedo rho, y = 0) under a unit square light of radiance le at height h facing
// down: L(p) = rho le F(p), F the point-to-parallel-rectangle form factor.
TEST(Render, PlaneUnderQuadLightMatchesFormFactor) {
    const float rho = 0.5f, le = 2.0f, h = 1.0f;
    Scene scene;
    TriangleMesh plane = Quad();
    Transform tp;
    tp.scale = Vec3f(20.0f);
    ApplyTransform(plane, tp);
    scene.objects.push_back(MakeObject("plane", plane, Vec3f(rho), Vec3f(0.0f)));
    TriangleMesh light = Quad();
    Transform tl;
    tl.rotateDeg = Vec3f(180.0f, 0.0f, 0.0f);  // front faces -y
    tl.translate = Vec3f(0.0f, h, 0.0f);
    ApplyTransform(light, tl);
    scene.objects.push_back(MakeObject("light", light, Vec3f(0.0f), Vec3f(le)));
    // Looking straight down from between the plane and the light.
    scene.camera.position = Vec3f(0.0f, 0.5f, 0.0f);
    scene.camera.lookAt = Vec3f(0.0f, 0.0f, 0.0f);
    scene.camera.up = Vec3f(0.0f, 0.0f, -1.0f);
    scene.camera.fovYDeg = 120.0f;
    scene.camera.width = scene.camera.height = 24;
    scene.render.photons = 0;
    scene.render.lightSamples = 64;
    scene.render.spp = 32;

    Image image = RenderOrDie(scene);
    CameraRays rays(scene.camera);
    double sumRendered = 0, sumExpected = 0, worst = 0;
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            // Expected pixel value: the form factor averaged over the pixel footprint.
            double expected = 0;
            const int k = 6;
            for (int j = 0; j < k; ++j) {
                for (int i = 0; i < k; ++i) {
                    Vec3f d = rays.Direction(x + (i + 0.5f) / k, y + (j + 0.5f) / k);
                    Vec3f p = rays.Origin() + d * (-rays.Origin().y / d.y);
                    expected += rho * le * test::RectFormFactor(p.x, p.z, -0.5, 0.5, -0.5, 0.5, h);
                }
            }
            expected /= k * k;
            double rendered = image.At(x, y).x;
            EXPECT_FLOAT_EQ(image.At(x, y).x, image.At(x, y).y);
            sumRendered += rendered;
            sumExpected += expected;
            worst = std::max(worst, std::abs(rendered - expected) / expected);
        }
    }
    EXPECT_NEAR(sumRendered / sumExpected, 1.0, 0.005);
    EXPECT_LT(worst, 0.03);
    // Under the centre of the light: F = 4 x corner(0.5, 0.5) = 0.2395 (tabulated value).
    EXPECT_NEAR(4 * test::CornerFormFactor(0.5, 0.5), 0.2395, 5e-4);
}

// A closed box whose every wall emits le and reflects albedo a: L = le (1 + a + a^2 + ...). With
// direct light only, what the camera sees is le (emission) + a le (direct).
TEST(Render, FurnaceDirectOnly) {
    const float a = 0.6f;
    Scene scene = FurnaceBox(Vec3f(a), 1.0f);
    scene.render.photons = 0;
    scene.render.lightSamples = 32;
    scene.render.spp = 2;
    Image image = RenderOrDie(scene);
    EXPECT_NEAR(MeanRgb(image), 1.0 + a, 0.01 * (1.0 + a));
}

// Full global illumination with the clamp off: the VPLs of depth 1..K add a^2 ... a^(K+1).
TEST(Render, FurnaceFullGlobalIllumination) {
    const float a = 0.5f;
    Scene scene = FurnaceBox(Vec3f(a), 1.0f);
    scene.render.photons = 3000;
    scene.render.lightSamples = 16;
    scene.render.maxBounces = 8;
    scene.render.clamp = std::numeric_limits<float>::infinity();
    RenderStats stats;
    Image image = RenderOrDie(scene, 2, &stats);
    double expected = 0;
    for (int j = 0; j <= scene.render.maxBounces + 1; ++j) expected += std::pow(double(a), j);
    EXPECT_NEAR(MeanRgb(image), expected, 0.03 * expected);
    // Direct-only would be 1.5; the indirect part must be there.
    EXPECT_GT(MeanRgb(image), 1.8);
    EXPECT_GT(stats.vpls, size_t(scene.render.photons));
    EXPECT_EQ(stats.blockedQueries, 0u);  // nothing inside a convex box blocks
}

// The knot in the Cornell box at 20 x 18 pixels, 2 samples each, 40 photons, 8 light samples.
Scene SmallKnotBox() {
    CornellSceneOptions co;
    co.width = 20;
    co.height = 18;
    co.torusKnot = true;
    Scene scene = MakeCornellScene(co);
    scene.render.photons = 40;
    scene.render.lightSamples = 8;
    scene.render.spp = 2;
    return scene;
}

TEST(Render, BitIdenticalForAnyThreadCount) {
    Scene scene = SmallKnotBox();
    RenderStats s1, s2, s3;
    Image a = RenderOrDie(scene, 1, &s1);
    Image b = RenderOrDie(scene, 2, &s2);
    Image c = RenderOrDie(scene, 3, &s3);
    ASSERT_EQ(a.rgb.size(), b.rgb.size());
    EXPECT_EQ(std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(a.rgb.data(), c.rgb.data(), a.rgb.size() * sizeof(float)), 0);
    EXPECT_EQ(s1.visibilityQueries, s2.visibilityQueries);
    EXPECT_EQ(s1.blockedQueries, s3.blockedQueries);
    EXPECT_EQ(s1.vpls, s2.vpls);
    EXPECT_GT(s1.blockedQueries, 0u);
    EXPECT_GT(MeanRgb(a), 0.0);
    // A different seed gives a different image.
    scene.render.seed = 2;
    Image d = RenderOrDie(scene, 2);
    EXPECT_NE(std::memcmp(a.rgb.data(), d.rgb.data(), a.rgb.size() * sizeof(float)), 0);
}

// The render scene's BVH quality (Low for sphere renders) changes build and trace times, never
// a hit: camera, photon and exact shadow rays through a Low and a Medium BVH give the High
// one's image bit for bit.
TEST(Render, AnyBvhQualityGivesTheSameImage) {
    const Scene scene = SmallKnotBox();
    RenderStats sh, sl;
    const Image high = RenderOrDie(scene, 2, &sh, BuildQuality::High);
    const Image low = RenderOrDie(scene, 2, &sl, BuildQuality::Low);
    const Image medium = RenderOrDie(scene, 2, nullptr, BuildQuality::Medium);
    ASSERT_EQ(high.rgb.size(), low.rgb.size());
    EXPECT_EQ(std::memcmp(high.rgb.data(), low.rgb.data(), high.rgb.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(high.rgb.data(), medium.rgb.data(), high.rgb.size() * sizeof(float)), 0);
    EXPECT_EQ(sh.blockedQueries, sl.blockedQueries);
    EXPECT_EQ(sh.vpls, sl.vpls);
    EXPECT_GT(sh.blockedQueries, 0u);
}

TEST(Render, PathTracerBitIdenticalForAnyThreadCount) {
    CornellSceneOptions co;
    co.width = co.height = 12;
    Scene scene = MakeCornellScene(co);
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    PathTracerOptions pt;
    pt.spp = 4;
    RenderOptions o1, o2;
    o1.threads = 1;
    o2.threads = 2;
    auto a = RenderPathTraced(scene, *rs, pt, o1);
    auto b = RenderPathTraced(scene, *rs, pt, o2);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(std::memcmp(a->rgb.data(), b->rgb.data(), a->rgb.size() * sizeof(float)), 0);
}

TEST(Render, StatsAndProgress) {
    CornellSceneOptions co;
    co.width = 33;  // not a multiple of the tile size
    co.height = 17;
    Scene scene = MakeCornellScene(co);
    scene.render.photons = 20;
    scene.render.lightSamples = 4;
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    auto vis = MakeExactVisibility(*rs);
    RenderOptions options;
    options.threads = 2;
    int calls = 0;
    double last = 0;
    bool monotonic = true;
    options.progress = [&](double f) {
        ++calls;
        monotonic = monotonic && f >= last;
        last = f;
    };
    RenderStats stats;
    auto image = Render(scene, *rs, *vis, options, &stats);
    ASSERT_TRUE(image.ok());
    EXPECT_EQ(calls, 3 * 2);  // 3 x 2 tiles
    EXPECT_TRUE(monotonic);
    EXPECT_DOUBLE_EQ(last, 1.0);
    EXPECT_EQ(stats.width, 33);
    EXPECT_EQ(stats.threads, 2);
    EXPECT_EQ(stats.visibilityMode, "exact");
    EXPECT_EQ(stats.visibilityQueries, stats.directQueries + stats.indirectQueries);
    EXPECT_GT(stats.directQueries, 0u);
    EXPECT_GT(stats.indirectQueries, 0u);
    // Direct queries: at most lightSamples per camera hit (back-facing pairs are skipped).
    EXPECT_LE(stats.directQueries, uint64_t(33 * 17 * 4));
    EXPECT_LE(stats.blockedQueries, stats.visibilityQueries);
    EXPECT_GT(stats.clamp, 0.0f);
    EXPECT_GE(stats.timeTotalS, stats.timeRenderS);
}

TEST(Render, EmitterSeenOnlyFromItsFront) {
    // A camera under a downward-facing light sees le; above it, from the back, sees no emission.
    Scene scene;
    TriangleMesh light = Quad();
    Transform t;
    t.rotateDeg = Vec3f(180.0f, 0.0f, 0.0f);
    ApplyTransform(light, t);
    scene.objects.push_back(MakeObject("light", light, Vec3f(0.0f), Vec3f(3.0f, 2.0f, 1.0f)));
    scene.camera.fovYDeg = 10.0f;
    scene.camera.width = scene.camera.height = 4;
    scene.camera.up = Vec3f(0.0f, 0.0f, 1.0f);
    scene.camera.position = Vec3f(0.0f, -1.0f, 0.0f);
    scene.camera.lookAt = Vec3f(0.0f);
    Image below = RenderOrDie(scene);
    EXPECT_FLOAT_EQ(below.At(1, 2).x, 3.0f);
    EXPECT_FLOAT_EQ(below.At(1, 2).z, 1.0f);
    scene.camera.position = Vec3f(0.0f, 1.0f, 0.0f);
    Image above = RenderOrDie(scene);
    EXPECT_FLOAT_EQ(above.At(1, 2).x, 0.0f);
}

TEST(Render, CameraOrientation) {
    // Pixel (0,0) is top-left: with the Cornell camera the red wall (x = 556) is on the left.
    // The standard camera frames the box's open front to within a pixel, so the corners of the
    // border pixels look past the walls: test the pixel centres (interiorOnly = false), and map
    // a miss to a name instead of indexing the objects with kNoObject.
    Scene scene = MakeCornellScene({});
    ASSERT_EQ(scene.camera.width, 64);
    ASSERT_EQ(scene.camera.height, 64);
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    std::vector<uint32_t> ids = (*rs)->PixelObjects(scene.camera, false);
    auto idAt = [&](int x, int y) -> std::string {
        uint32_t id = ids[size_t(y) * 64 + x];
        return id < scene.objects.size() ? scene.objects[id].name : std::string("(miss)");
    };
    EXPECT_EQ(idAt(1, 32), "left_wall");
    EXPECT_EQ(idAt(62, 32), "right_wall");
    EXPECT_EQ(idAt(32, 1), "ceiling");
    EXPECT_EQ(idAt(32, 62), "floor");
    EXPECT_EQ(idAt(32, 20), "back_wall");
    // The corner pixel's centre looks past the box's front edges.
    EXPECT_EQ(idAt(0, 0), "(miss)");

    // Interior pixels: the border pixels whose corners miss, and the edge between the short
    // block's top and front faces, are left out.
    std::vector<uint32_t> interior = (*rs)->PixelObjects(scene.camera, true);
    size_t left = 0;
    for (size_t i = 0; i < ids.size(); ++i) {
        if (interior[i] != RenderScene::kNoObject) {
            EXPECT_EQ(interior[i], ids[i]);
            ++left;
        }
    }
    EXPECT_GT(left, ids.size() * 3 / 4);
    EXPECT_LT(left, ids.size());
}

TEST(Render, BadInputIsAnError) {
    Scene empty;
    EXPECT_FALSE(PrepareScene(empty).ok());

    Scene scene = FurnaceBox(Vec3f(0.5f), 1.0f);
    Scene bad = scene;
    bad.objects[0].albedo = Vec3f(1.5f);
    auto r1 = PrepareScene(bad);
    ASSERT_FALSE(r1.ok());
    EXPECT_NE(r1.error().Message().find("albedo"), std::string::npos);
    bad = scene;
    bad.objects[0].mesh.triangles.clear();
    EXPECT_FALSE(PrepareScene(bad).ok());

    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    auto vis = MakeExactVisibility(*rs);
    bad = scene;
    bad.render.spp = 0;
    auto r2 = Render(bad, *rs, *vis, {});
    ASSERT_FALSE(r2.ok());
    EXPECT_NE(r2.error().Message().find("render.spp"), std::string::npos);
    bad = scene;
    bad.camera.width = -3;
    EXPECT_FALSE(Render(bad, *rs, *vis, {}).ok());
    bad = scene;
    bad.camera.up = Vec3f(0.0f, 0.0f, 2.0f);  // parallel to the view direction
    EXPECT_FALSE(Render(bad, *rs, *vis, {}).ok());
    bad = scene;
    bad.objects.push_back(bad.objects[0]);  // rs was prepared from another scene
    EXPECT_FALSE(Render(bad, *rs, *vis, {}).ok());
    EXPECT_FALSE(Render(scene, nullptr, *vis, {}).ok());
}

// The offsets (docs/rendering.md, "Self-intersection offsets"): 1e-6 x the largest vertex
// coordinate of the point's triangle, never more than 1e-4 x the view's diagonal; a point given
// without its triangle takes its object's largest. The clamp's scale: the view's diagonal, but
// at most twice the lit region's (a 10 km ground plane under a 1 m cube sets the first, not the
// second).
TEST(RenderScene, OffsetsFollowTheTrianglesAndTheClampTheLitRegion) {
    auto placed = [](TriangleMesh mesh, Vec3f scale, Vec3f rotateDeg, Vec3f translate) {
        ApplyTransform(mesh, Transform{scale, rotateDeg, translate});
        return mesh;
    };
    const Vec3f one(1.0f), none(0.0f);
    Scene scene;
    scene.objects.push_back(MakeObject(
        "ground", placed(Quad(), Vec3f(10000.0f, 1.0f, 10000.0f), none, none), Vec3f(0.5f), none));
    scene.objects.push_back(
        MakeObject("rock", placed(Cube(), one, none, Vec3f(0.0f, 0.5f, 0.0f)), Vec3f(0.5f), none));
    scene.objects.push_back(
        MakeObject("light", placed(Quad(), one, Vec3f(180.0f, 0.0f, 0.0f), Vec3f(0.0f, 2.5f, 0.0f)),
                   none, Vec3f(5.0f)));
    // On the ground, out of the view.
    scene.objects.push_back(MakeObject("far", placed(Quad(), one, none, Vec3f(3000.0f, 0.0f, 0.0f)),
                                       Vec3f(0.5f), none));
    scene.camera.position = Vec3f(0.0f, 2.5f, 2.5f);
    scene.camera.lookAt = Vec3f(0.0f, 0.3f, 0.0f);
    scene.camera.width = scene.camera.height = 32;
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    const RenderScene& r = **rs;
    // The view: the ground (the far quad is not seen), 14 km across.
    EXPECT_NEAR(r.ViewScale(), 10000.0f * std::sqrt(2.0f), 1.0f);
    EXPECT_EQ(r.MaxOffset(), RenderScene::kOffsetRelative * r.ViewScale());
    const float k = RenderScene::kOffsetPerMagnitude;
    EXPECT_EQ(r.OffsetAt(0, 0), k * 5000.0f);  // the ground's triangles reach 5000
    EXPECT_EQ(r.OffsetAt(1, 0), k * 1.0f);     // the cube's bottom face: y in [0, 1]
    EXPECT_EQ(r.OffsetAt(1, ShadingPoint::kNoPrim), k * 1.0f);
    EXPECT_EQ(r.ObjectOffset(3), k * 3000.5f);
    EXPECT_EQ(r.OffsetAt(9, 0), r.MaxOffset());  // no such object
    EXPECT_EQ(r.Emitters()[0].offset, k * 2.5f);
    // The clamp's scale follows the lit region: the ground the camera sees near the cube.
    EXPECT_LT(r.Scale(), 30.0f);
    EXPECT_GT(r.Scale(), 2 * 2.5f);

    // The cap: a scene far from the origin for its size.
    Scene off;
    off.objects.push_back(MakeObject("quad", placed(Quad(), one, none, Vec3f(1e6f, 0.0f, 0.0f)),
                                     Vec3f(0.5f), Vec3f(1.0f)));
    auto rsOff = PrepareScene(off);
    ASSERT_TRUE(rsOff.ok());
    EXPECT_EQ((*rsOff)->OffsetAt(0, 0), (*rsOff)->MaxOffset());
    EXPECT_LT((*rsOff)->MaxOffset(), k * 1e6f);
}

}  // namespace
}  // namespace sphocc
