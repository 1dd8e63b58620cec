// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The VPL renderer's SIMD loops (render_kernels.h): Gather and Connect of the shading, and
// EmitterPattern::Sample. Compiled for the baseline and once more for each higher instruction set
// (cmake/SphoccIsa.cmake); each compilation instantiates its own width. The fused multiply-adds
// are spelled out and the compiler fuses none of its own (-ffp-contract=off), so every width
// computes the same floats.
#include <algorithm>
#include <bit>
#include <span>

#include <sphocc/core/timer.h>
#include <sphocc/render/render_kernels.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/simd/simd.h>

namespace sphocc {

namespace {

// Emitter triangles up to which EmitterPattern::Sample finds the samples' bins eight at a time.
[[maybe_unused]] constexpr size_t kVectorBins = 8;

}  // namespace

#if !defined(SPHOCC_ISA_KERNELS_ONLY)  // once, in the baseline compilation
void ReserveConnections(ThreadState& ts, size_t n) {
    const size_t room = n + 2 * kMaxWidth;
    if (ts.cx.size() < room) {
        ts.points.resize(room);
        ts.cx.resize(room);
        ts.cy.resize(room);
        ts.cz.resize(room);
        ts.blocked.resize(room);
    }
    ts.count = 0;
}
#endif

// The sum runs in 16 partial sums whatever the SIMD width (connection i into partial sum i mod
// 16, in order: 16 / W vectors of W lanes; a blocked connection adds +0, which leaves a sum that
// starts at +0 as it is), then the 16 partial sums added in order: the same for any thread count
// and every SIMD width (docs/rendering.md).
template <int W>
Vec3f RenderKernels::Connect(const Visibility& visibility, const ShadingPoint& sp, LightKind kind,
                             ThreadState& ts, VisibilityTile* tile) {
    using vf = vfloat<W>;
    const size_t n = ts.count;
    if (n == 0) return Vec3f(0.0f);
    std::fill_n(ts.blocked.begin(), n, uint8_t(0));
    const uint64_t t0 = Ticks();
    if (tile) {
        visibility.OccludedInTile(*tile, sp, std::span<const Vec3f>(ts.points.data(), n),
                                  ts.selected, kind, std::span<uint8_t>(ts.blocked.data(), n));
    } else {
        visibility.Occluded(sp, std::span<const Vec3f>(ts.points.data(), n), kind,
                            std::span<uint8_t>(ts.blocked.data(), n));
    }
    ts.visibilityTicks += TicksSince(t0);
    (kind == LightKind::Direct ? ts.directQueries : ts.indirectQueries) += n;
    constexpr int kSums = 16, K = kSums / W;
    static_assert(kSums % W == 0);
    const vf zero(0.0f);
    vf sx[K], sy[K], sz[K];
    for (int k = 0; k < K; ++k) sx[k] = sy[k] = sz[k] = zero;
    uint64_t nBlocked = 0;
    for (size_t i = 0, k = 0; i < n; i += W, k = k + 1 == size_t(K) ? 0 : k + 1) {
        // Lanes past n hold zero contributions (Gather pads them); their blocked bytes are stale.
        const uint32_t bits =
            NonZeroBytes<W>(&ts.blocked[i]) & LowLanes<W>(int(std::min<size_t>(W, n - i)));
        nBlocked += uint64_t(std::popcount(bits));
        const vbool<W> b = vbool<W>::FromBits(bits);
        sx[k] = sx[k] + Select(b, zero, vf::LoadU(&ts.cx[i]));
        sy[k] = sy[k] + Select(b, zero, vf::LoadU(&ts.cy[i]));
        sz[k] = sz[k] + Select(b, zero, vf::LoadU(&ts.cz[i]));
    }
    ts.blockedQueries += nBlocked;
    alignas(64) float lx[kSums], ly[kSums], lz[kSums];
    for (int k = 0; k < K; ++k) {
        sx[k].Store(lx + k * W);
        sy[k].Store(ly + k * W);
        sz[k].Store(lz + k * W);
    }
    Vec3f sum(0.0f);
    for (int j = 0; j < kSums; ++j) sum += Vec3f(lx[j], ly[j], lz[j]);
    return sum;
}

// One division, no square root (see the loop); the light arrays are padded for any width.
template <int W>
void RenderKernels::Gather(const LightArrays& lights, Vec3f x, Vec3f n, float clamp, float scale,
                           ThreadState& ts, bool select) {
    using vf = vfloat<W>;
    ReserveConnections(ts, lights.n);
    float* cx = ts.cx.data();
    float* cy = ts.cy.data();
    float* cz = ts.cz.data();
    Vec3f* points = ts.points.data();
    const vf hx(x.x), hy(x.y), hz(x.z), sx(n.x), sy(n.y), sz(n.z);
    const vf zero(0.0f), one(1.0f), clampV(clamp), scaleV(scale);
    // The light arrays as local pointers: loaded once, not after every store.
    const float *lpx = lights.px.data(), *lpy = lights.py.data(), *lpz = lights.pz.data();
    const float *lnx = lights.nx.data(), *lny = lights.ny.data(), *lnz = lights.nz.data();
    const float *lwx = lights.wx.data(), *lwy = lights.wy.data(), *lwz = lights.wz.data();
    const size_t nLights = lights.n;
    uint32_t* selected = nullptr;
    if (select) {
        ts.selected.assign((nLights + 31) / 32, 0u);
        selected = ts.selected.data();
    }
    size_t m = 0;
    for (size_t i = 0; i < nLights; i += W) {
        const vf px = vf::LoadU(lpx + i), py = vf::LoadU(lpy + i), pz = vf::LoadU(lpz + i);
        vf dx = px - hx, dy = py - hy, dz = pz - hz;
        vf d2 = Fma(dz, dz, Fma(dx, dx, dy * dy));
        // cos_x / |d| = n.d / |d|^2 and cos_y / |d| = -n_y.d / |d|^2: one division, no square
        // root, and each factor stays in range whatever the scene's scale.
        vf inv2 = one / d2;
        vf dotX = Fma(sz, dz, Fma(sx, dx, sy * dy));
        vf dotY = Fma(vf::LoadU(lnz + i), dz, Fma(vf::LoadU(lny + i), dy, vf::LoadU(lnx + i) * dx));
        vbool<W> keep = (d2 > zero) & ~(dotX <= zero) & ~(dotY >= zero);
        uint32_t bits = keep.Bits() & LowLanes<W>(int(std::min<size_t>(W, nLights - i)));
        if (selected) selected[i / 32] |= bits << (i % 32);
        if (!bits) continue;
        vf g = (dotX * inv2) * ((zero - dotY) * inv2);  // cos_x cos_y / |d|^2
        g = Select(clampV < g, clampV, g) * scaleV;
        CompressStore(cx + m, vf::LoadU(lwx + i) * g, bits);
        CompressStore(cy + m, vf::LoadU(lwy + i) * g, bits);
        CompressStore(cz + m, vf::LoadU(lwz + i) * g, bits);
        CompressStore3(reinterpret_cast<float*>(points + m), px, py, pz, bits);
        m += size_t(std::popcount(bits));
    }
    // Zero contributions in the padding lanes of the last vector Connect reads.
    zero.StoreU(cx + m);
    zero.StoreU(cy + m);
    zero.StoreU(cz + m);
    ts.count = m;
}

template <int W>
void EmitterPattern::SampleAt(Rng& rng, LightArrays& out) const {
    using vf = vfloat<W>;
    out.Resize(size_t(n_));
    if (n_ == 0) return;
    const double s = rng.UniformD();
    const float t = rng.Uniform();
    const double invN = 1.0 / n_;
    const float* vBase = vBase_.data();
    const auto emitters = rs_->Emitters();
    const double total = cdf_.back();
    const size_t last = emitters.size() - 1;

    // Pass 1 (scalar, double): the triangle whose CDF bin holds u_i x total (zero-weight bins
    // skipped), walking on from the previous sample's and back to the start after the one wrap of
    // the shifted u_i, and u_i remapped into that bin.
    float* remapped = out.remapped.data();
    uint32_t* triangle = out.triangle.data();
    int i0 = 0;
#if defined(SPHOCC_SIMD_HAS_DOUBLE8)
    // Few emitter triangles (an area light): eight samples at a time, the same double arithmetic.
    // Walking on from the previous sample's bin ends where counting from 0 would (the targets
    // increase within a run and the CDF does not decrease), so the bin is the number of
    // boundaries cdf[t + 1] <= target, t < last, and its start and 1 / width are those of the
    // last boundary passed. Stores run up to 7 lanes past n_ (the arrays have a vector of slack).
    if (last <= kVectorBins) {
        using vd = vdouble<8>;
        const vd invNv(invN), sv(s), half(0.5), oneD(1.0);
        const vd uMax(0x1.fffffffffffffp-1), totalV(total);
        const vfloat<8> rMax(0x1.fffffep-1f);
        for (; i0 < n_; i0 += 8) {
            vd u = (vd(double(i0)) + vd::Iota() + half) * invNv + sv;
            u = Select(u >= oneD, u - oneD, u);
            u = Min(u, uMax);
            const vd target = u * totalV;
            vd lo(cdf_[0]), iw(invWidth_[0]), tv(0.0);
            for (size_t b = 0; b < last; ++b) {
                const vd c(cdf_[b + 1]);
                const vdbool<8> pass = c <= target;
                lo = Select(pass, c, lo);
                iw = Select(pass, vd(invWidth_[b + 1]), iw);
                tv = Select(pass, tv + oneD, tv);
            }
            Min(ToFloat((target - lo) * iw), rMax).StoreU(remapped + i0);
            StoreU32(triangle + i0, tv);
        }
    }
#endif
    size_t tri = 0;
    double prevU = -1.0;
    for (int i = i0; i < n_; ++i) {
        double u = (i + 0.5) * invN + s;
        if (u >= 1.0) u -= 1.0;
        u = std::min(u, 0x1.fffffffffffffp-1);
        const double target = u * total;
        if (u < prevU) tri = 0;
        prevU = u;
        while (tri < last && cdf_[tri + 1] <= target) ++tri;
        remapped[i] = std::min(float((target - cdf_[tri]) * invWidth_[tri]), 0x1.fffffep-1f);
        triangle[i] = uint32_t(tri);
    }

    // Pass 2 (SIMD, W lanes), run by run of samples on one triangle: the point in it as
    // SampleEmitter (barycentrics (1 - sqrt(r), v sqrt(r)) of SampleUniformTriangle, p = p0 + e1 b1
    // + e2 b2, p0 lifted by the triangle's offset). Vector stores run up to W - 1 lanes past a
    // run's end; the next run (or ClearPadding) overwrites them.
    const vf one(1.0f), vMax(0x1.fffffep-1f), tV(t);
    for (int a = 0; a < n_;) {
        int b = a + 1;
        while (b < n_ && triangle[b] == triangle[a]) ++b;
        const EmitterTriangle& et = emitters[triangle[a]];
        const Vec3f& w = weight_[triangle[a]];
        const Vec3f p0 = et.LiftedP0();
        const vf p0x(p0.x), p0y(p0.y), p0z(p0.z);
        const vf e1x(et.e1.x), e1y(et.e1.y), e1z(et.e1.z);
        const vf e2x(et.e2.x), e2y(et.e2.y), e2z(et.e2.z);
        const vf nx(et.normal.x), ny(et.normal.y), nz(et.normal.z), wx(w.x), wy(w.y), wz(w.z);
        for (int i = a; i < b; i += W) {
            vf v = vf::LoadU(&vBase[i]) + tV;  // lanes past n_ are unused
            v = Min(Select(v >= one, v - one, v), vMax);
            const vf su = Sqrt(vf::LoadU(&remapped[i]));
            const vf b1 = v * su;
            const vf b2 = (one - (one - su)) - b1;  // 1 - b0 - b1
            Fma(e2x, b2, Fma(e1x, b1, p0x)).StoreU(&out.px[i]);
            Fma(e2y, b2, Fma(e1y, b1, p0y)).StoreU(&out.py[i]);
            Fma(e2z, b2, Fma(e1z, b1, p0z)).StoreU(&out.pz[i]);
            nx.StoreU(&out.nx[i]);
            ny.StoreU(&out.ny[i]);
            nz.StoreU(&out.nz[i]);
            wx.StoreU(&out.wx[i]);
            wy.StoreU(&out.wy[i]);
            wz.StoreU(&out.wz[i]);
        }
        a = b;
    }
    out.ClearPadding();
}

// The loops at this compilation's width: each instruction set's compilation of this file
// instantiates its own (render.cpp and render_scene.cpp call the active one).
template Vec3f RenderKernels::Connect<kNativeWidth>(const Visibility&, const ShadingPoint&,
                                                    LightKind, ThreadState&, VisibilityTile*);
template void RenderKernels::Gather<kNativeWidth>(const LightArrays&, Vec3f, Vec3f, float, float,
                                                  ThreadState&, bool);
template void EmitterPattern::SampleAt<kNativeWidth>(Rng&, LightArrays&) const;

}  // namespace sphocc
