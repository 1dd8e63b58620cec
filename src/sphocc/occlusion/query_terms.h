// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The per-point terms that OccluderQuery's searches share: their SoA layout and padding, the
// per-point rejections, and the vector derivation of the light terms (internal).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <sphocc/occlusion/blocking_rule.h>
#include <sphocc/occlusion/kernels.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/simd/simd.h>

namespace sphocc {
inline namespace SPHOCC_ISA_NAMESPACE {

// Arrays of terms are padded to a multiple of kTermPad (at least kTermPad) entries.
inline constexpr size_t kTermPad = 16;
inline size_t RoundUp(size_t n) {
    return std::max(kTermPad, (n + kTermPad - 1) / kTermPad * kTermPad);
}

// Sphere terms are kTermArrays arrays of `stride` floats: ux, uy, uz, k, t, sqrt(k).
inline constexpr int kTermArrays = 6;

// Entries [from, to) of the sphere terms at base written as spheres that never block nor pass a
// cull (u = 0, k = -1, t = inf, sqrt(k) = -1).
inline void PadTerms(float* base, size_t stride, size_t from, size_t to) {
    for (size_t j = from; j < to; ++j) {
        base[j] = base[stride + j] = base[2 * stride + j] = 0;
        base[3 * stride + j] = -1.0f;
        base[4 * stride + j] = kInfinity;
        base[5 * stride + j] = -1.0f;
    }
}

inline SphereTermsSoA TermsView(const float* base, size_t stride) {
    return {base, base + stride, base + 2 * stride, base + 3 * stride, base + 4 * stride};
}

// Light terms are 4 arrays of `stride` floats: vx, vy, vz, z.
inline LightTermsSoA LightsView(const float* base, size_t stride) {
    return {base, base + stride, base + 2 * stride, base + 3 * stride};
}

// Whether the double-radius rule applies to a sphere of object `id`: the query's own object's
// spheres, or every sphere when the query names no object (paper section 4.2: it is a
// self-shadowing policy; other objects' spheres are tested as under every other policy).
inline bool DoubleRadiusApplies(uint32_t id, const QueryOptions& o) {
    return o.selfShadow == SelfShadow::DoubleRadius && (o.object == kNoObject || id == o.object);
}

// The lanes j < kNativeWidth of ids[0 .. kNativeWidth) the double-radius rule applies to (bit j),
// for DeriveSphereVector.
inline uint32_t DoubleRadiusLanes(const uint32_t* ids, const QueryOptions& o) {
    if (o.selfShadow != SelfShadow::DoubleRadius) return 0;
    uint32_t lanes = 0;
    for (int j = 0; j < kNativeWidth; ++j) lanes |= uint32_t(DoubleRadiusApplies(ids[j], o)) << j;
    return lanes;
}

// The per-point rejections of blocking_rule.h and the self-shadow policy, in one place.
inline bool KeepSphere(const OccluderSet& set, size_t i, Vec3f x, Vec3f n, const QueryOptions& o) {
    float r = set.Radius()[i];
    if (!(r > 0)) return false;
    float cx = set.Cx()[i], cy = set.Cy()[i], cz = set.Cz()[i];
    if (o.selfShadow == SelfShadow::ExcludeObject && set.ObjectId(i) == o.object) return false;
    if (DoubleRadiusApplies(set.ObjectId(i), o)) {
        float dx = cx - x.x, dy = cy - x.y, dz = cz - x.z;
        float tt = std::fma(dz, dz, std::fma(dy, dy, dx * dx));
        if (tt < 4.0f * (r * r)) return false;
    }
    return !BehindTangentPlane(x, n, cx, cy, cz, r);
}

// The light terms of blocking_rule.h's DeriveLight for one vector of lights, from w = y - x:
// v = w * (1 / |w|) and z = |w| (v = 0 and z = -1 where |w| is 0 or not finite). DeriveLights
// and OccludedTile share it, so both give the same floats.
inline void StoreLightTerms(vfloat<kNativeWidth> wx, vfloat<kNativeWidth> wy,
                            vfloat<kNativeWidth> wz, float* vx, float* vy, float* vz, float* z) {
    using vf = vfloat<kNativeWidth>;
    const vf zero(0.0f), inf(kInfinity);
    vf zz = Fma(wz, wz, Fma(wy, wy, wx * wx));
    vf d = Sqrt(zz);
    vbool<kNativeWidth> valid = (d > zero) & (zz < inf);
    const vf inv = vf(1.0f) / d;
    Select(valid, wx * inv, zero).Store(vx);
    Select(valid, wy * inv, zero).Store(vy);
    Select(valid, wz * inv, zero).Store(vz);
    Select(valid, d, vf(-1.0f)).Store(z);
}

}  // namespace SPHOCC_ISA_NAMESPACE
}  // namespace sphocc
