// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Parallel Delaunay insertion: identical output (tetrahedra, their order, vertex order and
// neighbours) for every thread count, the exact checks on the multi-threaded result, and a stress
// mode with tiny zones that forces many rollbacks.
#include <cmath>
#include <gtest/gtest.h>
#include <vector>

#include <sphocc/delaunay/delaunay.h>
#include <sphocc/delaunay/delaunay_internal.h>
#include <sphocc/math/rng.h>

#include "delaunay_check.h"

namespace sphocc {
namespace {

using namespace sphocc::dtest;
using detail::DelaunayStats;
using detail::DelaunayTuning;

// Small zones from the first few hundred points on: most insertions near a zone border, many
// rolled back.
DelaunayTuning Stress() {
    DelaunayTuning t;
    t.parallelFrom = 16;
    t.minChunk = 4;
    t.zonesPerThread = 16;
    t.maxPasses = 8;
    t.minPassShare = 0.0;
    t.blockSize = 64;
    return t;
}

// Parallel from small sizes on, with zones large enough that most insertions succeed.
DelaunayTuning Small() {
    DelaunayTuning t;
    t.parallelFrom = 200;
    t.minChunk = 64;
    return t;
}

std::vector<Vec3d> CubeFaces(int k) {
    std::vector<Vec3d> p;
    for (int x = 0; x <= k; ++x)
        for (int y = 0; y <= k; ++y)
            for (int z = 0; z <= k; ++z)
                if (x == 0 || x == k || y == 0 || y == k || z == 0 || z == k)
                    p.push_back(Vec3d(x, y, z));
    return p;
}

std::vector<Vec3d> FibonacciSphere(size_t n) {
    std::vector<Vec3d> p(n);
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (size_t i = 0; i < n; ++i) {
        const double z = 1.0 - 2.0 * (double(i) + 0.5) / double(n);
        const double r = std::sqrt(1.0 - z * z);
        p[i] = Vec3d(r * std::cos(golden * double(i)), r * std::sin(golden * double(i)), z);
    }
    return p;
}

// Each of `distinct` random points `copies` times, scrambled, plus a doubled grid.
std::vector<Vec3d> DuplicateHeavy(size_t distinct, int copies) {
    const std::vector<Vec3d> base = RandomPoints(distinct, 77);
    std::vector<Vec3d> p;
    for (int k = 0; k < copies; ++k)
        for (size_t i = 0; i < distinct; ++i)
            p.push_back(base[(i * 7919 + size_t(k) * 131) % distinct]);
    for (int c = 0; c < 2; ++c)
        for (const Vec3d& g : Grid(6)) p.push_back(Vec3d(2.0) + 0.1 * g);
    return p;
}

void ExpectIdentical(const Tetrahedralization& a, const Tetrahedralization& b, const char* what) {
    EXPECT_EQ(a.nDuplicates, b.nDuplicates) << what;
    EXPECT_TRUE(a.tets == b.tets) << what << ": tetrahedra differ (" << a.tets.size() << " vs "
                                  << b.tets.size() << ")";
    EXPECT_TRUE(a.neighbours == b.neighbours) << what << ": neighbours differ";
    EXPECT_TRUE(a.representative == b.representative) << what << ": representatives differ";
}

struct Input {
    const char* name;
    std::vector<Vec3d> points;
};

std::vector<Input> Inputs(bool small) {
    if (small) {
        return {{"uniform", RandomPoints(1500, 3)},
                {"grid", Grid(9)},
                {"cubefaces", CubeFaces(11)},
                {"fibsphere", FibonacciSphere(1200)},
                {"duplicates", DuplicateHeavy(400, 4)}};
    }
    return {{"uniform", RandomPoints(12000, 4)},
            {"grid", Grid(16)},
            {"cubefaces", CubeFaces(30)},
            {"fibsphere", FibonacciSphere(8000)},
            {"duplicates", DuplicateHeavy(3000, 4)}};
}

TEST(Delaunay3DParallel, SameOutputForEveryThreadCount) {
    for (const Input& in : Inputs(false)) {
        auto ref = Delaunay3D(in.points);
        ASSERT_TRUE(ref.ok()) << ref.error().Message();
        for (int threads : {2, 3, 4}) {
            for (const DelaunayTuning& tuning : {Small(), Stress()}) {
                DelaunayStats stats;
                auto d = detail::Delaunay3DTuned(in.points, {.threads = threads}, tuning, &stats);
                ASSERT_TRUE(d.ok()) << d.error().Message();
                ExpectIdentical(*ref, *d, in.name);
                EXPECT_GT(stats.parallelInserted, 0u) << in.name;
            }
        }
    }
}

TEST(Delaunay3DParallel, DefaultTuningAndAllCores) {
    const std::vector<Vec3d> p = RandomPoints(40000, 8);
    auto ref = Delaunay3D(p);
    ASSERT_TRUE(ref.ok());
    for (int threads : {0, 2, 4}) {
        DelaunayStats stats;
        auto d = detail::Delaunay3DTuned(p, {.threads = threads}, DelaunayTuning{}, &stats);
        ASSERT_TRUE(d.ok());
        ExpectIdentical(*ref, *d, "uniform 40000");
        if (threads != 0) {
            EXPECT_GT(stats.parallelInserted, 20000u);
        }
    }
}

// The points postponed at the borders of the first pass are inserted by the later passes, with
// their shifted (and wrapping) zones, not left to one thread: before the zones wrapped around the
// curve's ends, the border between them kept 5% of these points postponed in every pass.
TEST(Delaunay3DParallel, PostponedPointsGoToLaterPasses) {
    const std::vector<Vec3d> p = RandomPoints(200000, 9);
    DelaunayStats stats;
    auto d = detail::Delaunay3DTuned(p, {.threads = 2}, DelaunayTuning{}, &stats);
    ASSERT_TRUE(d.ok());
    EXPECT_GT(stats.postponed, p.size() / 50);  // the borders did postpone points
    EXPECT_LT(stats.sequentialTail, p.size() / 50) << "left to one thread " << stats.sequentialTail;
    EXPECT_GE(stats.passes, 4u);
}

TEST(Delaunay3DParallel, ExactChecksOnParallelResult) {
    for (const Input& in : Inputs(true)) {
        for (int threads : {2, 4}) {
            DelaunayStats stats;
            auto d = detail::Delaunay3DTuned(in.points, {.threads = threads}, Stress(), &stats);
            ASSERT_TRUE(d.ok()) << d.error().Message();
            SCOPED_TRACE(in.name);
            CheckTetrahedralization(in.points, *d);
            EXPECT_GT(stats.parallelInserted, 0u);
        }
    }
    // Volumes of the lattice cases: the union is the convex hull.
    auto g = detail::Delaunay3DTuned(Grid(9), {.threads = 3}, Stress());
    ASSERT_TRUE(g.ok());
    EXPECT_NEAR(TotalVolume(Grid(9), *g), 512.0, 1e-9);
}

TEST(Delaunay3DParallel, StressRollsBackOften) {
    const std::vector<Vec3d> p = RandomPoints(20000, 21);
    DelaunayStats stats;
    auto d = detail::Delaunay3DTuned(p, {.threads = 4}, Stress(), &stats);
    ASSERT_TRUE(d.ok());
    // Tiny zones: a large share of the insertions must be rolled back at least once.
    EXPECT_GT(stats.postponed, p.size() / 10) << "postponed " << stats.postponed;
    EXPECT_GT(stats.parallelInserted, p.size() / 20);
    EXPECT_GT(stats.passes, 8u);
    CheckTetrahedralization(p, *d, /*bruteSphere=*/false);
}

TEST(Delaunay3DParallel, SharedArrayFull) {
    // No room beyond one block per zone: zones run out of slots and postpone their points, which
    // the calling thread then inserts.
    const std::vector<Vec3d> p = RandomPoints(6000, 22);
    auto ref = Delaunay3D(p);
    ASSERT_TRUE(ref.ok());
    DelaunayTuning tuning = Stress();
    tuning.slotsPerPoint = 0;
    DelaunayStats stats;
    auto d = detail::Delaunay3DTuned(p, {.threads = 3}, tuning, &stats);
    ASSERT_TRUE(d.ok());
    ExpectIdentical(*ref, *d, "array full");
    EXPECT_GT(stats.sequentialTail, p.size() / 4);
    EXPECT_GT(stats.parallelInserted, 0u);
    // Without the spatial sort there are no rounds to run in parallel: one thread, the same
    // arrays as with threads = 1 (the canonical order follows the insertion order's vertex ids,
    // so it differs from the spatially sorted run's; the tetrahedra are the same).
    auto u = Delaunay3D(p, {.spatialSort = false, .threads = 4});
    auto u1 = Delaunay3D(p, {.spatialSort = false});
    ASSERT_TRUE(u.ok() && u1.ok());
    ExpectIdentical(*u1, *u, "no spatial sort");
    EXPECT_EQ(TetSet(*ref), TetSet(*u));
}

TEST(Delaunay3DParallel, CanonicalOrder) {
    // The order does not depend on the insertion order either: input order (no spatial sort)
    // gives the same arrays once the vertex ids are the same; with a sorted input both runs
    // number the vertices alike.
    const std::vector<Vec3d> p = RandomPoints(3000, 5);
    auto a = Delaunay3D(p);
    ASSERT_TRUE(a.ok());
    // Neighbour ids are consistent with the stored order.
    for (size_t t = 0; t < a->tets.size(); ++t)
        for (int i = 0; i < 4; ++i) {
            const uint32_t u = a->neighbours[t][i];
            if (u == kNoTet) continue;
            ASSERT_LT(u, a->tets.size());
            int back = 0;
            for (int j = 0; j < 4; ++j) back += a->neighbours[u][j] == t;
            EXPECT_EQ(back, 1);
        }
}

TEST(Delaunay3DParallel, ErrorsAreTheSame) {
    std::vector<Vec3d> flat;
    for (int i = 0; i < 50000; ++i) flat.push_back(Vec3d(i % 300, i / 300, 0));
    auto d = Delaunay3D(flat, {.threads = 4});
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(d.error().Message(), "Delaunay3D: degenerate input: all points are coplanar");
    // Coordinates are checked in parts with threads > 1: still the first bad point is named.
    std::vector<Vec3d> bad = RandomPoints(70000, 9);
    bad[60000].y = std::nan("");
    auto late = Delaunay3D(bad, {.threads = 2});
    ASSERT_FALSE(late.ok());
    EXPECT_EQ(late.error().Message(), "point 60000: coordinate y is not finite");
    bad[20000].z = 1e300;
    auto first = Delaunay3D(bad, {.threads = 2});
    ASSERT_FALSE(first.ok());
    EXPECT_EQ(first.error().Message().rfind("point 20000: coordinate z = ", 0), 0u)
        << first.error().Message();
}

}  // namespace
}  // namespace sphocc
