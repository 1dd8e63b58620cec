// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Spatial order: a permutation, deterministic, Hilbert keys a bijection with unit steps.
#include <algorithm>
#include <cstdlib>
#include <gtest/gtest.h>
#include <vector>

#include <sphocc/delaunay/spatial_sort.h>
#include <sphocc/math/rng.h>

namespace sphocc {
namespace {

TEST(SpatialSort, HilbertCurveVisitsNeighbouringCells) {
    // On a 8^3 grid the keys are a bijection onto [0, 512) and consecutive keys are face
    // neighbours: the defining property of a Hilbert curve.
    constexpr int bits = 3, side = 1 << bits;
    std::vector<int> cellOfKey(side * side * side, -1);
    for (int x = 0; x < side; ++x)
        for (int y = 0; y < side; ++y)
            for (int z = 0; z < side; ++z) {
                const uint64_t k = HilbertIndex3(uint32_t(x), uint32_t(y), uint32_t(z), bits);
                ASSERT_LT(k, cellOfKey.size());
                ASSERT_EQ(cellOfKey[k], -1);
                cellOfKey[k] = (x * side + y) * side + z;
            }
    for (size_t k = 1; k < cellOfKey.size(); ++k) {
        const int a = cellOfKey[k - 1], b = cellOfKey[k];
        const int d =
            std::abs(a / 64 - b / 64) + std::abs(a / 8 % 8 - b / 8 % 8) + std::abs(a % 8 - b % 8);
        EXPECT_EQ(d, 1) << "key " << k;
    }
}

// The parallel Delaunay passes join the curve's two end ranges into one zone (delaunay.cpp,
// InsertParallel): that is a compact region because the first and the last octant share a face.
TEST(SpatialSort, FirstAndLastOctantsShareAFace) {
    for (int bits : {2, 5, 12}) {
        const uint32_t side = 1u << bits, half = side / 2;
        uint32_t first[3] = {0, 0, 0}, last[3] = {0, 0, 0};
        bool seenFirst = false, seenLast = false;
        // The cells with key 0 and with the largest key, found among the 8 corner cells.
        for (uint32_t c = 0; c < 8; ++c) {
            const uint32_t x = c & 1 ? side - 1 : 0, y = c & 2 ? side - 1 : 0,
                           z = c & 4 ? side - 1 : 0;
            const uint64_t k = HilbertIndex3(x, y, z, bits);
            if (k == 0) {
                first[0] = x, first[1] = y, first[2] = z;
                seenFirst = true;
            }
            if (k == (uint64_t(1) << (3 * bits)) - 1) {
                last[0] = x, last[1] = y, last[2] = z;
                seenLast = true;
            }
        }
        ASSERT_TRUE(seenFirst && seenLast) << bits;
        int differ = 0;
        for (int i = 0; i < 3; ++i) differ += (first[i] >= half) != (last[i] >= half);
        EXPECT_EQ(differ, 1) << "bits " << bits;
    }
}

TEST(SpatialSort, PermutationAndDeterministic) {
    Rng rng(1);
    std::vector<Vec3d> p(5000);
    for (auto& q : p) q = Vec3d(rng.UniformD(), rng.UniformD(), rng.UniformD());
    for (bool brio : {false, true}) {
        std::vector<uint32_t> o = SpatialOrder(p, brio, 7);
        EXPECT_EQ(o, SpatialOrder(p, brio, 7));
        std::vector<uint32_t> s = o;
        std::sort(s.begin(), s.end());
        for (size_t i = 0; i < s.size(); ++i) ASSERT_EQ(s[i], i);
    }
    EXPECT_TRUE(SpatialOrder(std::vector<Vec3d>{}, true, 0).empty());
    // Spatially coherent: consecutive points along one Hilbert sort are close (random order:
    // about 0.66 apart on average in the unit cube).
    std::vector<Vec3d> big(20000);
    for (auto& q : big) q = Vec3d(rng.UniformD(), rng.UniformD(), rng.UniformD());
    const std::vector<uint32_t> o = SpatialOrder(big, false, 0);
    double sum = 0.0;
    for (size_t i = 1; i < o.size(); ++i) sum += Length(big[o[i]] - big[o[i - 1]]);
    EXPECT_LT(sum / double(o.size() - 1), 0.06);
}

TEST(SpatialSort, SameOrderAndKeysForEveryThreadCount) {
    // Above 2^16 points the keys, gathers and radix passes run in parts: the same stable order.
    // Coarse coordinates give many equal keys, so the stability across parts is tested too.
    Rng rng(2);
    std::vector<Vec3d> p(150000);
    for (auto& q : p)
        q = Vec3d(rng.UniformInt(300), rng.UniformInt(300), rng.UniformInt(300)) / 300.0;
    for (bool brio : {false, true}) {
        std::vector<uint64_t> keys1;
        const std::vector<uint32_t> o1 = SpatialOrder(p, brio, 3, &keys1, 1);
        for (int threads : {2, 3}) {
            std::vector<uint64_t> keys;
            EXPECT_EQ(o1, SpatialOrder(p, brio, 3, &keys, threads)) << threads << " threads";
            EXPECT_EQ(keys1, keys) << threads << " threads";
        }
        // Keys ascend inside each round (the whole order without BRIO).
        const std::vector<size_t> rounds =
            brio ? BrioRoundStarts(p.size()) : std::vector<size_t>{0, p.size()};
        for (size_t r = 0; r + 1 < rounds.size(); ++r)
            for (size_t k = rounds[r] + 1; k < rounds[r + 1]; ++k)
                ASSERT_LE(keys1[k - 1], keys1[k]);
    }
}

}  // namespace
}  // namespace sphocc
