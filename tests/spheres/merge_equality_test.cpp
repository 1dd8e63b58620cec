// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// GreedyMerge against the earlier best-partner search (merge_search.h): the same merges, in
// the same order, bit for bit, on random sets with ties and on the initial spheres of meshes.
#include <cmath>
#include <cstring>
#include <gtest/gtest.h>
#include <limits>
#include <vector>

#include <sphocc/math/rng.h>
#include <sphocc/spheres/generate.h>
#include <sphocc/spheres/merge_search.h>

namespace sphocc {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every merge: the same pair named in the same order, the same distance and the same sphere.
void ExpectSameTree(const MergeTree& got, const MergeTree& ref, const std::string& what) {
    ASSERT_EQ(got.NumMerges(), ref.NumMerges()) << what;
    for (size_t k = 0; k < ref.NumMerges(); ++k) {
        const MergeTree::Merge &g = got.Merges()[k], &r = ref.Merges()[k];
        ASSERT_EQ(g.a, r.a) << what << ", merge " << k;
        ASSERT_EQ(g.b, r.b) << what << ", merge " << k;
        ASSERT_TRUE(SameBits(g.distance, r.distance)) << what << ", merge " << k;
        ASSERT_TRUE(SameBits(g.result.radius, r.result.radius)) << what << ", merge " << k;
        for (int i = 0; i < 3; ++i) {
            ASSERT_TRUE(SameBits(g.result.centre[i], r.result.centre[i])) << what << k;
        }
    }
}

void ExpectSameAsReference(const std::vector<SphereD>& spheres, const std::string& what) {
    for (MergeDistance kind : {MergeDistance::D2, MergeDistance::D1, MergeDistance::Cover}) {
        MergeTree got = GreedyMerge(spheres, kind, AreaEstimator::Min);
        MergeTree ref = detail::ReferenceGreedyMerge(spheres, kind, AreaEstimator::Min);
        ExpectSameTree(got, ref, what + " " + ToString(kind));
    }
}

TEST(GreedyMergeReference, SameTreeOnRandomSets) {
    for (uint64_t seed : {1, 2, 3, 4}) {
        Rng rng(seed);
        std::vector<SphereD> s(3000);
        for (auto& x : s) {
            x.centre = Vec3d(rng.UniformD(), rng.UniformD(), rng.UniformD() * 0.3);
            // Many small spheres and a few large ones, as in a medial-ball set.
            x.radius = 0.002 + 0.2 * std::pow(rng.UniformD(), 4.0);
        }
        ExpectSameAsReference(s, "random " + std::to_string(seed));
    }
}

TEST(GreedyMergeReference, CoverSameTreeForEveryEstimator) {
    // Cover depends on the merged sphere, hence on the estimator; hull's areas can exceed the
    // sum, for which the k-d tree falls back to its weaker bound.
    Rng rng(5);
    std::vector<SphereD> s(1200);
    for (auto& x : s) {
        x.centre = Vec3d(rng.UniformD(), rng.UniformD(), rng.UniformD() * 0.3);
        x.radius = 0.002 + 0.2 * std::pow(rng.UniformD(), 4.0);
    }
    for (AreaEstimator area : {AreaEstimator::Hull, AreaEstimator::Exact, AreaEstimator::Sum}) {
        MergeTree got = GreedyMerge(s, MergeDistance::Cover, area);
        MergeTree ref = detail::ReferenceGreedyMerge(s, MergeDistance::Cover, area);
        ExpectSameTree(got, ref, std::string("cover ") + ToString(area));
    }
}

TEST(GreedyMergeReference, SameTreeWithTiesDuplicatesAndNesting) {
    // A lattice of equal spheres: every distance ties, and the order rests on the ids alone.
    std::vector<SphereD> s;
    for (int i = 0; i < 12; ++i) {
        for (int j = 0; j < 12; ++j) {
            for (int k = 0; k < 6; ++k) s.push_back({Vec3d(i, j, k) * 0.25, 0.1});
        }
    }
    // Exact duplicates and spheres nested in others (negative D2).
    for (size_t i = 0; i < 200; i += 7) s.push_back(s[i]);
    for (size_t i = 3; i < 200; i += 11) s.push_back({s[i].centre, s[i].radius * 0.5});
    ExpectSameAsReference(s, "lattice");
}

TEST(GreedyMergeReference, SameTreeOnMeshInitialSpheres) {
    struct Case {
        const char* name;
        TriangleMesh mesh;
        size_t samples;
    };
    const Case cases[] = {
        {"knot", TorusKnot(), 2000}, {"sphere", UvSphere(24, 48), 1500}, {"cube", Cube(4), 1500}};
    for (const Case& c : cases) {
        SphereGenParams p;
        p.nSamples = c.samples;
        p.calibrate = false;
        auto gen = GenerateSpheres(c.mesh, p);
        ASSERT_TRUE(gen.ok()) << gen.error().Message();
        ASSERT_GT(gen->tree.InitialCount(), 500u) << c.name;
        ExpectSameAsReference(gen->tree.Initial(), c.name);
    }
}

void ExpectEachMergeTheClosestLivePair(MergeDistance kind) {
    SphereGenParams p;
    p.nSamples = 300;
    p.distance = kind;
    p.calibrate = false;
    auto gen = GenerateSpheres(TorusKnot(), p);
    ASSERT_TRUE(gen.ok()) << gen.error().Message();
    const MergeTree& tree = gen->tree;
    ASSERT_EQ(tree.Distance(), kind);
    std::vector<SphereD> all = tree.Initial();
    std::vector<uint8_t> alive(all.size(), 1);
    for (const MergeTree::Merge& m : tree.Merges()) {
        double best = std::numeric_limits<double>::infinity();
        for (size_t i = 0; i < all.size(); ++i) {
            if (!alive[i]) continue;
            for (size_t j = i + 1; j < all.size(); ++j) {
                if (alive[j])
                    best = std::min(best, SphereDistance(kind, all[i], all[j], tree.Area()));
            }
        }
        ASSERT_TRUE(alive[m.a] && alive[m.b]);
        ASSERT_EQ(m.distance, SphereDistance(kind, all[m.a], all[m.b], tree.Area()));
        ASSERT_EQ(m.distance, best);
        alive[m.a] = alive[m.b] = 0;
        all.push_back(m.result);
        alive.push_back(1);
    }
}

TEST(GreedyMergeReference, EachMergeIsTheClosestLivePairOnMeshSpheres) {
    // Property: on a medial-ball set (not only uniform random spheres), each merge joins the
    // closest live pair by brute force, ties to the smaller ids.
    for (MergeDistance kind : {MergeDistance::D2, MergeDistance::Cover}) {
        SCOPED_TRACE(ToString(kind));
        ExpectEachMergeTheClosestLivePair(kind);
    }
}

}  // namespace
}  // namespace sphocc
