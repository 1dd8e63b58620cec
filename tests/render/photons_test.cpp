// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Photon tracing: VPL fluxes against the emitted power and the albedo.
#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <numeric>
#include <tuple>
#include <vector>

#include <sphocc/render/photons.h>
#include <sphocc/render/render_scene.h>

#include "test_scenes.h"

namespace sphocc {
namespace {

// In a closed box every photon hits a wall: the depth-d VPLs carry (in expectation) the emitted
// power times albedo^d, per channel, whatever the Russian roulette does.
TEST(Photons, FluxesSumToEmittedPowerTimesAlbedo) {
    const Vec3f albedo(0.8f, 0.5f, 0.2f);
    Scene scene = test::FurnaceBox(albedo, 1.5f);
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    const Vec3d power = (*rs)->EmittedPower();
    EXPECT_NEAR(power.x, 1.5 * 24 * kPiD, 1e-3);  // area 24, pi x radiance per unit area

    const int nPhotons = 40000, maxBounces = 5;
    std::vector<Vpl> vpls = TracePhotons(**rs, nPhotons, maxBounces, 7);
    std::vector<Vec3d> byDepth(maxBounces + 1);
    size_t firstHits = 0;
    for (const Vpl& v : vpls) {
        ASSERT_GE(v.depth, 1);
        ASSERT_LE(v.depth, maxBounces);
        byDepth[v.depth] += Vec3d(v.power);
        if (v.depth == 1) ++firstHits;
        // The VPL normal faces into the box (towards where the photon came from).
        EXPECT_LT(Dot(v.n, v.p), 0.0f);
    }
    EXPECT_EQ(firstHits, size_t(nPhotons));
    for (int d = 1; d <= 3; ++d) {
        for (int c = 0; c < 3; ++c) {
            double expected = power[c] * std::pow(double(albedo[c]), d);
            // Depth 1 is exact; deeper depths carry Russian-roulette noise (~1% at depth 3).
            EXPECT_NEAR(byDepth[d][c] / expected, 1.0, d == 1 ? 1e-4 : 0.03)
                << "depth " << d << " channel " << c;
        }
    }
}

TEST(Photons, DeterministicAndZeroMeansNone) {
    Scene scene = test::FurnaceBox(Vec3f(0.5f), 1.0f);
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    EXPECT_TRUE(TracePhotons(**rs, 0, 8, 1).empty());
    auto a = TracePhotons(**rs, 500, 8, 3);
    auto b = TracePhotons(**rs, 500, 8, 3);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].p, b[i].p);
        EXPECT_EQ(a[i].power, b[i].power);
    }
}

// Two unit quads in the y = 0 plane, the one at x = 5 three times as bright.
Scene TwoEmitterQuads() {
    Scene scene;
    TriangleMesh a = Quad(), b = Quad();
    Transform tb;
    tb.translate = Vec3f(5.0f, 0.0f, 0.0f);
    ApplyTransform(b, tb);
    scene.objects.push_back(test::MakeObject("dim", a, Vec3f(0.5f), Vec3f(1.0f)));
    scene.objects.push_back(test::MakeObject("bright", b, Vec3f(0.5f), Vec3f(3.0f)));
    return scene;
}

TEST(Photons, EmitterSamplingFollowsAreaTimesRadiance) {
    // Two unit quads, one 3x as bright: 3/4 of the samples land on the bright one, and the
    // estimator weight radiance / pdf equals the total weight (area x mean radiance) for both
    // (grey emitters).
    Scene scene = TwoEmitterQuads();
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    EXPECT_NEAR((*rs)->EmitterWeightTotal(), 4.0, 1e-5);
    Rng rng(1);
    CacheLineVector<EmitterSample> samples;
    CacheLineVector<uint32_t> perm;
    SampleEmittersStratified(**rs, 1000, rng, samples, perm);
    int bright = 0;
    for (const EmitterSample& s : samples) {
        bool isBright = s.p.x > 2.5f;
        bright += isBright;
        EXPECT_NEAR(s.radianceOverPdf.x, 4.0f, 1e-4f);
        EXPECT_NEAR(s.n.y, 1.0f, 1e-6f);
    }
    EXPECT_EQ(bright, 750);  // stratified: exact up to one stratum
}

// The spatial order is a permutation of the VPLs (same fluxes, deterministic) and makes
// consecutive VPLs far closer together than the photon-path order does.
TEST(Photons, SpatialOrderIsCoherentPermutation) {
    Scene scene = test::FurnaceBox(Vec3f(0.5f), 1.0f);
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    const std::vector<Vpl> original = TracePhotons(**rs, 2000, 4, 5);
    std::vector<Vpl> sorted = original, again = original;
    OrderVplsSpatially(sorted);
    OrderVplsSpatially(again);
    ASSERT_EQ(sorted.size(), original.size());
    auto key = [](const Vpl& v) { return std::tuple(v.p.x, v.p.y, v.p.z, v.depth, v.power.x); };
    std::vector<std::tuple<float, float, float, int, float>> a, b;
    for (const Vpl& v : original) a.push_back(key(v));
    for (const Vpl& v : sorted) b.push_back(key(v));
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b);
    for (size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(key(sorted[i]), key(again[i]));
    auto path = [](const std::vector<Vpl>& v) {
        double len = 0;
        for (size_t i = 1; i < v.size(); ++i) len += Length(Vec3d(v[i].p - v[i - 1].p));
        return len;
    };
    // Path order: consecutive VPLs are independent points in the box (mean distance ~1.4 for
    // points on the faces of [-1, 1]^3); a space-filling curve through ~4000 points: ~0.05.
    EXPECT_LT(path(sorted), 0.1 * path(original));
}

