// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// MakeVisibility: parse helpers, modes, sphere files, generated sets moved from mesh coordinates
// (instances, frames, non-uniform scales), --spheres 0, bad input.
#include <gtest/gtest.h>

#include <sphocc/core/file.h>
#include <sphocc/core/log.h>
#include <sphocc/math/rng.h>
#include <sphocc/render/exact_visibility.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/scene/animation.h>
#include <sphocc/visibility/sphere_cache.h>
#include <sphocc/visibility/visibility_factory.h>

#include "visibility_test_util.h"

namespace sphocc {
namespace {

using namespace test;

TEST(VisibilityParse, AcceptsEveryNameAndRejectsOthers) {
    EXPECT_EQ(*ParseVisibilityMode("exact"), VisibilityMode::Exact);
    EXPECT_EQ(*ParseVisibilityMode("spheres"), VisibilityMode::Spheres);
    EXPECT_EQ(*ParseVisibilityMode("hybrid"), VisibilityMode::Hybrid);
    EXPECT_EQ(*ParseSelfShadow("none"), SelfShadowMode::None);
    EXPECT_EQ(*ParseSelfShadow("exclude"), SelfShadowMode::Exclude);
    EXPECT_EQ(*ParseSelfShadow("exact"), SelfShadowMode::Exact);
    EXPECT_EQ(*ParseSelfShadow("double-radius"), SelfShadowMode::DoubleRadius);
    EXPECT_EQ(*ParseOccluderSearch("linear"), OccluderSearch::Linear);
    EXPECT_EQ(*ParseOccluderSearch("tree"), OccluderSearch::Tree);
    EXPECT_EQ(*ParseOccluderSearch("auto"), OccluderSearch::Auto);
    auto bad = ParseSelfShadow("double");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().Message().find("double-radius"), std::string::npos);
    EXPECT_NE(bad.error().Message().find("'double'"), std::string::npos);
    EXPECT_FALSE(ParseVisibilityMode("Exact").ok());
    EXPECT_FALSE(ParseOccluderSearch("").ok());
    for (auto m : {VisibilityMode::Exact, VisibilityMode::Spheres, VisibilityMode::Hybrid}) {
        EXPECT_EQ(*ParseVisibilityMode(ToString(m)), m);
    }
    for (auto m : {SelfShadowMode::None, SelfShadowMode::Exclude, SelfShadowMode::Exact,
                   SelfShadowMode::DoubleRadius}) {
        EXPECT_EQ(*ParseSelfShadow(ToString(m)), m);
    }
}

Scene OneBallScene(const fs::path& dir) {
    Scene scene;
    scene.objects.push_back(Floor(4));
    scene.objects.push_back(Ball(dir, "ball", {0, 1.5f, 0}, 1.0f, 16));
    scene.objects.push_back(Lamp(6));
    return scene;
}

// MakeVisibility in spheres mode with default options on the prepared scene; null on a failure.
std::unique_ptr<Visibility> SphereModeVisibility(const Scene& scene) {
    auto rs = PrepareScene(scene);
    EXPECT_TRUE(rs.ok());
    if (!rs.ok()) return nullptr;
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    auto vis = MakeVisibility(*rs, scene, opt, nullptr);
    EXPECT_TRUE(vis.ok()) << vis.error().Message();
    return vis.ok() ? std::move(*vis) : nullptr;
}

TEST(MakeVisibility, ExactModeIsTheExactBackEnd) {
    TempDir dir("exact");
    Scene scene = OneBallScene(dir.Path());
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    VisibilityInfo info;
    auto vis = MakeVisibility(*rs, scene, {}, &info);
    ASSERT_TRUE(vis.ok()) << vis.error().Message();
    EXPECT_STREQ((*vis)->Name(), "exact");
    EXPECT_EQ(info.mode, "exact");
    EXPECT_TRUE(info.spheresPerObject.empty());
}

TEST(MakeVisibility, SpheresFileIsTransformedToWorldSpace) {
    TempDir dir("file");
    Scene scene = OneBallScene(dir.Path());
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    VisibilityInfo info;
    auto vis = MakeVisibility(*rs, scene, opt, &info);
    ASSERT_TRUE(vis.ok()) << vis.error().Message();
    EXPECT_STREQ((*vis)->Name(), "spheres");
    ASSERT_EQ(info.spheresPerObject.size(), 1u);
    EXPECT_EQ(info.spheresPerObject[0].first, "ball");
    EXPECT_EQ(info.spheresPerObject[0].second, 1u);
    // Straight up through the ball's centre (0, 1.5, 0): blocked; beside it: open.
    ShadingPoint x{{0, 0, 0}, {0, 1, 0}, 0};
    std::vector<Vec3f> lights{{0, 5, 0}, {4, 3, 0}, {0, 1.5f, 1.8f}, {0, 1.0f, 0.3f}};
    std::vector<uint8_t> blocked(lights.size(), 9);
    (*vis)->Occluded(x, lights, LightKind::Indirect, blocked);
    EXPECT_EQ(blocked[0], 1);
    EXPECT_EQ(blocked[1], 0);
    EXPECT_EQ(blocked[2], 0);  // beside the sphere (radius 1 after the transform)
    EXPECT_EQ(blocked[3], 0);  // inside it, nearer than its centre: the cone test says open
    VisibilityCounters c = GetVisibilityCounters(**vis);
    EXPECT_EQ(c.indirectQueries, 4u);
    EXPECT_EQ(c.blocked, 1u);
    EXPECT_EQ(c.sphereQueries, 4u);
}

TEST(MakeVisibility, SpheresFileUnderNonUniformScaleIsRefusedNamingSceneAndObject) {
    TempDir dir("nonuniform-file");
    Scene scene = OneBallScene(dir.Path());
    scene.file = dir.Path() / "stretched.json";
    scene.objects[1].transform.scale = Vec3f(1, 2, 1);
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Hybrid;
    auto vis = MakeVisibility(*rs, scene, opt, nullptr);
    ASSERT_FALSE(vis.ok());
    const std::string m = vis.error().Message();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_NE(m.find("stretched.json: object \"ball\""), std::string::npos) << m;
    EXPECT_NE(m.find("ball.json"), std::string::npos) << m;
    EXPECT_NE(m.find("scale (1, 2, 1) is not uniform"), std::string::npos) << m;
    // A uniform scale, and --spheres N (which generates instead of reading the file), are fine.
    opt.spheresOverride = 5;
    opt.cacheDir = dir.Path() / "cache";
    EXPECT_TRUE(MakeVisibility(*rs, scene, opt, nullptr).ok());
    scene.objects[1].transform.scale = Vec3f(1.5f);
    opt.spheresOverride = -1;
    EXPECT_TRUE(MakeVisibility(*rs, scene, opt, nullptr).ok());
    // A matrix that shears or stretches is refused the same way; a rotation with one scale is not.
    scene.objects[1].transform = Transform{};
    AffineMatrix shear;
    shear.m[1] = 0.5;
    scene.objects[1].matrix = shear;
    vis = MakeVisibility(*rs, scene, opt, nullptr);
    ASSERT_FALSE(vis.ok());
    EXPECT_NE(vis.error().Message().find("matrix scales the mesh's axes by (1, 1.11803399, 1)"),
              std::string::npos)
        << vis.error().Message();
    scene.objects[1].matrix = AffineMatrix{{0, -2, 0, 0, 2, 0, 0, 1.5, 0, 0, 2, 0}};
    EXPECT_TRUE(MakeVisibility(*rs, scene, opt, nullptr).ok());
}

TEST(MakeVisibility, MatrixMovesAndScalesASpheresFile) {
    TempDir dir("matrix-file");
    Scene scene = OneBallScene(dir.Path());
    // The unit sphere of the ball's file, rotated 90 degrees about z, scaled by 1 and moved to
    // (0, 1.5, 0): the same world sphere as the ball's transform gives.
    scene.objects[1].transform = Transform{};
    scene.objects[1].matrix = AffineMatrix{{0, -1, 0, 0, 1, 0, 0, 1.5, 0, 0, 1, 0}};
    std::unique_ptr<Visibility> vis = SphereModeVisibility(scene);
    ASSERT_TRUE(vis);
    ShadingPoint x{{0, 0, 0}, {0, 1, 0}, 0};
    std::vector<Vec3f> lights{{0, 5, 0}, {0, 1.5f, 1.8f}};
    std::vector<uint8_t> blocked(lights.size(), 9);
    vis->Occluded(x, lights, LightKind::Indirect, blocked);
    EXPECT_EQ(blocked[0], 1);
    EXPECT_EQ(blocked[1], 0);
}

TEST(MakeVisibility, GeneratedSetUnderNonUniformScaleFollowsTheScaledMeshAndIsCachedByIt) {
    TempDir dir("nonuniform-gen");
    auto stretched = [&](Vec3f scale) {
        Scene scene;
        scene.objects.push_back(Floor(4));
        Transform t;
        t.scale = scale;
        t.translate = Vec3f(0, 1.5f, 0);
        scene.objects.push_back(Object("egg", UvSphere(12, 24), OccluderMode::Spheres, t));
        scene.objects.back().nSpheres = 40;
        scene.objects.push_back(Lamp(6));
        return scene;
    };
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    opt.cacheDir = dir.Path() / "cache";
    // An ellipsoid 0.5 wide in x and y and 2 long in z.
    Scene scene = stretched(Vec3f(0.5f, 0.5f, 2.0f));
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    VisibilityInfo info;
    auto vis = MakeVisibility(*rs, scene, opt, &info);
    ASSERT_TRUE(vis.ok()) << vis.error().Message();
    EXPECT_EQ(info.cacheMisses, 1u);
    // Straight up at z = 1.2 (inside the long axis): blocked. At x = 0.8 (beyond the short
    // axis, inside a sphere inflated to the largest factor): open.
    std::vector<uint8_t> blocked(1, 9);
    ShadingPoint along{{0, 0, 1.2f}, {0, 1, 0}, 0};
    (*vis)->Occluded(along, std::vector<Vec3f>{{0, 5, 1.2f}}, LightKind::Indirect, blocked);
    EXPECT_EQ(blocked[0], 1);
    ShadingPoint beside{{0.8f, 0, 0}, {0, 1, 0}, 0};
    (*vis)->Occluded(beside, std::vector<Vec3f>{{0.8f, 5, 0}}, LightKind::Indirect, blocked);
    EXPECT_EQ(blocked[0], 0);
    // Another scale is another cache entry; the first scale again is a hit.
    Scene other = stretched(Vec3f(2.0f, 0.5f, 0.5f));
    auto rs2 = PrepareScene(other);
    ASSERT_TRUE(rs2.ok());
    ASSERT_TRUE(MakeVisibility(*rs2, other, opt, &info).ok());
    EXPECT_EQ(info.cacheMisses, 1u);
    EXPECT_EQ(info.cacheHits, 0u);
    ASSERT_TRUE(MakeVisibility(*rs, scene, opt, &info).ok());
    EXPECT_EQ(info.cacheHits, 1u);
    EXPECT_EQ(info.cacheMisses, 0u);
}

// An object of a shared mesh in its own coordinates, at `t`, with a generated set of 30 spheres.
SceneObject Instance(const std::string& name, const std::shared_ptr<const TriangleMesh>& mesh,
                     const Transform& t = {}) {
    SceneObject o = Object(name, *mesh, OccluderMode::Spheres, t);
    o.objectMesh = mesh;
    o.nSpheres = 30;
    return o;
}

// The set MakeSphereSets should cut from `mesh` in its own coordinates: the tree's 30-sphere cut,
// calibrated (no cache), with the options' seed.
std::vector<Sphere> MeshSpaceCut(const TriangleMesh& mesh, const VisibilityOptions& opt) {
    SphereGenParams params;
    params.seed = opt.seed;
    params.nSamples = opt.nSamples;
    auto tree = GenerateSphereTree(mesh, params);
    EXPECT_TRUE(tree.ok());
    if (!tree.ok()) return {};
    std::vector<Sphere> cut = tree->Cut(30);
    EXPECT_TRUE(CalibrateCut(mesh, params, cut).ok());
    return cut;
}

void ExpectSameSpheres(const std::vector<Sphere>& got, const std::vector<Sphere>& want,
                       const std::string& what) {
    ASSERT_EQ(got.size(), want.size()) << what;
    for (size_t k = 0; k < got.size(); ++k) {
        EXPECT_EQ(got[k].centre, want[k].centre) << what << " sphere " << k;
        EXPECT_EQ(got[k].radius, want[k].radius) << what << " sphere " << k;
    }
}

TEST(MakeVisibility, InstancesOfOneMeshShareOneSetMovedByEachSimilarity) {
    TempDir dir("instances");
    auto egg = std::make_shared<const TriangleMesh>(UvSphere(12, 24));
    Transform a;
    a.scale = Vec3f(0.5f);
    a.rotateDeg = Vec3f(10, 20, 30);
    a.translate = Vec3f(1, 1, 0);
    // A rotation by 90 degrees about z, scaled by 2, moved to (-2, 1.5, 0).
    const AffineMatrix m{{0, -2, 0, -2, 2, 0, 0, 1.5, 0, 0, 2, 0}};
    Scene scene;
    scene.objects.push_back(Floor(4));
    scene.objects.push_back(Instance("a", egg, a));
    scene.objects.push_back(Instance("b", egg));
    for (Vec3f& p : scene.objects.back().mesh.positions) p = m.Apply(p);
    scene.objects.back().matrix = m;
    scene.objects.push_back(Lamp(6));
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    opt.cacheDir = dir.Path() / "cache";

    // By hand: the mesh-space cut, centres through each transform, radii times its scale.
    const std::vector<Sphere> cut = MeshSpaceCut(*egg, opt);
    std::vector<Sphere> wantA, wantB;
    for (const Sphere& s : cut) {
        wantA.push_back({a.Apply(s.centre), s.radius * 0.5f});
        wantB.push_back({m.Apply(s.centre), float(double(s.radius) * 2.0)});
    }
    for (int pass = 0; pass < 2; ++pass) {
        VisibilityInfo info;
        auto sets = MakeSphereSets(scene, opt, info);
        ASSERT_TRUE(sets.ok()) << sets.error().Message();
        ASSERT_EQ(sets->size(), 4u);
        EXPECT_TRUE((*sets)[0].empty());
        ExpectSameSpheres((*sets)[1], wantA, "transform");
        ExpectSameSpheres((*sets)[2], wantB, "matrix");
        // One tree and one cut for both instances: the first pass generates it, the second reads
        // it from the cache; the second instance takes the first one's cut either way.
        EXPECT_EQ(info.cacheMisses, pass == 0 ? 1u : 0u);
        EXPECT_EQ(info.cacheHits, pass == 0 ? 0u : 1u);
        EXPECT_EQ(info.calibrationMisses, pass == 0 ? 1u : 0u);
        EXPECT_EQ(info.calibrationHits, pass == 0 ? 0u : 1u);
        EXPECT_EQ(info.setsReused, 1u);
    }
    // The cache entry is the mesh's in its own coordinates, whatever the transforms.
    SphereGenParams params;
    params.seed = opt.seed;
    EXPECT_TRUE(fs::exists(SphereCachePath(opt.cacheDir, SphereCacheKey(*egg, params))));
}

TEST(MakeVisibility, AnimatedObjectIsCutOnceAndMovedToEachFrame) {
    TempDir dir("frames");
    auto egg = std::make_shared<const TriangleMesh>(UvSphere(12, 24));
    Scene scene;
    scene.objects.push_back(Floor(4));
    scene.objects.push_back(Instance("egg", egg));
    Keyframe k0, k1;
    k0.transform.scale = Vec3f(0.8f);
    k0.transform.translate = Vec3f(0, 1.5f, 0);
    k1.frame = 4;
    k1.transform.scale = Vec3f(1.2f);
    k1.transform.rotateDeg = Vec3f(0, 90, 45);
    k1.transform.translate = Vec3f(1, 2, 0.5f);
    scene.objects.back().animation = {k0, k1};
    scene.objects.push_back(Lamp(6));
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    opt.cacheDir = dir.Path() / "cache";
    SphereSetMemo memo;
    std::vector<Sphere> previous;
    for (int f = 0; f <= 5; ++f) {
        auto at = SceneAtFrame(scene, f);
        ASSERT_TRUE(at.ok()) << at.error().Message();
        VisibilityInfo info;
        auto sets = MakeSphereSets(*at, opt, info, &memo);
        ASSERT_TRUE(sets.ok()) << sets.error().Message();
        // Frame 0 cuts the set (generating its tree); every later frame only moves it.
        EXPECT_EQ(info.cacheMisses, f == 0 ? 1u : 0u) << f;
        EXPECT_EQ(info.cacheHits, 0u) << f;
        EXPECT_EQ(info.calibrationHits + info.calibrationMisses, f == 0 ? 1u : 0u) << f;
        EXPECT_EQ(info.setsReused, f == 0 ? 0u : 1u) << f;
        EXPECT_EQ(memo.Size(), 1u);
        // The same set as a render of that frame alone gives (from the cache, no memo).
        VisibilityInfo alone;
        auto still = MakeSphereSets(*at, opt, alone);
        ASSERT_TRUE(still.ok());
        EXPECT_EQ(alone.cacheHits, 1u);
        ExpectSameSpheres((*sets)[1], (*still)[1], "frame " + std::to_string(f));
        if (f > 0 && f < 5) {
            EXPECT_NE((*sets)[1][0].centre, previous[0].centre) << f;
        }
        previous = (*sets)[1];
    }
}

TEST(MakeVisibility, GeneratedSetUnderNonUniformScaleComesFromTheWorldSpaceMesh) {
    TempDir dir("nonuniform-object");
    auto egg = std::make_shared<const TriangleMesh>(UvSphere(12, 24));
    Transform t;
    t.scale = Vec3f(0.5f, 0.5f, 2.0f);
    t.rotateDeg = Vec3f(0, 30, 0);
    t.translate = Vec3f(0, 1.5f, 0);
    Scene scene;
    scene.objects.push_back(Floor(4));
    scene.objects.push_back(Instance("egg", egg, t));
    scene.objects.push_back(Lamp(6));
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    opt.cacheDir = dir.Path() / "cache";
    VisibilityInfo info;
    auto sets = MakeSphereSets(scene, opt, info);
    ASSERT_TRUE(sets.ok()) << sets.error().Message();
    EXPECT_EQ(info.cacheMisses, 1u);
    EXPECT_EQ(info.tMoveSpheresS, 0.0);
    // The set of the world-space mesh, cut and calibrated there, and cached by it.
    ExpectSameSpheres((*sets)[1], MeshSpaceCut(scene.objects[1].mesh, opt), "non-uniform");
    SphereGenParams params;
    params.seed = opt.seed;
    EXPECT_TRUE(
        fs::exists(SphereCachePath(opt.cacheDir, SphereCacheKey(scene.objects[1].mesh, params))));
    EXPECT_FALSE(fs::exists(SphereCachePath(opt.cacheDir, SphereCacheKey(*egg, params))));
}

TEST(MakeVisibility, ZeroSpheresCastNothingWithAWarning) {
    TempDir dir("zero");
    Scene scene = OneBallScene(dir.Path());
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    opt.spheresOverride = 0;
    opt.cacheDir = dir.Path() / "cache";
    VisibilityInfo info;
    int warnings = WarningCount();
    auto vis = MakeVisibility(*rs, scene, opt, &info);
    ASSERT_TRUE(vis.ok()) << vis.error().Message();
    EXPECT_GT(WarningCount(), warnings);
    ASSERT_EQ(info.spheresPerObject.size(), 1u);
    EXPECT_EQ(info.spheresPerObject[0].second, 0u);
    ShadingPoint x{{0, 0, 0}, {0, 1, 0}, 0};
    std::vector<Vec3f> lights{{0, 5, 0}};
    std::vector<uint8_t> blocked(1, 9);
    (*vis)->Occluded(x, lights, LightKind::Direct, blocked);
    EXPECT_EQ(blocked[0], 0);
}

TEST(MakeVisibility, BadSphereFilesAreErrorsNamingTheFile) {
    TempDir dir("bad");
    Scene scene = OneBallScene(dir.Path());
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Hybrid;
    const char* bodies[] = {
        "{ not json",
        R"({"format": "sphocc-spheres", "version": 1, "spheres": []})",
        R"({"format": "sphocc-spheres", "version": 1, "spheres": [[0, 0, 0, -1]]})",
        R"({"format": "sphocc-spheres", "version": 99, "spheres": [[0, 0, 0, 1]]})",
    };
    for (const char* body : bodies) {
        fs::path file = dir.Path() / "broken.json";
        ASSERT_TRUE(WriteFileAtomic(file, body).ok());
        scene.objects[1].spheresFile = file;
        auto vis = MakeVisibility(*rs, scene, opt, nullptr);
        ASSERT_FALSE(vis.ok()) << body;
        EXPECT_NE(vis.error().Message().find("broken.json"), std::string::npos)
            << vis.error().Message();
        EXPECT_NE(vis.error().Message().find("ball"), std::string::npos);
    }
}

TEST(MakeVisibility, ObjectsMarkedNoneCastNothingAndExactObjectsCastExactly) {
    TempDir dir("none");
    Scene scene = OneBallScene(dir.Path());
    // A slab at y = 3 over x > 1: exact; the ball: none.
    Transform t;
    t.scale = Vec3f(2, 1, 2);
    t.translate = Vec3f(2.2f, 3, 0);
    scene.objects.push_back(Object("slab", Quad(), OccluderMode::Exact, t));
    scene.objects[1].occluder = OccluderMode::None;
    std::unique_ptr<Visibility> vis = SphereModeVisibility(scene);
    ASSERT_TRUE(vis);
    ShadingPoint x{{0, 0, 0}, {0, 1, 0}, 0};
    std::vector<Vec3f> lights{{0, 5, 0}, {4, 5, 0}, {-4, 5, 0}};
    std::vector<uint8_t> blocked(3, 9);
    vis->Occluded(x, lights, LightKind::Indirect, blocked);
    EXPECT_EQ(blocked[0], 0);  // through the ball, which is "none"
    EXPECT_EQ(blocked[1], 1);  // through the exact slab
    EXPECT_EQ(blocked[2], 0);
}

// A wavy open sheet (a cloth, a leaf, a terrain patch): n x n quads over [-0.5, 0.5]^2, height
// `amplitude` sin(6x) cos(5z), at y = 0 in its own coordinates.
TriangleMesh WavySheet(int n, float amplitude) {
    TriangleMesh m;
    m.name = "sheet";
    for (int i = 0; i <= n; ++i) {
        for (int j = 0; j <= n; ++j) {
            const float x = float(i) / float(n) - 0.5f, z = float(j) / float(n) - 0.5f;
            m.positions.push_back({x, amplitude * std::sin(6 * x) * std::cos(5 * z), z});
        }
    }
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            const uint32_t a = uint32_t(i * (n + 1) + j), b = a + 1, c = a + uint32_t(n + 1),
                           d = c + 1;
            m.triangles.push_back({a, b, d});
            m.triangles.push_back({a, d, c});
        }
    }
    return m;
}

