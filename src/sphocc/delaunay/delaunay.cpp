// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Delaunay3D: validation, the insertion order, the insertion rounds (sequential, or parallel for
// the later BRIO rounds) and the output in input indices. The builder itself is in
// delaunay_builder.h and the files it names.
#include <algorithm>
#include <cmath>
#include <new>
#include <string>
#include <thread>

#include <sphocc/delaunay/delaunay.h>
#include <sphocc/delaunay/delaunay_builder.h>
#include <sphocc/delaunay/delaunay_internal.h>
#include <sphocc/delaunay/huge_pages.h>
#include <sphocc/delaunay/parallel.h>
#include <sphocc/delaunay/predicates.h>
#include <sphocc/delaunay/spatial_sort.h>

namespace sphocc {
namespace {

using detail::ParallelFor;
using detail::RunParts;
using detail::delaunay::Builder;
using detail::delaunay::PhaseTimer;
using detail::delaunay::Release;

// Neighbour codes are tet << 2 | face, so tetrahedra are limited to 2^30; with about 6.5 tets per
// point that is well above this point limit.
constexpr size_t kMaxPoints = size_t(100) * 1000 * 1000;

std::string PointName(size_t i) { return "point " + std::to_string(i); }

// The predicates are exact only inside their coordinate range (predicates.h): the first point
// (input order) with a coordinate outside it is an error. Checked in parts on `threads` threads.
Status CheckCoordinates(std::span<const Vec3d> points, int threads) {
    const size_t n = points.size();
    // The first bad point of each part, then of all (the error names the first).
    const int parts = detail::PartsFor(threads, n);
    std::vector<size_t> firstBad(static_cast<size_t>(parts), n);
    RunParts(parts, [&](int c) {
        for (size_t i = detail::PartBegin(n, c, parts), e = detail::PartBegin(n, c + 1, parts);
             i < e && firstBad[size_t(c)] == n; ++i)
            for (int k = 0; k < 3; ++k)
                if (!PredicateCoordinateOk(points[i][k])) firstBad[size_t(c)] = i;
    });
    const size_t i = *std::min_element(firstBad.begin(), firstBad.end());
    if (i < n) {
        const Vec3d& p = points[i];
        for (int c = 0; c < 3; ++c) {
            if (!PredicateCoordinateOk(p[c])) {
                const char* axis = c == 0 ? "x" : (c == 1 ? "y" : "z");
                const std::string what =
                    std::isfinite(p[c])
                        ? "coordinate " + std::string(axis) + " = " + std::to_string(p[c]) +
                              " is outside the supported magnitude range (0 or 1e-40 .. 1e40)"
                        : "coordinate " + std::string(axis) + " is not finite";
                return MakeError(PointName(i), what);
            }
        }
    }
    return {};
}

// Insert (section 3: Bowyer-Watson), in spatial order: the first rounds on this thread, the later
// ones in parallel when asked (`parallel`: BRIO rounds and their Hilbert `keys`).
void InsertAll(Builder& builder, const std::vector<uint8_t>& used,
               const std::vector<uint64_t>& keys, bool parallel, int threads,
               const detail::DelaunayTuning& tuning, detail::DelaunayStats& stats) {
    const size_t n = used.size();
    if (!parallel) {
        for (uint32_t k = 0; k < n; ++k)
            if (!used[k]) builder.Insert(k);
        return;
    }
    const std::vector<size_t> rounds = BrioRoundStarts(n);
    for (size_t r = 0; r + 1 < rounds.size(); ++r) {
        const size_t lo = rounds[r], hi = rounds[r + 1];
        if (lo >= tuning.parallelFrom && hi - lo >= 2 * tuning.minChunk) {
            builder.InsertParallel(lo, hi, used, keys, threads, tuning, stats);
        } else {
            for (size_t k = lo; k < hi; ++k)
                if (!used[k]) builder.Insert(uint32_t(k));
        }
    }
}

// The builder's arrays into `out`, in input indices (`order`: insertion position -> input index).
// Duplicates: the kept copy of a point is the one inserted first, which in parallel rounds depends
// on timing; the tetrahedra take the first position of the group instead, and the group its
// smallest input index.
void Output(Builder& builder, std::vector<uint32_t>& order, int helpers, Tetrahedralization& out) {
    const size_t n = order.size();
    const std::vector<uint32_t>& rep = builder.rep;  // by insertion position
    std::vector<uint32_t> group;                     // position -> first position of its group
    if (builder.nDuplicates > 0) {
        detail::AssignHuge(group, n);
        for (size_t k = 0; k < n; ++k) group[k] = uint32_t(k);
        for (size_t k = 0; k < n; ++k) group[rep[k]] = std::min(group[rep[k]], uint32_t(k));
        for (size_t k = 0; k < n; ++k) group[k] = group[rep[k]];
    }
    // Back to input indices; duplicates to the smallest input index of their group.
    std::vector<uint32_t> canon =
        detail::HugeVector<uint32_t>(n);  // first position of a group -> input index
    ParallelFor(helpers, n, [&](size_t k0, size_t k1) {
        std::copy(order.begin() + ptrdiff_t(k0), order.begin() + ptrdiff_t(k1),
                  canon.begin() + ptrdiff_t(k0));
    });
    if (!group.empty())
        for (size_t k = 0; k < n; ++k) canon[group[k]] = std::min(canon[group[k]], order[k]);
    detail::AssignHuge(out.representative, n);
    ParallelFor(helpers, n, [&](size_t k0, size_t k1) {
        for (size_t k = k0; k < k1; ++k)
            out.representative[order[k]] = canon[group.empty() ? k : group[k]];
    });
    Release(builder.rep);
    Release(order);
    builder.Finish(out, group.empty() ? nullptr : &group, canon, helpers);
    out.nDuplicates = builder.nDuplicates;
}

Result<Tetrahedralization> Build(std::span<const Vec3d> points, const DelaunayOptions& options,
                                 const detail::DelaunayTuning& tuning,
                                 detail::DelaunayStats& stats) {
    const size_t n = points.size();
    PhaseTimer orderTimer(stats.order);
    // Validate.
    if (n > kMaxPoints) {
        return MakeError("Delaunay3D", std::to_string(n) + " points exceed the limit of " +
                                           std::to_string(kMaxPoints));
    }
    int threads = options.threads;
    if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::min(threads, 64);
    // Parallel rounds need the BRIO rounds and the Hilbert keys.
    const bool parallel = threads > 1 && options.spatialSort;
    // Threads for the work that is not insertion (with the parallel rounds only).
    const int helpers = parallel ? threads : 1;
    SPHOCC_TRY_STATUS(CheckCoordinates(points, helpers));
    if (n < 4) {
        return MakeError("Delaunay3D",
                         "degenerate input: fewer than four points (" + std::to_string(n) + ")");
    }

    // Order.
    std::vector<uint32_t> order;
    std::vector<uint64_t> keys;
    if (options.spatialSort) {
        order = SpatialOrder(points, true, 0, parallel ? &keys : nullptr, helpers);
    } else {
        detail::AssignHuge(order, n);
        for (size_t i = 0; i < n; ++i) order[i] = uint32_t(i);
    }

    // Set up the builder: the points in insertion order, the first tetrahedron.
    std::vector<Vec3d> sorted = detail::HugeVector<Vec3d>(n, Vec3d(0.0), helpers);
    ParallelFor(helpers, n, [&](size_t k0, size_t k1) {
        for (size_t k = k0; k < k1; ++k) sorted[k] = points[order[k]];
    });
    Builder builder(std::move(sorted), helpers);
    detail::AssignHuge(builder.rep, n, 0u, helpers);
    ParallelFor(helpers, n, [&](size_t k0, size_t k1) {
        for (size_t k = k0; k < k1; ++k) builder.rep[k] = uint32_t(k);
    });
    std::vector<uint8_t> used = detail::HugeVector<uint8_t>(n, 0);
    std::string why;
    if (!builder.Init(why, used)) return MakeError("Delaunay3D", why);
    orderTimer.Stop();

    PhaseTimer insertTimer(stats.insert);
    InsertAll(builder, used, keys, parallel, threads, tuning, stats);
    Release(keys);
    Release(used);
    stats.hashLinked += builder.SequentialHashLinked();
    insertTimer.Stop();

    PhaseTimer finishTimer(stats.finish);
    Tetrahedralization out;
    Output(builder, order, helpers, out);
    finishTimer.Stop();
    return out;
}

}  // namespace

Result<Tetrahedralization> Delaunay3D(std::span<const Vec3d> points,
                                      const DelaunayOptions& options) {
    return detail::Delaunay3DTuned(points, options, detail::DelaunayTuning{});
}

Result<Tetrahedralization> detail::Delaunay3DTuned(std::span<const Vec3d> points,
                                                   const DelaunayOptions& options,
                                                   const DelaunayTuning& tuning,
                                                   DelaunayStats* stats) {
    // About 300 bytes per point at the peak; a failed allocation is an error, not a crash.
    DelaunayStats ignored;
    try {
        return Build(points, options, tuning, stats ? *stats : ignored);
    } catch (const std::bad_alloc&) {
        return MakeError("Delaunay3D",
                         "out of memory for " + std::to_string(points.size()) + " points");
    }
}

}  // namespace sphocc
