// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// TriangleOccluder: exact occlusion by a few small meshes without a ray tracer (beyond the
// paper; docs/visibility.md, "Small meshes"). A mesh of a few dozen triangles (a box, a wall, a
// lamp, a low-poly prop) is cheaper to test triangle by triangle, 16 segments at a time, than
// through its spheres or an Embree ray per segment: the per-point half of each segment-triangle
// test is shared by every light of the batch, and the per-light half is three dot products.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <sphocc/math/sphere.h>
#include <sphocc/math/vec.h>
#include <sphocc/mesh/triangle_mesh.h>

namespace sphocc {

class TriangleOccluder {
  public:
    TriangleOccluder() = default;
    // The triangles of the meshes (world space), each mesh one group culled by its bounding
    // sphere. Zero-area triangles are kept (they block nothing).
    static TriangleOccluder Build(std::span<const TriangleMesh* const> meshes);

    bool Empty() const { return triangles_ == 0; }
    size_t NumTriangles() const { return triangles_; }
    size_t NumGroups() const { return groups_.size(); }
    // Each group's bounding sphere (every segment that meets a triangle of the group meets it),
    // in group order: for culling per block of pixels (SphereVisibility's tile path).
    std::vector<Sphere> GroupSpheres() const;

    // For each light j with blocked[j] == 0 and farther from org than the near-light limit
    // (IsNearLight): blocked[j] = 1 when a triangle meets the segment org + t (lights[j] - org),
    // 0 <= t <= 1 - eps / |lights[j] - org| (the exact back-end's segment: the far end pulled
    // back by the origin's offset eps). Other entries are left as they are; a NaN light is never
    // blocked. Returns the segments tested. The same answers at every instruction set (lane-wise
    // float operations in one order), and for any batch split of the lights.
    uint64_t Occluded(const Vec3f& org, float eps, std::span<const Vec3f> lights,
                      std::span<uint8_t> blocked, float nearLimit2) const;

    // The loops of Occluded at width W (triangle_occluder_kernels.cpp, compiled once per
    // instruction set).
    template <int W>
    uint64_t OccludedAt(const Vec3f& org, float eps, std::span<const Vec3f> lights,
                        std::span<uint8_t> blocked, float nearLimit2) const;

  private:
    // A group holds at most this many triangles, neighbours in the Morton order of their
    // centroids (a larger mesh is split into several, each culled by its own bounding ball);
    // the kernel keeps a group's per-point terms on the stack.
    static constexpr uint32_t kGroupTriangles = 32;
    struct Group {
        uint32_t begin = 0, end = 0;  // its triangles [begin, end)
        Vec3f centre;
        float radius = 0;  // grown for the cull's rounding (Build)
    };
    std::vector<Group> groups_;
    // Per triangle (structure of arrays): its first corner v0, edges e1 = v1 - v0, e2 = v2 - v0,
    // and the unnormalised normal n = e1 x e2.
    std::vector<float> v0x_, v0y_, v0z_, e1x_, e1y_, e1z_, e2x_, e2y_, e2z_, nx_, ny_, nz_;
    size_t triangles_ = 0;
};

// The segments of a batch that an exact ray must be cast for, against objects inside boxes
// (SphereVisibility::ExactObjects): the lights still 0 in `blocked`, farther from org than the
// near-light limit (IsNearLight), whose segment org -> light meets boxes[0] and one of boxes[1..]
// (boxes[0] alone when there is no other), by the slab test with its rounding, in light order:
// dirs[k] = light - org, tfar[k] = 1 - eps / |light - org| (the exact back-end's segment), and
// index[k] = the light's index. A segment with a non-finite coordinate counts as meeting a box
// (its ray is cast). Each array must hold lights.size() + kSlack entries (vector stores run past
// the last). Returns the count. The same selection as the scalar tests, at every
// instruction set (the same float operations in the same order).
class SegmentBoxFilter {
  public:
    static constexpr size_t kSlack = 16;  // the widest vector (AVX-512's 16 lanes)
    static size_t Candidates(const Vec3f& org, float eps, std::span<const Vec3f> lights,
                             std::span<const uint8_t> blocked, float nearLimit2,
                             std::span<const Bounds3f> boxes, Vec3f* dirs, float* tfar,
                             uint32_t* index);
    template <int W>
    static size_t CandidatesAt(const Vec3f& org, float eps, std::span<const Vec3f> lights,
                               std::span<const uint8_t> blocked, float nearLimit2,
                               std::span<const Bounds3f> boxes, Vec3f* dirs, float* tfar,
                               uint32_t* index);
};

}  // namespace sphocc