// Objects whose sphere set cannot stand for them block light by exact rays instead, with a
// warning naming them (docs/visibility.md, "Exact fallback"): a wavy open sheet, whose only
// sphere has a line Jaccard near 0.37, and a flat panel, which gives no sphere set at all. Their
// answers are then the exact back-end's on segments through and around them (the sheet's one
// calibrated ball would block many of these wrongly); the decision is the same when the cut comes
// back from the cache. A knot asked for a single sphere (a poor set, but its tree reaches far
// better) keeps its sphere.
TEST(MakeVisibility, ObjectsSpheresCannotStandForBlockByExactRays) {
    TempDir dir("fallback");
    Transform up;
    up.translate = Vec3f(0, 1, 0);
    Transform panelAt;
    panelAt.scale = Vec3f(0.6f, 1, 0.6f);
    panelAt.rotateDeg = Vec3f(90, 0, 0);
    panelAt.translate = Vec3f(1.5f, 1, 0);
    Scene scene;
    scene.objects.push_back(Floor(4));
    scene.objects.push_back(Object("sheet", WavySheet(20, 0.05f), OccluderMode::Spheres, up));
    scene.objects.push_back(Object("panel", Quad(), OccluderMode::Spheres, panelAt));
    scene.objects.push_back(Lamp(6));
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    opt.cacheDir = dir.Path() / "cache";
    // The 2-triangle panel goes to the generator, not to the small-mesh test.
    opt.smallMeshTriangles = 0;
    std::unique_ptr<Visibility> exact = MakeExactVisibility(*rs);
    Rng rng(7);
    auto uniform = [&rng](float lo, float hi) { return lo + (hi - lo) * rng.Uniform(); };
    std::vector<ShadingPoint> points;
    std::vector<Vec3f> lights;
    for (int k = 0; k < 64; ++k) {
        points.push_back({{uniform(-1, 2.5f), 0.01f, uniform(-1, 1)}, {0, 1, 0}, 0});
        lights.push_back({uniform(-1, 2.5f), 2.5f, uniform(-1, 1)});
    }
    for (int pass = 0; pass < 2; ++pass) {
        VisibilityInfo info;
        const int warnings = WarningCount();
        auto vis = MakeVisibility(*rs, scene, opt, &info);
        ASSERT_TRUE(vis.ok()) << vis.error().Message();
        EXPECT_EQ(info.exactFallbacks, (std::vector<std::string>{"sheet", "panel"})) << pass;
        EXPECT_GE(WarningCount(), warnings + 2) << pass;
        ASSERT_EQ(info.spheresPerObject.size(), 2u);
        EXPECT_EQ(info.spheresPerObject[0].second, 0u);
        if (pass == 1) {
            EXPECT_EQ(info.cutCacheHits, 1u);  // the sheet's cut, with its quality
        }
        size_t blockedCount = 0;
        for (const ShadingPoint& x : points) {
            std::vector<uint8_t> got(lights.size(), 9), want(lights.size(), 9);
            (*vis)->Occluded(x, lights, LightKind::Direct, got);
            exact->Occluded(x, lights, LightKind::Direct, want);
            EXPECT_EQ(got, want) << pass;
            for (uint8_t b : want) blockedCount += b;
        }
        // Both objects stand between many of the segments, and not between all of them.
        EXPECT_GT(blockedCount, points.size() * lights.size() / 10);
        EXPECT_LT(blockedCount, points.size() * lights.size() * 9 / 10);
    }

    Scene knot;
    knot.objects.push_back(Floor(4));
    knot.objects.push_back(Object("knot", TorusKnot(), OccluderMode::Spheres, up));
    knot.objects.back().nSpheres = 1;
    knot.objects.push_back(Lamp(6));
    VisibilityInfo info;
    auto sets = MakeSphereSets(knot, opt, info);
    ASSERT_TRUE(sets.ok()) << sets.error().Message();
    EXPECT_TRUE(info.exactFallbacks.empty());
    EXPECT_EQ((*sets)[1].size(), 1u);
}

