// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The built-in scenes behind builtin_scenes.h.
#include <memory>
#include <string>
#include <utility>

#include <sphocc/core/error.h>
#include <sphocc/scene/builtin_scenes.h>
#include <sphocc/scene/scene_json.h>

namespace sphocc {

std::vector<CornellPart> CornellBoxParts(bool blocks, bool light) {
    CornellBox b = CornellBoxGeometry();
    const Vec3f none(0.0f);
    std::vector<CornellPart> parts;
    parts.push_back({"floor", std::move(b.floor), kCornellWhite, none});
    parts.push_back({"ceiling", std::move(b.ceiling), kCornellWhite, none});
    parts.push_back({"back_wall", std::move(b.backWall), kCornellWhite, none});
    parts.push_back({"left_wall", std::move(b.leftWall), kCornellRed, none});
    parts.push_back({"right_wall", std::move(b.rightWall), kCornellGreen, none});
    if (blocks) {
        parts.push_back({"short_block", std::move(b.shortBlock), kCornellWhite, none});
        parts.push_back({"tall_block", std::move(b.tallBlock), kCornellWhite, none});
    }
    if (light) {
        parts.push_back({"light", std::move(b.light), kCornellLightAlbedo, kCornellLightRadiance});
    }
    return parts;
}

Scene MakeCornellScene(const CornellSceneOptions& options) {
    Scene scene;
    auto add = [&](std::string name, TriangleMesh mesh, Vec3f albedo, Vec3f emission) {
        SceneObject o;
        o.source = "builtin:cornell_box/" + name;
        o.name = std::move(name);
        o.mesh = std::move(mesh);
        o.albedo = albedo;
        o.emission = emission;
        scene.objects.push_back(std::move(o));
    };
    std::vector<CornellPart> parts = CornellBoxParts(options.blocks, true);
    auto addPart = [&](CornellPart& p) { add(p.name, std::move(p.mesh), p.albedo, p.emission); };
    for (size_t i = 0; i + 1 < parts.size(); ++i) addPart(parts[i]);
    if (options.torusKnot) {
        auto objectKnot = std::make_shared<const TriangleMesh>(TorusKnot());
        TriangleMesh knot = *objectKnot;
        Transform t;
        t.scale = Vec3f(90.0f);
        t.rotateDeg = Vec3f(20.0f, 0.0f, 0.0f);
        t.translate = Vec3f(278.0f, 250.0f, 280.0f);
        ApplyTransform(knot, t);
        add("torus_knot", std::move(knot), kCornellWhite, Vec3f(0.0f));
        scene.objects.back().transform = t;
        scene.objects.back().objectMesh = std::move(objectKnot);
        scene.objects.back().source = "builtin:torus_knot";
    }
    addPart(parts.back());  // the light

    scene.camera.position = Vec3f(278.0f, 273.0f, -800.0f);
    scene.camera.lookAt = Vec3f(278.0f, 273.0f, 0.0f);
    scene.camera.up = Vec3f(0.0f, 1.0f, 0.0f);
    scene.camera.fovYDeg = 39.3f;
    scene.camera.width = options.width;
    scene.camera.height = options.height;
    return scene;
}

namespace {

// Kept identical to data/scenes/knot_in_box.json (tests/scene checks that they parse the same).
constexpr std::string_view kDemoJson = R"json({
  "format": "sphocc-scene",
  "version": 1,
  "description": "The paper's 2880-triangle torus knot inside the Cornell box (without its blocks), lit by the box's ceiling light. Units: millimetres.",
  "camera": {
    "position": [278, 273, -800],
    "look_at": [278, 273, 0],
    "up": [0, 1, 0],
    "fov_y_deg": 39.3,
    "width": 256,
    "height": 256
  },
  "objects": [
    {"name": "box", "builtin": "cornell_box", "params": {"blocks": false}},
    {
      "name": "knot",
      "builtin": "torus_knot",
      "transform": {"scale": 95, "rotate_deg": [-30, 20, 0], "translate": [278, 230, 280]},
      "albedo": [0.75, 0.75, 0.75]
    }
  ],
  "render": {"photons": 500, "light_samples": 100, "spp": 1, "seed": 1}
}
)json";

}  // namespace

std::string_view DemoSceneJson() { return kDemoJson; }

Scene DemoScene() {
    Result<Scene> scene = ParseScene(kDemoJson, "");
    CHECK(scene.ok());
    return std::move(scene).value();
}

}  // namespace sphocc
