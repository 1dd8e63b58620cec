// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// RefineSpheres: held-back Jaccard never lower, radii positive and finite (thread-independence:
// generate_test.cpp, DeterministicForASeedWhateverTheThreadCount).
#include <cmath>
#include <gtest/gtest.h>

#include <sphocc/core/log.h>
#include <sphocc/spheres/generate.h>
#include <sphocc/spheres/gssa.h>
#include <sphocc/spheres/refine.h>

namespace sphocc {
namespace {

SphereGenParams Small() {
    SphereGenParams p;
    p.nSamples = 3000;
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

}  // namespace
}  // namespace sphocc
