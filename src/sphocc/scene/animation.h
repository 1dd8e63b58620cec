// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Rigid animation (docs/scene-format.md, "Animation"): an object's transform at a frame, and the
// scene with every animated object moved to it.
#pragma once

#include <span>

#include <sphocc/core/error.h>
#include <sphocc/scene/scene.h>

namespace sphocc {

// The transform at `frame` of keys in increasing frame order (non-empty): translate, rotate_deg
// (per component) and scale linear between the two keys around the frame, the nearest key's
// outside them. Between keys f0 < f1, u = (frame - f0) / (f1 - f0) and v = a + (b - a) * u, in
// double, rounded to float once.
Transform TransformAtFrame(std::span<const Keyframe> keys, int frame);

// Whether any object of the scene is animated.
bool IsAnimated(const Scene& scene);

// The scene at `frame`: each animated object's mesh is its object-space mesh under
// TransformAtFrame, and its `transform` that transform, as if the scene file gave it as the
// object's "transform". Errors name the scene file, object and frame (a key that makes the mesh
// invalid).
Result<Scene> SceneAtFrame(const Scene& scene, int frame);

}  // namespace sphocc
