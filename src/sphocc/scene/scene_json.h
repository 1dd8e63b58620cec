// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The JSON scene description (docs/scene-format.md) -> Scene.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <sphocc/core/error.h>
#include <sphocc/core/file.h>
#include <sphocc/scene/limits.h>
#include <sphocc/scene/scene.h>

namespace sphocc {

// The "format" value and the newest "version" this build reads. A file without "version" is 1.
// Version 2 added an object's "matrix", version 3 rigid animation ("animation" keys on objects,
// a top-level "frames" range), version 4 point and spot lights (a top-level "lights" array),
// version 5 glTF imports (an "objects" entry {"import": "file.glb"}) and a top-level "defaults".
inline constexpr const char* kSceneFormatName = "sphocc-scene";
inline constexpr int kSceneFormatVersion = 5;

// Reads and parses a scene file (a .gltf or .glb file: LoadGltfScene, gltf_scene.h); mesh and
// sphere files are resolved relative to its folder and loaded. Errors name the scene file and the
// JSON field path (a value beyond one of limits.h's limits names the limit), e.g. "scene.json:
// objects[2].transform.scale: expected a number or an array of 3 numbers".
Result<Scene> LoadScene(const std::filesystem::path& file);

// The files a loaded scene was read from: the scene file and each object's mesh and sphere file,
// for CheckDistinctPaths (an output must not overwrite any of them).
std::vector<RolePath> SceneInputFiles(const Scene& scene);

// Parses scene text; `file` names it in errors and its folder anchors relative paths (the current
// folder when `file` is empty).
Result<Scene> ParseScene(std::string_view text, const std::filesystem::path& file);
// The same with a smaller budget: a scene whose triangles (built-in shapes counted from their
// parameters before any is built, mesh files by their counts) would pass maxTriangles is refused
// as one past kMaxSceneTriangles is. For harnesses that must bound their work (the fuzzers).
struct SceneReadOptions {
    long long maxTriangles = kMaxSceneTriangles;
};
Result<Scene> ParseScene(std::string_view text, const std::filesystem::path& file,
                         const SceneReadOptions& options);

// Checks camera and render settings against limits.h (the CLI calls it after applying
// command-line overrides); `where` names the scene for the error.
Status ValidateSceneSettings(const Scene& scene, const std::string& where);

}  // namespace sphocc
