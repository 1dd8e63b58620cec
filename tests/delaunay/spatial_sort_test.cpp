// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Spatial order: a permutation, deterministic, the same for every thread count.
#include <algorithm>
#include <gtest/gtest.h>
#include <vector>

#include <sphocc/delaunay/spatial_sort.h>
#include <sphocc/math/rng.h>

namespace sphocc {
namespace {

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
