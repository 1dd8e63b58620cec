// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Mesh preparation for sphere generation: consistent outward orientation, boundary detection,
// hole capping, and a triangle BVH for distance and generalised winding-number queries.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <sphocc/math/vec.h>
#include <sphocc/mesh/triangle_mesh.h>

namespace sphocc {

struct OrientationReport {
    size_t nWelded = 0;            // vertices merged with an identical earlier position
    size_t nComponents = 0;        // edge-connected components
    size_t nBoundaryEdges = 0;     // edges used by one triangle (the mesh is open)
    size_t nNonManifoldEdges = 0;  // edges used by more than two triangles
    size_t nConflicts = 0;         // manifold edges left inconsistent (non-orientable surface)
    size_t nFlipped = 0;           // triangles whose winding was reversed
    size_t nHoles = 0;             // boundary loops found (and capped by CapHoles)
    bool Closed() const { return nBoundaryEdges == 0 && nNonManifoldEdges == 0; }
};

// Welds identical positions, then makes the winding consistent across manifold edges (breadth-
// first propagation) and outward per component (positive signed volume). Triangles keep their
// order; only their winding may change. Nested shells (a cavity inside a solid) come out all
// facing outward, which is a known limitation.
TriangleMesh OrientOutward(const TriangleMesh& mesh, OrientationReport* report);

// Closes every boundary loop of an oriented mesh with a fan around the loop's centroid, wound to
// match. Used only for the inside and protrusion tests, never for sampling: spheres may then not
// escape through the holes.
TriangleMesh CapHoles(const TriangleMesh& oriented, size_t* nHoles);

// Connected components of a mesh: triangles sharing a vertex, after identical positions are
// welded (as OrientOutward welds them), belong to one component. Components are numbered in the
// order of their first triangle, so a mesh of one piece has the single component 0.
struct MeshComponents {
    size_t count = 0;
    std::vector<uint32_t> ofTriangle;  // the component of each triangle
    std::vector<size_t> triangles;     // triangles per component
    std::vector<Bounds3f> bounds;      // bounding box per component
};
MeshComponents FindComponents(const TriangleMesh& mesh);

// A bounding-volume hierarchy over a mesh's triangles. Thread-safe for queries.
class TriangleBvh {
  public:
    explicit TriangleBvh(const TriangleMesh& mesh);
    // Squared distance from p to the closest point of any triangle.
    double SquaredDistance(const Vec3d& p) const;
    // Whether some triangle is closer to p than sqrt(r2) (early exit: cheaper than the distance).
    bool AnyCloserThan(const Vec3d& p, double r2) const;
    // The index (in the mesh given) of a triangle closest to p; 0 for an empty mesh.
    uint32_t NearestTriangle(const Vec3d& p) const;
    // Generalised winding number (Jacobson et al. 2013): the signed solid angle of the surface
    // seen from p over 4 pi, 1 inside a closed outward surface, 0 outside. Clusters farther than
    // `beta` times their radius use the dipole (first-order) expansion (Barill et al. 2018).
    double WindingNumber(const Vec3d& p, double beta = 2.0) const;
    // Distance t > 0 along the ray o + t dir (dir of unit length) to the nearest triangle it
    // meets, the triangle `skip` (an index in the mesh given) left out; infinity when it meets
    // none.
    double RayDistance(const Vec3d& o, const Vec3d& dir, uint32_t skip) const;
    // The triangles' indices (in the mesh given) in the order of the leaves: neighbours in space
    // are near in it, so queries issued in this order reuse the cache.
    const std::vector<uint32_t>& LeafOrder() const { return ids_; }

  private:
    // The smallest squared distance from p to a triangle if it is below `bound`, else `bound`;
    // with firstBelow, returns as soon as any triangle is closer than `bound`. *nearest (when
    // given) receives the index of the closest triangle found below `bound`.
    double Nearest(const Vec3d& p, double bound, bool firstBelow,
                   uint32_t* nearest = nullptr) const;

    struct Node {
        Bounds3f box;
        Vec3d centre;                   // area-weighted centroid of the triangles below
        Vec3d vectorArea;               // sum of the triangles' area-weighted normals
        double radius = 0;              // of a ball around `centre` holding every triangle below
        uint32_t first = 0, count = 0;  // leaf: triangle range in order_; inner: count = 0
        uint32_t right = 0;             // inner: second child (first child is the next node)
    };
    uint32_t Build(uint32_t begin, uint32_t end, std::vector<Vec3f>& centroids);
    std::vector<Node> nodes_;
    std::vector<std::array<Vec3f, 3>> tris_;  // in leaf order
    std::vector<uint32_t> ids_;               // each one's index in the mesh
};

}  // namespace sphocc
