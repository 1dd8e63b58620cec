// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// SurfaceAlbedo: an object's albedo that varies over its surface (docs/rendering.md, "Albedo"):
// per-face materials, each a constant factor, optionally times a texture at the point's texture
// coordinates, times an interpolated per-vertex colour. An object without one has its constant
// `albedo` (SceneObject).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <sphocc/core/error.h>
#include <sphocc/image/texture.h>
#include <sphocc/math/vec.h>

namespace sphocc {

struct AlbedoMaterial {
    Vec3f factor{0.8f};                      // linear, each in [0, 1]
    std::shared_ptr<const Texture> texture;  // null: the factor alone
};

struct SurfaceAlbedo {
    std::vector<AlbedoMaterial> materials;  // at least one
    // Per triangle of the object's mesh: an index into materials (empty: material 0 for all).
    std::vector<uint32_t> material;
    // Per triangle corner, in the texture's convention (s right, t down from the image's top
    // left); needed when a material has a texture.
    std::vector<std::array<Vec2f, 3>> uv;
    // Per triangle corner, linear RGB in [0, 1]; empty: white.
    std::vector<std::array<Vec3f, 3>> colour;

    // The albedo at barycentrics (u, v) of the triangle's corners 1 and 2 (corner 0 has
    // 1 - u - v), as RenderScene's hits give them: the material's factor x its texture, bilinear
    // at the interpolated (s, t), x the interpolated colour, clamped to [0, 1].
    Vec3f At(uint32_t triangle, float u, float v) const;
    // Whether the arrays fit a mesh of n triangles and every index, coordinate and colour is
    // valid (finite, colours and factors in [0, 1]); `where` names the object.
    Status Check(size_t n, const std::string& where) const;
    // The triangles of `kept` (their indices here, in order), as ValidateMesh reports them.
    SurfaceAlbedo Kept(const std::vector<uint32_t>& kept) const;
    // Corners 1 and 2 swapped, for a mesh whose triangles a mirroring transform reversed.
    SurfaceAlbedo Mirrored() const;
};

}  // namespace sphocc
