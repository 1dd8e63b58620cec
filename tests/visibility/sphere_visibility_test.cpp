// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The sphere back-end against exact rays, the self-shadowing policies (paper section 4.2), the
// hybrid split and determinism across thread counts.
#include <gtest/gtest.h>
#include <random>

#include <sphocc/exact/exact_scene.h>
#include <sphocc/math/rng.h>
#include <sphocc/render/exact_visibility.h>
#include <sphocc/render/render.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/scene/builtin_scenes.h>
#include <sphocc/visibility/sphere_visibility.h>

#include "visibility_test_util.h"

namespace sphocc {
namespace {

using namespace test;

struct Ball3 {
    Vec3f c;
    float r;
};

// Exact Embree rays against finely tessellated spheres (the spheres themselves as geometry) and
// the sphere test against the same spheres agree except near silhouettes, where the cone test's
// approximation and the tessellation differ (paper section 2).
TEST(SphereVisibility, AgreesWithExactRaysAgainstTheSpheresAsGeometry) {
    TempDir dir("agree");
    const std::vector<Ball3> balls{{{-2.5f, 1.2f, -1.5f}, 0.9f}, {{1.5f, 2.0f, -2.0f}, 1.0f},
                                   {{0.0f, 3.5f, 1.5f}, 0.7f},   {{2.5f, 0.8f, 2.0f}, 0.6f},
                                   {{-1.5f, 2.5f, 2.5f}, 0.8f},  {{0.5f, 1.0f, 0.0f}, 0.5f}};
    Scene scene;
    scene.objects.push_back(Floor(6));
    for (size_t i = 0; i < balls.size(); ++i) {
        scene.objects.push_back(
            Ball(dir.Path(), "ball" + std::to_string(i), balls[i].c, balls[i].r, 96));
    }
    scene.objects.push_back(Lamp(8));
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok()) << rs.error().Message();
    auto exact = MakeExactVisibility(*rs);

