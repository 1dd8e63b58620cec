// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Adaptive sampling by local thickness: the thickness of known shapes, the weights, and the thin
// part's share of the samples and of the initial spheres rising with the weighting.
#include <cmath>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <sphocc/mesh/surface_sampling.h>
#include <sphocc/spheres/generate.h>
#include <sphocc/spheres/mesh_prep.h>

namespace sphocc {
namespace {

constexpr float kSlab = 0.05f;  // the slab's thickness (y), against the cube's 1

// A box of side `size` centred at `at`, `sub` subdivisions per edge.
TriangleMesh Box(Vec3f size, Vec3f at, int sub) {
    TriangleMesh box = Cube(sub);
    Transform t;
    t.scale = size;
    t.translate = at;
    ApplyTransform(box, t);
    return box;
}

// A unit cube and, beside it (not touching), a 1 x kSlab x 1 slab: triangles [0, cubeTris) are
// the cube's.
struct CubeAndSlab {
    TriangleMesh mesh;
    size_t cubeTris = 0;
};
CubeAndSlab MakeCubeAndSlab() {
    CubeAndSlab out;
    out.mesh = Box(Vec3f(1.0f), Vec3f(0.0f), 8);
    out.cubeTris = out.mesh.NumTriangles();
    out.mesh.Append(Box(Vec3f(1.0f, kSlab, 1.0f), Vec3f(2.0f, 0.0f, 0.0f), 8));
    return out;
}

bool OnSlab(const Vec3d& p) { return p.x > 1.2; }

TEST(LocalThickness, KnownSlabAndCube) {
    CubeAndSlab cs = MakeCubeAndSlab();
    TriangleBvh bvh(cs.mesh);
    std::vector<double> th = LocalThickness(cs.mesh, bvh);
    ASSERT_EQ(th.size(), cs.mesh.NumTriangles());
    for (size_t t = 0; t < th.size(); ++t) {
        Vec3f n = cs.mesh.GeometricNormal(t);
        const bool slabFace = t >= cs.cubeTris && std::abs(n.y) > 0.5f * Length(n);
        // Across the slab: its thickness; every other ray crosses a side of length 1.
        EXPECT_NEAR(th[t], slabFace ? kSlab : 1.0, 1e-6) << t;
    }
}

TEST(LocalThickness, RaysThroughAHoleEscapeUnlessCapped) {
    // The cube without its +y face: the -y face's rays leave through the hole.
    TriangleMesh open = Cube(2);
    TriangleMesh kept;
    kept.positions = open.positions;
    for (size_t t = 0; t < open.NumTriangles(); ++t) {
        Vec3f n = open.GeometricNormal(t);
        if (!(n.y > 0.5f * Length(n))) kept.triangles.push_back(open.triangles[t]);
    }
    OrientationReport rep;
    TriangleMesh oriented = OrientOutward(kept, &rep);
    ASSERT_EQ(rep.nBoundaryEdges, 8u);
    auto bottom = [&](size_t t) {
        Vec3f n = oriented.GeometricNormal(t);
        return n.y < -0.5f * Length(n);
    };
    std::vector<double> uncapped = LocalThickness(oriented, TriangleBvh(oriented));
    TriangleMesh capped = CapHoles(oriented, nullptr);
    std::vector<double> withCaps = LocalThickness(oriented, TriangleBvh(capped));
    ASSERT_EQ(withCaps.size(), oriented.NumTriangles());
    size_t nBottom = 0;
    for (size_t t = 0; t < oriented.NumTriangles(); ++t) {
        if (!bottom(t)) continue;
        ++nBottom;
        EXPECT_TRUE(std::isinf(uncapped[t])) << t;
        EXPECT_NEAR(withCaps[t], 1.0, 1e-6) << t;
    }
    EXPECT_EQ(nBottom, 8u);
    // An escaping ray weighs 1.
    std::vector<double> w = ThicknessWeights(oriented, uncapped);
    for (size_t t = 0; t < w.size(); ++t) {
        if (bottom(t)) {
            EXPECT_EQ(w[t], 1.0);
        }
    }
}

TEST(ThicknessWeights, ThinFacesGetTheCapAndTheRestOne) {
    CubeAndSlab cs = MakeCubeAndSlab();
    std::vector<double> th = LocalThickness(cs.mesh, TriangleBvh(cs.mesh));
    std::vector<double> w = ThicknessWeights(cs.mesh, th);
    // The area-weighted median is the cube's 1 (6 of the 8.2 units of area): the slab's faces,
    // 0.05 thick, would get 0.5 x 1 / 0.05 = 10, capped; sides and cube 0.5, raised to 1.
    for (size_t t = 0; t < w.size(); ++t) {
        EXPECT_EQ(w[t], th[t] < 0.5 ? kThinWeightCap : 1.0) << t;
    }
}

// Fraction of the samples on the slab.
double SlabShare(const std::vector<SurfaceSample>& samples) {
    size_t on = 0;
    for (const SurfaceSample& s : samples) on += OnSlab(Vec3d(s.position));
    return double(on) / double(samples.size());
}

TEST(AdaptiveSampling, TheThinPartsShareRises) {
    CubeAndSlab cs = MakeCubeAndSlab();
    std::vector<double> w =
        ThicknessWeights(cs.mesh, LocalThickness(cs.mesh, TriangleBvh(cs.mesh)));
    const size_t n = 4000;
    // Area only: 2.2 of 8.2; weighted: the slab's faces x 4, (8 + 0.2) of (6 + 8.2).
    EXPECT_NEAR(SlabShare(SampleSurface(cs.mesh, n, 3)), 2.2 / 8.2, 0.002);
    EXPECT_NEAR(SlabShare(SampleSurface(cs.mesh, n, 3, w)), 8.2 / 14.2, 0.002);
}

TEST(AdaptiveSampling, MoreInitialSpheresOnTheThinPartByDefault) {
    CubeAndSlab cs = MakeCubeAndSlab();
    SphereGenParams p;
    p.nSamples = 3000;
    p.calibrate = false;
    ASSERT_TRUE(p.adaptiveSampling);  // the default
    auto count = [&](const SphereGenParams& params) {
        auto gen = GenerateSpheres(cs.mesh, params);
        EXPECT_TRUE(gen.ok()) << gen.error().Message();
        size_t on = 0;
        for (const SphereD& s : gen->tree.CutD(gen->tree.InitialCount())) on += OnSlab(s.centre);
        return on;
    };
    const size_t adaptive = count(p);
    p.adaptiveSampling = false;
    const size_t areaOnly = count(p);
    EXPECT_GT(double(adaptive), 1.5 * double(areaOnly)) << adaptive << " vs " << areaOnly;
}

TEST(AdaptiveSampling, DeterministicWhateverTheThreadCount) {
    CubeAndSlab cs = MakeCubeAndSlab();
    SphereGenParams p;
    p.nSamples = 2000;
    p.calibrationLines = 20000;
    auto run = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
        auto gen = GenerateSpheres(cs.mesh, p);
        EXPECT_TRUE(gen.ok());
        return gen->Spheres(40);
    };
    std::vector<Sphere> a = run(1), b = run(4);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].centre, b[i].centre) << i;
        EXPECT_EQ(a[i].radius, b[i].radius) << i;
    }
}

}  // namespace
}  // namespace sphocc
