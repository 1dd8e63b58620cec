// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The built-in scenes, which need no files: the Cornell box (optionally with the paper's torus
// knot) of the reference check, the benchmarks and the tests, the demo (the knot in the box), and
// the Cornell box's parts with their published colours, which the scene format's "cornell_box"
// shape uses too.
#pragma once

#include <string_view>
#include <vector>

#include <sphocc/math/vec.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/scene/scene.h>

namespace sphocc {

// The usual RGB reflectances derived from the published spectral data, and the ceiling light's
// albedo and radiance.
inline constexpr Vec3f kCornellWhite{0.725f, 0.71f, 0.68f};
inline constexpr Vec3f kCornellRed{0.63f, 0.065f, 0.05f};
inline constexpr Vec3f kCornellGreen{0.14f, 0.45f, 0.091f};
inline constexpr Vec3f kCornellLightAlbedo{0.78f, 0.78f, 0.78f};
inline constexpr Vec3f kCornellLightRadiance{17.0f, 12.0f, 4.0f};

// One part of the Cornell box (CornellBoxGeometry, millimetres): its name ("floor", "ceiling",
// "back_wall", "left_wall" (red), "right_wall" (green), "short_block", "tall_block", "light"),
// mesh and colours; emission is kCornellLightRadiance for the light, else 0.
struct CornellPart {
    const char* name;
    TriangleMesh mesh;
    Vec3f albedo;
    Vec3f emission;
};
// The parts in that order, without the blocks or the light when those are false.
std::vector<CornellPart> CornellBoxParts(bool blocks, bool light);

struct CornellSceneOptions {
    bool blocks = true;      // the short and tall block
    bool torusKnot = false;  // a 2880-triangle torus knot floating under the light
    int width = 64, height = 64;
};

// The Cornell box's parts (CornellBoxParts) and the standard camera at (278, 273, -800) looking
// along +z with a 39.3 degree vertical field of view. One SceneObject per part, the light last.
Scene MakeCornellScene(const CornellSceneOptions& options = {});

// The built-in demo: the paper's torus knot inside the Cornell box (without its blocks) under the
// ceiling light; the same scene as data/scenes/knot_in_box.json. Needs no files.
Scene DemoScene();
// The JSON text DemoScene() is parsed from.
std::string_view DemoSceneJson();

}  // namespace sphocc