// A "spheres" object of a few triangles blocks light exactly, triangle by triangle, without a
// sphere set (docs/visibility.md, "Small meshes"): a cube standing on the floor (12 triangles)
// answers as the exact back-end does, and is listed in smallMeshObjects without a warning; a knot
// keeps its spheres. With smallMeshTriangles = 0 the cube gets spheres, and their answers differ.
TEST(MakeVisibility, SmallMeshesBlockExactlyWithoutSpheres) {
    TempDir dir("small");
    Transform cubeAt, knotAt;
    cubeAt.scale = Vec3f(0.8f);
    cubeAt.rotateDeg = Vec3f(0, 30, 0);
    cubeAt.translate = Vec3f(0.6f, 0.4f, -0.6f);  // away from the default camera's position
    knotAt.scale = Vec3f(0.3f);
    knotAt.translate = Vec3f(2.5f, 1, 2.5f);
    Scene scene;
    scene.objects.push_back(Floor(4));
    scene.objects.push_back(Object("cube", Cube(), OccluderMode::Spheres, cubeAt));
    scene.objects.push_back(Object("knot", TorusKnot(), OccluderMode::Spheres, knotAt));
    scene.objects.push_back(Lamp(6));
    Scene cubeOnly = scene;
    cubeOnly.objects[2].occluder = OccluderMode::None;  // the knot far away, and casting nothing
    auto rs = PrepareScene(cubeOnly);
    ASSERT_TRUE(rs.ok());
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    opt.cacheDir = dir.Path() / "cache";
    std::unique_ptr<Visibility> exact = MakeExactVisibility(*rs);

    VisibilityInfo info;
    const int warnings = WarningCount();
    auto sets = MakeSphereSets(scene, opt, info);
    ASSERT_TRUE(sets.ok()) << sets.error().Message();
    EXPECT_EQ(info.smallMeshObjects, std::vector<std::string>{"cube"});
    EXPECT_TRUE(info.exactFallbacks.empty());
    EXPECT_EQ(WarningCount(), warnings);
    ASSERT_EQ(info.spheresPerObject.size(), 2u);
    EXPECT_EQ(info.spheresPerObject[0], (std::pair<std::string, size_t>{"cube", 0}));
    EXPECT_GT(info.spheresPerObject[1].second, 0u);
    EXPECT_TRUE((*sets)[1].empty());

    // Floor points around the cube, lights on the lamp and around the cube's top.
    Rng rng(3);
    auto uniform = [&rng](float lo, float hi) { return lo + (hi - lo) * rng.Uniform(); };
    std::vector<ShadingPoint> points;
    std::vector<Vec3f> lights;
    for (int k = 0; k < 64; ++k) {
        points.push_back({{uniform(-2, 2), 0.0f, uniform(-2, 2)}, {0, 1, 0}, 0});
        lights.push_back(
            k % 2 ? Vec3f(uniform(-1, 1), 2.5f, uniform(-1, 1))
                  : Vec3f(uniform(-0.9f, 2.1f), uniform(0.1f, 1.5f), uniform(-2.1f, 0.9f)));
    }
    size_t differ[2] = {0, 0}, blockedCount = 0;
    for (size_t small : {kSmallMeshTriangles, size_t(0)}) {
        VisibilityOptions o = opt;
        o.smallMeshTriangles = small;
        VisibilityInfo inf;
        auto vis = MakeVisibility(*rs, cubeOnly, o, &inf);
        ASSERT_TRUE(vis.ok()) << vis.error().Message();
        EXPECT_EQ(inf.smallMeshObjects.size(), small ? 1u : 0u);
        EXPECT_TRUE(inf.exactFallbacks.empty());
        for (const ShadingPoint& x : points) {
            std::vector<uint8_t> got(lights.size(), 9), want(lights.size(), 9);
            (*vis)->Occluded(x, lights, LightKind::Indirect, got);
            exact->Occluded(x, lights, LightKind::Indirect, want);
            for (size_t j = 0; j < lights.size(); ++j) {
                differ[small ? 0 : 1] += got[j] != want[j];
                if (small) blockedCount += want[j];
            }
        }
        const VisibilityCounters c = GetVisibilityCounters(**vis);
        if (small) {
            EXPECT_GT(c.smallMeshSegments, 0u);
            EXPECT_EQ(c.exactRays, 0u);  // the floor and the cube: no Embree ray at all
        }
    }
    EXPECT_EQ(differ[0], 0u) << "the small-mesh test must give the exact back-end's answers";
    EXPECT_GT(differ[1], 0u) << "the cube's spheres should not be exact";
    EXPECT_GT(blockedCount, points.size() * lights.size() / 20);
}

