// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Sphere-set quality per connected component (GssaMeter::MeasureComponents): against a plain
// loop over lines and triangles, equal to the whole-mesh figures for one component, and a small
// part left without spheres found and warned about.
#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <vector>

#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/spheres/generate.h>
#include <sphocc/spheres/gssa.h>

namespace sphocc {
namespace {

// A unit sphere (8 x 16 facets, 224 triangles) and one of radius `small` at (3, 0, 0).
TriangleMesh BigAndSmall(float small, int stacks = 8, int slices = 16) {
    TriangleMesh big = UvSphere(stacks, slices), part = UvSphere(stacks, slices);
    ApplyTransform(part, Transform{{small, small, small}, {0, 0, 0}, {3.0f, 0, 0}});
    big.Append(part);
    big.name = "two";
    return big;
}

// Six times the signed volume of the tetrahedron (a, b, c, d).
double Volume(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d) {
    return Dot(b - a, Cross(c - a, d - a));
}

// Segment a-b against triangle (p, q, r) by signed volumes, in double: the end points on
// opposite sides of the triangle's plane, and the segment's line on the same side of the three
// edges.
bool SegmentHitsTriangle(const Vec3d& a, const Vec3d& b, const Vec3d& p, const Vec3d& q,
                         const Vec3d& r) {
    double va = Volume(a, p, q, r), vb = Volume(b, p, q, r);
    if ((va > 0) == (vb > 0) || va == 0 || vb == 0) return false;
    double e0 = Volume(a, b, p, q), e1 = Volume(a, b, q, r), e2 = Volume(a, b, r, p);
    return (e0 >= 0 && e1 >= 0 && e2 >= 0) || (e0 <= 0 && e1 <= 0 && e2 <= 0);
}

bool SegmentHitsSphere(const Vec3d& a, const Vec3d& b, const Sphere& s) {
    Vec3d d = b - a, c(s.centre);
    double t = std::clamp(Dot(c - a, d) / LengthSquared(d), 0.0, 1.0);
    return Length(a + d * t - c) <= s.radius;
}

TEST(MeasureComponents, AgreesWithAPlainLoopOverLinesAndTriangles) {
    TriangleMesh mesh = BigAndSmall(0.4f);
    // Spheres: two inside the big one, one overlapping the small one, one away from both (its
    // nearest triangle is the small sphere's), so every count is exercised.
    std::vector<Sphere> spheres = {
        {{-0.3f, 0, 0}, 0.7f}, {{0.4f, 0.2f, 0}, 0.6f}, {{3.1f, 0, 0}, 0.3f}, {{3, 1.2f, 0}, 0.2f}};
    auto meter = GssaMeter::Build(mesh, 20000, 17, /*perComponent=*/true);
    ASSERT_TRUE(meter.ok()) << meter.error().Message();
    ASSERT_EQ(meter->Components().count, 2u);
    std::vector<ComponentQuality> q = meter->MeasureComponents(spheres);
    ASSERT_EQ(q.size(), 2u);

    const size_t nBig = UvSphere(8, 16).triangles.size();
    const std::vector<uint32_t> ownerOfSphere = {0, 0, 1, 1};
    std::vector<size_t> lines(2, 0), both(2, 0), falseHits(2, 0);
    size_t nMesh = 0;
    const LineSet& l = meter->Lines();
    for (size_t i = 0; i < l.Size(); ++i) {
        Vec3d a(l.a[i]), b(l.b[i]);
        bool hit[2] = {false, false};
        for (size_t t = 0; t < mesh.triangles.size(); ++t) {
            const auto& tri = mesh.triangles[t];
            size_t c = t < nBig ? 0 : 1;
            if (!hit[c] &&
                SegmentHitsTriangle(a, b, Vec3d(mesh.positions[tri[0]]),
                                    Vec3d(mesh.positions[tri[1]]), Vec3d(mesh.positions[tri[2]]))) {
                hit[c] = true;
            }
        }
        bool ownHit[2] = {false, false}, anySphere = false;
        for (size_t s = 0; s < spheres.size(); ++s) {
            if (SegmentHitsSphere(a, b, spheres[s])) {
                anySphere = true;
                ownHit[ownerOfSphere[s]] = true;
            }
        }
        nMesh += hit[0] || hit[1];
        for (int c = 0; c < 2; ++c) {
            lines[c] += hit[c];
            both[c] += hit[c] && anySphere;
            falseHits[c] += !hit[0] && !hit[1] && ownHit[c];
        }
    }
    ASSERT_GT(lines[1], 300u);
    for (int c = 0; c < 2; ++c) {
        // Embree and the double-precision loop may part on a line grazing an edge: one at most.
        EXPECT_NEAR(double(q[c].nLines), double(lines[c]), 1.0) << c;
        EXPECT_NEAR(double(q[c].nBoth), double(both[c]), 1.0) << c;
        EXPECT_NEAR(double(q[c].nFalse), double(falseHits[c]), 1.0) << c;
        EXPECT_EQ(q[c].nSpheres, 2u) << c;
        EXPECT_EQ(q[c].triangles, nBig);
        EXPECT_NEAR(q[c].share, double(lines[c]) / double(nMesh), 2e-3);
        EXPECT_DOUBLE_EQ(q[c].missRate, double(q[c].nLines - q[c].nBoth) / double(q[c].nLines));
        EXPECT_DOUBLE_EQ(q[c].jaccard, double(q[c].nBoth) / double(q[c].nLines + q[c].nFalse));
    }
    EXPECT_GT(q[0].nFalse + q[1].nFalse, 100u);
    // Only built per component on request.
    auto plain = GssaMeter::Build(mesh, 1000, 17);
    ASSERT_TRUE(plain.ok());
    EXPECT_TRUE(plain->MeasureComponents(spheres).empty());
}

TEST(MeasureComponents, OneComponentGivesTheWholeMeshFigures) {
    TriangleMesh mesh = TorusKnot();
    auto meter = GssaMeter::Build(mesh, 30000, 4, /*perComponent=*/true);
    ASSERT_TRUE(meter.ok()) << meter.error().Message();
    auto gen = GenerateSpheres(mesh, SphereGenParams{.nSamples = 1500});
    ASSERT_TRUE(gen.ok()) << gen.error().Message();
    for (size_t n : {3, 40}) {
        std::vector<Sphere> set = gen->Spheres(n);
        GssaResult r = meter->Measure(set);
        std::vector<ComponentQuality> q = meter->MeasureComponents(set);
        ASSERT_EQ(q.size(), 1u);
        EXPECT_EQ(q[0].nLines, r.nMesh);
        EXPECT_EQ(q[0].nBoth, r.nBoth);
        EXPECT_EQ(q[0].nFalse, r.nSpheres - r.nBoth);
        EXPECT_EQ(q[0].nSpheres, n);
        EXPECT_EQ(q[0].share, 1.0);
        EXPECT_EQ(q[0].jaccard, r.jaccard);
        EXPECT_EQ(q[0].missRate, double(r.nMesh - r.nBoth) / double(r.nMesh));
        EXPECT_EQ(q[0].triangles, mesh.triangles.size());
        EXPECT_FALSE(ComponentMissed(q[0]));
    }
}

TEST(MeasureComponents, ASmallPartWithoutSpheresIsFoundAndWarned) {
    // A unit sphere and one of radius 0.25 beside it: at one sphere the small part has none and
    // most of its lines miss, while the whole-mesh Jaccard reads well; at 64 it is covered.
    TriangleMesh mesh = BigAndSmall(0.25f, 16, 32);
    auto gen = GenerateSpheres(mesh, SphereGenParams{.nSamples = 3000});
    ASSERT_TRUE(gen.ok()) << gen.error().Message();
    auto meter = GssaMeter::Build(mesh, 40000, 8, /*perComponent=*/true);
    ASSERT_TRUE(meter.ok()) << meter.error().Message();

    std::vector<Sphere> one = gen->Spheres(1);
    GssaResult whole = meter->Measure(one);
    std::vector<ComponentQuality> q = meter->MeasureComponents(one);
    ASSERT_EQ(q.size(), 2u);
    EXPECT_GT(whole.jaccard, 0.8);  // the trap: the whole set looks fine
    EXPECT_GT(q[1].share, kComponentMinShare);
    EXPECT_GT(q[1].missRate, 0.7);
    EXPECT_EQ(q[1].nSpheres, 0u);
    EXPECT_TRUE(ComponentMissed(q[1]));
    EXPECT_FALSE(ComponentMissed(q[0]));
    std::string w = MissedComponentWarning(mesh.name, q[1], q.size());
    EXPECT_NE(w.find("two: component 1 of 2 ("), std::string::npos) << w;
    EXPECT_NE(w.find(std::to_string(q[1].triangles) + " triangles"), std::string::npos) << w;
    EXPECT_NE(w.find("box (2.75, -0.25"), std::string::npos) << w;
    char miss[32];
    std::snprintf(miss, sizeof miss, "%.1f%% of the %zu lines", 100.0 * q[1].missRate, q[1].nLines);
    EXPECT_NE(w.find(miss), std::string::npos) << w;

    std::vector<ComponentQuality> q64 = meter->MeasureComponents(gen->Spheres(64));
    EXPECT_LT(q64[1].missRate, 0.2);
    EXPECT_GT(q64[1].nSpheres, 0u);
    EXPECT_GT(q64[1].jaccard, 0.8);
    EXPECT_FALSE(ComponentMissed(q64[1]));
}

}  // namespace
}  // namespace sphocc
