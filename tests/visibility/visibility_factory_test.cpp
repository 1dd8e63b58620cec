// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// MakeVisibility: parse helpers, modes, sphere files, --spheres 0, bad input.
#include <gtest/gtest.h>

#include <sphocc/core/file.h>
#include <sphocc/core/log.h>
#include <sphocc/render/render_scene.h>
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
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    auto vis = MakeVisibility(*rs, scene, opt, nullptr);
    ASSERT_TRUE(vis.ok()) << vis.error().Message();
    ShadingPoint x{{0, 0, 0}, {0, 1, 0}, 0};
    std::vector<Vec3f> lights{{0, 5, 0}, {4, 5, 0}, {-4, 5, 0}};
    std::vector<uint8_t> blocked(3, 9);
    (*vis)->Occluded(x, lights, LightKind::Indirect, blocked);
    EXPECT_EQ(blocked[0], 0);  // through the ball, which is "none"
    EXPECT_EQ(blocked[1], 1);  // through the exact slab
    EXPECT_EQ(blocked[2], 0);
}

}  // namespace
}  // namespace sphocc
