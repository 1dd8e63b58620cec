// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Photon tracing: VPL fluxes against the emitted power and the albedo.
#include "render/photons.h"

#include <gtest/gtest.h>

#include <cmath>

#include "render/render_scene.h"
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

TEST(Photons, EmitterSamplingFollowsAreaTimesRadiance) {
    // Two unit quads, one 3x as bright: 3/4 of the samples land on the bright one, and the
    // estimator weight radiance / pdf equals the total weight (area x mean radiance) for both
    // (grey emitters).
    Scene scene;
    TriangleMesh a = Quad(), b = Quad();
    Transform tb;
    tb.translate = Vec3f(5.0f, 0.0f, 0.0f);
    ApplyTransform(b, tb);
    scene.objects.push_back(test::MakeObject("dim", a, Vec3f(0.5f), Vec3f(1.0f)));
    scene.objects.push_back(test::MakeObject("bright", b, Vec3f(0.5f), Vec3f(3.0f)));
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    EXPECT_NEAR((*rs)->EmitterWeightTotal(), 4.0, 1e-5);
    Rng rng(1);
    std::vector<EmitterSample> samples;
    std::vector<uint32_t> perm;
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

}  // namespace
}  // namespace sphocc
