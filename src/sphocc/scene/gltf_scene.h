// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// A glTF 2.0 file (.gltf or .glb) read as a whole Scene (docs/gltf.md): one object per mesh node
// and material, the node hierarchy's transforms, base colour (factor, texture and vertex colours)
// and emission (factor and texture), and a camera.
#pragma once

#include <filesystem>
#include <string>

#include <sphocc/core/error.h>
#include <sphocc/scene/scene.h>

namespace sphocc {

// The image width of a glTF scene when the command line gives none; the height follows the
// camera's aspect ratio (square without one).
inline constexpr int kGltfDefaultWidth = 512;

struct GltfSceneOptions {
    // The camera to look through, by its name or its node's name; empty: the scene's first
    // perspective camera (a default view framing the scene when there is none).
    std::string camera;
    // Whether the file must light itself (an emissive material or a point or spot light), as a
    // glTF scene rendered on its own must. A JSON scene that imports the file turns it off: its
    // own emitters and lights may light the objects, and it checks the scene as a whole.
    bool requireLight = true;
    // Whether the scene looks through the file's camera. Off (an import into a scene that has a
    // camera, or an import after the first), the reader does not say that it made a default view.
    bool cameraUsed = true;
};

// True for a path ending in .gltf or .glb (any case): LoadScene reads such a file with
// LoadGltfScene.
bool IsGltfPath(const std::filesystem::path& file);

// Reads a glTF 2.0 scene. Errors are one line naming the file and the field
// ("scene.gltf: nodes[2].rotation[1]: expected a finite number"); what is not supported is left
// out or rendered diffuse with one warning per kind naming the objects.
Result<Scene> LoadGltfScene(const std::filesystem::path& file,
                            const GltfSceneOptions& options = {});

}  // namespace sphocc
