// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// TriangleOccluder::Occluded's loops (triangle_occluder.h), compiled for the baseline and once
// more for each higher instruction set (cmake/SphoccIsa.cmake); W names the compilation's width.
// Lane-wise float operations in one order and no fused multiply-add (-ffp-contract=off), so every
// level answers the same.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <span>

#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/simd/simd.h>
#include <sphocc/visibility/triangle_occluder.h>

namespace sphocc {

// The segment-triangle test is Moller and Trumbore's with the triangle's half hoisted out of
// the light loop. For the segment o + t d and a triangle (v0, e1, e2) with n = e1 x e2 and
// s = o - v0, every determinant is a dot product with d: D = d.n, u D = d.(s x e2),
// v D = d.(e1 x s), and t D = e2.(e1 x s) does not depend on d at all. A hit (u, v >= 0,
// u + v <= 1, 0 <= t <= tfar) needs D of the sign of t D, known per point: so per point and
// triangle the vectors n, s x e2, e1 x s and the scalar t D are multiplied by that sign (exact),
// and per light the test is three dot products and D > 0, u D >= 0, v D >= 0, (u + v) D <= D,
// t D <= tfar D.
template <int W>
uint64_t TriangleOccluder::OccludedAt(const Vec3f& org, float eps, std::span<const Vec3f> lights,
                                      std::span<uint8_t> blocked, float nearLimit2) const {
    using V = vfloat<W>;
    using B = vbool<W>;
    // The lights in chunks of kChunk, W to a vector, in place (no compaction: which lights are
    // open follows no pattern, and most segments meet no group), on the stack (a call holds a
    // few dozen lights on average: buffers of its own would cost more than the tests); the
    // near-light rule is applied to the hits only (a near light is never blocked, whatever it
    // meets).
    constexpr size_t kChunk = 128, kVectors = kChunk / W;
    static_assert(kChunk % 16 == 0);
    alignas(64) float dx[kChunk], dy[kChunk], dz[kChunk], ddv[kChunk], tf[kChunk];
    uint32_t open[kVectors], done[kVectors], cull[kVectors];
    bool far[kVectors];  // whether tf is formed (for the vectors that meet a group)
    // The per-point half of the test for the m entries of group termsOf. Per entry (a triangle,
    // turned so that a hit has D > 0; two for a triangle whose plane holds the origin): n,
    // s x e2, e1 x s and e2.(e1 x s), each times the turn's sign.
    constexpr uint32_t kEntries = 2 * kGroupTriangles;
    alignas(64) float nx[kEntries], ny[kEntries], nz[kEntries], ax[kEntries], ay[kEntries],
        az[kEntries], qx[kEntries], qy[kEntries], qz[kEntries], tq[kEntries];
    uint32_t m = 0;
    size_t termsOf = groups_.size();
    const V zero(0.0f), one(1.0f), veps(eps);
    uint64_t tested = 0;
    for (size_t first = 0; first < lights.size(); first += kChunk) {
        const size_t nl = std::min(kChunk, lights.size() - first);
        const size_t nv = (nl + W - 1) / W, padded = nv * W;
        const Vec3f* y = lights.data() + first;
        uint8_t* out = blocked.data() + first;
        for (size_t k = 0; k < nl; ++k) {
            dx[k] = y[k].x - org.x, dy[k] = y[k].y - org.y, dz[k] = y[k].z - org.z;
        }
        for (size_t k = nl; k < padded; ++k) dx[k] = dy[k] = dz[k] = 0.0f;
        // Per vector: the open lanes (blocked still 0) and |d|^2.
        uint32_t anyOpen = 0;
        for (size_t v = 0; v < nv; ++v) {
            const size_t k = v * W;
            const V x = V::Load(dx + k), yy = V::Load(dy + k), z = V::Load(dz + k);
            (x * x + yy * yy + z * z).Store(ddv + k);
            uint32_t bits = 0;
            if (k + W <= nl) {
                bits = NonZeroBytes<W>(out + k);
            } else {
                for (size_t j = k; j < padded; ++j) bits |= uint32_t(j >= nl || out[j]) << (j - k);
            }
            open[v] = ~bits & LowLanes<W>(W);
            anyOpen |= open[v];
            tested += uint64_t(std::popcount(open[v]));
            done[v] = 0;
            far[v] = false;
        }
        if (!anyOpen) continue;
        for (size_t gi = 0; gi < groups_.size(); ++gi) {
            const Group& g = groups_[gi];
            // The group's bounding sphere against each whole segment o + t d, 0 <= t <= 1 (a
            // superset of the tested part), without a division: with w = c - o, the closest
            // point is o when w.d <= 0, the light when w.d >= |d|^2 (then |w - d|^2 <= R^2),
            // else the line's, |w|^2 |d|^2 - (w.d)^2 <= R^2 |d|^2. R^2 is grown by 2e-6 |w|^2,
            // which covers the rounding of those products (about 10 units of 2^-24 of
            // |w|^2 |d|^2) and of |w - d|^2 (|d| <= 2 |w| when the light is in a ball that does
            // not hold o).
            const float wx = g.centre.x - org.x, wy = g.centre.y - org.y, wz = g.centre.z - org.z;
            const float ww = wx * wx + wy * wy + wz * wz;
            const float r2 = g.radius * g.radius + 2e-6f * ww;
            const bool inside = !(ww > r2);  // the origin in the ball (or NaN): every open lane
            const V vwx(wx), vwy(wy), vwz(wz), vww(ww), vr2(r2);
            uint32_t any = 0;
            for (size_t v = 0; v < nv; ++v) {
                cull[v] = 0;
                const uint32_t live = open[v] & ~done[v];
                if (!live) continue;
                if (inside) {
                    any |= cull[v] = live;
                    continue;
                }
                const V ddx = V::Load(dx + v * W), ddy = V::Load(dy + v * W),
                        ddz = V::Load(dz + v * W), dd = V::Load(ddv + v * W);
                const V wd = ddx * vwx + ddy * vwy + ddz * vwz;
                const V ex = vwx - ddx, ey = vwy - ddy, ez = vwz - ddz;
                const B atLight = (wd >= dd) & ((ex * ex + ey * ey + ez * ez) <= vr2);
                const B alongLine = (wd > zero) & (wd < dd) & ((vww * dd - wd * wd) <= vr2 * dd);
                cull[v] = (atLight | alongLine).Bits() & live;
                any |= cull[v];
            }
            if (!any) continue;
            if (termsOf != gi) {
                termsOf = gi;
                m = 0;
                for (uint32_t t = g.begin; t < g.end; ++t) {
                    const float sx = org.x - v0x_[t], sy = org.y - v0y_[t], sz = org.z - v0z_[t];
                    const float qqx = e1y_[t] * sz - e1z_[t] * sy;
                    const float qqy = e1z_[t] * sx - e1x_[t] * sz;
                    const float qqz = e1x_[t] * sy - e1y_[t] * sx;
                    const float tqq = e2x_[t] * qqx + e2y_[t] * qqy + e2z_[t] * qqz;
                    // t D = tqq: a hit has D of tqq's sign, so the terms are turned to make it
                    // positive (sign -1), and the test asks D > 0. tqq = 0 (the origin in the
                    // triangle's plane) allows either sign: two entries.
                    for (const float sg : {tqq < 0.0f ? -1.0f : 1.0f, -1.0f}) {
                        nx[m] = nx_[t] * sg, ny[m] = ny_[t] * sg, nz[m] = nz_[t] * sg;
                        ax[m] = (sy * e2z_[t] - sz * e2y_[t]) * sg;
                        ay[m] = (sz * e2x_[t] - sx * e2z_[t]) * sg;
                        az[m] = (sx * e2y_[t] - sy * e2x_[t]) * sg;
                        qx[m] = qqx * sg, qy[m] = qqy * sg, qz[m] = qqz * sg;
                        tq[m] = tqq * sg;
                        ++m;
                        if (!(tqq == 0.0f)) break;
                    }
                }
            }
            for (size_t v = 0; v < nv; ++v) {
                const uint32_t want = cull[v];
                if (!want) continue;
                if (!far[v]) {
                    (one - veps / Sqrt(V::Load(ddv + v * W))).Store(tf + v * W);
                    far[v] = true;
                }
                const V ddx = V::Load(dx + v * W), ddy = V::Load(dy + v * W),
                        ddz = V::Load(dz + v * W), vtf = V::Load(tf + v * W);
                B hit = B::FromBits(0);
                for (uint32_t i = 0; i < m; ++i) {
                    // Every 8 entries: stop once every wanted lane is blocked (a check per
                    // triangle costs more than it saves).
                    if (i % 8 == 0 && i > 0 && (hit.Bits() & want) == want) break;
                    const V det = ddx * V(nx[i]) + ddy * V(ny[i]) + ddz * V(nz[i]);
                    const V us = ddx * V(ax[i]) + ddy * V(ay[i]) + ddz * V(az[i]);
                    const V vs = ddx * V(qx[i]) + ddy * V(qy[i]) + ddz * V(qz[i]);
                    hit = hit | ((det > zero) & (us >= zero) & (vs >= zero) & ((us + vs) <= det) &
                                 (V(tq[i]) <= vtf * det));
                }
                done[v] |= hit.Bits() & want;
            }
        }
        for (size_t v = 0; v < nv; ++v) {
            for (uint32_t bits = done[v]; bits; bits &= bits - 1) {
                const size_t j = v * W + size_t(std::countr_zero(bits));
                if (!IsNearLight(y[j], org, nearLimit2)) out[j] = 1;
            }
        }
    }
    return tested;
}

template <int W>
size_t SegmentBoxFilter::CandidatesAt(const Vec3f& org, float eps, std::span<const Vec3f> lights,
                                      std::span<const uint8_t> blocked, float nearLimit2,
                                      std::span<const Bounds3f> boxes, Vec3f* dirs, float* tfar,
                                      uint32_t* index) {
    using V = vfloat<W>;
    using B = vbool<W>;
    const V zero(0.0f), one(1.0f), veps(eps), limit(nearLimit2);
    // The slab test of one box, lane by lane as the scalar one (std::max, std::min, the swap):
    // a lane dies once t0 > t1 (t0 only grows and t1 only shrinks after); an axis with d = 0
    // keeps the lane when o lies within the box's slab, else kills it.
    auto meets = [&](const Bounds3f& b, const V* d) {
        V t0 = zero, t1 = one;
        B dead = B::FromBits(0);
        for (int a = 0; a < 3; ++a) {
            const B flat = (d[a] >= zero) & (d[a] <= zero);
            const bool outside = org[a] < b.lower[a] || org[a] > b.upper[a];
            if (outside) dead = dead | flat;
            const V inv = one / d[a];
            const V ta = V(b.lower[a] - org[a]) * inv, tb = V(b.upper[a] - org[a]) * inv;
            const B swap = ta > tb;
            const V lo = Select(swap, tb, ta), hi = Select(swap, ta, tb);
            t0 = Select(~flat & (t0 < lo), lo, t0);
            t1 = Select(~flat & (hi < t1), hi, t1);
            dead = dead | (t0 > t1);
        }
        return ~dead;
    };
    const std::span<const Bounds3f> each = boxes.size() > 1 ? boxes.subspan(1) : boxes;
    constexpr size_t kChunk = 128;
    alignas(64) float px[kChunk], py[kChunk], pz[kChunk];
    size_t m = 0;
    for (size_t first = 0; first < lights.size(); first += kChunk) {
        const size_t nl = std::min(kChunk, lights.size() - first);
        const size_t padded = (nl + W - 1) / W * W;
        const Vec3f* y = lights.data() + first;
        for (size_t k = 0; k < nl; ++k) {
            px[k] = y[k].x - org.x, py[k] = y[k].y - org.y, pz[k] = y[k].z - org.z;
        }
        for (size_t k = nl; k < padded; ++k) px[k] = py[k] = pz[k] = 0.0f;
        for (size_t k = 0; k < nl; k += W) {
            uint32_t bits = 0;
            if (k + W <= nl) {
                bits = ~NonZeroBytes<W>(blocked.data() + first + k) & LowLanes<W>(W);
            } else {
                for (size_t j = k; j < nl; ++j) bits |= uint32_t(!blocked[first + j]) << (j - k);
            }
            if (!bits) continue;
            const V d[3] = {V::Load(px + k), V::Load(py + k), V::Load(pz + k)};
            // IsNearLight's arithmetic (a NaN distance is near).
            const V d2 = Fma(d[2], d[2], Fma(d[0], d[0], d[1] * d[1]));
            bits &= (d2 > limit).Bits();
            if (!bits) continue;
            B in = meets(boxes[0], d);
            if (each.data() != boxes.data()) {
                B any = B::FromBits(0);
                for (const Bounds3f& b : each) any = any | meets(b, d);
                in = in & any;
            }
            bits &= in.Bits();
            if (!bits) continue;
            // tfar = 1 - eps / Length(d), Length's operations (no fused multiply-add).
            const V len = Sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            CompressStore3(reinterpret_cast<float*>(dirs + m), d[0], d[1], d[2], bits);
            CompressStore(tfar + m, one - veps / len, bits);
            CompressStoreIota<W>(index + m, uint32_t(first + k), bits);
            m += size_t(std::popcount(bits));
        }
    }
    return m;
}

// The loops at this compilation's width: each instruction set's compilation of this file
// instantiates its own (triangle_occluder.cpp calls the active one).
template uint64_t TriangleOccluder::OccludedAt<kNativeWidth>(const Vec3f&, float,
                                                             std::span<const Vec3f>,
                                                             std::span<uint8_t>, float) const;

template size_t SegmentBoxFilter::CandidatesAt<kNativeWidth>(const Vec3f&, float,
                                                             std::span<const Vec3f>,
                                                             std::span<const uint8_t>, float,
                                                             std::span<const Bounds3f>, Vec3f*,
                                                             float*, uint32_t*);

}  // namespace sphocc
