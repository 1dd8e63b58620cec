// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Insertion order for incremental Delaunay: Hilbert curve order inside BRIO rounds.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <sphocc/math/vec.h>

namespace sphocc {

// A permutation of [0, points.size()) for insertion: a Biased Randomized Insertion Order (Amenta,
// Choi, Rote 2003) whose rounds are each sorted along a Hilbert curve. The points are shuffled with
// a PCG32 stream of `seed`; the last 3/4 form the final round, the first 1/4 is split the same way
// recursively down to 64 points. With brio = false, one Hilbert sort of all points. Deterministic.
// The keys are cells of a 2^12 grid over the bounding box (a radix sort); at most 2^27 points.
// With `keys`, (*keys)[k] is the Hilbert key of the k-th point of the order (ascending inside each
// round; the parallel insertion partitions space by these keys). `threads` > 1 computes the keys
// and sorts on that many threads: the same result.
std::vector<uint32_t> SpatialOrder(std::span<const Vec3d> points, bool brio = true,
                                   uint64_t seed = 0, std::vector<uint64_t>* keys = nullptr,
                                   int threads = 1);

// The BRIO rounds of SpatialOrder(points, true, ...) for n points, as ascending start positions
// followed by n: round r is [starts[r], starts[r + 1]).
std::vector<size_t> BrioRoundStarts(size_t n);

}  // namespace sphocc
