// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Tests for builtin_scenes.h: the demo scene against its data file, and the Cornell box's parts
// the same in MakeCornellScene and in the scene format's "cornell_box" shape.
#include <filesystem>
#include <gtest/gtest.h>
#include <string>

#include <sphocc/scene/builtin_scenes.h>
#include <sphocc/scene/scene_json.h>

namespace sphocc {
namespace {
namespace fs = std::filesystem;

const fs::path kScenes = fs::path(SPHOCC_SOURCE_DIR) / "data" / "scenes";

const SceneObject* Find(const Scene& s, const std::string& name) {
    for (const auto& o : s.objects) {
        if (o.name == name) return &o;
    }
    return nullptr;
}

TEST(BuiltinScenes, DemoSceneMatchesItsDataFile) {
    Scene demo = DemoScene();
    auto file = LoadScene(kScenes / "knot_in_box.json");
    ASSERT_TRUE(file) << file.error().Message();
    ASSERT_EQ(file->objects.size(), demo.objects.size());
    for (size_t i = 0; i < demo.objects.size(); ++i) {
        EXPECT_EQ(file->objects[i].name, demo.objects[i].name);
        EXPECT_EQ(file->objects[i].mesh.positions.size(), demo.objects[i].mesh.positions.size());
        EXPECT_EQ(file->objects[i].mesh.triangles, demo.objects[i].mesh.triangles);
        EXPECT_EQ(file->objects[i].emission, demo.objects[i].emission);
        EXPECT_EQ(file->objects[i].albedo, demo.objects[i].albedo);
    }
    EXPECT_EQ(file->render.lightSamples, demo.render.lightSamples);
    EXPECT_EQ(file->render.photons, demo.render.photons);
    EXPECT_EQ(file->camera.width, demo.camera.width);
    EXPECT_TRUE(demo.file.empty());
}

TEST(BuiltinScenes, DemoSceneIsTheKnotInsideTheBoxUnderTheLight) {
    Scene demo = DemoScene();
    const SceneObject* knot = Find(demo, "knot");
    const SceneObject* light = Find(demo, "box/light");
    const SceneObject* floor = Find(demo, "box/floor");
    ASSERT_TRUE(knot && light && floor);
    EXPECT_EQ(knot->mesh.NumTriangles(), 2880u);  // the paper's knot
    EXPECT_EQ(Find(demo, "box/tall_block"), nullptr);
    EXPECT_TRUE(light->IsEmitter());
    EXPECT_FALSE(knot->IsEmitter());
    Bounds3f k = knot->mesh.Bounds(), l = light->mesh.Bounds();
    // Inside the box, clear of every wall, below the light.
    EXPECT_GT(k.lower.x, 10.0f);
    EXPECT_LT(k.upper.x, 546.0f);
    EXPECT_GT(k.lower.y, 10.0f);
    EXPECT_LT(k.upper.y, l.lower.y - 10.0f);
    EXPECT_GT(k.lower.z, 10.0f);
    EXPECT_LT(k.upper.z, 549.0f);
    // The light faces down onto the knot.
    EXPECT_LT(light->mesh.GeometricNormal(0).y, 0.0f);
}

TEST(BuiltinScenes, CornellSceneHasTheSceneFormatsCornellBox) {
    CornellSceneOptions co;
    co.torusKnot = true;
    const Scene built = MakeCornellScene(co);
    auto parsed = ParseScene(
        R"({"camera": {"position": [278, 273, -800], "look_at": [278, 273, 0]},
            "objects": [{"name": "box", "builtin": "cornell_box"}]})",
        "");
    ASSERT_TRUE(parsed) << parsed.error().Message();
    // The same parts in the same order, the knot before the light.
    ASSERT_EQ(built.objects.size(), parsed->objects.size() + 1);
    EXPECT_EQ(built.objects[7].name, "torus_knot");
    for (size_t i = 0, j = 0; i < built.objects.size(); ++i) {
        if (built.objects[i].name == "torus_knot") continue;
        const SceneObject& b = built.objects[i];
        const SceneObject& p = parsed->objects[j++];
        EXPECT_EQ("box/" + b.name, p.name);
        EXPECT_EQ(b.mesh.positions, p.mesh.positions) << b.name;
        EXPECT_EQ(b.mesh.triangles, p.mesh.triangles) << b.name;
        EXPECT_EQ(b.albedo, p.albedo) << b.name;
        EXPECT_EQ(b.emission, p.emission) << b.name;
    }
    const SceneObject* light = Find(built, "light");
    ASSERT_TRUE(light);
    EXPECT_EQ(light->emission, Vec3f(17, 12, 4));
    EXPECT_EQ(light->albedo, Vec3f(0.78f));
    EXPECT_EQ(built.objects.back().name, "light");
    EXPECT_EQ(Find(built, "left_wall")->albedo, Vec3f(0.63f, 0.065f, 0.05f));
}

TEST(BuiltinScenes, CornellBoxPartsLeaveOutBlocksAndLight) {
    EXPECT_EQ(CornellBoxParts(true, true).size(), 8u);
    auto parts = CornellBoxParts(false, false);
    ASSERT_EQ(parts.size(), 5u);
    for (const CornellPart& p : parts) EXPECT_EQ(p.emission, Vec3f(0.0f)) << p.name;
    EXPECT_STREQ(parts.back().name, "right_wall");
}

}  // namespace
}  // namespace sphocc