    for (OccluderSearch search : {OccluderSearch::Linear, OccluderSearch::Tree}) {
        VisibilityOptions opt;
        opt.mode = VisibilityMode::Spheres;
        opt.selfShadow = SelfShadowMode::Exclude;
        opt.search = search;
        auto vis = MakeVisibility(*rs, scene, opt, nullptr);
        ASSERT_TRUE(vis.ok()) << vis.error().Message();

        std::mt19937 gen(7);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        auto outside = [&](Vec3f p) {
            for (const Ball3& b : balls)
                if (Distance(p, b.c) < b.r * 1.01f) return false;
            return true;
        };
        size_t total = 0, agree = 0, blockedExact = 0;
        std::vector<Vec3f> lights;
        std::vector<uint8_t> a, b;
        for (int k = 0; k < 3000; ++k) {
            ShadingPoint x;
            if (k % 2 == 0) {  // on the floor
                x = {{u(gen) * 10 - 5, 0, u(gen) * 10 - 5}, {0, 1, 0}, 0};
                if (!outside(x.p)) continue;
            } else {  // on a ball, facing out
                size_t i = size_t(u(gen) * balls.size()) % balls.size();
                float z = 2 * u(gen) - 1, phi = 2 * kPi * u(gen), s = std::sqrt(1 - z * z);
                Vec3f n(s * std::cos(phi), s * std::sin(phi), z);
                x = {balls[i].c + n * balls[i].r, n, uint32_t(i + 1)};
                if (x.p.y < 0.05f) continue;
            }
            lights.clear();
            while (lights.size() < 16) {
                Vec3f y(u(gen) * 12 - 6, 0.05f + u(gen) * 7, u(gen) * 12 - 6);
                if (outside(y) && Dot(y - x.p, x.n) > 0) lights.push_back(y);
            }
            a.assign(lights.size(), 9);
            b.assign(lights.size(), 9);
            exact->Occluded(x, lights, LightKind::Indirect, a);
            (*vis)->Occluded(x, lights, LightKind::Indirect, b);
            for (size_t j = 0; j < lights.size(); ++j) {
                ++total;
                agree += a[j] == b[j];
                blockedExact += a[j];
            }
        }
        double rate = double(agree) / double(total);
        EXPECT_GT(rate, 0.99) << ToString(search) << ": " << agree << " of " << total;
        EXPECT_GT(double(blockedExact) / double(total), 0.05);  // not a trivial workload
        EXPECT_LT(double(blockedExact) / double(total), 0.6);
    }
}

// Two balls in one object ("pair", the right one's sphere deliberately larger than its mesh) and
// a lone ball ("hover") over the floor; each policy on a case built to separate it.
class SelfShadowTest : public ::testing::Test {
  protected:
    void SetUp() override {
        TriangleMesh pair = UvSphere(32, 64), right = UvSphere(32, 64);
        Transform tl, tr;
        tl.translate = Vec3f(-2, 1.5f, 0);
        tr.translate = Vec3f(2, 1.5f, 0);
        ApplyTransform(pair, tl);
        ApplyTransform(right, tr);
        pair.Append(right);
        Transform th;
        th.translate = Vec3f(0, 1.5f, 4);
        scene_.objects.push_back(Floor(8));
        scene_.objects.push_back(Object("pair", pair, OccluderMode::Spheres));
        scene_.objects.push_back(Object("hover", UvSphere(32, 64), OccluderMode::Spheres, th));
        scene_.objects.push_back(Lamp(9));
        spheres_.resize(scene_.objects.size());
        spheres_[1] = {{{-2, 1.5f, 0}, 1.0f}, {{2, 1.5f, 0}, 1.3f}};
        spheres_[2] = {{{0, 1.5f, 4}, 1.0f}};
        auto rs = PrepareScene(scene_);
        ASSERT_TRUE(rs.ok()) << rs.error().Message();
        rs_ = *rs;
    }
    // Blocked flags of the three cases under one policy.
    std::vector<int> Run(SelfShadowMode mode) {
        VisibilityOptions opt;
        opt.mode = VisibilityMode::Spheres;
        opt.selfShadow = mode;
        auto vis = SphereVisibility::Create(rs_, scene_, spheres_, opt);
        EXPECT_TRUE(vis.ok()) << vis.error().Message();
        std::vector<int> out;
        auto query = [&](ShadingPoint x, Vec3f y) {
            uint8_t b = 9;
            (*vis)->Occluded(x, std::span<const Vec3f>(&y, 1), LightKind::Indirect, {&b, 1});
            out.push_back(b);
        };
        // A: from the left ball towards the right one, straight through its centre.
        query({{-1, 1.5f, 0}, {1, 0, 0}, 1}, {4, 1.5f, 0});
        // C: from the left ball past the right one: its sphere (r 1.3) is hit, its mesh (r 1)
        // is missed (closest approach 1.15 from its centre).
        query({{-1, 1.5f, 0}, {1, 0, 0}, 1}, {5, 3.99f, 0});
        // B: from the floor up through "hover", whose centre is 1.5 < 2 r away.
        query({{0, 0, 4}, {0, 1, 0}, 0}, {0, 5, 4});
        // D: from the top of the right ball's mesh straight up: the point lies inside that
        // ball's own sphere (r 1.3, centre 1 away), which then blocks every light beyond its
        // centre; the ball itself does not block.
        query({{2, 2.5f, 0}, {0, 1, 0}, 1}, {2, 6, 0});
        return out;
    }
    Scene scene_;
    std::vector<std::vector<Sphere>> spheres_;
    std::shared_ptr<const RenderScene> rs_;
};

TEST_F(SelfShadowTest, NoneTestsEverySphere) {
    EXPECT_EQ(Run(SelfShadowMode::None), (std::vector<int>{1, 1, 1, 1}));
}

TEST_F(SelfShadowTest, ExcludeSkipsTheOwnObject) {
    EXPECT_EQ(Run(SelfShadowMode::Exclude), (std::vector<int>{0, 0, 1, 0}));
}

TEST_F(SelfShadowTest, ExactCastsARayAgainstTheOwnTriangles) {
    EXPECT_EQ(Run(SelfShadowMode::Exact), (std::vector<int>{1, 0, 1, 0}));
}

// The own object's near spheres are skipped (D; in A and C the right ball's sphere, 3 > 2.6 away,
// still blocks), another object's near sphere is tested (B: "hover" shadows the floor, as its
// mesh does).
TEST_F(SelfShadowTest, DoubleRadiusSkipsNearSpheresOfTheOwnObject) {
    EXPECT_EQ(Run(SelfShadowMode::DoubleRadius), (std::vector<int>{1, 1, 1, 0}));
}

// Hybrid: the mesh and its sphere set are put in different places, so the answer shows which
// back-end gave it.
TEST(SphereVisibility, HybridUsesExactRaysForDirectAndSpheresForIndirect) {
    Scene scene;
    Transform t;
    t.translate = Vec3f(0, 1.5f, 0);
    scene.objects.push_back(Floor(8));
    scene.objects.push_back(Object("ball", UvSphere(32, 64), OccluderMode::Spheres, t));
    scene.objects.push_back(Lamp(9));
    std::vector<std::vector<Sphere>> spheres(3);
    spheres[1] = {{{3, 1.5f, 0}, 1.0f}};
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Hybrid;
    auto vis = SphereVisibility::Create(*rs, scene, spheres, opt);
    ASSERT_TRUE(vis.ok()) << vis.error().Message();
    EXPECT_STREQ((*vis)->Name(), "hybrid");
    ShadingPoint x{{0, 0, 0}, {0, 1, 0}, 0};
    std::vector<Vec3f> lights{{0, 5, 0}, {6, 3, 0}};
    std::vector<uint8_t> direct(2, 9), indirect(2, 9);
    (*vis)->Occluded(x, lights, LightKind::Direct, direct);
    (*vis)->Occluded(x, lights, LightKind::Indirect, indirect);
    EXPECT_EQ(direct, (std::vector<uint8_t>{1, 0}));    // the mesh at (0, 1.5, 0)
    EXPECT_EQ(indirect, (std::vector<uint8_t>{0, 1}));  // the sphere at (3, 1.5, 0)
    VisibilityCounters c = (*vis)->Counters();
    EXPECT_EQ(c.directQueries, 2u);
    EXPECT_EQ(c.indirectQueries, 2u);
    EXPECT_EQ(c.sphereQueries, 2u);
    EXPECT_EQ(c.blocked, 2u);
}

// The "exact" objects' rays are cast only for segments that meet a box around them
// (SphereVisibility::ExactObjects): every answer is the sphere answer or, where the spheres leave
// a light open, an exact ray's, as when every open light cast its ray. Two small exact objects (a
// thin quad and a cube) beside a sphere object; queries from the floor, from a wall beside the
// quad and from points on the quad's own plane, to lights spread over the scene and to lights
// just outside each box, on its faces and edges, inside the cube, and a NaN light.
TEST(SphereVisibility, ExactObjectsCastRaysOnlyWhereTheirBoxesAreMet) {
    Scene scene;
    Transform tq, tc, tb;
    tq.scale = Vec3f(0.6f, 1.0f, 0.6f);
    tq.translate = Vec3f(0.8f, 1.7f, -0.8f);
    tc.scale = Vec3f(0.4f);
    tc.translate = Vec3f(-1.0f, 0.5f, 0.5f);
    tb.translate = Vec3f(0.0f, 1.0f, 1.5f);
    tb.scale = Vec3f(0.5f);
    scene.objects.push_back(Object("floor", Quad(), OccluderMode::None, [] {
        Transform t;
        t.scale = Vec3f(8.0f, 1.0f, 8.0f);
        return t;
    }()));
    scene.objects.push_back(Object("quad", Quad(), OccluderMode::Exact, tq));
    scene.objects.push_back(Object("cube", Cube(), OccluderMode::Exact, tc));
    scene.objects.push_back(Object("ball", UvSphere(16, 32), OccluderMode::Spheres, tb));
    scene.objects.push_back(Lamp(3));
    std::vector<std::vector<Sphere>> spheres(scene.objects.size());
    spheres[3] = {{{0.0f, 1.0f, 1.5f}, 0.5f}};
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok()) << rs.error().Message();
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    opt.selfShadow = SelfShadowMode::Exclude;
    // Embree rays for the two exact objects, small as they are (the triangle test of small
    // meshes rounds its own way, and the lights below graze the boxes within a few ulps).
    opt.smallMeshTriangles = 0;
    auto vis = SphereVisibility::Create(*rs, scene, spheres, opt);
    ASSERT_TRUE(vis.ok()) << vis.error().Message();
    ASSERT_NE((*vis)->NewTile(), nullptr) << "exact objects must not turn tile culling off";
    // The spheres alone (the exact objects cast nothing), and the exact objects' own scene.
    Scene noExact = scene;
    noExact.objects[1].occluder = noExact.objects[2].occluder = OccluderMode::None;
    auto rsNo = PrepareScene(noExact);
    ASSERT_TRUE(rsNo.ok());
    auto spheresOnly = SphereVisibility::Create(*rsNo, noExact, spheres, opt);
    ASSERT_TRUE(spheresOnly.ok());
    const TriangleMesh* meshes[] = {&scene.objects[1].mesh, &scene.objects[2].mesh};
    auto exact = ExactScene::Build(meshes);
    ASSERT_TRUE(exact.ok());
    // The shading points below lie on object 0 (no triangle given): its largest offset.
    const float eps = (*rs)->ObjectOffset(0);
    ASSERT_EQ(eps, (*rsNo)->ObjectOffset(0));

