// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Inline filtered predicates for the module's hot loops (private: include only from files that
// are compiled with -ffp-contract=off, i.e. the sphocc_delaunay sources).
#pragma once

#include <cmath>

#include <sphocc/delaunay/predicates.h>

namespace sphocc::detail {

// Shewchuk's stages B and C after a failed stage-A filter, then the exact evaluation
// (predicates.cpp). Our sign convention; `permanent` is the stage-A permanent.
int InSphereAdapt(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d, const Vec3d& e,
                  double permanent);

// Shewchuk's machine epsilon for doubles (half an ulp of 1) and his stage-A error bounds: when
// |det| exceeds bound * permanent, the sign of the computed det is the sign of the exact one.
// The bounds account for the rounding of the coordinate differences and of every product and sum.
inline constexpr double kEps = 0x1p-53;
inline constexpr double kOrientBound = (7.0 + 56.0 * kEps) * kEps;
inline constexpr double kInSphereBound = (16.0 + 224.0 * kEps) * kEps;

// Orient3D with the filter first; see predicates.h for the sign convention.
inline int Orient3DFiltered(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d) {
    const double adx = a.x - d.x, bdx = b.x - d.x, cdx = c.x - d.x;
    const double ady = a.y - d.y, bdy = b.y - d.y, cdy = c.y - d.y;
    const double adz = a.z - d.z, bdz = b.z - d.z, cdz = c.z - d.z;
    const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
    const double cdxady = cdx * ady, adxcdy = adx * cdy;
    const double adxbdy = adx * bdy, bdxady = bdx * ady;
    // Shewchuk's orient3d(a, b, c, d) = det[a - d; b - d; c - d]; ours is its negation.
    const double det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
    const double permanent = (std::fabs(bdxcdy) + std::fabs(cdxbdy)) * std::fabs(adz) +
                             (std::fabs(cdxady) + std::fabs(adxcdy)) * std::fabs(bdz) +
                             (std::fabs(adxbdy) + std::fabs(bdxady)) * std::fabs(cdz);
    const double bound = kOrientBound * permanent;
    if (det > bound) return -1;
    if (-det > bound) return 1;
    return Orient3DExact(a, b, c, d);
}

// Shewchuk's insphere determinant of the rounded differences in doubles (the negation of ours)
// and its permanent, the stage-A filter's error scale.
inline double InSphereStageA(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d,
                             const Vec3d& e, double& permanent) {
    const double aex = a.x - e.x, bex = b.x - e.x, cex = c.x - e.x, dex = d.x - e.x;
    const double aey = a.y - e.y, bey = b.y - e.y, cey = c.y - e.y, dey = d.y - e.y;
    const double aez = a.z - e.z, bez = b.z - e.z, cez = c.z - e.z, dez = d.z - e.z;

    const double aexbey = aex * bey, bexaey = bex * aey;
    const double bexcey = bex * cey, cexbey = cex * bey;
    const double cexdey = cex * dey, dexcey = dex * cey;
    const double dexaey = dex * aey, aexdey = aex * dey;
    const double aexcey = aex * cey, cexaey = cex * aey;
    const double bexdey = bex * dey, dexbey = dex * bey;
    const double ab = aexbey - bexaey, bc = bexcey - cexbey, cd = cexdey - dexcey;
    const double da = dexaey - aexdey, ac = aexcey - cexaey, bd = bexdey - dexbey;

    const double abc = aez * bc - bez * ac + cez * ab;
    const double bcd = bez * cd - cez * bd + dez * bc;
    const double cda = cez * da + dez * ac + aez * cd;
    const double dab = dez * ab + aez * bd + bez * da;

    const double alift = aex * aex + aey * aey + aez * aez;
    const double blift = bex * bex + bey * bey + bez * bez;
    const double clift = cex * cex + cey * cey + cez * cez;
    const double dlift = dex * dex + dey * dey + dez * dez;

    const double aezp = std::fabs(aez), bezp = std::fabs(bez);
    const double cezp = std::fabs(cez), dezp = std::fabs(dez);
    const double abp = std::fabs(aexbey) + std::fabs(bexaey);
    const double bcp = std::fabs(bexcey) + std::fabs(cexbey);
    const double cdp = std::fabs(cexdey) + std::fabs(dexcey);
    const double dap = std::fabs(dexaey) + std::fabs(aexdey);
    const double acp = std::fabs(aexcey) + std::fabs(cexaey);
    const double bdp = std::fabs(bexdey) + std::fabs(dexbey);
    permanent = ((cdp * bezp + bdp * cezp) + bcp * dezp) * alift +
                ((dap * cezp + acp * dezp) + cdp * aezp) * blift +
                ((abp * dezp + bdp * aezp) + dap * bezp) * clift +
                ((bcp * aezp + acp * bezp) + abp * cezp) * dlift;
    return (dlift * abc - clift * dab) + (blift * cda - alift * bcd);
}

// InSphere with the filter first; see predicates.h for the sign convention.
inline int InSphereFiltered(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d,
                            const Vec3d& e) {
    double permanent;
    // Shewchuk's insphere (positive inside for his positive orientation); ours is its negation.
    const double det = InSphereStageA(a, b, c, d, e, permanent);
    const double bound = kInSphereBound * permanent;
    if (det > bound) return -1;
    if (-det > bound) return 1;
    return InSphereAdapt(a, b, c, d, e, permanent);
}

}  // namespace sphocc::detail
