// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The built-in Cornell box scene.
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/render/cornell_scene.h>

namespace sphocc {

Scene MakeCornellScene(const CornellSceneOptions& options) {
    const Vec3f white(0.725f, 0.71f, 0.68f), red(0.63f, 0.065f, 0.05f), green(0.14f, 0.45f, 0.091f);
    CornellBox box = CornellBoxGeometry();
    Scene scene;
    auto add = [&](const char* name, TriangleMesh mesh, Vec3f albedo, Vec3f emission) {
        SceneObject o;
        o.name = name;
        o.mesh = std::move(mesh);
        o.source = std::string("builtin:cornell_box/") + name;
        o.albedo = albedo;
        o.emission = emission;
        scene.objects.push_back(std::move(o));
    };
    add("floor", box.floor, white, Vec3f(0.0f));
    add("ceiling", box.ceiling, white, Vec3f(0.0f));
    add("back_wall", box.backWall, white, Vec3f(0.0f));
    add("left_wall", box.leftWall, red, Vec3f(0.0f));
    add("right_wall", box.rightWall, green, Vec3f(0.0f));
    if (options.blocks) {
        add("short_block", box.shortBlock, white, Vec3f(0.0f));
        add("tall_block", box.tallBlock, white, Vec3f(0.0f));
    }
    if (options.torusKnot) {
        TriangleMesh knot = TorusKnot();
        Transform t;
        t.scale = Vec3f(90.0f);
        t.rotateDeg = Vec3f(20.0f, 0.0f, 0.0f);
        t.translate = Vec3f(278.0f, 250.0f, 280.0f);
        ApplyTransform(knot, t);
        add("torus_knot", std::move(knot), white, Vec3f(0.0f));
        scene.objects.back().transform = t;
        scene.objects.back().source = "builtin:torus_knot";
    }
    add("light", box.light, Vec3f(0.78f), Vec3f(17.0f, 12.0f, 4.0f));

    scene.camera.position = Vec3f(278.0f, 273.0f, -800.0f);
    scene.camera.lookAt = Vec3f(278.0f, 273.0f, 0.0f);
    scene.camera.up = Vec3f(0.0f, 1.0f, 0.0f);
    scene.camera.fovYDeg = 39.3f;
    scene.camera.width = options.width;
    scene.camera.height = options.height;
    return scene;
}

}  // namespace sphocc
