// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The built-in demo scene: the paper's torus knot inside the Cornell box under its ceiling light.
#include <string_view>

#include <sphocc/scene/scene_json.h>

namespace sphocc {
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
