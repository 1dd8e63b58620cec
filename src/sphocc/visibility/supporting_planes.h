// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// SupportingPlanes: per triangle of a mesh, whether the whole mesh lies on or behind the
// triangle's plane (the triangle lies on the mesh's convex hull). A segment whose two ends are
// both in front of such a plane cannot meet the mesh: the own-object test of a shading point on
// that triangle needs neither the self-visibility map nor a ray for it (beyond paper section 4.2;
// docs/visibility.md, "Supporting planes"). Every triangle of a convex mesh is supporting.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <sphocc/math/vec.h>
#include <sphocc/mesh/triangle_mesh.h>

namespace sphocc {

class SupportingPlanes {
  public:
    // Tests every triangle's plane against the mesh's vertices (a vertex tree prunes the vertices
    // that lie far behind it). Deterministic; about 50 ms for 100k triangles of a convex mesh.
    static SupportingPlanes Build(const TriangleMesh& mesh);
    // The planes of `base` (built on a mesh) for that mesh moved by a similarity world = s Q p +
    // t (Q orthogonal, a mirror allowed; `rowMajor` = s Q and t as the rows of a 3 x 4 matrix,
    // `scale` = s) onto `moved`, the moved mesh as stored: the same triangles supporting, each
    // plane moved (n' = Q n, d' = s d + n'.t) instead of retested against the vertices. Margin:
    // s times base's plus three times the tolerance of `moved`'s own coordinates (Build's), which
    // covers the rounding of the moved planes and of `moved`'s vertices.
    static SupportingPlanes Moved(const SupportingPlanes& base,
                                  const std::array<double, 12>& rowMajor, double scale,
                                  const TriangleMesh& moved);

    // Marks `mark` into clear[j] (for the j still 0 there) when the segment from org to lights[j]
    // cannot meet the mesh: prim is a supporting triangle and org and lights[j] both lie farther
    // in front of its plane than the margin. Returns how many it marked (0 when prim is out of
    // range, not supporting, or org is not in front).
    size_t Clear(uint32_t prim, const Vec3f& org, std::span<const Vec3f> lights,
                 std::span<uint8_t> clear, uint8_t mark) const;

    size_t NumSupporting() const { return supporting_; }
    size_t NumTriangles() const { return planes_.size(); }
    bool Convex() const { return !planes_.empty() && supporting_ == planes_.size(); }
    // How far in front of a plane both ends must lie: three times the tolerance by which a
    // vertex may stand in front of its plane and still count as on it (1e-6 of the mesh's
    // extent plus its largest coordinate, far above the rounding of the dot products).
    float Margin() const { return margin_; }

  private:
    struct Plane {
        Vec3f n;      // unit normal; zero when the triangle is not supporting
        float d = 0;  // Dot(n, p) for points on the plane
    };
    std::vector<Plane> planes_;
    size_t supporting_ = 0;
    float margin_ = 0;
};

}  // namespace sphocc
