// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// 3D Delaunay tetrahedralisation by Bowyer-Watson insertion (paper section 3, [Fil96]).
// Points in, tetrahedra out; knows nothing of meshes.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <sphocc/core/error.h>
#include <sphocc/math/vec.h>

namespace sphocc {

inline constexpr uint32_t kNoTet = 0xffffffffu;

struct Tetrahedralization {
    // Finite tetrahedra, indices into the INPUT point array, positively oriented
    // (orient3d(p0,p1,p2,p3) > 0 in the convention documented in predicates.h). The order of the
    // tetrahedra and of each one's vertices is canonical: it depends only on the input points and
    // `spatialSort`, not on `threads`.
    std::vector<std::array<uint32_t, 4>> tets;
    // neighbours[t][i] = the tetrahedron across the face opposite tets[t][i], or kNoTet when that
    // face lies on the convex hull.
    std::vector<std::array<uint32_t, 4>> neighbours;
    // representative[i] = the input index that point i was merged into (itself if unique).
    std::vector<uint32_t> representative;
    size_t nDuplicates = 0;  // input points merged into an earlier identical point
};

struct DelaunayOptions {
    bool spatialSort = true;  // BRIO/Hilbert order before insertion
    // Threads for the later insertion rounds (0: all cores; only with spatialSort, and only for
    // inputs of about 40 000 points or more). The result is the same, bit for bit, for every
    // value: the tetrahedra are sorted into a canonical order at the end.
    int threads = 1;
};

// Preconditions: every coordinate finite (else an Error naming the first bad index). Fewer than
// four distinct points, or all points coplanar, is an Error ("degenerate input: ...").
// Otherwise completes for any input (grids, cospherical, coplanar subsets, duplicates).
Result<Tetrahedralization> Delaunay3D(std::span<const Vec3d> points,
                                      const DelaunayOptions& options = {});

}  // namespace sphocc
