// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The built-in Cornell box scene (optionally with the paper's torus knot) used by the reference
// check, the benchmark and the tests.
#pragma once

#include <sphocc/scene/scene.h>

namespace sphocc {

struct CornellSceneOptions {
    bool blocks = true;      // the short and tall block
    bool torusKnot = false;  // a 2880-triangle torus knot floating under the light
    int width = 64, height = 64;
};

// The published Cornell geometry (millimetres) with the usual RGB reflectances (white 0.725,
// 0.71, 0.68; red 0.63, 0.065, 0.05; green 0.14, 0.45, 0.091), a ceiling light of radiance
// (17, 12, 4) and albedo 0.78, and the standard camera at (278, 273, -800) looking along +z with a
// 39.3 degree vertical field of view. One SceneObject per part, the light last.
Scene MakeCornellScene(const CornellSceneOptions& options = {});

}  // namespace sphocc