// The same answers as the exact back-end for points spread over [lo, hi] facing up, to lights
// spread over [llo, lhi]; returns how many of the segments the exact back-end finds open.
size_t ExpectExactAnswers(const Visibility& vis, const Visibility& exact, Vec3f lo, Vec3f hi,
                          Vec3f llo, Vec3f lhi, const std::string& what) {
    Rng rng(11);
    auto at = [&rng](Vec3f a, Vec3f b) {
        return Vec3f(a.x + (b.x - a.x) * rng.Uniform(), a.y + (b.y - a.y) * rng.Uniform(),
                     a.z + (b.z - a.z) * rng.Uniform());
    };
    std::vector<Vec3f> lights;
    for (int k = 0; k < 32; ++k) lights.push_back(at(llo, lhi));
    size_t open = 0;
    for (int k = 0; k < 32; ++k) {
        const ShadingPoint x{at(lo, hi), {0, 1, 0}, 0};
        std::vector<uint8_t> got(lights.size(), 9), want(lights.size(), 9);
        vis.Occluded(x, lights, LightKind::Indirect, got);
        exact.Occluded(x, lights, LightKind::Indirect, want);
        EXPECT_EQ(got, want) << what;
        for (uint8_t b : want) open += b == 0;
    }
    return open;
}

