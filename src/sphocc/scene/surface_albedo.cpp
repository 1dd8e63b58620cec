// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// SurfaceAlbedo lookup and bookkeeping.
#include <algorithm>
#include <cmath>
#include <utility>

#include <sphocc/scene/surface_albedo.h>

namespace sphocc {
namespace {

bool InUnit(const Vec3f& c) {
    return c.x >= 0 && c.y >= 0 && c.z >= 0 && c.x <= 1 && c.y <= 1 && c.z <= 1;
}

template <typename T>
std::vector<T> Pick(const std::vector<T>& v, const std::vector<uint32_t>& kept) {
    if (v.empty()) return {};
    std::vector<T> out;
    out.reserve(kept.size());
    for (uint32_t i : kept) out.push_back(v[i]);
    return out;
}

}  // namespace

Vec3f SurfaceAlbedo::At(uint32_t triangle, float u, float v) const {
    const AlbedoMaterial& m = materials[material.empty() ? 0 : material[triangle]];
    const float w = 1.0f - u - v;
    Vec3f a = m.factor;
    if (m.texture) {
        const auto& c = uv[triangle];
        const float s = w * c[0].x + u * c[1].x + v * c[2].x;
        const float t = w * c[0].y + u * c[1].y + v * c[2].y;
        a = a * m.texture->Sample(s, t);
    }
    if (!colour.empty()) {
        const auto& c = colour[triangle];
        a = a * (c[0] * w + c[1] * u + c[2] * v);
    }
    return Vec3f(std::clamp(a.x, 0.0f, 1.0f), std::clamp(a.y, 0.0f, 1.0f),
                 std::clamp(a.z, 0.0f, 1.0f));
}

Status SurfaceAlbedo::Check(size_t n, const std::string& where) const {
    if (materials.empty()) return MakeError(where, "a surface albedo without materials");
    bool textured = false;
    for (const AlbedoMaterial& m : materials) {
        if (!IsFinite(m.factor) || !InUnit(m.factor)) {
            return MakeError(where, "a material's albedo factor is outside [0, 1]");
        }
        textured = textured || m.texture;
    }
    if (!material.empty() && material.size() != n) {
        return MakeError(where, "the per-face materials do not match the mesh's triangles");
    }
    for (size_t i = 0; i < material.size(); ++i) {
        if (material[i] >= materials.size()) {
            return MakeError(where, "triangle " + std::to_string(i) + ": material index " +
                                        std::to_string(material[i]) + " is out of range");
        }
    }
    if ((textured || !uv.empty()) && uv.size() != n) {
        return MakeError(where, "the texture coordinates do not match the mesh's triangles");
    }
    for (size_t i = 0; i < uv.size(); ++i) {
        for (const Vec2f& c : uv[i]) {
            if (!std::isfinite(c.x) || !std::isfinite(c.y)) {
                return MakeError(where, "triangle " + std::to_string(i) +
                                            ": a texture coordinate is not finite");
            }
        }
    }
    if (!colour.empty() && colour.size() != n) {
        return MakeError(where, "the vertex colours do not match the mesh's triangles");
    }
    for (size_t i = 0; i < colour.size(); ++i) {
        for (const Vec3f& c : colour[i]) {
            if (!IsFinite(c) || !InUnit(c)) {
                return MakeError(
                    where, "triangle " + std::to_string(i) + ": a vertex colour is outside [0, 1]");
            }
        }
    }
    return {};
}

SurfaceAlbedo SurfaceAlbedo::Kept(const std::vector<uint32_t>& kept) const {
    SurfaceAlbedo out;
    out.materials = materials;
    out.material = Pick(material, kept);
    out.uv = Pick(uv, kept);
    out.colour = Pick(colour, kept);
    return out;
}

SurfaceAlbedo SurfaceAlbedo::Mirrored() const {
    SurfaceAlbedo out = *this;
    for (auto& c : out.uv) std::swap(c[1], c[2]);
    for (auto& c : out.colour) std::swap(c[1], c[2]);
    return out;
}

}  // namespace sphocc