    Rng rng(17);
    auto uniform = [&](float lo, float hi) { return lo + (hi - lo) * rng.Uniform(); };
    std::vector<Vec3f> lights;
    for (int k = 0; k < 400; ++k) {
        lights.push_back({uniform(-4, 4), uniform(0.05f, 3.5f), uniform(-4, 4)});
    }
    // On and around each box: its corners, face centres and edge midpoints, pushed out by
    // -2 eps .. +2 eps, so that segments graze the boxes.
    for (int o = 1; o <= 2; ++o) {
        const Bounds3f b = scene.objects[o].mesh.Bounds();
        for (int k = 0; k < 27; ++k) {
            const Vec3f f(float(k % 3) * 0.5f, float(k / 3 % 3) * 0.5f, float(k / 9) * 0.5f);
            const Vec3f p = b.lower + b.Diagonal() * f;
            for (float push : {-2.0f, -0.5f, 0.0f, 0.5f, 2.0f}) {
                lights.push_back(p + (p - b.Centre()) * (push * eps));
            }
        }
    }
    lights.push_back(Vec3f(std::nanf("")));
    const ShadingPoint points[] = {
        {{0.8f, 0.0f, -0.8f}, {0, 1, 0}, 0},   // under the quad
        {{-1.0f, 0.0f, 0.9f}, {0, 1, 0}, 0},   // beside the cube
        {{2.5f, 0.0f, 2.5f}, {0, 1, 0}, 0},    // far from both
        {{0.3f, 1.7f, -0.8f}, {1, 0, 0}, 0},   // in the quad's plane, beside it
        {{-1.8f, 0.5f, 0.5f}, {1, 0, 0}, 0}};  // level with the cube
    size_t open = 0, blockedByExact = 0;
    for (const ShadingPoint& x : points) {
        std::vector<uint8_t> got(lights.size(), 9), base(lights.size(), 9);
        (*vis)->Occluded(x, lights, LightKind::Indirect, got);
        (*spheresOnly)->Occluded(x, lights, LightKind::Indirect, base);
        const Vec3f org = x.p + x.n * eps;
        for (size_t j = 0; j < lights.size(); ++j) {
            uint8_t want = base[j];
            const Vec3f d = lights[j] - org;
            if (!want && LengthSquared(d) > 4.0f * eps * eps) {  // NaN: unblocked
                const float tfar = 1.0f - eps / Length(d);
                uint8_t ray = 0;
                exact->OccludedBatch(org, std::span(&d, 1), std::span(&tfar, 1), 0.0f,
                                     std::span(&ray, 1));
                want = ray;
                ++open;
                blockedByExact += ray;
            }
            EXPECT_EQ(int(got[j]), int(want))
                << "light " << j << " from (" << x.p.x << ", " << x.p.y << ", " << x.p.z << ")";
        }
    }
    EXPECT_GT(blockedByExact, 50u);  // the exact objects do block
    // Most open segments meet no box: far fewer rays than open lights.
    EXPECT_LT((*vis)->Counters().exactRays, open / 2);
}

