// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Visibility: all the integrator knows about shadows. Batched per shading point, because the
// sphere back-end's precomputation (paper section 2) is per shading point.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include <sphocc/math/sphere.h>
#include <sphocc/math/vec.h>

namespace sphocc {

// A shading point: position, unit geometric normal facing the side being shaded, the object it
// lies on (index into Scene::objects), and where on that object's mesh: the triangle and the
// barycentrics of its vertices 1 and 2 (prim = kNoPrim: unknown), for self-shadowing policies.
struct ShadingPoint {
    static constexpr uint32_t kNoPrim = 0xffffffffu;
    Vec3f p;
    Vec3f n;
    uint32_t object = 0;
    uint32_t prim = kNoPrim;
    float u = 0, v = 0;
};

// What kind of connection a batch is (hybrid mode uses exact rays for Direct, spheres for VPLs).
enum class LightKind { Direct, Indirect };

// A back-end's per-thread scratch for tile culling (Visibility::NewTile).
class VisibilityTile {
  public:
    virtual ~VisibilityTile() = default;
};

class Visibility {
  public:
    virtual ~Visibility() = default;
    // blocked[i] = 1 when the segment from x to lights[i] is blocked, else 0. The light points lie
    // on surfaces too (the renderer's come lifted off theirs by their own offsets);
    // implementations lift x by its offset and pull the far end back (docs/rendering.md,
    // "Self-intersection offsets").
    virtual void Occluded(const ShadingPoint& x, std::span<const Vec3f> lights, LightKind kind,
                          std::span<uint8_t> blocked) const = 0;

    // Tile culling (optional; docs/rendering.md, "Tile culling"): work shared by the shading
    // points of an image tile whose lights all come from one array (the VPLs). NewTile returns a
    // per-thread context, or null when the back-end has none (the renderer then calls Occluded).
    virtual std::unique_ptr<VisibilityTile> NewTile() const { return nullptr; }
    // Prepares `tile` for shading points within `bound` (their positions, before any offset)
    // whose Indirect lights are taken from `lights` (the span must stay valid while the tile is
    // used) and whose Direct lights lie within `emitters` (radius < 0: unknown).
    virtual void BeginTile(VisibilityTile& /*tile*/, const Sphere& /*bound*/,
                           std::span<const Vec3f> /*lights*/, const Sphere& /*emitters*/) const {}
    // Occluded(x, lights, kind, blocked) for a shading point within the tile's bound. Indirect:
    // the lights are the tile lights selected by `selected` (bit i % 32 of word i / 32 set for
    // tile light i) in increasing order, lights[j] the j-th selected one. Direct: lights within
    // the emitters' ball, `selected` unused. The answers must be exactly Occluded's.
    virtual void OccludedInTile(VisibilityTile& /*tile*/, const ShadingPoint& x,
                                std::span<const Vec3f> lights,
                                std::span<const uint32_t> /*selected*/, LightKind kind,
                                std::span<uint8_t> blocked) const {
        Occluded(x, lights, kind, blocked);
    }

    // A short name for stats ("exact", "spheres", ...).
    virtual const char* Name() const { return "custom"; }
};

}  // namespace sphocc