// The rotated pattern keeps one point per stratum in each coordinate, for any shift and
// permutation (a Latin hypercube).
TEST(Photons, EmitterPatternIsLatinHypercubeForAnyShift) {
    auto rs = PrepareScene(TwoEmitterQuads());
    ASSERT_TRUE(rs.ok());
    const int n = 37;
    EmitterPattern pattern(**rs, n);
    Rng rng(3);
    std::vector<std::pair<double, float>> uv;
    for (int trial = 0; trial < 50; ++trial) {
        pattern.Points(rng.UniformD(), rng.Uniform(), uv);
        std::vector<int> inU(n, 0), inV(n, 0);
        for (const auto& [u, v] : uv) {
            ASSERT_GE(u, 0.0);
            ASSERT_LT(u, 1.0);
            ASSERT_GE(v, 0.0f);
            ASSERT_LT(v, 1.0f);
            ++inU[int(u * n)];
            ++inV[std::min(n - 1, int(v * float(n)))];
        }
        for (int j = 0; j < n; ++j) {
            EXPECT_EQ(inU[j], 1) << "u stratum " << j;
            EXPECT_EQ(inV[j], 1) << "v stratum " << j;
        }
    }
}

// Sample() places point i where SampleEmitter puts the pattern's (u_i, v_i); the split between the
// quads is exact up to one stratum; and the estimator of the integral of Le(y) z^2 over the
// emitters (1/12 + 3/12 = 1/3) is unbiased over the per-sample rotations.
TEST(Photons, EmitterPatternSamplesAreaTimesRadianceUnbiased) {
    Scene scene = TwoEmitterQuads();
    const Bounds3f qb = scene.objects[0].mesh.Bounds();
    ASSERT_EQ(qb.lower, Vec3f(-0.5f, 0.0f, -0.5f));
    ASSERT_EQ(qb.upper, Vec3f(0.5f, 0.0f, 0.5f));
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    const int n = 1000;
    EmitterPattern pattern(**rs, n);
    LightArrays out;
    Rng rng(11);
    Rng copy = rng;  // the same two numbers Sample() draws
    const double s = copy.UniformD();
    const float t = copy.Uniform();
    pattern.Sample(rng, out);
    ASSERT_EQ(out.n, size_t(n));
    std::vector<std::pair<double, float>> uv;
    pattern.Points(s, t, uv);
    int bright = 0;
    for (size_t i = 0; i < out.n; ++i) {
        const EmitterSample e = (*rs)->SampleEmitter(uv[i].first, uv[i].second);
        const Vec3f p = out.Position(i);
        EXPECT_NEAR(p.x, e.p.x, 1e-5f);
        EXPECT_NEAR(p.z, e.p.z, 1e-5f);
        // Lifted off the quads (y = 0, front normal +y) by their triangles' offset: 1e-6 x the
        // largest vertex coordinate, 0.5 on the dim quad and 5.5 on the bright one.
        EXPECT_EQ(p.y, e.p.y);
        EXPECT_EQ(p.y, RenderScene::kOffsetPerMagnitude * (p.x > 2.5f ? 5.5f : 0.5f));
        EXPECT_NEAR(out.wx[i], e.radianceOverPdf.x, 1e-5f);
        EXPECT_EQ(out.ny[i], 1.0f);
        bright += p.x > 2.5f;
    }
    EXPECT_NEAR(bright, 750, 1);
    for (size_t i = out.n; i < out.wx.size(); ++i) ASSERT_EQ(out.wx[i], 0.0f);  // padding

    const int nSmall = 16, trials = 20000;
    EmitterPattern small(**rs, nSmall);
    double sum = 0, sum2 = 0;
    for (int trial = 0; trial < trials; ++trial) {
        small.Sample(rng, out);
        double est = 0;
        for (size_t i = 0; i < out.n; ++i) est += double(out.wx[i]) * out.pz[i] * out.pz[i];
        est /= nSmall;
        sum += est;
        sum2 += est * est;
    }
    const double mean = sum / trials;
    const double sigma = std::sqrt(std::max(0.0, sum2 / trials - mean * mean) / trials);
    EXPECT_NEAR(mean, 1.0 / 3.0, 4 * sigma + 1e-6) << "sigma of the mean " << sigma;
    EXPECT_LT(sigma, 2e-3);  // the check above is sharp
}

// The lattice generator: coprime with n (so the pattern is a Latin hypercube) and spreading the
// points nearly as well as a hexagonal packing (minimum distance 1.07 / sqrt(n)) for every n >= 8
// (the worst below 400 is n = 210, 0.68 / sqrt(n); the diagonal g = 1 would give 1.41 / n).
TEST(Photons, LatticeGeneratorSpreadsPoints) {
    double worst = 1e9;
    for (int n = 3; n <= 400; ++n) {
        const int g = LatticeGenerator(n);
        ASSERT_GE(g, 1);
        ASSERT_LT(g, n);
        ASSERT_EQ(std::gcd(g, n), 1) << "n " << n;
        double d2 = 1e9;
        for (int i = 1; i < n; ++i) {
            const int a = std::min(i, n - i), b0 = int((int64_t(i) * g) % n);
            const int b = std::min(b0, n - b0);
            d2 = std::min(d2, double(a) * a + double(b) * b);
        }
        if (n >= 8) worst = std::min(worst, std::sqrt(d2) / n * std::sqrt(double(n)));
    }
    EXPECT_GT(worst, 0.65);
}

}  // namespace
}  // namespace sphocc
