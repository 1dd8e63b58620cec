// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Greedy merging: exact greedy order (checked by brute force), counts, cuts, determinism.
#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <vector>

#include <sphocc/math/rng.h>
#include <sphocc/spheres/merge_tree.h>

namespace sphocc {
namespace {

std::vector<SphereD> RandomSpheres(size_t n, uint64_t seed, double rMax = 0.1) {
    Rng rng(seed);
    std::vector<SphereD> s(n);
    for (auto& x : s) {
        x.centre = Vec3d(rng.UniformD(), rng.UniformD(), rng.UniformD() * 0.3);
        x.radius = 0.005 + rMax * rng.UniformD() * rng.UniformD();
    }
    return s;
}

// Brute-force greedy merging: the reference the k-d tree version must reproduce.
std::vector<MergeTree::Merge> BruteForce(std::vector<SphereD> s, MergeDistance kind,
                                         AreaEstimator area) {
    std::vector<uint32_t> alive(s.size());
    for (uint32_t i = 0; i < s.size(); ++i) alive[i] = i;
    std::vector<MergeTree::Merge> merges;
    while (alive.size() > 1) {
        double best = std::numeric_limits<double>::infinity();
        uint32_t bi = 0, bj = 0;
        for (size_t x = 0; x < alive.size(); ++x) {
            for (size_t y = x + 1; y < alive.size(); ++y) {
                double d = SphereDistance(kind, s[alive[x]], s[alive[y]], area);
                if (d < best) {
                    best = d;
                    bi = alive[x];
                    bj = alive[y];
                }
            }
        }
        s.push_back(MergePair(s[bi], s[bj], area));
        merges.push_back({bi, bj, s.back(), best});
        std::erase(alive, bi);
        std::erase(alive, bj);
        alive.push_back(uint32_t(s.size() - 1));
    }
    return merges;
}

TEST(GreedyMerge, MatchesBruteForceGreedyOrder) {
    for (MergeDistance kind : {MergeDistance::D1, MergeDistance::D2, MergeDistance::Cover}) {
        for (uint64_t seed : {1, 2, 3}) {
            auto spheres = RandomSpheres(150, seed);
            MergeTree tree = GreedyMerge(spheres, kind, AreaEstimator::Min);
            auto ref = BruteForce(spheres, kind, AreaEstimator::Min);
            ASSERT_EQ(tree.NumMerges(), ref.size());
            for (size_t k = 0; k < ref.size(); ++k) {
                // Same distance at every step (the pair may be named in either order).
                ASSERT_NEAR(tree.Merges()[k].distance, ref[k].distance, 1e-12) << k;
                uint32_t a = tree.Merges()[k].a, b = tree.Merges()[k].b;
                bool same = (a == ref[k].a && b == ref[k].b) || (a == ref[k].b && b == ref[k].a);
                ASSERT_TRUE(same) << "step " << k;
            }
        }
    }
}

TEST(GreedyMerge, CountsAndFiniteness) {
    auto spheres = RandomSpheres(2000, 9);
    MergeTree tree = GreedyMerge(spheres, MergeDistance::D2, AreaEstimator::Exact);
    EXPECT_EQ(tree.InitialCount(), 2000u);
    EXPECT_EQ(tree.NumMerges(), 1999u);
    EXPECT_EQ(tree.MinCount(), 1u);
    for (size_t n : {2000u, 1000u, 250u, 100u, 25u, 10u, 1u}) {
        auto cut = tree.Cut(n);
        ASSERT_EQ(cut.size(), n);
        for (const Sphere& s : cut) {
            ASSERT_TRUE(IsFinite(s.centre));
            ASSERT_TRUE(std::isfinite(s.radius) && s.radius > 0);
        }
    }
    EXPECT_EQ(tree.Cut(5000).size(), 2000u);
    EXPECT_EQ(tree.Cut(0).size(), 1u);
}

TEST(GreedyMerge, MergedRadiusNeverBelowLargerParent) {
    auto spheres = RandomSpheres(500, 4);
    MergeTree tree = GreedyMerge(spheres, MergeDistance::D2, AreaEstimator::Fit);
    std::vector<SphereD> all = tree.Initial();
    for (const auto& m : tree.Merges()) {
        EXPECT_GE(m.result.radius, std::max(all[m.a].radius, all[m.b].radius));
        all.push_back(m.result);
    }
}

TEST(GreedyMerge, CutEqualsDirectRunToThatCount) {
    // A direct run that stops at n: replay the brute-force greedy for initial - n steps and
    // compare the surviving sets sphere by sphere.
    auto spheres = RandomSpheres(120, 21);
    MergeTree tree = GreedyMerge(spheres, MergeDistance::D2, AreaEstimator::Min);
    auto ref = BruteForce(spheres, MergeDistance::D2, AreaEstimator::Min);
    for (size_t n : {100u, 37u, 10u, 1u}) {
        std::vector<SphereD> all = spheres;
        std::vector<uint8_t> dead(2 * spheres.size(), 0);
        for (size_t k = 0; k < spheres.size() - n; ++k) {
            all.push_back(ref[k].result);
            dead[ref[k].a] = dead[ref[k].b] = 1;
        }
        std::vector<SphereD> direct;
        for (size_t i = 0; i < all.size(); ++i) {
            if (!dead[i]) direct.push_back(all[i]);
        }
        auto cut = tree.CutD(n);
        ASSERT_EQ(cut.size(), direct.size());
        for (size_t i = 0; i < cut.size(); ++i) {
            EXPECT_NEAR(cut[i].radius, direct[i].radius, 1e-12);
            EXPECT_NEAR(Distance(cut[i].centre, direct[i].centre), 0.0, 1e-12);
        }
    }
}

TEST(GreedyMerge, DeterministicAndHandlesDuplicates) {
    auto spheres = RandomSpheres(300, 5);
    // Exact duplicates and a contained sphere: distances tie or go negative.
    spheres.push_back(spheres[0]);
    spheres.push_back(spheres[0]);
    spheres.push_back({spheres[1].centre, spheres[1].radius * 0.5});
    MergeTree a = GreedyMerge(spheres, MergeDistance::D2, AreaEstimator::Min);
    MergeTree b = GreedyMerge(spheres, MergeDistance::D2, AreaEstimator::Min);
    ASSERT_EQ(a.NumMerges(), b.NumMerges());
    for (size_t k = 0; k < a.NumMerges(); ++k) {
        EXPECT_EQ(a.Merges()[k].a, b.Merges()[k].a);
        EXPECT_EQ(a.Merges()[k].b, b.Merges()[k].b);
    }
    EXPECT_LE(a.Merges()[0].distance, 0.0);
}

TEST(GreedyMerge, TinyInputs) {
    EXPECT_EQ(GreedyMerge({}, MergeDistance::D2, AreaEstimator::Min).Cut(1).size(), 0u);
    std::vector<SphereD> one = {{{0, 0, 0}, 1}};
    MergeTree t1 = GreedyMerge(one, MergeDistance::D2, AreaEstimator::Min);
    EXPECT_EQ(t1.Cut(1).size(), 1u);
    std::vector<SphereD> two = {{{0, 0, 0}, 1}, {{1, 0, 0}, 1}};
    MergeTree t2 = GreedyMerge(two, MergeDistance::D1, AreaEstimator::Min);
    ASSERT_EQ(t2.NumMerges(), 1u);
    EXPECT_NEAR(t2.Cut(1)[0].centre.x, 0.5f, 1e-6f);
}

}  // namespace
}  // namespace sphocc