TEST(SphereVisibility, TransformSpheresUsesTheLargestScale) {
    Transform t;
    t.scale = Vec3f(2, -3, 1);
    t.translate = Vec3f(1, 0, 0);
    std::vector<Sphere> in{{{1, 1, 1}, 0.5f}};
    std::vector<Sphere> out = TransformSpheres(in, t);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_FLOAT_EQ(out[0].radius, 1.5f);
    EXPECT_FLOAT_EQ(out[0].centre.x, 3);
    EXPECT_FLOAT_EQ(out[0].centre.y, -3);
    EXPECT_FLOAT_EQ(out[0].centre.z, 1);
}

// A small Cornell render with the blocks as sphere occluders and the walls casting nothing:
// the same image bit for bit with 1 and 2 threads, in spheres and hybrid mode.
TEST(SphereVisibility, RenderIsDeterministicAcrossThreadCounts) {
    CornellSceneOptions co;
    co.width = co.height = 20;
    Scene scene = MakeCornellScene(co);
    scene.render.photons = 60;
    scene.render.lightSamples = 8;
    std::vector<std::vector<Sphere>> spheres(scene.objects.size());
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        SceneObject& o = scene.objects[i];
        if (o.name == "short_block" || o.name == "tall_block") {
            o.occluder = OccluderMode::Spheres;
            Bounds3f b = o.mesh.Bounds();
            Vec3f d = b.Diagonal();
            float r = 0.5f * std::min(d.x, d.z);
            for (float y = b.lower.y + r; y <= b.upper.y; y += r) {
                spheres[i].push_back({{b.Centre().x, y, b.Centre().z}, r});
            }
        } else if (!o.IsEmitter()) {
            o.occluder = OccluderMode::None;
        }
    }
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    for (VisibilityMode mode : {VisibilityMode::Spheres, VisibilityMode::Hybrid}) {
        VisibilityOptions opt;
        opt.mode = mode;
        auto vis = SphereVisibility::Create(*rs, scene, spheres, opt);
        ASSERT_TRUE(vis.ok()) << vis.error().Message();
        std::vector<Image> images;
        for (int threads : {1, 2}) {
            RenderOptions ro;
            ro.threads = threads;
            RenderStats stats;
            auto image = Render(scene, *rs, **vis, ro, &stats);
            ASSERT_TRUE(image.ok()) << image.error().Message();
            EXPECT_EQ(stats.visibilityMode, ToString(mode));
            EXPECT_GT(stats.blockedQueries, 0u);
            images.push_back(std::move(image).value());
        }
        EXPECT_EQ(images[0].rgb, images[1].rgb) << ToString(mode);
    }
}

