// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The JSON scene description (docs/scene-format.md) -> Scene, its limits, and the demo scene.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <sphocc/core/error.h>
#include <sphocc/scene/scene.h>

namespace sphocc {

// The "format" value and the newest "version" this build reads. A file without "version" is 1.
inline constexpr const char* kSceneFormatName = "sphocc-scene";
inline constexpr int kSceneFormatVersion = 1;

// Limits (docs/scene-format.md); a value beyond one is an error naming the field and the limit.
// The image size limits are kMaxImageSide and kMaxImagePixels from image/image_io.h.
inline constexpr size_t kMaxSceneFileBytes = size_t(16) << 20;
inline constexpr int kMaxSceneJsonDepth = 32;
inline constexpr int kMaxSceneObjects = 10000;
inline constexpr int kMaxPhotons = 10'000'000;
inline constexpr int kMaxLightSamples = 65536;
inline constexpr int kMaxSpp = 65536;
inline constexpr int kMaxBouncesLimit = 64;
inline constexpr int kMaxSpheresPerObject = 1'000'000;
// Built-in shapes may produce at most this many triangles each.
inline constexpr long long kMaxBuiltinTriangles = 10'000'000;

// Reads and parses a scene file; mesh and sphere files are resolved relative to its folder and
// loaded. Errors name the scene file and the JSON field path, e.g.
// "scene.json: objects[2].transform.scale: expected a number or an array of 3 numbers".
Result<Scene> LoadScene(const std::filesystem::path& file);

// Parses scene text; `file` names it in errors and its folder anchors relative paths (the current
// folder when `file` is empty).
Result<Scene> ParseScene(std::string_view text, const std::filesystem::path& file);

// Checks camera and render settings against the limits above (the CLI calls it after applying
// command-line overrides); `where` names the scene for the error.
Status ValidateSceneSettings(const Scene& scene, const std::string& where);

// The built-in demo: the paper's torus knot inside the Cornell box (without its blocks) under the
// ceiling light; the same scene as data/scenes/knot_in_box.json. Needs no files.
Scene DemoScene();
// The JSON text DemoScene() is parsed from.
std::string_view DemoSceneJson();

}  // namespace sphocc
