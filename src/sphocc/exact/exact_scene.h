// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// ExactScene: the only place Embree appears. Exact ray casts and occlusion tests on triangle
// meshes.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>

#include <sphocc/core/error.h>
#include <sphocc/math/vec.h>
#include <sphocc/mesh/triangle_mesh.h>

namespace sphocc {

// A ray hit: distance along the (not necessarily unit) direction, which geometry and triangle,
// barycentrics, and the unnormalised geometric normal (v1-v0)x(v2-v0) of the triangle hit.
struct RayHit {
    float t = 0;
    uint32_t geomId = kNoHit;
    uint32_t primId = kNoHit;
    float u = 0, v = 0;
    Vec3f ng;
    static constexpr uint32_t kNoHit = 0xffffffffu;
    bool Hit() const { return geomId != kNoHit; }
};

enum class BuildQuality { Low, Medium, High };

// A set of triangle meshes (each one Embree geometry; geomId = its index in the span given to
// Build) in one BVH. Thread-safe for queries after Build. Movable, not copyable.
class ExactScene {
  public:
    // Copies the meshes into Embree buffers. Errors (Embree device or build failures) are
    // reported as Error values, never thrown.
    static Result<ExactScene> Build(std::span<const TriangleMesh* const> meshes,
                                    BuildQuality quality = BuildQuality::High);
    // The scene `base` moved by an affine map: world = M [x, y, z, 1]^T, `rowMajor` the rows of
    // M's upper 3 x 4 part (an Embree instance of base's BVH: nothing is rebuilt, base is kept
    // alive by the result). Queries take and return world-space rays; their t is base's t (an
    // affine map keeps it), and Intersect's ng is the world triangle's (v1-v0)x(v2-v0). Errors:
    // a null or multi-geometry base, a non-finite or singular map, an Embree failure.
    static Result<ExactScene> Instance(std::shared_ptr<const ExactScene> base,
                                       const std::array<double, 12>& rowMajor);
    ExactScene(ExactScene&&) noexcept;
    ExactScene& operator=(ExactScene&&) noexcept;
    ~ExactScene();

    // Closest hit of org + t dir, t in (tnear, tfar).
    RayHit Intersect(const Vec3f& org, const Vec3f& dir, float tnear, float tfar) const;
    // True when anything lies on org + t dir, t in (tnear, tfar).
    bool Occluded(const Vec3f& org, const Vec3f& dir, float tnear, float tfar) const;
    // Batch of n (<= 16 per call internally chunked) occlusion rays sharing one origin:
    // blocked[i] = 1 when the segment org -> org + dir[i] * tfar[i] is blocked in (tnear, tfar[i]).
    void OccludedBatch(const Vec3f& org, std::span<const Vec3f> dirs, std::span<const float> tfar,
                       float tnear, std::span<uint8_t> blocked) const;
    // Batch of closest-hit distances from one origin (coherent 16-ray packets): t[i] = the hit
    // distance of org + t dir[i] in (tnear, tfar), or +inf when nothing is hit.
    void IntersectBatch(const Vec3f& org, std::span<const Vec3f> dirs, float tnear, float tfar,
                        std::span<float> t) const;
    // Same, but only against one geometry (self-shadowing "exact" mode, paper section 4.2). A
    // scene of that geometry alone is built on the first call for it (thread-safe; a lock per
    // call): for occasional use, not for hot loops.
    bool OccludedGeometry(uint32_t geomId, const Vec3f& org, const Vec3f& dir, float tnear,
                          float tfar) const;

    size_t NumGeometries() const;

  private:
    struct Impl;
    explicit ExactScene(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace sphocc