// Tile culling (docs/rendering.md, "Tile culling") drops only spheres that cannot block: the
// render with it equals the render without it pixel for pixel, for every self-shadow policy and
// search that takes the tile path, at 1 and 2 samples per pixel and 1 and 2 threads.
TEST(SphereVisibility, TileCullingGivesTheSameImage) {
    CornellSceneOptions co;
    co.width = 36;
    co.height = 28;  // partial tiles at the image edges
    Scene scene = MakeCornellScene(co);
    scene.render.photons = 150;
    scene.render.lightSamples = 6;
    std::vector<std::vector<Sphere>> spheres(scene.objects.size());
    Rng rng(5);
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        SceneObject& o = scene.objects[i];
        if (o.name == "short_block" || o.name == "tall_block") {
            // Spheres of random sizes filling the block's box, some poking out of it.
            o.occluder = OccluderMode::Spheres;
            const Bounds3f b = o.mesh.Bounds();
            const Vec3f d = b.Diagonal();
            for (int k = 0; k < 70; ++k) {
                const Vec3f c(b.lower.x + d.x * rng.Uniform(), b.lower.y + d.y * rng.Uniform(),
                              b.lower.z + d.z * rng.Uniform());
                spheres[i].push_back({c, (0.05f + 0.2f * rng.Uniform()) * d.x});
            }
        } else {
            o.occluder = OccluderMode::None;  // as in the demo: only the blocks cast shadows
        }
    }
    // The same blocks in a set of 1140 spheres, the other 1000 far below the floor (they meet
    // no block's hull): blocks whose direct lists exceed 48 spheres but stay under a quarter of
    // the set take OccludedAmong too (kDirectAmongMaxSpheres).
    std::vector<std::vector<Sphere>> padded = spheres;
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        if (scene.objects[i].name != "short_block") continue;
        for (int k = 0; k < 1000; ++k) {
            padded[i].push_back({Vec3f(100.0f * rng.Uniform(), -500.0f - float(k), 0.0f), 0.5f});
        }
    }
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    struct Case {
        SelfShadowMode selfShadow;
        OccluderSearch search;
        int spp;
        VisibilityMode mode = VisibilityMode::Spheres;
        bool padded = false;      // the 1140-sphere set
        bool exactBlock = false;  // the short block an "exact" object (its rays after the tile)
        // The short block's 10 triangles as a small mesh (TriangleOccluder, culled per tile)
        // or, with 0, through Embree rays; under Map, the tall block's own triangles too.
        size_t smallMesh = kSmallMeshTriangles;
    };
    const Case cases[] = {
        {SelfShadowMode::DoubleRadius, OccluderSearch::Auto, 1},
        {SelfShadowMode::None, OccluderSearch::Linear, 2},
        {SelfShadowMode::Exclude, OccluderSearch::Tree, 1},
        {SelfShadowMode::DoubleRadius, OccluderSearch::Auto, 1, VisibilityMode::Hybrid},
        {SelfShadowMode::Exclude, OccluderSearch::Auto, 1, VisibilityMode::Spheres, true},
        {SelfShadowMode::DoubleRadius, OccluderSearch::Auto, 1, VisibilityMode::Spheres, false,
         true},
        {SelfShadowMode::DoubleRadius, OccluderSearch::Auto, 1, VisibilityMode::Spheres, false,
         true, 0},
        {SelfShadowMode::Map, OccluderSearch::Auto, 1, VisibilityMode::Spheres, false, true},
        {SelfShadowMode::Map, OccluderSearch::Auto, 1, VisibilityMode::Hybrid, false, true}};
    Scene exactScene = scene;
    for (SceneObject& o : exactScene.objects) {
        if (o.name == "short_block") o.occluder = OccluderMode::Exact;
    }
    auto rsExact = PrepareScene(exactScene);
    ASSERT_TRUE(rsExact.ok());
    for (const Case& c : cases) {
        Scene& sc = c.exactBlock ? exactScene : scene;
        const std::shared_ptr<const RenderScene>& prepared = c.exactBlock ? *rsExact : *rs;
        sc.render.spp = c.spp;
        VisibilityOptions opt;
        opt.mode = c.mode;
        opt.selfShadow = c.selfShadow;
        opt.search = c.search;
        opt.smallMeshTriangles = c.smallMesh;
        auto vis = SphereVisibility::Create(prepared, sc, c.padded ? padded : spheres, opt);
        ASSERT_TRUE(vis.ok()) << vis.error().Message();
        ASSERT_NE((*vis)->NewTile(), nullptr) << "this case must take the tile path";
        std::vector<Image> images;
        std::vector<uint64_t> blocked;
        for (int k = 0; k < 3; ++k) {
            RenderOptions ro;
            ro.threads = k == 2 ? 2 : 1;
            ro.tileCulling = k != 0;
            RenderStats stats;
            auto image = Render(sc, prepared, **vis, ro, &stats);
            ASSERT_TRUE(image.ok()) << image.error().Message();
            images.push_back(std::move(image).value());
            blocked.push_back(stats.blockedQueries);
        }
        EXPECT_GT(blocked[0], 0u);
        EXPECT_EQ(blocked[0], blocked[1]);
        EXPECT_EQ(blocked[0], blocked[2]);
        EXPECT_EQ(images[0].rgb, images[1].rgb) << "tile culling changed the image";
        EXPECT_EQ(images[0].rgb, images[2].rgb) << "tile culling at 2 threads";
    }
}

