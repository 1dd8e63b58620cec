// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// KHR_lights_punctual for the glTF scene reader (docs/gltf.md): a node's point or spot light,
// placed by the node's world transform.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include <sphocc/scene/scene.h>

namespace sphocc {

// What a node's light is: the light (none for a directional light, which is not supported), the
// name to report it by (the light's, else the node's) and whether it gives a `range` (ignored).
struct GltfLight {
    std::optional<PunctualLight> light;
    std::string name;
    bool range = false;
};

// The light that a node's "KHR_lights_punctual" extension object `ext` names in the document's
// extensions.KHR_lights_punctual.lights, at the node's world transform `world` (row-major 4x4:
// the light sits at its origin, a spot points down its -Z). Checks the light's fields
// (KHR_lights_punctual's ranges: type, color in [0, 1], intensity >= 0, range > 0,
// 0 <= innerConeAngle < outerConeAngle <= pi / 2) and throws JsonFieldError naming the field;
// `nodePath` ("nodes[3]") and `nodeName` name the node.
GltfLight ReadGltfLight(const nlohmann::json& root, const nlohmann::json& ext,
                        const std::array<double, 16>& world, const std::string& nodePath,
                        const std::string& nodeName);

}  // namespace sphocc
