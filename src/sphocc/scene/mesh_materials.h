// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The materials of OBJ and PLY mesh files (docs/scene-format.md, "Materials of mesh files"): an
// OBJ's MTL materials (Kd, Ke, map_Kd) per face, and a PLY's vertex colours.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <sphocc/math/vec.h>
#include <sphocc/mesh/mesh_surface.h>
#include <sphocc/scene/surface_albedo.h>

namespace sphocc {

struct MeshMaterials {
    std::optional<Vec3f> albedo;                   // one constant albedo
    std::shared_ptr<const SurfaceAlbedo> surface;  // or one that varies over the surface
    std::optional<Vec3f> emission;                 // the Ke every face's material shares
    std::vector<std::filesystem::path> files;      // the MTL files and textures read
};

// What the OBJ or PLY `file`, loaded with `surface` (for its triangles), gives object `object`:
// nothing for other formats. Malformed materials throw JsonFieldError{field, "<file>:<line>:
// ..."}; a missing MTL file or material keeps the default with a warning.
MeshMaterials ReadMeshMaterials(const std::filesystem::path& file, const std::string& object,
                                const std::string& field, const MeshSurface& surface);

}  // namespace sphocc
