// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The float formula that defines "blocked" (paper section 2): per-sphere and per-light terms.
#pragma once

// Every back-end (scalar reference, the vfloat<N> kernels at every width, the culled searches)
// computes exactly these float operations in this order, so they agree bit for bit.
//
// Per shading point x and sphere (c, r), once (DeriveSphere):
//   d = c - x;  tt = fma(dz, dz, fma(dy, dy, dx * dx));  t = sqrt(tt);  u = d * (1 / t)
//   rho2 = (r * r) / tt;  cosGamma = sqrt(1 - rho2);  K = (2 * rho2) / (1 + cosGamma)
// K is the squared chord |u - v|^2 between unit vectors at angle gamma: 2 (1 - cos gamma), written
// without the cancellation of 1 - cos(gamma) for small or distant spheres
// (docs/paper_map.md#cone-test).
// When x is inside the sphere (tt <= r * r) the sphere blocks every light at least as far as its
// centre: K = 5 (> 4, the largest squared chord), and u = d * (1 / t) (or 0 when t = 0).
//
// Per light y, once (DeriveLight):
//   w = y - x;  zz = fma(wz, wz, fma(wy, wy, wx * wx));  z = sqrt(zz);  v = w * (1 / z)
// (One division and three products rather than three divisions, for u as for v: both are
// within about 3 ulp of unit vectors either way, and every back-end computes the same floats.)
// A light with z == 0 or non-finite terms is never blocked (z = -1, v = 0).
//
// The test, for each sphere that survives the rejections below:
//   e = v - u;  f = fma(-ez, ez, fma(-ey, ey, fma(-ex, ex, K)))  (= K - |v - u|^2)
//   blocked  <=>  f >= 0  and  z >= t
// i.e. the direction to the light lies inside the sphere's cone (delta <= gamma) and the light is
// at least as far as the centre (the sphere acts as the paper's disk through its centre). In the
// kernels both conditions are read from sign bits: acc &= (f | (z - t)); no NaN can arise.
//
// Rejections before the test (all exact: they only drop spheres that could not pass it):
//   radius == 0 (a point blocks nothing); behind the tangent plane: dot(n, d) < -r with
//   nd = fma(nz, dz, fma(ny, dy, nx * dx)) (paper section 4); farther than every light of a batch:
//   t > max z; and the self-shadow policy (section 4.2, see occluder_query.h).

#include <cmath>
#include <cstdint>

#include <sphocc/math/vec.h>
#include <sphocc/simd/isa.h>

namespace sphocc {

// The derived per-sphere terms of one shading point.
struct SphereTerms {
    float ux, uy, uz;  // unit direction from x to the centre
    float k;           // squared chord of the cone's half-angle
    float t;           // distance from x to the centre
};

// The derived per-light terms of one shading point.
struct LightTerms {
    float vx, vy, vz;  // unit direction from x to the light
    float z;           // distance from x to the light; -1 for a degenerate light
};

// The functions are compiled into every instruction set's kernels: in its namespace (isa.h).
inline namespace SPHOCC_ISA_NAMESPACE {

inline constexpr float kInsideK = 5.0f;

// The product a * b rounded to a float and kept as such: without this barrier, -ffp-contract=fast
// (GCC's default) may fuse the product into a later subtraction (v - u) once the derivation is
// inlined into the test, an FMA rounded once, which would differ from the vector paths, where the
// products are stored before they are used.
inline float RoundedProduct(float a, float b) {
    float p = a * b;
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
    asm("" : "+x"(p));
#elif defined(__GNUC__)
    asm("" : "+m"(p));
#endif
    return p;
}

inline SphereTerms DeriveSphere(Vec3f x, float cx, float cy, float cz, float r) {
    float dx = cx - x.x, dy = cy - x.y, dz = cz - x.z;
    float tt = std::fma(dz, dz, std::fma(dy, dy, dx * dx));
    float t = std::sqrt(tt);
    float rr = r * r;
    SphereTerms s;
    s.t = t;
    if (tt <= rr) {
        s.k = kInsideK;
        if (t > 0) {
            const float inv = 1.0f / t;
            s.ux = RoundedProduct(dx, inv), s.uy = RoundedProduct(dy, inv);
            s.uz = RoundedProduct(dz, inv);
        } else {
            s.ux = s.uy = s.uz = 0;
        }
        return s;
    }
    float rho2 = rr / tt;
    float cosGamma = std::sqrt(1.0f - rho2);
    s.k = (2.0f * rho2) / (1.0f + cosGamma);
    const float inv = 1.0f / t;
    s.ux = RoundedProduct(dx, inv), s.uy = RoundedProduct(dy, inv);
    s.uz = RoundedProduct(dz, inv);
    return s;
}

inline LightTerms DeriveLight(Vec3f x, Vec3f y) {
    float wx = y.x - x.x, wy = y.y - x.y, wz = y.z - x.z;
    float zz = std::fma(wz, wz, std::fma(wy, wy, wx * wx));
    float z = std::sqrt(zz);
    if (!(z > 0) || !std::isfinite(zz)) return {0, 0, 0, -1.0f};
    const float inv = 1.0f / z;
    return {RoundedProduct(wx, inv), RoundedProduct(wy, inv), RoundedProduct(wz, inv), z};
}

// dot(n, c - x) < -r: the sphere lies entirely behind the tangent plane of x.
inline bool BehindTangentPlane(Vec3f x, Vec3f n, float cx, float cy, float cz, float r) {
    float dx = cx - x.x, dy = cy - x.y, dz = cz - x.z;
    float nd = std::fma(n.z, dz, std::fma(n.y, dy, n.x * dx));
    return nd < -r;
}

// The test itself, scalar: f >= 0 and z >= t.
inline bool ConeBlocks(const SphereTerms& s, const LightTerms& l) {
    float ex = l.vx - s.ux, ey = l.vy - s.uy, ez = l.vz - s.uz;
    float f = std::fma(-ez, ez, std::fma(-ey, ey, std::fma(-ex, ex, s.k)));
    return f >= 0 && l.z >= s.t;
}

}  // namespace SPHOCC_ISA_NAMESPACE
}  // namespace sphocc
