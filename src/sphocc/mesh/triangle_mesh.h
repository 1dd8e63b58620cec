// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// TriangleMesh: what every stage downstream sees of geometry; import, built-in shapes, transforms.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <sphocc/core/error.h>
#include <sphocc/math/vec.h>

namespace sphocc {

// An indexed triangle mesh. Invariants (checked by Validate): every index < positions.size(),
// every coordinate finite. Winding defines the geometric normal (v1-v0)x(v2-v0), the "front".
struct TriangleMesh {
    std::vector<Vec3f> positions;
    std::vector<std::array<uint32_t, 3>> triangles;
    std::string name;

    size_t NumTriangles() const { return triangles.size(); }
    Bounds3f Bounds() const;
    double Area() const;  // total surface area
    double TriangleArea(size_t i) const;
    Vec3f GeometricNormal(size_t i) const;  // unnormalised (v1-v0)x(v2-v0)
    // Appends `other` (indices shifted).
    void Append(const TriangleMesh& other);
};

// Limits enforced by the importers (documented in docs/robustness.md).
inline constexpr size_t kMaxMeshTriangles = 50'000'000;
// The supported coordinates (docs/robustness.md, Coordinates): every vertex within +-1e12, and a
// mesh at least 1e-10 across (its bounding box's diagonal, over the triangles of non-zero area).
// Measured on a subdivided cube: sphere generation and the random-line hit probabilities are
// right from a side of 1e-12 to 1e13 and fail beyond (no line meets the mesh in Embree); the
// limits keep a factor of 10 to 100 from those ends.
inline constexpr double kMaxMeshCoordinate = 1e12;
inline constexpr double kMinMeshSize = 1e-10;

// Checks indices and coordinates; `where` names the file for the error. Drops zero-area
// triangles (with a count in *nDropped when given, and the indices the kept ones had before, in
// order, in *kept). An empty result is an error.
Status ValidateMesh(TriangleMesh& mesh, const std::string& where, size_t* nDropped = nullptr,
                    std::vector<uint32_t>* kept = nullptr);

// OBJ, PLY, OFF, STL, glTF/GLB and what else assimp reads; all meshes in the file merged, with
// node transforms applied. Errors name the file. A file that would give more than maxTriangles
// triangles (counting every instance of a mesh that several nodes use, and an OFF file by its
// header's face count) is refused before its triangles are copied out:
// "m.off: 60,000,000 triangles, over the limit of 50,000,000".
Result<TriangleMesh> LoadMesh(const std::filesystem::path& file,
                              size_t maxTriangles = kMaxMeshTriangles);

// "12,000,000": a count with its thousands grouped, as the limit messages write them.
std::string GroupedCount(unsigned long long n);

// "a, b, c": names as messages list them, the first eight and then ", and N more".
std::string NameList(const std::vector<std::string>& names);

// Writes an ASCII OFF (used by tests and benchmarks).
Status SaveOff(const TriangleMesh& mesh, const std::filesystem::path& file);

// Similarity transform: scale (per axis), then rotate about x, y, z (degrees, in that order),
// then translate.
struct Transform {
    Vec3f scale{1.0f};
    Vec3f rotateDeg{0.0f};
    Vec3f translate{0.0f};
    Vec3f Apply(const Vec3f& p) const;
    // The same map as world = M [x, y, z, 1]^T: the rows of M's upper 3 x 4 part, in double.
    std::array<double, 12> RowMajor() const;
};
void ApplyTransform(TriangleMesh& mesh, const Transform& t);

// The volume enclosed by a closed mesh, positive when its triangles face outwards (counter-
// clockwise seen from outside); for an open mesh, the signed volume of the cone it spans with the
// origin. Summed in double precision.
double SignedVolume(const TriangleMesh& mesh);

// Whether every vertex lies in the plane of the mesh's largest triangle (within 1e-6 of the
// bounding box's diagonal): a sphere set cannot be made of such a mesh (a floor, a wall, a quad).
bool IsPlanarMesh(const TriangleMesh& mesh);

// Built-in shapes. -------------------------------------------------------------------------------

// A (p, q) torus knot tube. Default: 144 x 10 segments = 2880 triangles, like the paper's knot;
// the knot curve has radius ~ (R + r) = 1.5, so it fits in about [-1.5, 1.5]^2 x [-0.5, 0.5]
// before the tube is added.
struct TorusKnotParams {
    int p = 2, q = 3;
    float majorRadius = 1.0f;  // R of the torus the curve winds around
    float minorRadius = 0.5f;  // r of that torus
    float tubeRadius = 0.18f;  // thickness of the tube
    int segments = 144;        // along the curve
    int sides = 10;            // around the tube
};
TriangleMesh TorusKnot(const TorusKnotParams& params = {});

// The published Cornell box (walls, floor, ceiling, short and tall block) in its own millimetre
// units, x in [0, 556], y up in [0, 548.8], z in [0, 559.2], open towards -z where the camera
// stands. The ceiling light is returned separately (its front faces down).
struct CornellBox {
    TriangleMesh floor, ceiling, backWall, leftWall /*red, x = 556*/, rightWall /*green, x = 0*/;
    TriangleMesh shortBlock, tallBlock;
    TriangleMesh light;
};
CornellBox CornellBoxGeometry();
// Every part of the Cornell box but the light, as one mesh.
TriangleMesh CornellBoxShell();

// Unit quad in the xz plane, [-0.5, 0.5]^2 at y = 0, front facing +y.
TriangleMesh Quad();
// Unit cube [-0.5, 0.5]^3, fronts facing out; `subdivisions` per edge (>= 1).
TriangleMesh Cube(int subdivisions = 1);
// UV sphere of radius 1, fronts facing out.
TriangleMesh UvSphere(int stacks = 32, int slices = 64);

}  // namespace sphocc