// Large batches on large sets are queried in spatial order (SphereQuery's SpatialOrder): every
// light's answer equals its answer queried alone (one light: no reordering, the linear kernel),
// for area-light-like batches on a long emitter, with duplicates, lights inside spheres and a
// NaN light among them.
TEST(SphereVisibility, SpatialOrderGivesEveryLightItsOwnAnswer) {
    Scene scene;
    scene.objects.push_back(Floor(20));
    scene.objects.push_back(Lamp(6));
    std::vector<std::vector<Sphere>> spheres(scene.objects.size());
    // 8 x 100 spheres in a row of clumps, as 8 objects' sets (the first object's only).
    Rng rng(9);
    for (int o = 0; o < 8; ++o) {
        for (int k = 0; k < 100; ++k) {
            const Vec3f c(float(o) - 3.5f + 0.6f * (rng.Uniform() - 0.5f),
                          0.1f + 0.8f * rng.Uniform(), 0.6f * (rng.Uniform() - 0.5f));
            spheres[0].push_back({c, 0.03f + 0.12f * rng.Uniform()});
        }
    }
    scene.objects[0].occluder = OccluderMode::Spheres;
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok()) << rs.error().Message();
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    opt.selfShadow = SelfShadowMode::None;
    auto vis = SphereVisibility::Create(*rs, scene, spheres, opt);
    ASSERT_TRUE(vis.ok()) << vis.error().Message();
    std::vector<Vec3f> lights;
    std::vector<uint8_t> batch;
    size_t blocked = 0, total = 0;
    for (int p = 0; p < 200; ++p) {
        // Points on the floor (not on a sphere object: object id 99 has no spheres).
        const ShadingPoint x{
            {8.0f * (rng.Uniform() - 0.5f), 0.0f, 3.0f * (rng.Uniform() - 0.5f)}, {0, 1, 0}, 99};
        lights.clear();
        for (int j = 0; j < 100; ++j) {  // samples of an 8 x 1.5 light at height 2.5
            lights.push_back({8.0f * (rng.Uniform() - 0.5f), 2.5f, 1.5f * (rng.Uniform() - 0.5f)});
        }
        lights[7] = lights[3];                    // a duplicate
        lights[11] = spheres[0][p % 800].centre;  // inside a sphere
        if (p % 10 == 0) lights[20] = Vec3f(std::nanf(""), 1.0f, 0.0f);
        batch.assign(lights.size(), 7);
        (*vis)->Occluded(x, lights, LightKind::Direct, batch);
        for (size_t j = 0; j < lights.size(); ++j) {
            uint8_t alone = 7;
            (*vis)->Occluded(x, std::span(&lights[j], 1), LightKind::Direct, std::span(&alone, 1));
            ASSERT_EQ(batch[j], alone) << "point " << p << " light " << j;
            blocked += alone;
            ++total;
        }
    }
    EXPECT_GT(blocked, total / 20) << "the row must block some samples";
    EXPECT_LT(blocked, total - total / 20);
}

