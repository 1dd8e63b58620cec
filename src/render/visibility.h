// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Visibility: all the integrator knows about shadows. Batched per shading point, because the
// sphere back-end's precomputation (paper section 2) is per shading point.
#pragma once

#include <cstdint>
#include <span>

#include "math/vec.h"

namespace sphocc {

// A shading point: position, unit geometric normal facing the side being shaded, and the
// object it lies on (index into Scene::objects), for self-shadowing policies.
struct ShadingPoint {
    Vec3f p;
    Vec3f n;
    uint32_t object = 0;
};

// What kind of connection a batch is (hybrid mode uses exact rays for Direct, spheres for VPLs).
enum class LightKind { Direct, Indirect };

class Visibility {
  public:
    virtual ~Visibility() = default;
    // blocked[i] = 1 when the segment from x to lights[i] is blocked, else 0. The light points lie
    // on surfaces too; implementations offset both ends (documented in docs/rendering.md).
    virtual void Occluded(const ShadingPoint& x, std::span<const Vec3f> lights, LightKind kind,
                          std::span<uint8_t> blocked) const = 0;
    // A short name for stats ("exact", "spheres", ...).
    virtual const char* Name() const { return "custom"; }
};

}  // namespace sphocc
