// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The occluder test kernels (paper section 2), written once over vfloat<N> for every width.
#pragma once

// Two layouts:
//  - BatchKernel: N lights per vector against one sphere at a time (the sphere's terms are
//    broadcast), up to four light vectors per pass so each broadcast is reused.
//  - AnyKernel: one light against N spheres per vector, returning at the first blocker.
// Both compute exactly the formula of blocking_rule.h; see there for what "blocked" means.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>

#include <sphocc/occlusion/blocking_rule.h>
#include <sphocc/simd/simd.h>

namespace sphocc {
inline namespace SPHOCC_ISA_NAMESPACE {

// Derived sphere terms of one query, SoA. For AnyKernel the arrays hold a multiple of N entries,
// padded with k = -1, t = +inf (never blocks).
struct SphereTermsSoA {
    const float* ux;
    const float* uy;
    const float* uz;
    const float* k;
    const float* t;
};

// Derived light terms of a batch, SoA, padded to a multiple of N with v = 0, z = -1.
struct LightTermsSoA {
    const float* vx;
    const float* vy;
    const float* vz;
    const float* z;
};

inline constexpr float kInfinity = std::numeric_limits<float>::infinity();

namespace detail {

// Tests light vectors [first, first + L) against spheres [0, nSpheres) (sphere i is idx[i] when
// an index list is given). acc[l] holds, per lane, a value whose sign bit is clear once the lane
// is blocked.
template <int N, int L, bool kIndexed>
inline void TestLightVectors(const LightTermsSoA& lights, size_t first, const SphereTermsSoA& s,
                             const uint32_t* idx, size_t nSpheres, uint32_t doneBits,
                             vfloat<N>* acc) {
    using vf = vfloat<N>;
    vf vx[L], vy[L], vz[L], z[L];
    for (int l = 0; l < L; ++l) {
        size_t o = (first + l) * N;
        vx[l] = vf::Load(lights.vx + o);
        vy[l] = vf::Load(lights.vy + o);
        vz[l] = vf::Load(lights.vz + o);
        z[l] = vf::Load(lights.z + o);
    }
    constexpr size_t kCheckEvery = 8;
    for (size_t i0 = 0; i0 < nSpheres; i0 += kCheckEvery) {
        size_t i1 = i0 + kCheckEvery < nSpheres ? i0 + kCheckEvery : nSpheres;
        // Test: f = K - |v - u|^2 and g = z - t; a lane is blocked when both sign bits are clear.
        // One sphere's terms are broadcast and reused by the L light vectors.
        for (size_t i = i0; i < i1; ++i) {
            size_t j = kIndexed ? idx[i] : i;
            vf ux = vf::Broadcast(s.ux[j]), uy = vf::Broadcast(s.uy[j]);
            vf uz = vf::Broadcast(s.uz[j]), k = vf::Broadcast(s.k[j]);
            vf t = vf::Broadcast(s.t[j]);
            for (int l = 0; l < L; ++l) {
                vf ex = vx[l] - ux, ey = vy[l] - uy, ez = vz[l] - uz;
                vf f = Fnma(ez, ez, Fnma(ey, ey, Fnma(ex, ex, k)));
                acc[l] = AndOr(acc[l], f, z[l] - t);
            }
        }
        // Early out: every lane of every vector blocked.
        uint32_t all = doneBits;
        for (int l = 0; l < L; ++l) all &= SignClear(acc[l]).Bits();
        if (all == doneBits) return;
    }
}

template <int N>
inline vfloat<N> InitialAcc(size_t firstLight, size_t nLights) {
    // Real lanes start "not blocked" (sign set); padding lanes start "blocked" (+0) so that the
    // early out only waits for real lights.
    static constexpr float kSigns[32] = {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
                                         -1, -1, -1, -1, -1, 0,  0,  0,  0,  0,  0,
                                         0,  0,  0,  0,  0,  0,  0,  0,  0,  0};
    size_t real = nLights - firstLight;
    if (real >= size_t(N)) return vfloat<N>(-1.0f);
    return vfloat<N>::LoadU(kSigns + (16 - real));
}

template <int N>
inline void StoreBlocked(vfloat<N> acc, size_t firstLight, size_t nLights, uint8_t* blocked) {
    uint32_t bits = SignClear(acc).Bits();
    if (nLights - firstLight >= size_t(N)) {
        StoreLaneBytes<N>(blocked + firstLight, bits);
        return;
    }
    for (int j = 0; j < N && firstLight + j < nLights; ++j) {
        blocked[firstLight + j] = uint8_t((bits >> j) & 1u);
    }
}

}  // namespace detail

// blocked[i] = 1 when light i is blocked by any of the nSpheres spheres, for i < nLights.
// The light arrays must be padded to a multiple of N.
template <int N>
void BatchKernel(const LightTermsSoA& lights, size_t nLights, const SphereTermsSoA& spheres,
                 size_t nSpheres, uint8_t* blocked) {
    size_t nVectors = (nLights + N - 1) / N;
    constexpr uint32_t kAll = AllLanes<N>();
    size_t v = 0;
    for (; v + 4 <= nVectors; v += 4) {
        vfloat<N> acc[4];
        for (int l = 0; l < 4; ++l) acc[l] = detail::InitialAcc<N>((v + l) * N, nLights);
        detail::TestLightVectors<N, 4, false>(lights, v, spheres, nullptr, nSpheres, kAll, acc);
        for (int l = 0; l < 4; ++l) detail::StoreBlocked<N>(acc[l], (v + l) * N, nLights, blocked);
    }
    for (; v < nVectors; ++v) {
        vfloat<N> acc[1] = {detail::InitialAcc<N>(v * N, nLights)};
        detail::TestLightVectors<N, 1, false>(lights, v, spheres, nullptr, nSpheres, kAll, acc);
        detail::StoreBlocked<N>(acc[0], v * N, nLights, blocked);
    }
}

// One light vector (lights [vector * N, vector * N + N)) against a sphere list; used by the
// culled searches, where each light vector has its own candidate list.
template <int N>
void VectorKernel(const LightTermsSoA& lights, size_t vector, size_t nLights,
                  const SphereTermsSoA& spheres, size_t nSpheres, uint8_t* blocked) {
    vfloat<N> acc[1] = {detail::InitialAcc<N>(vector * N, nLights)};
    detail::TestLightVectors<N, 1, false>(lights, vector, spheres, nullptr, nSpheres, AllLanes<N>(),
                                          acc);
    detail::StoreBlocked<N>(acc[0], vector * N, nLights, blocked);
}

// Same, with the spheres given by an index list idx[0 .. nSpheres) into the SoA arrays.
template <int N>
void IndexedVectorKernel(const LightTermsSoA& lights, size_t vector, size_t nLights,
                         const SphereTermsSoA& spheres, const uint32_t* idx, size_t nSpheres,
                         uint8_t* blocked) {
    vfloat<N> acc[1] = {detail::InitialAcc<N>(vector * N, nLights)};
    detail::TestLightVectors<N, 1, true>(lights, vector, spheres, idx, nSpheres, AllLanes<N>(),
                                         acc);
    detail::StoreBlocked<N>(acc[0], vector * N, nLights, blocked);
}

// Light vectors [first, first + 4) against one index list, each sphere's terms loaded once.
template <int N>
void IndexedBatchKernel4(const LightTermsSoA& lights, size_t first, size_t nLights,
                         const SphereTermsSoA& spheres, const uint32_t* idx, size_t nSpheres,
                         uint8_t* blocked) {
    vfloat<N> acc[4];
    for (int l = 0; l < 4; ++l) acc[l] = detail::InitialAcc<N>((first + l) * N, nLights);
    detail::TestLightVectors<N, 4, true>(lights, first, spheres, idx, nSpheres, AllLanes<N>(), acc);
    for (int l = 0; l < 4; ++l) detail::StoreBlocked<N>(acc[l], (first + l) * N, nLights, blocked);
}

// Relative allowance of the per-vector cone cull below; the float test's own rounding is below
// 20 ulp (docs/occlusion.md derives the bound), this is about 170.
inline constexpr float kConeCullAllowance = 1e-5f;

// The per-light-vector cone cull (a conservative pre-test, exact in its answers): a light
// vector whose directions v_j lie within chord distance cMax of the point m (|v_j - m| <= cMax,
// m need not be a unit vector) and whose distances are at most zMax can be blocked by a sphere
// only if |u - m| <= sqrt(K) + cMax (triangle inequality of the chord metric: |v - u| <= sqrt(K)
// for a blocked light) and t <= zMax. Writes the indices i < nSpheres that pass to out and
// returns their count. sk[i] = sqrt(K); the arrays are padded to a multiple of N.
template <int N>
size_t ConeCull(const SphereTermsSoA& s, const float* sk, size_t nSpheres, Vec3f m, float cMax,
                float zMax, uint32_t* out, uint32_t indexBase = 0) {
    using vf = vfloat<N>;
    vf mx = vf::Broadcast(m.x), my = vf::Broadcast(m.y), mz = vf::Broadcast(m.z);
    vf c = vf::Broadcast(cMax), zm = vf::Broadcast(zMax);
    vf grow = vf::Broadcast(1.0f + kConeCullAllowance), tiny = vf::Broadcast(1e-30f);
    size_t n = 0;
    for (size_t i = 0; i < nSpheres; i += N) {
        vf dx = vf::Load(s.ux + i) - mx, dy = vf::Load(s.uy + i) - my;
        vf dz = vf::Load(s.uz + i) - mz;
        vf d2 = Fma(dz, dz, Fma(dy, dy, dx * dx));
        vf bound = vf::Load(sk + i) + c;
        vf keep2 = Fma(bound * bound, grow, tiny);
        uint32_t bits = ((d2 <= keep2) & (vf::Load(s.t + i) <= zm)).Bits();
        if (nSpheres - i < size_t(N)) bits &= LowLanes<N>(int(nSpheres - i));
        while (bits) {
            out[n++] = indexBase + uint32_t(i + std::countr_zero(bits));
            bits &= bits - 1;
        }
    }
    return n;
}

// The per-sphere terms of blocking_rule.h's DeriveSphere for spheres [i, i + N) of a packed set,
// vectorised with the same float operations (so identical bit for bit). Returns the lanes that
// survive the rejections: radius > 0, not behind the tangent plane (n = 0 disables it), and in the
// lanes of doubleRadiusLanes (bit j for sphere i + j), not nearer than 2r (paper section 4.2). out:
// ux, uy, uz, k, t, sqrt(k), N each, array a at out + a * outStride. With neutralise, the rejected
// lanes are written as spheres that never block nor pass a cull (u = 0, k = -1, t = inf, sqrt(k) =
// -1).
template <int N>
uint32_t DeriveSphereVector(Vec3f x, Vec3f n, const float* cx, const float* cy, const float* cz,
                            const float* r, size_t i, uint32_t doubleRadiusLanes, float* out,
                            size_t outStride = N, bool neutralise = false) {
    using vf = vfloat<N>;
    vf zero(0.0f);
    vf dx = vf::Load(cx + i) - vf::Broadcast(x.x), dy = vf::Load(cy + i) - vf::Broadcast(x.y);
    vf dz = vf::Load(cz + i) - vf::Broadcast(x.z), rad = vf::Load(r + i);
    vf tt = Fma(dz, dz, Fma(dy, dy, dx * dx));
    vf t = Sqrt(tt);
    vf rr = rad * rad;
    // Rejections.
    vf nd = Fma(vf::Broadcast(n.z), dz, Fma(vf::Broadcast(n.y), dy, vf::Broadcast(n.x) * dx));
    vbool<N> keep = (rad > zero) & ~(nd < zero - rad);
    if (doubleRadiusLanes)
        keep = keep & ~((tt < vf(4.0f) * rr) & vbool<N>::FromBits(doubleRadiusLanes));
    vbool<N> inside = tt <= rr;
    vf rho2 = rr / tt;
    vf cosGamma = Sqrt(vf(1.0f) - rho2);
    vf k = Select(inside, vf(kInsideK), (vf(2.0f) * rho2) / (vf(1.0f) + cosGamma));
    vbool<N> positive = t > zero;
    const vf inv = vf(1.0f) / t;  // u = d * (1 / t), as DeriveSphere
    vf ux = Select(positive, dx * inv, zero), uy = Select(positive, dy * inv, zero);
    vf uz = Select(positive, dz * inv, zero), sk = Sqrt(k);
    if (neutralise) {
        const vf minusOne(-1.0f);
        ux = Select(keep, ux, zero), uy = Select(keep, uy, zero), uz = Select(keep, uz, zero);
        k = Select(keep, k, minusOne), t = Select(keep, t, vf(kInfinity));
        sk = Select(keep, sk, minusOne);
    }
    ux.StoreU(out);
    uy.StoreU(out + outStride);
    uz.StoreU(out + 2 * outStride);
    k.StoreU(out + 3 * outStride);
    t.StoreU(out + 4 * outStride);
    sk.StoreU(out + 5 * outStride);
    return keep.Bits() & AllLanes<N>();
}

// Absolute allowance of the cluster cone: the float directions u and v are within about 3e-7 of
// exact unit vectors, so the float test accepts lights up to about 1e-6 (in chord) outside the
// exact cone of a sphere, which the exact cluster cone must cover (docs/occlusion.md).
inline constexpr float kClusterChordAllowance = 4e-6f;

// Cluster terms for clusters [i, i + N) (balls of centre c and radius R, each containing its
// spheres): the direction u to c, a chord bound sk with |v - u| <= sk for every light direction
// v that the float test of any sphere inside can accept, and tMin <= t of every sphere inside.
// With x inside the ball, sk = 3 (every direction). The lanes returned are the clusters not
// entirely behind the tangent plane of x (nScale >= max(1, |n|); n = 0 disables the rejection) and
// with R > 0. out: ux, uy, uz, sk, tMin, N each. Used with ConeCull (the tMin array as t).
template <int N>
uint32_t DeriveClusterVector(Vec3f x, Vec3f n, float nScale, const float* cx, const float* cy,
                             const float* cz, const float* radius, size_t i, float* out) {
    using vf = vfloat<N>;
    vf zero(0.0f), margin(1e-5f);
    vf dx = vf::Load(cx + i) - vf::Broadcast(x.x), dy = vf::Load(cy + i) - vf::Broadcast(x.y);
    vf dz = vf::Load(cz + i) - vf::Broadcast(x.z), rad = vf::Load(radius + i);
    vf tt = Fma(dz, dz, Fma(dy, dy, dx * dx));
    vf t = Sqrt(tt);
    vf rr = rad * rad;
    vbool<N> inside = tt <= rr * vf(1.0f + 1e-5f);
    vf rho2 = rr / tt;
    vf cosGamma = Sqrt(vf(1.0f) - rho2);
    vf sk = Sqrt((vf(2.0f) * rho2) / (vf(1.0f) + cosGamma)) + vf(kClusterChordAllowance);
    vbool<N> positive = t > zero;
    const vf inv = vf(1.0f) / t;
    Select(positive, dx * inv, zero).Store(out);
    Select(positive, dy * inv, zero).Store(out + N);
    Select(positive, dz * inv, zero).Store(out + 2 * N);
    Select(inside, vf(3.0f), sk).Store(out + 3 * N);
    (t - rad - margin * (t + rad)).Store(out + 4 * N);
    vf nd = Fma(vf::Broadcast(n.z), dz, Fma(vf::Broadcast(n.y), dy, vf::Broadcast(n.x) * dx));
    vf behind = zero - (rad + margin * (t + rad)) * vf::Broadcast(nScale);
    vbool<N> keep = (rad > zero) & ~(nd < behind);
    return keep.Bits() & AllLanes<N>();
}

// Whether one light is blocked by any of nSpheres spheres; the sphere arrays are padded to N.
template <int N>
bool AnyKernel(const LightTerms& light, const SphereTermsSoA& s, size_t nSpheres) {
    using vf = vfloat<N>;
    vf vx = vf::Broadcast(light.vx), vy = vf::Broadcast(light.vy);
    vf vz = vf::Broadcast(light.vz), z = vf::Broadcast(light.z);
    for (size_t i = 0; i < nSpheres; i += N) {
        vf ex = vx - vf::Load(s.ux + i), ey = vy - vf::Load(s.uy + i), ez = vz - vf::Load(s.uz + i);
        vf f = Fnma(ez, ez, Fnma(ey, ey, Fnma(ex, ex, vf::Load(s.k + i))));
        vf acc = AndOr(vf::Broadcast(-1.0f), f, z - vf::Load(s.t + i));
        if (SignClear(acc).Bits() != 0) return true;
    }
    return false;
}

}  // namespace SPHOCC_ISA_NAMESPACE
}  // namespace sphocc