// A point light's direct light goes through the same Visibility as the area lights' samples:
// the ball's sphere (at the origin's zenith; its mesh stands aside) shadows the floor under it
// in sphere mode, and only there: exact rays (exact mode, and hybrid mode's direct light) see the
// mesh, which is not in the way.
TEST(SphereVisibility, SpheresShadowAPointLight) {
    Scene scene;
    Transform t;
    t.scale = Vec3f(0.5f);
    t.translate = Vec3f(3, 1, 0);
    scene.objects.push_back(Floor(8));
    scene.objects.push_back(Object("ball", UvSphere(16, 32), OccluderMode::Spheres, t));
    PunctualLight lamp;
    lamp.position = Vec3f(0, 3, 0);
    lamp.intensity = Vec3f(5.0f);
    scene.lights.push_back(lamp);
    scene.camera.position = Vec3f(0, 0.6f, 2.5f);
    scene.camera.lookAt = Vec3f(0, 0, 0);
    scene.camera.fovYDeg = 20;
    scene.camera.width = scene.camera.height = 9;
    scene.render.photons = 0;
    scene.render.lightSamples = 1;
    std::vector<std::vector<Sphere>> spheres(2);
    spheres[1] = {{{0, 1, 0}, 0.5f}};
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok()) << rs.error().Message();
    auto centre = [&](const Visibility& vis) {
        RenderStats stats;
        auto image = Render(scene, *rs, vis, RenderOptions{}, &stats);
        EXPECT_TRUE(image.ok()) << image.error().Message();
        EXPECT_EQ(stats.directQueries, 81u);  // one connection per pixel
        return image->At(4, 4).x;
    };
    // Lit: about I cos / r^2 x albedo / pi, r = 3 straight above.
    const float lit = centre(*MakeExactVisibility(*rs));
    EXPECT_NEAR(lit, 5.0f / 9.0f * 0.8f / kPi, 0.02f * lit);  // the pixel spans 0.4 along z
    for (VisibilityMode mode : {VisibilityMode::Spheres, VisibilityMode::Hybrid}) {
        VisibilityOptions opt;
        opt.mode = mode;
        auto vis = SphereVisibility::Create(*rs, scene, spheres, opt);
        ASSERT_TRUE(vis.ok()) << vis.error().Message();
        EXPECT_EQ(centre(**vis), mode == VisibilityMode::Spheres ? 0.0f : lit) << ToString(mode);
    }
}

