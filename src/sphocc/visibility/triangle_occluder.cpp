// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// TriangleOccluder's build and its dispatch to the active instruction set's kernel
// (triangle_occluder_kernels.cpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include <sphocc/simd/dispatch.h>
#include <sphocc/visibility/triangle_occluder.h>

namespace sphocc {

namespace {

// Bits 0..9 of v spread to every third bit (a 30-bit Morton code's interleave).
uint32_t Spread10(uint32_t v) {
    v &= 0x3ffu;
    v = (v | (v << 16)) & 0x030000ffu;
    v = (v | (v << 8)) & 0x0300f00fu;
    v = (v | (v << 4)) & 0x030c30c3u;
    v = (v | (v << 2)) & 0x09249249u;
    return v;
}

}  // namespace

TriangleOccluder TriangleOccluder::Build(std::span<const TriangleMesh* const> meshes) {
    TriangleOccluder o;
    for (const TriangleMesh* m : meshes) {
        const size_t n = m->NumTriangles();
        if (n == 0) continue;
        // The triangles in Morton order of their centroids over the mesh's box (ties in input
        // order), so that each group of kGroupTriangles is a compact patch with a tight ball.
        const Bounds3f mb = m->Bounds();
        const Vec3f ext = mb.upper - mb.lower;
        auto cell = [](float v, float lo, float e) {
            const float f = e > 0 ? (v - lo) / e : 0.0f;
            return uint32_t(std::clamp(f * 1023.0f, 0.0f, 1023.0f));  // NaN: 0
        };
        std::vector<std::pair<uint32_t, uint32_t>> order(n);
        for (size_t t = 0; t < n; ++t) {
            const std::array<uint32_t, 3>& tri = m->triangles[t];
            const Vec3f c = (m->positions[tri[0]] + m->positions[tri[1]] + m->positions[tri[2]]) *
                            (1.0f / 3.0f);
            const uint32_t code = Spread10(cell(c.x, mb.lower.x, ext.x)) |
                                  (Spread10(cell(c.y, mb.lower.y, ext.y)) << 1) |
                                  (Spread10(cell(c.z, mb.lower.z, ext.z)) << 2);
            order[t] = {code, uint32_t(t)};
        }
        std::stable_sort(order.begin(), order.end(),
                         [](const auto& a, const auto& b) { return a.first < b.first; });
        for (size_t first = 0; first < n; first += kGroupTriangles) {
            const size_t last = std::min(n, first + size_t(kGroupTriangles));
            Group g;
            g.begin = uint32_t(o.triangles_);
            Bounds3f box;
            for (size_t k = first; k < last; ++k) {
                const std::array<uint32_t, 3>& tri = m->triangles[order[k].second];
                const Vec3f a = m->positions[tri[0]], b = m->positions[tri[1]],
                            c = m->positions[tri[2]];
                box.Extend(a);
                box.Extend(b);
                box.Extend(c);
                const Vec3f e1 = b - a, e2 = c - a, nn = Cross(e1, e2);
                o.v0x_.push_back(a.x), o.v0y_.push_back(a.y), o.v0z_.push_back(a.z);
                o.e1x_.push_back(e1.x), o.e1y_.push_back(e1.y), o.e1z_.push_back(e1.z);
                o.e2x_.push_back(e2.x), o.e2y_.push_back(e2.y), o.e2z_.push_back(e2.z);
                o.nx_.push_back(nn.x), o.ny_.push_back(nn.y), o.nz_.push_back(nn.z);
                ++o.triangles_;
            }
            g.end = uint32_t(o.triangles_);
            g.centre = (box.lower + box.upper) * 0.5f;
            float r2 = 0, mag = 1.0f;
            for (size_t k = first; k < last; ++k) {
                for (uint32_t v : m->triangles[order[k].second]) {
                    const Vec3f p = m->positions[v];
                    r2 = std::max(r2, LengthSquared(p - g.centre));
                    mag = std::max({mag, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
                }
            }
            // Grown for the rounding of the centre and of the distances above.
            g.radius = std::sqrt(r2) * (1.0f + 1e-5f) + 1e-6f * mag;
            o.groups_.push_back(g);
        }
    }
    return o;
}

std::vector<Sphere> TriangleOccluder::GroupSpheres() const {
    std::vector<Sphere> out;
    out.reserve(groups_.size());
    for (const Group& g : groups_) out.push_back({g.centre, g.radius});
    return out;
}

uint64_t TriangleOccluder::Occluded(const Vec3f& org, float eps, std::span<const Vec3f> lights,
                                    std::span<uint8_t> blocked, float nearLimit2) const {
    if (triangles_ == 0 || lights.empty()) return 0;
    return AtActiveWidth([&](auto w) {
        return OccludedAt<decltype(w)::value>(org, eps, lights, blocked, nearLimit2);
    });
}

size_t SegmentBoxFilter::Candidates(const Vec3f& org, float eps, std::span<const Vec3f> lights,
                                    std::span<const uint8_t> blocked, float nearLimit2,
                                    std::span<const Bounds3f> boxes, Vec3f* dirs, float* tfar,
                                    uint32_t* index) {
    if (lights.empty() || boxes.empty()) return 0;
    return AtActiveWidth([&](auto w) {
        return CandidatesAt<decltype(w)::value>(org, eps, lights, blocked, nearLimit2, boxes, dirs,
                                                tfar, index);
    });
}

}  // namespace sphocc
