// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Exact visibility: Embree occlusion rays with the renderer's self-intersection offsets
// (docs/rendering.md), as a Visibility back-end and as a function the other back-ends share.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include <sphocc/math/vec.h>
#include <sphocc/render/visibility.h>

namespace sphocc {

class ExactScene;
class RenderScene;

// Embree occlusion of the connections from x to each light against `scene`, with the renderer's
// self-intersection offsets (docs/rendering.md): blocked[i] = 1 where blocked; segments shorter
// than 2 x offset are unblocked. Returns the number of rays cast. Thread-safe.
uint64_t OccludedExact(const ExactScene& scene, float offset, const ShadingPoint& x,
                       std::span<const Vec3f> lights, std::span<uint8_t> blocked);

// The exact back-end: Embree occlusion rays against every object.
std::unique_ptr<Visibility> MakeExactVisibility(std::shared_ptr<const RenderScene> rs);

}  // namespace sphocc
