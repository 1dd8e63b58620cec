// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Exact geometric predicates on doubles (orientation, in-sphere) with floating-point filters.
//
// Every predicate here returns the EXACT sign of its determinant for inputs that meet the
// preconditions below: a fast floating-point evaluation decides when its magnitude exceeds a proven
// forward error bound (Shewchuk 1997, "Adaptive precision floating-point arithmetic and fast robust
// geometric predicates", stage-A bounds); for the in-sphere test, when that fails, a double-double
// evaluation with a rigorous error bound and Shewchuk's stage C (first-order corrections for the
// rounded coordinate differences) decide next (predicates.cpp, InSphereAdapt); otherwise the
// determinant is evaluated exactly with floating-point expansions (two-sum / two-product,
// FMA-based) or 128-bit integers and the sign of the exact value is returned. No epsilon is
// involved anywhere.
//
// Preconditions (all predicates):
//   - every coordinate is finite and either 0 or of magnitude in
//     [kPredicateMinAbs, kPredicateMaxAbs] (1e-40 .. 1e40). This keeps every intermediate
//     product of degree <= 5 inside the normal double range, so neither the filter's error
//     bound nor the exact expansions can be broken by underflow or overflow. Delaunay3D checks
//     it and returns an Error naming the point otherwise; callers of these functions must check
//     it themselves (PredicateCoordinateOk).
//   - the floating-point environment is the default one (round to nearest even, no flush-to-zero).
//     The implementation is compiled with -ffp-contract=off so that the filters' error analysis
//     matches the code (FMA contraction would change the rounding sequence).
//
// Sign conventions:
//   Orient3D(a, b, c, d) = sign det[b - a; c - a; d - a] = sign ((b - a) x (c - a)) . (d - a):
//     +1 when d lies on the side of the plane abc that (b - a) x (c - a) points to, i.e. when abc
//     appears clockwise seen from d; 0 when coplanar. The unit tetrahedron (0, e1, e2, e3) is +1.
//     (This is the negation of Shewchuk's orient3d.) A tetrahedron abcd is "positively oriented"
//     when Orient3D(a, b, c, d) > 0; Delaunay3D outputs only such tetrahedra.
//   InSphere(a, b, c, d, e) = sign of the lifted 5x5 determinant, normalised so that, for a
//     positively oriented abcd, +1 means e is strictly inside the circumsphere of abcd, -1 strictly
//     outside, 0 on it. For a negatively oriented abcd the sign flips; for a coplanar abcd the
//     value is the (orientation-free) degenerate determinant, rarely useful.
#pragma once

#include <cstdint>

#include <sphocc/math/vec.h>

namespace sphocc {

inline constexpr double kPredicateMinAbs = 1e-40;
inline constexpr double kPredicateMaxAbs = 1e40;

// True when x meets the coordinate precondition above (finite, 0 or within the magnitude range).
bool PredicateCoordinateOk(double x);

// Exact signs (+1, 0, -1), filtered.
int Orient3D(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d);
int InSphere(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d, const Vec3d& e);

// InSphere under a symbolic perturbation (simulation of simplicity): never returns 0.
// Each point p is lifted to |p|^2 + eps(p), with infinitesimals ordered by the points'
// lexicographic (x, y, z) order: the lexicographically larger point gets the (infinitely) larger
// eps. When e is exactly on the sphere, the result is the sign of the first non-zero coefficient
// of the perturbation polynomial, taking the points from the largest to the smallest:
//   for q in {a, b, c, d}: Orient3D of abcd with q replaced by e (e's barycentric coordinate
//   with respect to q, times the orientation of abcd), for q = e: -Orient3D(a, b, c, d).
// The same rule decides every test of a run, so the result is the Delaunay tetrahedralisation of
// one consistently perturbed point set, which is also a Delaunay tetrahedralisation of the
// unperturbed points, and is independent of insertion order.
// Preconditions: a, b, c, d not coplanar; the five points pairwise distinct.
int InSphereSoS(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d, const Vec3d& e);

// The perturbation's decision alone: equals InSphereSoS when InSphere(a, b, c, d, e) == 0, so a
// caller that has already evaluated InSphere need not evaluate it again. Same preconditions.
int InSphereTieBreak(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d,
                     const Vec3d& e);

// Exact: true when a, b, c lie on one line (including coincident points).
bool Collinear(const Vec3d& a, const Vec3d& b, const Vec3d& c);

// Always through the exact expansion path (for tests and for the filters' fallback).
int Orient3DExact(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d);
int InSphereExact(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d, const Vec3d& e);

// Shewchuk's adaptive stages B and C (then the exact evaluation) without the stage-A filter in
// front: what InSphere runs when that filter cannot decide. For tests of those stages.
int InSphereAdaptive(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d,
                     const Vec3d& e);

// Plain double evaluation of the same determinants (no filter, may have the wrong sign near
// degeneracy). For tests that show why the exact versions exist, and for inexact walks.
double Orient3DNaive(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d);
double InSphereNaive(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d,
                     const Vec3d& e);

// Lexicographic (x, then y, then z) strict order used for the symbolic perturbation.
inline bool LexLess(const Vec3d& a, const Vec3d& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    return a.z < b.z;
}

}  // namespace sphocc
