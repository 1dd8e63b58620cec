// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Random-line measurement: isotropy of the lines, sphere hits, and GSSA of a tessellated sphere.
#include <cmath>
#include <gtest/gtest.h>

#include <sphocc/math/rng.h>
#include <sphocc/spheres/gssa.h>

namespace sphocc {
namespace {

// Binomial standard deviation of a hit fraction.
double Sigma(double p, size_t n) { return std::sqrt(p * (1 - p) / double(n)); }

TEST(LineSet, ConcentricBallIsHitWithProbabilityKSquared) {
    // Section 3.3.5: lines through two uniform points on a sphere are isotropic uniform lines,
    // so a concentric ball of radius k R is hit with probability k^2.
    const size_t n = 200000;
    LineSet lines = LineSet::Random({1, 2, 3}, 2.0, n, 11);
    for (double k : {0.1, 0.3, 0.6, 0.9}) {
        Sphere s{{1, 2, 3}, float(2.0 * k)};
        auto hits = SphereHits(lines, std::span<const Sphere>(&s, 1));
        size_t nHit = 0;
        for (uint8_t h : hits) nHit += h;
        double p = double(nHit) / n;
        EXPECT_NEAR(p, k * k, 5 * Sigma(k * k, n)) << k;
    }
}

TEST(LineSet, DependsOnlyOnSeedAndIndex) {
    LineSet a = LineSet::Random({0, 0, 0}, 1.0, 1000, 3);
    LineSet b = LineSet::Random({0, 0, 0}, 1.0, 2000, 3);
    for (size_t i = 0; i < 1000; ++i) {
        EXPECT_EQ(a.a[i], b.a[i]);
        EXPECT_EQ(a.b[i], b.b[i]);
    }
    LineSet c = LineSet::Random({0, 0, 0}, 1.0, 1000, 4);
    EXPECT_NE(a.a[0], c.a[0]);
}

TEST(SphereHits, BvhMatchesBruteForce) {
    Rng rng(21);
    std::vector<Sphere> spheres(300);
    for (Sphere& s : spheres) {
        s.centre = {rng.Uniform() * 4 - 2, rng.Uniform() * 4 - 2, rng.Uniform() * 4 - 2};
        s.radius = 0.02f + 0.2f * rng.Uniform();
    }
    LineSet lines = LineSet::Random({0, 0, 0}, 4.0, 20000, 5);
    auto hits = SphereHits(lines, spheres);
    size_t nHit = 0;
    for (size_t i = 0; i < lines.Size(); ++i) {
        Vec3d a(lines.a[i]), d = Vec3d(lines.b[i]) - a;
        bool brute = false;
        for (const Sphere& s : spheres) {
            Vec3d c(s.centre);
            double t = std::clamp(Dot(c - a, d) / LengthSquared(d), 0.0, 1.0);
            double dist = Length(a + d * t - c);
            // Skip lines that graze a sphere within float rounding.
            if (std::fabs(dist - s.radius) < 1e-5) {
                brute = hits[i];
                break;
            }
            if (dist <= s.radius) brute = true;
        }
        ASSERT_EQ(bool(hits[i]), brute) << i;
        nHit += hits[i];
    }
    EXPECT_GT(nHit, 1000u);
    EXPECT_LT(nHit, 19000u);
}

TEST(CompareHits, RatioAndJaccard) {
    std::vector<uint8_t> mesh = {1, 1, 0, 0, 1, 0};
    std::vector<uint8_t> sph = {1, 0, 1, 0, 1, 0};
    GssaResult r = CompareHits(mesh, sph);
    EXPECT_EQ(r.nLines, 6u);
    EXPECT_EQ(r.nMesh, 3u);
    EXPECT_EQ(r.nSpheres, 3u);
    EXPECT_EQ(r.nBoth, 2u);
    EXPECT_DOUBLE_EQ(r.ratio, 1.0);
    EXPECT_DOUBLE_EQ(r.jaccard, 0.5);
    EXPECT_DOUBLE_EQ(r.pMesh, 0.5);
}

TEST(GssaMeter, TessellatedSphereMatchesItsSphere) {
    // A finely tessellated unit sphere and the unit sphere itself: the same lines hit both,
    // apart from the thin shell between the polygon and the sphere.
    TriangleMesh mesh = UvSphere(64, 128);
    auto meter = GssaMeter::Build(mesh, 100000, 9);
    ASSERT_TRUE(meter.ok()) << meter.error().Message();
    Sphere s{{0, 0, 0}, 1.0f};
    GssaResult r = meter->Measure(std::span<const Sphere>(&s, 1));
    EXPECT_NEAR(r.ratio, 1.0, 0.005);
    EXPECT_GT(r.jaccard, 0.99);
    // The probability is (1 / enclosing radius)^2 (Cauchy-Crofton for nested convex bodies).
    Vec3d c;
    double R;
    EnclosingBall(mesh, &c, &R);
    EXPECT_NEAR(r.pMesh, 1.0 / (R * R), 5 * Sigma(1.0 / (R * R), r.nLines));
    // A sphere 10% larger in radius has 21% more GSSA.
    Sphere big{{0, 0, 0}, 1.1f};
    EXPECT_NEAR(meter->Measure(std::span<const Sphere>(&big, 1)).ratio, 1.21, 0.01);
}

TEST(RadiusFactor, ScalingHitsTheTargetProbability) {
    Rng rng(3);
    std::vector<Sphere> spheres(50);
    for (Sphere& s : spheres) {
        s.centre = {rng.Uniform() * 2 - 1, rng.Uniform() * 2 - 1, rng.Uniform() * 2 - 1};
        s.radius = 0.05f + 0.1f * rng.Uniform();
    }
    LineSet lines = LineSet::Random({0, 0, 0}, 2.5, 20000, 8);
    for (double target : {0.1, 0.3}) {
        double f = RadiusFactor(lines, spheres, target);
        std::vector<Sphere> scaled = spheres;
        for (Sphere& s : scaled) s.radius = float(s.radius * f * (1 + 1e-6));
        auto hits = SphereHits(lines, scaled);
        size_t nHit = 0;
        for (uint8_t h : hits) nHit += h;
        EXPECT_NEAR(double(nHit) / lines.Size(), target, 3.0 / lines.Size()) << target;
    }
}

// A target that too few lines stand for (here none: a mesh no line met) leaves the radii alone
// instead of scaling them to zero.
TEST(RadiusFactor, TooFewTargetHitsMeansNoScaling) {
    std::vector<Sphere> spheres = {{{0, 0, 0}, 0.5f}};
    LineSet lines = LineSet::Random({0, 0, 0}, 2.5, 20000, 8);
    EXPECT_EQ(RadiusFactor(lines, spheres, 0.0), 1.0);
    EXPECT_EQ(RadiusFactor(lines, spheres, double(kMinCalibrationHits - 1) / lines.Size()), 1.0);
    // At the threshold the factor is computed (a 0.5 sphere hits far more than 400 of the lines).
    EXPECT_LT(RadiusFactor(lines, spheres, double(kMinCalibrationHits) / lines.Size()), 1.0);
}

}  // namespace
}  // namespace sphocc
