// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// SelfVisibilityMap::Occluded's loops (self_visibility.h), compiled for the baseline and once more
// for each higher instruction set (cmake/SphoccIsa.cmake); W names the compilation's width (the
// loops are left to the compiler's vectorisation, but for the votes: vfloat<W> with TexelQuads'
// gathers). Lane-wise float operations only and no fused multiply-add the source does not spell
// (-ffp-contract=off), so every level answers the same.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>

#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/simd/simd.h>
#include <sphocc/visibility/self_visibility.h>

namespace sphocc {

template <int W>
bool SelfVisibilityMap::OccludedAt(uint32_t prim, float u, float v, const Vec3f& n,
                                   const Vec3f& org, std::span<const Vec3f> lights,
                                   std::span<uint8_t> blocked, float nearLimit2,
                                   uint64_t* looked) const {
    if (prim >= cornerProbes_.size()) return false;
    const std::array<uint32_t, 3>& probes = cornerProbes_[prim];
    const float bary[3] = {1.0f - u - v, u, v};
    const uint16_t* maps[3];
    float w[3];
    float wsum = 0;
    int nm = 0;
    const size_t texels = size_t(res_) * size_t(res_);
    for (int i = 0; i < 3; ++i) {
        const uint32_t p = probes[i];
        if (!(Dot(probeNormal_[p], n) > 0)) continue;
        maps[nm] = Dist() + p * texels;
        w[nm] = std::max(bary[i], 0.0f) + 1e-6f;
        wsum += w[nm];
        ++nm;
    }
    if (nm == 0) return false;
    const float lo = (0.5f - kAskBand) * wsum, hi = (0.5f + kAskBand) * wsum;
    // Blocked by probe i when its quantised distance q < kNearFraction |d| / scale_, compared
    // squared; the texel comes from the unnormalised d (the octahedral map is scale-free).
    const float k2 = kNearFraction * kNearFraction / (scale_ * scale_);
    const float res = float(res_), resMax = float(res_ - 1);
    const int cellMax = res_ - 2;
    // The open lights in chunks: their texel coordinates in one branch-free pass (it
    // vectorises; Encode's operations, lane by lane), then the votes probe by probe.
    constexpr size_t kChunk = 64;
    alignas(64) float dx[kChunk], dy[kChunk], dz[kChunk], limit2[kChunk], ws0[kChunk], ws1[kChunk],
        ws2[kChunk], ws3[kChunk], acc[kChunk];
    alignas(64) int32_t cell[kChunk];
    alignas(64) uint32_t index[kChunk];
    uint64_t count = 0;
    for (size_t j = 0; j < lights.size();) {
        size_t m = 0;
        for (; j < lights.size() && m < kChunk; ++j) {
            if (blocked[j] || IsNearLight(lights[j], org, nearLimit2)) continue;
            index[m] = uint32_t(j);
            dx[m] = lights[j].x - org.x, dy[m] = lights[j].y - org.y, dz[m] = lights[j].z - org.z;
            ++m;
        }
        count += m;
        for (size_t i = 0; i < m; ++i) {
            const Vec3f d(dx[i], dy[i], dz[i]);
            limit2[i] = LengthSquared(d) * k2;
            const Vec2f e = Encode(d);
            const float ex = e.x, ey = e.y;
            // Bilinear over the 4 texels around d (clamped at the map's border).
            const float fx = std::clamp(ex * res - 0.5f, 0.0f, resMax);
            const float fy = std::clamp(ey * res - 0.5f, 0.0f, resMax);
            const int x0 = std::min(int(fx), cellMax), y0 = std::min(int(fy), cellMax);
            const float a = fx - float(x0), b = fy - float(y0);
            ws0[i] = (1 - a) * (1 - b);
            ws1[i] = a * (1 - b);
            ws2[i] = (1 - a) * b;
            ws3[i] = a * b;
            cell[i] = y0 * res_ + x0;
        }
        // The votes, probe by probe in order (acc = ((0 + v0 w0) + v1 w1) + v2 w2 per light,
        // at every width), over the texels (x0, y0), (x0 + 1, y0), (x0, y0 + 1), (x0 + 1, y0 + 1).
        size_t i = 0;
        if constexpr (W > 1) {
            // W lights at a time (TexelQuads: x0 <= res - 2 and y0 <= res - 2 keep the quads
            // inside the probe's map). The padding lanes (cell 0, limit 0, weights 0) are
            // computed and dropped.
            for (size_t k = m; k < (m + W - 1) / W * W; ++k) {
                cell[k] = 0;
                limit2[k] = ws0[k] = ws1[k] = ws2[k] = ws3[k] = 0;
            }
            using V = vfloat<W>;
            const V zero(0.0f);
            for (; i < m; i += W) {
                const V lim = V::Load(limit2 + i);
                const V wq[4] = {V::Load(ws0 + i), V::Load(ws1 + i), V::Load(ws2 + i),
                                 V::Load(ws3 + i)};
                V sum = zero;
                for (int p = 0; p < nm; ++p) {
                    V t[4];
                    vbool<W> live[4];
                    TexelQuads<W>(maps[p], res_, cell + i, kFar, t, live);
                    V vote = zero;
                    for (int q = 0; q < 4; ++q) {
                        vote = vote + Select(live[q] & (t[q] * t[q] < lim), wq[q], zero);
                    }
                    sum = sum + vote * V(w[p]);
                }
                sum.Store(acc + i);
            }
        }
        for (; i < m; ++i) {
            const float wsq[4] = {ws0[i], ws1[i], ws2[i], ws3[i]};
            const float lim = limit2[i];
            float sum = 0;
            for (int p = 0; p < nm; ++p) {
                const uint16_t* t = maps[p] + cell[i];
                const uint16_t ts[4] = {t[0], t[1], t[res_], t[res_ + 1]};
                float vote = 0;
                for (int q = 0; q < 4; ++q) {
                    const float tf = float(ts[q]);
                    vote += ts[q] != kFar && tf * tf < lim ? wsq[q] : 0.0f;
                }
                sum += vote * w[p];
            }
            acc[i] = sum;
        }
        // Clear votes answer; a split vote (near a self-shadow's edge) is left to a ray.
        for (size_t i = 0; i < m; ++i) {
            blocked[index[i]] = acc[i] >= hi ? 1 : acc[i] <= lo ? 0 : kAsk;
        }
    }
    *looked += count;
    return true;
}

// The loops at this compilation's width: each instruction set's compilation of this file
// instantiates its own (self_visibility.cpp calls the active one).
template bool SelfVisibilityMap::OccludedAt<kNativeWidth>(uint32_t, float, float, const Vec3f&,
                                                          const Vec3f&, std::span<const Vec3f>,
                                                          std::span<uint8_t>, float,
                                                          uint64_t*) const;

}  // namespace sphocc
