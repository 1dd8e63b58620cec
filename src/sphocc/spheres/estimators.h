// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Generalised shadowing surface area (GSSA) of two spheres and the merge rule (paper 3.2-3.4).
#pragma once

#include <sphocc/math/vec.h>

namespace sphocc {

// A sphere in double precision, as the generator works with it.
struct SphereD {
    Vec3d centre;
    double radius = 0;
};

// Distance between two spheres that greedy merging minimises (paper section 3.2). With R >= r the
// larger and smaller radius and d the centre distance: D1 = d, D2 = d + r - R (how much the larger
// sphere must grow to contain the smaller; negative when it already does).
// Cover (beyond the paper; docs/sphere-generation.md, "Merge order"): what the merge leaves
// uncovered as well as what it must grow, max(0, u) + kCoverD2Weight x D2, where u is how far
// the farther of the two reaches beyond their merged sphere (MergePair with the run's area
// estimator): max(|c - c_a| + r_a, |c - c_b| + r_b) - R_merged. kCoverD2Weight x D2 when one
// contains the other (the merge is the larger sphere, u = 0).
enum class MergeDistance { D1, D2, Cover };
inline constexpr double kCoverD2Weight = 0.5;

// How the radius of a merged sphere is chosen (paper section 3.3): 4 pi R_new^2 = A(R, r, d).
//   Sum, Union, Hull: the paper's geometric estimators (3.3.2-3.3.4), all over-estimates.
//   Min: the smallest of the three (the paper's choice).
//   Fit: a Monte-Carlo-fitted closed form (3.3.5), clamped to [4 pi R^2, min(sum, union,
//        hull)] (raw, a fit can shrink the larger sphere): sphocc's own fit, which beat the
//        paper's (as read in docs/paper_map.md) on the bench/gssa_fit table; GssaPaperFit keeps
//        the latter.
//   Exact: sphocc's own estimator: the exact measure of lines hitting the union of the two balls
//        (Cauchy-Crofton: mean projected area over directions), tabulated once and interpolated;
//        docs/sphere-generation.md compares it with the Monte-Carlo measurements.
enum class AreaEstimator { Min, Sum, Union, Hull, Fit, Exact };

const char* ToString(MergeDistance d);
const char* ToString(AreaEstimator a);
// Parses "d1"/"d2"/"cover" and "min"/"sum"/"union"/"hull"/"fit"/"exact"; false when unknown.
bool ParseMergeDistance(const char* s, MergeDistance* out);
bool ParseAreaEstimator(const char* s, AreaEstimator* out);

// GSSA estimators for radii R >= r >= 0 and centre distance d >= 0 (any order of R, r accepted:
// they are swapped). All return an area (the 4 pi R_eq^2 of the equivalent sphere).
double GssaSum(double R, double r, double d);          // 3.3.2: 4 pi R^2 + 4 pi r^2
double GssaUnion(double R, double r, double d);        // 3.3.3: surface area of the union
double GssaHull(double R, double r, double d);         // 3.3.4: surface area of the convex hull
double GssaMin(double R, double r, double d);          // min of the three
double GssaPaperFitRaw(double R, double r, double d);  // 3.3.5 closed form as read, unclamped
double GssaPaperFit(double R, double r, double d);     // paper fit clamped like GssaFit
// sphocc's own closed form, fitted by bench/gssa_fit to the Monte-Carlo table (it has about
// half the paper fit's mean error there, docs/sphere-generation.md): A / (4 pi R^2) =
// 1 + rho^2 e^a / (e^a + b rho^c), rho = r/R, e = d/R - (1 - rho), unclamped.
double GssaOwnFitRaw(double R, double r, double d);
double GssaFit(double R, double r, double d);  // own fit clamped (see AreaEstimator::Fit)
// The exact line measure by quadrature (slow, about 1 us); GssaExact interpolates a table of it.
double GssaExactQuadrature(double R, double r, double d);
double GssaExact(double R, double r, double d);
double Gssa(AreaEstimator estimator, double R, double r, double d);

// The merge distance of a and b; `area` (the estimator of the merge) matters for Cover only.
double SphereDistance(MergeDistance kind, const SphereD& a, const SphereD& b,
                      AreaEstimator area = AreaEstimator::Min);

// The sphere replacing a and b (paper 3.3 radius, 3.4 centre): radius sqrt(A / (4 pi)); centre the
// average of the two centres weighted by the convex-hull cap areas S_R and S_r. When one sphere
// contains the other the result is the larger one. The radius never falls below the larger input.
SphereD MergePair(const SphereD& a, const SphereD& b, AreaEstimator estimator);

// The Cover distance of a and b given their D2 `d2` (computed by the caller, so that every search
// uses the same bits): at least kCoverD2Weight x d2, which the k-d tree's bound relies on.
// Symmetric in a and b to the bit.
double CoverDistance(const SphereD& a, const SphereD& b, double d2, AreaEstimator area);

}  // namespace sphocc
