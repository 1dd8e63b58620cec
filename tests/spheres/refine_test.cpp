// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// RefineSpheres and RefineTree: held-back Jaccard never lower, radii positive and finite, the
// refined tree within the merge bounds the sphere cache checks, degenerate inputs
// (thread-independence: generate_test.cpp, DeterministicForASeedWhateverTheThreadCount).
#include <cmath>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <sphocc/core/log.h>
#include <sphocc/spheres/generate.h>
#include <sphocc/spheres/gssa.h>
#include <sphocc/spheres/refine.h>

namespace sphocc {
namespace {

SphereGenParams Small(size_t samples = 3000) {
    SphereGenParams p;
    p.nSamples = samples;
    p.calibrationLines = 40000;
    return p;
}

// A closed mesh with a large hole: the UV sphere without its cap above z = 0.6 (a fifth of its
// area), the kind of scan a user brings.
TriangleMesh OpenSphere() {
    TriangleMesh m = UvSphere(24, 48);
    std::erase_if(m.triangles, [&](const auto& t) {
        return m.positions[t[0]].z > 0.6f && m.positions[t[1]].z > 0.6f &&
               m.positions[t[2]].z > 0.6f;
    });
    m.name = "open-sphere";
    return m;
}

void CheckRefinement(const TriangleMesh& mesh, std::initializer_list<size_t> counts) {
    auto gen = GenerateSpheres(mesh, Small());
    ASSERT_TRUE(gen.ok()) << gen.error().Message();
    const GssaMeter& cal = *gen->calibration;
    auto meter = GssaMeter::Build(mesh, 100000, 4242);  // independent of the calibration lines
    ASSERT_TRUE(meter.ok());
    for (size_t n : counts) {
        std::vector<Sphere> base = gen->Spheres(n);
        RefineReport rep;
        std::vector<Sphere> refined =
            RefineSpheres(cal.Lines(), cal.MeshHits(), base, cal.MeshProbability(), {}, &rep);
        ASSERT_EQ(refined.size(), base.size());
        for (const Sphere& s : refined) {
            ASSERT_TRUE(IsFinite(s.centre));
            ASSERT_TRUE(std::isfinite(s.radius));
            ASSERT_GT(s.radius, 0.0f);
        }
        // The lines held back from the descent (by construction), then independent lines.
        EXPECT_GE(rep.heldAfter, rep.heldBefore) << n;
        EXPECT_GE(rep.trainAfter, rep.trainBefore) << n;
        GssaResult before = meter->Measure(base), after = meter->Measure(refined);
        EXPECT_GE(after.jaccard, before.jaccard - 0.002) << mesh.name << " " << n;
        EXPECT_NEAR(after.ratio, 1.0, 0.03) << n;
        std::printf("%s, %zu spheres: Jaccard %.4f -> %.4f, ratio %.4f -> %.4f (%s)\n",
                    mesh.name.c_str(), n, before.jaccard, after.jaccard, before.ratio, after.ratio,
                    rep.accepted ? "refined" : "kept");
    }
}

TEST(RefineSpheres, NeverLowersHeldBackJaccardOnTheKnot) {
    TriangleMesh knot = TorusKnot();
    knot.name = "knot";
    CheckRefinement(knot, {100, 25});
}

TEST(RefineSpheres, NeverLowersHeldBackJaccardOnAMeshWithALargeHole) {
    SetLogLevel(LogLevel::Quiet);  // the open-mesh warning
    CheckRefinement(OpenSphere(), {64, 10});
}

TEST(RefineSpheres, LargeHoleStillGivesAGoodSetAt64) {
    SetLogLevel(LogLevel::Quiet);
    TriangleMesh open = OpenSphere();
    SphereGenParams p = Small();
    p.refine = true;
    auto gen = GenerateSpheres(open, p);
    ASSERT_TRUE(gen.ok());
    auto meter = GssaMeter::Build(open, 100000, 4242);
    ASSERT_TRUE(meter.ok());
    GssaResult r = meter->Measure(gen->Spheres(64));
    std::printf("open sphere, 64 refined spheres: ratio %.4f, Jaccard %.4f\n", r.ratio, r.jaccard);
    EXPECT_GE(r.jaccard, 0.85);
}

TEST(RefineSpheres, EmptyAndTinyInputs) {
    LineSet lines = LineSet::Random({0, 0, 0}, 1, 1, 1);
    std::vector<uint8_t> hits(1, 0);
    EXPECT_TRUE(RefineSpheres(lines, hits, {}, 0.5).empty());
    std::vector<Sphere> one = {{{0, 0, 0}, 0.5f}};
    auto out = RefineSpheres(lines, hits, one, 0.5);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_GT(out[0].radius, 0.0f);
}

// The bounds CheckSphereTreePlausible (visibility/sphere_cache.cpp) holds a cached tree to:
// merged radii between the larger part's and the parts' radii plus their distance, centres in the
// box of the initial ones, everything finite and radii > 0.
void ExpectMergeBounds(const MergeTree& tree) {
    Vec3d lo = tree.Initial()[0].centre, hi = lo;
    for (const SphereD& s : tree.Initial()) {
        lo = Min(lo, s.centre);
        hi = Max(hi, s.centre);
        ASSERT_TRUE(std::isfinite(s.radius) && s.radius > 0);
    }
    for (size_t k = 0; k < tree.NumMerges(); ++k) {
        const MergeTree::Merge& m = tree.Merges()[k];
        const SphereD &a = tree.Node(m.a), &b = tree.Node(m.b), &r = m.result;
        ASSERT_TRUE(IsFinite(r.centre) && std::isfinite(r.radius)) << k;
        EXPECT_GE(r.radius, std::max(a.radius, b.radius)) << k;
        EXPECT_LE(r.radius, a.radius + b.radius + Length(a.centre - b.centre)) << k;
        for (int i = 0; i < 3; ++i) {
            EXPECT_GE(r.centre[i], lo[i]) << k;
            EXPECT_LE(r.centre[i], hi[i]) << k;
        }
    }
}

// The tree refined by GenerateSpheres (refine on) against the same tree unrefined: every count
// of the ladder's range keeps its Jaccard on independent lines (to the noise of 200000 lines;
// the rungs are checked on held-back lines), the GSSA ratio stays calibrated, some nodes moved,
// and the bounds hold.
void CheckTreeRefinement(const TriangleMesh& mesh, std::initializer_list<size_t> counts) {
    SphereGenParams p = Small();
    auto plain = GenerateSpheres(mesh, p);
    p.refine = true;
    auto refined = GenerateSpheres(mesh, p);
    ASSERT_TRUE(plain.ok() && refined.ok());
    const TreeRefineReport& rep = refined->stats.refine;
    EXPECT_GT(rep.rungs, 5u);
    EXPECT_GT(rep.nodesMoved, 0u);
    EXPECT_EQ(refined->tree.InitialCount(), plain->tree.InitialCount());
    ASSERT_EQ(refined->tree.NumMerges(), plain->tree.NumMerges());
    for (size_t k = 0; k < plain->tree.NumMerges(); ++k) {  // the same merges, in order
        EXPECT_EQ(refined->tree.Merges()[k].a, plain->tree.Merges()[k].a);
        EXPECT_EQ(refined->tree.Merges()[k].b, plain->tree.Merges()[k].b);
    }
    ExpectMergeBounds(refined->tree);
    auto meter = GssaMeter::Build(mesh, 200000, 4242);
    ASSERT_TRUE(meter.ok());
    double gain = 0;
    for (size_t n : counts) {
        GssaResult before = meter->Measure(plain->Spheres(n));
        GssaResult after = meter->Measure(refined->Spheres(n));
        EXPECT_GE(after.jaccard, before.jaccard - 0.003) << mesh.name << " " << n;
        EXPECT_NEAR(after.ratio, 1.0, 0.02) << n;
        gain += after.jaccard - before.jaccard;
        std::printf("%s, %zu spheres: Jaccard %.4f -> %.4f, ratio %.4f -> %.4f\n",
                    mesh.name.c_str(), n, before.jaccard, after.jaccard, before.ratio, after.ratio);
    }
    EXPECT_GT(gain, 0.0) << mesh.name;  // on the whole, it helps
}

TEST(RefineTree, KeepsJaccardAndBoundsOnTheKnot) {
    TriangleMesh knot = TorusKnot();
    knot.name = "knot";
    CheckTreeRefinement(knot, {8, 27, 64, 140, 315});
}

TEST(RefineTree, KeepsJaccardAndBoundsOnAMeshWithALargeHole) {
    SetLogLevel(LogLevel::Quiet);
    CheckTreeRefinement(OpenSphere(), {5, 18, 64, 210});
}

TEST(RefineTree, SameTreeWhateverTheThreadCount) {
    SetLogLevel(LogLevel::Quiet);
    const TriangleMesh open = OpenSphere();  // one whose nodes move
    SphereGenParams p = Small(2000);
    p.refine = true;
    std::vector<MergeTree> trees;
    for (int threads : {1, 3}) {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, size_t(threads));
        auto g = GenerateSpheres(open, p);
        ASSERT_TRUE(g.ok());
        EXPECT_GT(g->stats.refine.nodesMoved, 0u);
        trees.push_back(g->tree);
    }
    ASSERT_EQ(trees[0].NumMerges(), trees[1].NumMerges());
    for (size_t k = 0; k < trees[0].NumMerges(); ++k) {
        EXPECT_EQ(trees[0].Merges()[k].result.centre, trees[1].Merges()[k].result.centre) << k;
        EXPECT_EQ(trees[0].Merges()[k].result.radius, trees[1].Merges()[k].result.radius) << k;
    }
}

TEST(RefineTree, DegenerateInputs) {
    const LineSet lines = LineSet::Random({0, 0, 0}, 2, 4000, 7);
    std::vector<uint8_t> none(lines.Size(), 0), all(lines.Size(), 1);
    // An empty tree, a tree of one sphere, of two, no lines, no mesh hits, every line a hit.
    MergeTree empty;
    RefineTree(empty, lines, all);
    EXPECT_EQ(empty.InitialCount(), 0u);
    for (size_t n : {1, 2, 7}) {
        std::vector<SphereD> initial;
        for (size_t i = 0; i < n; ++i) initial.push_back({{0.3 * double(i), 0, 0}, 0.5});
        const MergeTree base = GreedyMerge(initial, MergeDistance::D2, AreaEstimator::Min);
        for (const auto* hits : {&none, &all}) {
            MergeTree t = base;
            TreeRefineReport rep;
            RefineTree(t, lines, *hits, {}, &rep);
            ExpectMergeBounds(t);
            for (size_t id = 0; id < t.InitialCount() + t.NumMerges(); ++id) {
                EXPECT_GT(t.Node(uint32_t(id)).radius, 0.0);
            }
        }
        MergeTree t = base;
        RefineTree(t, LineSet{}, {});  // no lines: unchanged
        for (size_t k = 0; k < t.NumMerges(); ++k) {
            EXPECT_EQ(t.Merges()[k].result.radius, base.Merges()[k].result.radius);
        }
    }
    // A tiny closed mesh (24 triangles) through the whole pipeline.
    SphereGenParams p = Small(200);
    p.refine = true;
    SetLogLevel(LogLevel::Quiet);
    auto g = GenerateSpheres(UvSphere(4, 6), p);
    ASSERT_TRUE(g.ok()) << g.error().Message();
    ExpectMergeBounds(g->tree);
    EXPECT_FALSE(g->Spheres(1).empty());
}

}  // namespace
}  // namespace sphocc
