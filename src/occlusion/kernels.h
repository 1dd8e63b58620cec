// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The occluder test kernels (paper section 2), written once over vfloat<N> for every width.
#pragma once

// Two layouts:
//  - BatchKernel: N lights per vector against one sphere at a time (the sphere's terms are
//    broadcast), up to four light vectors per pass so each broadcast is reused.
//  - AnyKernel: one light against N spheres per vector, returning at the first blocker.
// Both compute exactly the formula of cone_test.h; see there for what "blocked" means.

#include <cstddef>
#include <cstdint>

#include "occlusion/cone_test.h"
#include "simd/simd.h"

namespace sphocc {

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

namespace detail {

// Tests light vectors [first, first + L) against spheres [0, nSpheres). acc[l] holds, per lane,
// a value whose sign bit is clear once the lane is blocked.
template <int N, int L>
inline void TestLightVectors(const LightTermsSoA& lights, size_t first, const SphereTermsSoA& s,
                             size_t nSpheres, uint32_t doneBits, vfloat<N>* acc) {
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
        for (size_t i = i0; i < i1; ++i) {
            vf ux = vf::Broadcast(s.ux[i]), uy = vf::Broadcast(s.uy[i]);
            vf uz = vf::Broadcast(s.uz[i]), k = vf::Broadcast(s.k[i]);
            vf t = vf::Broadcast(s.t[i]);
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
    alignas(64) float init[N];
    for (int j = 0; j < N; ++j) init[j] = firstLight + j < nLights ? -1.0f : 0.0f;
    return vfloat<N>::Load(init);
}

template <int N>
inline void StoreBlocked(vfloat<N> acc, size_t firstLight, size_t nLights, uint8_t* blocked) {
    uint32_t bits = SignClear(acc).Bits();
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
        detail::TestLightVectors<N, 4>(lights, v, spheres, nSpheres, kAll, acc);
        for (int l = 0; l < 4; ++l) detail::StoreBlocked<N>(acc[l], (v + l) * N, nLights, blocked);
    }
    for (; v < nVectors; ++v) {
        vfloat<N> acc[1] = {detail::InitialAcc<N>(v * N, nLights)};
        detail::TestLightVectors<N, 1>(lights, v, spheres, nSpheres, kAll, acc);
        detail::StoreBlocked<N>(acc[0], v * N, nLights, blocked);
    }
}

// One light vector (lights [vector * N, vector * N + N)) against a sphere list; used by the
// culled searches, where each light vector has its own candidate list.
template <int N>
void VectorKernel(const LightTermsSoA& lights, size_t vector, size_t nLights,
                  const SphereTermsSoA& spheres, size_t nSpheres, uint8_t* blocked) {
    vfloat<N> acc[1] = {detail::InitialAcc<N>(vector * N, nLights)};
    detail::TestLightVectors<N, 1>(lights, vector, spheres, nSpheres, AllLanes<N>(), acc);
    detail::StoreBlocked<N>(acc[0], vector * N, nLights, blocked);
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

}  // namespace sphocc
