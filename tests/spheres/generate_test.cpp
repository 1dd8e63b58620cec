// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The whole sphere-generation pipeline (paper section 3): quality, determinism, degenerate meshes.
#include <cmath>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <sphocc/core/log.h>
#include <sphocc/spheres/generate.h>
#include <sphocc/spheres/gssa.h>

namespace sphocc {
namespace {

SphereGenParams Small(size_t samples = 3000) {
    SphereGenParams p;
    p.nSamples = samples;
    p.calibrationLines = 40000;
    return p;
}

TEST(Circumsphere, IsEquidistantAndFlatIsNonFinite) {
    Vec3d a(0.1, 0.2, 0.3), b(1.3, 0.1, -0.2), c(0.4, 1.1, 0.5), d(0.2, 0.3, 1.7);
    SphereD s = Circumsphere(a, b, c, d);
    for (const Vec3d& p : {a, b, c, d}) EXPECT_NEAR(Distance(p, s.centre), s.radius, 1e-12);
    SphereD flat = Circumsphere({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0});
    EXPECT_FALSE(IsFinite(flat.centre) && std::isfinite(flat.radius));
}

TEST(GenerateSpheres, TorusKnotGivesTheCountsWithGssaNearOne) {
    TriangleMesh knot = TorusKnot();
    auto gen = GenerateSpheres(knot, Small());
    ASSERT_TRUE(gen.ok()) << gen.error().Message();
    const SphereGenStats& st = gen->stats;
    EXPECT_EQ(st.nSamples, 3000u);
    EXPECT_GT(st.nInitial, 1000u);
    // Every tetrahedron passing the normal test is either kept or counted by one filter.
    EXPECT_EQ(st.nNormalTest, st.nInitial + st.nOutsideBox + st.nProtruding + st.nOutside);
    EXPECT_EQ(gen->tree.InitialCount(), st.nInitial);
    // Independent lines (not the calibration's) measure the quality.
    auto meter = GssaMeter::Build(knot, 100000, 777);
    ASSERT_TRUE(meter.ok());
    for (size_t n : {1000u, 100u, 25u, 10u}) {
        double factor = 0;
        auto spheres = gen->Spheres(n, &factor);
        ASSERT_EQ(spheres.size(), n);
        EXPECT_GT(factor, 0.5);
        EXPECT_LT(factor, 1.2);
        GssaResult r = meter->Measure(spheres);
        EXPECT_GE(r.ratio, 0.9) << n;
        EXPECT_LE(r.ratio, 1.1) << n;
        EXPECT_GT(r.jaccard, n >= 100 ? 0.9 : 0.5) << n;  // 10 balls on a thin tube
    }
    // Without calibration the merge alone keeps the ratio near 1 at high counts.
    GssaResult raw = meter->Measure(gen->tree.Cut(1000));
    EXPECT_GE(raw.ratio, 0.9);
    EXPECT_LE(raw.ratio, 1.1);
    // The initial set is tight: inner spheres that stay inside the mesh.
    GssaResult init = meter->Measure(gen->tree.Cut(gen->tree.InitialCount()));
    EXPECT_NEAR(init.ratio, 1.0, 0.05);
}

TEST(GenerateSpheres, UvSphereInitialSetMatchesTheSphere) {
    TriangleMesh sphere = UvSphere(32, 64);
    SphereGenParams p = Small(2000);
    p.calibrate = false;
    auto gen = GenerateSpheres(sphere, p);
    ASSERT_TRUE(gen.ok()) << gen.error().Message();
    auto meter = GssaMeter::Build(sphere, 50000, 3);
    ASSERT_TRUE(meter.ok());
    GssaResult r = meter->Measure(gen->tree.Cut(gen->tree.InitialCount()));
    EXPECT_NEAR(r.ratio, 1.0, 0.03);
    // Merged down to one sphere: it cannot be far from the unit sphere itself.
    auto one = gen->tree.CutD(1);
    ASSERT_EQ(one.size(), 1u);
    EXPECT_LT(Length(one[0].centre), 0.1);
    EXPECT_GT(one[0].radius, 0.9);
    EXPECT_LT(one[0].radius, 1.3);
}

TEST(GenerateSpheres, DeterministicForASeedWhateverTheThreadCount) {
    TriangleMesh knot = TorusKnot();
    for (bool refine : {false, true}) {  // RefineTree too
        SphereGenParams p = Small(2000);
        p.refine = refine;
        std::vector<Sphere> a, b;
        {
            tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
            auto g = GenerateSpheres(knot, p);
            ASSERT_TRUE(g.ok());
            a = g->Spheres(50);
        }
        {
            tbb::global_control two(tbb::global_control::max_allowed_parallelism, 4);
            auto g = GenerateSpheres(knot, p);
            ASSERT_TRUE(g.ok());
            b = g->Spheres(50);
        }
        ASSERT_EQ(a.size(), b.size());
        for (size_t i = 0; i < a.size(); ++i) {
            EXPECT_EQ(a[i].centre, b[i].centre) << refine;
            EXPECT_EQ(a[i].radius, b[i].radius) << refine;
        }
    }
}

TEST(GenerateSpheres, DegenerateMeshesWarnOrFailClearly) {
    SphereGenParams p = Small(1500);
    // A cube: flat faces sampled densely (coplanar and cospherical subsets) completes.
    {
        auto g = GenerateSpheres(Cube(2), p);
        ASSERT_TRUE(g.ok()) << g.error().Message();
        EXPECT_GT(g->tree.InitialCount(), 10u);
        auto one = g->tree.CutD(1);
        EXPECT_LT(Length(one[0].centre), 0.1);
    }
    // An open cube (one face missing): completes with a warning; the cap keeps spheres inside.
    {
        TriangleMesh cube = Cube(2), open = cube;
        open.triangles.clear();
        for (size_t t = 0; t < cube.triangles.size(); ++t) {
            if (Normalize(cube.GeometricNormal(t)).y < 0.9f)
                open.triangles.push_back(cube.triangles[t]);
        }
        int before = WarningCount();
        auto g = GenerateSpheres(open, p);
        ASSERT_TRUE(g.ok()) << g.error().Message();
        EXPECT_GT(WarningCount(), before);
        EXPECT_EQ(g->stats.orientation.nHoles, 1u);
        for (const Sphere& s : g->tree.Cut(g->tree.InitialCount())) {
            EXPECT_LT(s.centre.y + s.radius, 0.5f + 0.2f);
        }
    }
    // A single triangle and a flat quad: all samples coplanar, a clear error naming the mesh.
    for (TriangleMesh m : {Quad(), TriangleMesh{}}) {
        if (m.triangles.empty()) {
            m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
            m.triangles = {{0, 1, 2}};
        }
        m.name = "flat.obj";
        auto g = GenerateSpheres(m, p);
        ASSERT_FALSE(g.ok());
        EXPECT_NE(g.error().Message().find("flat.obj"), std::string::npos);
        EXPECT_NE(g.error().Message().find("flat"), std::string::npos) << g.error().Message();
    }
    // An empty mesh.
    TriangleMesh empty;
    empty.name = "empty.off";
    auto g = GenerateSpheres(empty, p);
    ASSERT_FALSE(g.ok());
    EXPECT_NE(g.error().Message().find("empty.off"), std::string::npos);
}

TEST(SearchCountForJaccard, FindsACountReachingTheTargetDeterministically) {
    SphereGenParams p = Small(2000);
    p.calibrate = false;
    TriangleMesh knot = TorusKnot();
    auto gen = GenerateSpheres(knot, p);
    ASSERT_TRUE(gen.ok()) << gen.error().Message();
    const MergeTree& tree = gen->tree;
    JaccardSearchParams sp;
    auto a = SearchCountForJaccard(knot, tree, 4, sp);
    ASSERT_TRUE(a.ok()) << a.error().Message();
    EXPECT_GT(a->count, 4u);
    EXPECT_LT(a->count, 1000u);
    EXPECT_GE(a->bestJaccard, sp.target);
    auto b = SearchCountForJaccard(knot, tree, 4, sp);
    ASSERT_TRUE(b.ok());
    EXPECT_EQ(a->count, b->count);
    // Starting at a count that already reaches it returns that count.
    auto c = SearchCountForJaccard(knot, tree, a->count, sp);
    ASSERT_TRUE(c.ok());
    EXPECT_EQ(c->count, a->count);
    // A target no set reaches: no count, and the best seen.
    sp.target = 1.01;
    sp.maxCount = 256;
    auto none = SearchCountForJaccard(knot, tree, 4, sp);
    ASSERT_TRUE(none.ok());
    EXPECT_EQ(none->count, 0u);
    EXPECT_GT(none->bestJaccard, 0.9);
    EXPECT_LE(none->bestCount, 256u);
}

}  // namespace
}  // namespace sphocc
