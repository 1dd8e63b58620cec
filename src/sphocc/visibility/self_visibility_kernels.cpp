// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// SelfVisibilityMap::Occluded's loops (self_visibility.h), compiled for the baseline and once more
// for each higher instruction set (cmake/SphoccIsa.cmake); W names the compilation's width (the
// loops are left to the compiler's vectorisation, but for the votes, whose texel gathers are
// written out for AVX2 and AVX-512). Lane-wise float operations only and no fused multiply-add
// the source does not spell (-ffp-contract=off), so every level answers the same.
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
        maps[nm] = &dist_[p * texels];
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
#if defined(SPHOCC_SIMD_HAS16)
        if constexpr (W == 16) {
            // Two 32-bit gathers per probe at byte offset 2 cell: each reads a texel and its
            // right neighbour (x0 <= res - 2, y0 <= res - 2: inside the probe's map). The padding
            // lanes (cell 0, limit 0, weights 0) are computed and dropped.
            for (size_t k = m; k < (m + 15) / 16 * 16; ++k) {
                cell[k] = 0;
                limit2[k] = ws0[k] = ws1[k] = ws2[k] = ws3[k] = 0;
            }
            const __m512i low = _mm512_set1_epi32(0xffff);
            for (; i < m; i += 16) {
                const __m512i c = _mm512_load_si512(cell + i);
                const __m512 lim = _mm512_load_ps(limit2 + i);
                const __m512 wq[4] = {_mm512_load_ps(ws0 + i), _mm512_load_ps(ws1 + i),
                                      _mm512_load_ps(ws2 + i), _mm512_load_ps(ws3 + i)};
                __m512 sum = _mm512_setzero_ps();
                for (int p = 0; p < nm; ++p) {
                    const __m512i g0 = _mm512_i32gather_epi32(c, maps[p], 2);
                    const __m512i g1 = _mm512_i32gather_epi32(c, maps[p] + res_, 2);
                    const __m512i ts[4] = {_mm512_and_si512(g0, low), _mm512_srli_epi32(g0, 16),
                                           _mm512_and_si512(g1, low), _mm512_srli_epi32(g1, 16)};
                    __m512 vote = _mm512_setzero_ps();
                    for (int q = 0; q < 4; ++q) {
                        const __m512 tf = _mm512_cvtepi32_ps(ts[q]);
                        const __mmask16 hit =
                            _mm512_cmpneq_epi32_mask(ts[q], low) &
                            _mm512_cmp_ps_mask(_mm512_mul_ps(tf, tf), lim, _CMP_LT_OQ);
                        vote = _mm512_add_ps(vote, _mm512_maskz_mov_ps(hit, wq[q]));
                    }
                    sum = _mm512_add_ps(sum, _mm512_mul_ps(vote, _mm512_set1_ps(w[p])));
                }
                _mm512_store_ps(acc + i, sum);
            }
        }
#endif
#if defined(SPHOCC_SIMD_HAS8)
        if constexpr (W == 8) {
            for (size_t k = m; k < (m + 7) / 8 * 8; ++k) {
                cell[k] = 0;
                limit2[k] = ws0[k] = ws1[k] = ws2[k] = ws3[k] = 0;
            }
            const __m256i low = _mm256_set1_epi32(0xffff);
            for (; i < m; i += 8) {
                const __m256i c = _mm256_load_si256(reinterpret_cast<const __m256i*>(cell + i));
                const __m256 lim = _mm256_load_ps(limit2 + i);
                const __m256 wq[4] = {_mm256_load_ps(ws0 + i), _mm256_load_ps(ws1 + i),
                                      _mm256_load_ps(ws2 + i), _mm256_load_ps(ws3 + i)};
                __m256 sum = _mm256_setzero_ps();
                for (int p = 0; p < nm; ++p) {
                    const int* base = reinterpret_cast<const int*>(maps[p]);
                    const int* below = reinterpret_cast<const int*>(maps[p] + res_);
                    const __m256i g0 = _mm256_i32gather_epi32(base, c, 2);
                    const __m256i g1 = _mm256_i32gather_epi32(below, c, 2);
                    const __m256i ts[4] = {_mm256_and_si256(g0, low), _mm256_srli_epi32(g0, 16),
                                           _mm256_and_si256(g1, low), _mm256_srli_epi32(g1, 16)};
                    __m256 vote = _mm256_setzero_ps();
                    for (int q = 0; q < 4; ++q) {
                        const __m256 tf = _mm256_cvtepi32_ps(ts[q]);
                        const __m256 far = _mm256_castsi256_ps(_mm256_cmpeq_epi32(ts[q], low));
                        const __m256 near = _mm256_andnot_ps(
                            far, _mm256_cmp_ps(_mm256_mul_ps(tf, tf), lim, _CMP_LT_OQ));
                        vote = _mm256_add_ps(vote, _mm256_and_ps(near, wq[q]));
                    }
                    sum = _mm256_add_ps(sum, _mm256_mul_ps(vote, _mm256_set1_ps(w[p])));
                }
                _mm256_store_ps(acc + i, sum);
            }
        }
#endif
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
