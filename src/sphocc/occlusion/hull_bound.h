// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The one bound of tile culling: whether a ball may meet the convex hull of two balls (internal).
#pragma once

// The hull of balls (b, rho) and (e, rE) is the union over s in [0, 1] of the balls (p(s) = b +
// s (e - b), rho + s sigma), sigma = rE - rho (a shaft from a ball to a point is the case rE = 0,
// sigma = -rho). With L = |e - b|, s* the closest point of the segment to c (clamped to [0, 1])
// and D* = |c - p(s*)|: |c - p(s)|^2 >= D*^2 + ((s - s*) L)^2 on the side where the radius grows,
// so min over s of |c - p(s)| - R - rho - s sigma >= D* sqrt(1 - sigma^2 / L^2) - (R + rho +
// s* sigma). A ball (c, R) that meets the hull therefore has D*^2 (L^2 - sigma^2) <= (R + rho +
// s* sigma + margin)^2 L^2 (the margin covers the roundings), unless |sigma| >= L (one ball
// inside the other: always kept).

#include <cstdint>

#include <sphocc/simd/simd.h>

namespace sphocc {
inline namespace SPHOCC_ISA_NAMESPACE {

// The lanes where ball (c, R) may meet the hull of balls (b, rho) and (e, rE), from the terms
// relative to b: q = c - b, d = e - b, invL2 = 1 / |d|^2 (0 for d = 0), L2 = |d|^2, lw = L2 -
// sigma^2 (<= 0: always kept), sigma = rE - rho and allow0 = R + rho + margin. Every operand may
// vary per lane or be broadcast (one ball against many hulls, or many balls against one hull);
// the same float operations in every use and at every width.
template <int W>
inline uint32_t HullMayMeetBall(vfloat<W> qx, vfloat<W> qy, vfloat<W> qz, vfloat<W> dx,
                                vfloat<W> dy, vfloat<W> dz, vfloat<W> invL2, vfloat<W> L2,
                                vfloat<W> lw, vfloat<W> sigma, vfloat<W> allow0) {
    using vf = vfloat<W>;
    const vf zero(0.0f), one(1.0f);
    vf s = Fma(qz, dz, Fma(qy, dy, qx * dx)) * invL2;
    s = Select(s < zero, zero, Select(one < s, one, s));
    const vf ex = qx - s * dx, ey = qy - s * dy, ez = qz - s * dz;
    const vf d2 = Fma(ez, ez, Fma(ey, ey, ex * ex));
    const vf allow = Fma(s, sigma, allow0);  // R + rho + s sigma + margin
    return ((d2 * lw <= allow * allow * L2) | (lw <= zero)).Bits() & AllLanes<W>();
}

}  // namespace SPHOCC_ISA_NAMESPACE
}  // namespace sphocc
