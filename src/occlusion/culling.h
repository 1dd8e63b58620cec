// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Conservative culling of spheres against a ball of shading points and a ball of lights
// (paper section 4.1's acceleration, done as a hull test on the sphere hierarchy).
#pragma once

// Every segment from a point p in B(b, rho) to a light y in B(l, sigma) lies in the convex hull
// of the two balls, which is the union over s in [0, 1] of the balls
// B(b + s (l - b), rho + s (sigma - rho)). A sphere can block such a segment in the float test of
// cone_test.h only if its inflated radius reaches that hull, and only if its centre can be no
// farther from p than y is. SphereMayBlock() evaluates the exact minimum over s of
// |c - m(s)| - R(s) (a convex function of s; the unconstrained minimum is a cos(alpha) - R(s0),
// with a the distance of c from the axis and sin(alpha) = (sigma - rho) / |l - b|, the bound of
// NOTES.md section 7), in double precision.
//
// Float allowance: the float cone test can accept a direction up to a few 1e-7 rad outside the
// exact cone and a light up to a relative 1e-7 nearer than the centre. Inflating the radius by
// 1e-5 (r + |c - b| + rho + |l - b| + sigma) covers both with a wide margin; tests check culled
// answers against the linear search bit for bit.

#include <algorithm>
#include <cmath>

#include "math/vec.h"

namespace sphocc {

// A ball in double precision: a bounding volume of shading points or of lights.
struct BallD {
    Vec3d centre;
    double radius = 0;
};

inline constexpr double kCullAllowance = 1e-5;

// False only when no segment from B(b, rho) to B(l, sigma) can be blocked by the sphere (c, r).
// For a hierarchy node, (c, r) is the node's ball and centreSpread = r (the sphere centres below
// it lie within r of c); for a single sphere centreSpread = 0.
inline bool SphereMayBlock(const BallD& points, const BallD& lights, Vec3d c, double r,
                           double centreSpread = 0) {
    const Vec3d b = points.centre, l = lights.centre;
    const double rho = points.radius, sigma = lights.radius;
    Vec3d e = l - b;
    double len = Length(e);
    Vec3d cb = c - b;
    double distB = Length(cb);
    double slack = kCullAllowance * (r + distB + rho + len + sigma);
    double reach = r + slack;
    // Farther than every light: t >= |c - b| - rho, z <= |l - b| + rho + sigma.
    if (distB - centreSpread - rho > (len + rho + sigma) * (1 + kCullAllowance) + slack)
        return false;
    double k = sigma - rho;
    if (len <= std::abs(k) * (1 + 1e-12) || len == 0) {
        // One ball contains the other: the hull is the larger ball.
        return sigma > rho ? Distance(c, l) - sigma <= reach : distB - rho <= reach;
    }
    double s0 = Dot(cb, e) / (len * len);
    double a = Length(cb - e * s0);
    double kappa = k / len;
    double cosAlpha = std::sqrt(std::max(0.0, 1 - kappa * kappa));
    double sOpt = s0 + a * kappa / (cosAlpha * len);
    double minGap;
    if (sOpt <= 0) {
        minGap = distB - rho;
    } else if (sOpt >= 1) {
        minGap = Distance(c, l) - sigma;
    } else {
        minGap = a * cosAlpha - (rho + k * s0);
    }
    return minGap <= reach;
}

}  // namespace sphocc
