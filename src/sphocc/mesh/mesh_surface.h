// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// What a mesh file says of its surface besides the geometry: per-face material ids, texture
// coordinates and vertex colours, per triangle of the mesh LoadMesh returns (scene/
// surface_albedo.h turns them into an albedo; docs/scene-format.md, "Materials of mesh files").
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <sphocc/core/error.h>
#include <sphocc/math/vec.h>
#include <sphocc/mesh/triangle_mesh.h>

namespace sphocc {

// Kept per triangle corner, not per vertex: LoadMesh welds vertices at one position, which would
// merge the two sides of a texture seam or of a colour edge.
struct MeshSurface {
    std::vector<std::string> materials;  // the file's materials by index (their names)
    std::vector<uint32_t> material;      // per triangle: an index into materials
    // The first texture coordinate set, per triangle corner, as the file stores it (for OBJ, v
    // up from the image's bottom row); empty when the file has none.
    std::vector<std::array<Vec2f, 3>> uv;
    // The first vertex colour set of a PLY file, per corner, in [0, 1] as the file's values
    // scaled by their type's range (uchar / 255; floats as written); empty when it has none.
    std::vector<std::array<Vec3f, 3>> colour;
};

// LoadMesh, also filling *surface for the triangles of the returned mesh (in their order).
Result<TriangleMesh> LoadMesh(const std::filesystem::path& file, size_t maxTriangles,
                              MeshSurface* surface);

}  // namespace sphocc
