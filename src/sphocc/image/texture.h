// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Colour textures: 8-bit sRGB PNG or JPEG images decoded from memory, looked up as linear RGB with
// a wrap mode per axis and bilinear filtering (docs/gltf.md, "Textures").
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <sphocc/core/error.h>
#include <sphocc/math/vec.h>

namespace sphocc {

// The largest texture side, in texels (so at most 2^26 texels, 192 MiB as 8-bit RGB); a texture
// beyond it is refused before its pixels are decoded.
inline constexpr int kMaxTextureSide = 8192;

// glTF's sampler wrap modes (its wrapS / wrapT codes 10497, 33071, 33648).
enum class TextureWrap { Repeat, ClampToEdge, MirroredRepeat };

// An RGB texture, its rows stored top row first; texture coordinates (s, t) run right and down
// from the image's top-left corner (glTF's convention), one unit across the image.
class Texture {
  public:
    Texture(int width, int height, std::vector<uint8_t> srgb);
    int Width() const { return width_; }
    int Height() const { return height_; }
    TextureWrap wrapS = TextureWrap::Repeat, wrapT = TextureWrap::Repeat;

    // Texel (x, y) decoded from sRGB to linear (x, y inside the image).
    Vec3f Texel(int x, int y) const;
    // Bilinear filtering of the decoded texels: texel (x, y) has its centre at
    // ((x + 0.5) / width, (y + 0.5) / height); coordinates outside [0, 1] wrap by the axis' mode.
    // s and t must be finite.
    Vec3f Sample(float s, float t) const;
    // The mean of Sample over the triangle whose corners have texture coordinates uv (uniform
    // over its area, so also over the surface triangle they are the corners' coordinates of):
    // Sample at the centroids of k x k equal sub-triangles, k four times the triangle's longest
    // edge in texels, rounded up, within [1, 64]. Coordinates must be finite.
    Vec3f MeanOverTriangle(const std::array<Vec2f, 3>& uv) const;

  private:
    int width_ = 0, height_ = 0;
    std::vector<uint8_t> srgb_;  // R, G, B per texel
};

// Decodes a PNG (any colour type and bit depth; alpha ignored) or a baseline or progressive JPEG
// (grey or colour) by its magic number. Errors are one line naming `where`.
Result<std::shared_ptr<Texture>> DecodeTexture(const std::string& bytes, const std::string& where);

}  // namespace sphocc