// A generated set that holds other geometry blocks light by exact rays instead (docs/visibility.md,
// "Exact fallback"): an open box with a coaster lying in it (the capped box's spheres fill it),
// and a closed room seen from inside with its lamp inside (the spheres enclose the camera). Light
// reaches the box's inside through its opening and the room's air from its lamp, as the exact
// back-end says (the spheres would block all of it). A ball standing on a floor, and a ball sunk
// half into a cube (the sunk half hidden in the cube), keep their spheres.
TEST(MakeVisibility, SetsThatHoldOtherGeometryBlockByExactRays) {
    TempDir dir("enclosed");
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    opt.cacheDir = dir.Path() / "cache";
    {
        TriangleMesh box = Cube(8);
        box.name = "box";
        std::vector<std::array<uint32_t, 3>> sides;
        for (const auto& t : box.triangles) {
            bool top = true;
            for (uint32_t v : t) top = top && box.positions[v].y > 0.49f;
            if (!top) sides.push_back(t);
        }
        box.triangles = sides;  // no lid
        Transform boxAt, coasterAt;
        boxAt.translate = Vec3f(0, 0.5f, 0);
        coasterAt.scale = Vec3f(0.4f, 1, 0.4f);
        coasterAt.translate = Vec3f(0, 0.02f, 0);
        Scene scene;
        scene.camera.position = Vec3f(0, 4, 6);
        scene.objects.push_back(Floor(4));
        scene.objects.push_back(Object("box", box, OccluderMode::Spheres, boxAt));
        scene.objects.push_back(Object("coaster", Quad(), OccluderMode::None, coasterAt));
        scene.objects.push_back(Lamp(6));
        auto rs = PrepareScene(scene);
        ASSERT_TRUE(rs.ok());
        VisibilityInfo info;
        const int warnings = WarningCount();
        auto vis = MakeVisibility(*rs, scene, opt, &info);
        ASSERT_TRUE(vis.ok()) << vis.error().Message();
        EXPECT_EQ(info.exactFallbacks, std::vector<std::string>{"box"});
        EXPECT_GT(WarningCount(), warnings);
        ASSERT_EQ(info.spheresPerObject.size(), 1u);
        EXPECT_EQ(info.spheresPerObject[0].second, 0u);
        std::unique_ptr<Visibility> exact = MakeExactVisibility(*rs);
        const size_t open =
            ExpectExactAnswers(**vis, *exact, {-0.4f, 0.05f, -0.4f}, {0.4f, 0.3f, 0.4f},
                               {-0.3f, 3, -0.3f}, {0.3f, 3, 0.3f}, "open box");
        EXPECT_GT(open, 100u);  // through the opening
    }
    {
        Transform roomAt, lampAt;
        roomAt.scale = Vec3f(4, 2.5f, 4);
        roomAt.translate = Vec3f(0, 1.25f, 0);
        TriangleMesh room = Cube(4);
        room.name = "room";
        Scene scene;
        scene.camera.position = Vec3f(0, 1.5f, 1.8f);
        scene.objects.push_back(Object("room", room, OccluderMode::Spheres, roomAt));
        scene.objects.push_back(Lamp(2.2f));
        auto rs = PrepareScene(scene);
        ASSERT_TRUE(rs.ok());
        VisibilityInfo info;
        auto vis = MakeVisibility(*rs, scene, opt, &info);
        ASSERT_TRUE(vis.ok()) << vis.error().Message();
        EXPECT_EQ(info.exactFallbacks, std::vector<std::string>{"room"});
        std::unique_ptr<Visibility> exact = MakeExactVisibility(*rs);
        const size_t open =
            ExpectExactAnswers(**vis, *exact, {-1.5f, 0.2f, -1.5f}, {1.5f, 1.5f, 1.5f},
                               {-0.2f, 2.1f, -0.2f}, {0.2f, 2.1f, 0.2f}, "room");
        EXPECT_EQ(open, 32u * 32u);  // nothing in the room's air
    }
    // Sets that hold nothing: on a floor, with `extra` beside the ball, nothing falls back.
    auto expectNoFallback = [&](Transform ballAt, const std::vector<SceneObject>& extra,
                                const std::string& what) {
        Scene scene;
        scene.camera.position = Vec3f(0, 4, 6);
        scene.objects.push_back(Floor(2));
        for (const SceneObject& o : extra) scene.objects.push_back(o);
        scene.objects.push_back(Object("ball", UvSphere(16, 32), OccluderMode::Spheres, ballAt));
        scene.objects.push_back(Lamp(6));
        VisibilityInfo info;
        auto sets = MakeSphereSets(scene, opt, info);
        ASSERT_TRUE(sets.ok()) << sets.error().Message();
        EXPECT_TRUE(info.exactFallbacks.empty()) << what;
        EXPECT_FALSE((*sets)[scene.objects.size() - 2].empty()) << what;
    };
    Transform onFloor, sunk, cubeAt;
    onFloor.scale = Vec3f(0.5f);
    onFloor.translate = Vec3f(0, 0.5f, 0);
    expectNoFallback(onFloor, {}, "a ball standing on the floor");
    // Half the sunk ball's surface is inside the cube's spheres, but hidden in the cube.
    cubeAt.translate = Vec3f(0, 0.5f, 0);
    sunk.scale = Vec3f(0.45f);
    sunk.translate = Vec3f(0, 1.0f, 0);
    expectNoFallback(sunk, {Object("cube", Cube(6), OccluderMode::Spheres, cubeAt)},
                     "a ball sunk half into a cube");
}

// The rule on its own: a poor set falls back only when no count of its tree does well either.
TEST(MakeVisibility, ExactFallbackReasonNeedsAPoorSetAndAPoorTree) {
    EXPECT_FALSE(ExactFallbackReason(1, 0.37, 0.37).empty());
    EXPECT_NE(ExactFallbackReason(1, 0.37, 0.37).find("0.370"), std::string::npos);
    EXPECT_TRUE(ExactFallbackReason(1, 0.37, 0.95).empty()) << "more spheres would do";
    EXPECT_FALSE(ExactFallbackReason(100, 0.72, 0.73).empty()) << "a curved open panel";
    EXPECT_TRUE(ExactFallbackReason(100, 0.72, 0.93).empty()) << "more spheres would do";
    EXPECT_TRUE(ExactFallbackReason(100, 0.8, 0.8).empty());
    EXPECT_TRUE(ExactFallbackReason(100, 0.79, 0.8).empty());
    EXPECT_FALSE(ExactFallbackReason(100, 0.79, 0.799).empty());
    EXPECT_TRUE(ExactFallbackReason(100, 0.95, 0.95).empty());
}

}  // namespace
}  // namespace sphocc