// Instances of one mesh (a shared objectMesh under similarities, one of them mirrored) share
// one own-object BVH and one set of supporting planes; their own-object answers ("exact"
// policy: the own triangles by ray, no spheres of their own in the way) are those of the same
// scene whose objects each build their own, but for rays grazing an edge.
TEST(SphereVisibility, InstancesShareTheirOwnObjectAndAnswerAlike) {
    TorusKnotParams kp;
    kp.segments = 96;
    kp.sides = 12;
    const auto knot = std::make_shared<const TriangleMesh>(TorusKnot(kp));
    Scene shared;
    shared.objects.push_back(Floor(8));
    Transform ts[3];
    ts[0].scale = Vec3f(0.8f);
    ts[0].translate = Vec3f(-3, 1.2f, 0);
    ts[1].scale = Vec3f(1.1f);
    ts[1].rotateDeg = Vec3f(30, 50, -20);
    ts[1].translate = Vec3f(1, 1.5f, 2);
    ts[2].scale = Vec3f(-0.9f, 0.9f, 0.9f);  // a mirror
    ts[2].rotateDeg = Vec3f(90, 0, 0);
    ts[2].translate = Vec3f(3, 1.2f, -2);
    for (int k = 0; k < 3; ++k) {
        SceneObject o = Object("knot" + std::to_string(k), *knot, OccluderMode::Spheres, ts[k]);
        o.objectMesh = knot;
        shared.objects.push_back(std::move(o));
    }
    shared.objects.push_back(Lamp(9));
    Scene own = shared;
    for (SceneObject& o : own.objects) o.objectMesh = nullptr;
    // One small sphere per knot, far below the floor: the sphere test never blocks here.
    std::vector<std::vector<Sphere>> spheres(shared.objects.size());
    for (int k = 1; k <= 3; ++k) spheres[size_t(k)] = {{{0, -50, 0}, 0.01f}};
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    opt.selfShadow = SelfShadowMode::Exact;
    auto rsShared = PrepareScene(shared), rsOwn = PrepareScene(own);
    ASSERT_TRUE(rsShared.ok() && rsOwn.ok());
    auto a = SphereVisibility::Create(*rsShared, shared, spheres, opt);
    auto b = SphereVisibility::Create(*rsOwn, own, spheres, opt);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ((*a)->OwnMeshesShared(), 1u);
    EXPECT_EQ((*b)->OwnMeshesShared(), 0u);
    Rng rng(17);
    size_t queries = 0, agree = 0, blocked = 0;
    for (uint32_t k = 1; k <= 3; ++k) {
        const TriangleMesh& m = shared.objects[k].mesh;
        for (int i = 0; i < 300; ++i) {
            const uint32_t prim =
                uint32_t(rng.Uniform() * float(m.NumTriangles())) % uint32_t(m.NumTriangles());
            const auto& tri = m.triangles[prim];
            const float u = rng.Uniform(), v = rng.Uniform() * (1 - u);
            ShadingPoint x;
            x.p = m.positions[tri[0]] * (1 - u - v) + m.positions[tri[1]] * u +
                  m.positions[tri[2]] * v;
            x.n = Normalize(m.GeometricNormal(prim));
            x.object = k;
            x.prim = prim;
            x.u = u;
            x.v = v;
            std::vector<Vec3f> lights;
            for (int j = 0; j < 16; ++j) {
                lights.push_back(x.p + Vec3f(6 * rng.Uniform() - 3, 6 * rng.Uniform() - 3,
                                             6 * rng.Uniform() - 3));
            }
            std::vector<uint8_t> ba(lights.size(), 9), bb(lights.size(), 9);
            (*a)->Occluded(x, lights, LightKind::Indirect, ba);
            (*b)->Occluded(x, lights, LightKind::Indirect, bb);
            for (size_t j = 0; j < lights.size(); ++j) {
                ++queries;
                agree += ba[j] == bb[j];
                blocked += bb[j];
            }
        }
    }
    EXPECT_GT(blocked, queries / 10);  // the knots do shadow themselves
    EXPECT_GE(agree, queries - queries / 500);
}

}  // namespace
}  // namespace sphocc
