// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// GSSA estimators against Monte-Carlo line counts (Cauchy-Crofton) and the merge rule.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <gtest/gtest.h>
#include <vector>

#include <sphocc/math/rng.h>
#include <sphocc/math/sampling.h>
#include <sphocc/spheres/estimators.h>

namespace sphocc {
namespace {

constexpr double kFourPi = 4.0 * kPiD;

// Spheres at (0,0,0) radius R and (d,0,0) radius r; lines through a ball holding both.
struct McCounts {
    double hitEither = 0;  // x 4 pi Rb^2 = exact line measure of the union
    double hitHull = 0;    // x 4 pi Rb^2 = area of the convex hull (convex: Cauchy-Crofton)
    double intervals = 0;  // mean number of disjoint chords x 4 pi Rb^2 = union surface area
    double ballArea = 0;
};

// Chord [t0, t1] of line p + t u (u unit) in ball (c, r); false when missed.
bool Chord(const Vec3d& p, const Vec3d& u, const Vec3d& c, double r, double* t0, double* t1) {
    Vec3d v = c - p;
    double tc = Dot(v, u);
    double h2 = LengthSquared(v) - tc * tc;
    if (h2 > r * r) return false;
    double w = std::sqrt(r * r - h2);
    *t0 = tc - w;
    *t1 = tc + w;
    return true;
}

McCounts MonteCarlo(double R, double r, double d, size_t nLines, uint64_t seed) {
    Vec3d c1(0.0), c2(d, 0, 0);
    double lo = std::min(-R, d - r), hi = std::max(R, d + r);
    Vec3d centre(0.5 * (lo + hi), 0, 0);
    double rb = 1.01 * std::max(std::fabs(centre.x) + R, std::fabs(d - centre.x) + r);
    McCounts m;
    m.ballArea = kFourPi * rb * rb;
    Rng rng(seed);
    size_t either = 0, hull = 0, intervals = 0;
    for (size_t i = 0; i < nLines; ++i) {
        Vec3d p = centre + SampleUniformSphere(rng.UniformD(), rng.UniformD()) * rb;
        Vec3d q = centre + SampleUniformSphere(rng.UniformD(), rng.UniformD()) * rb;
        Vec3d u = Normalize(q - p);
        double a0, a1, b0, b1;
        bool h1 = Chord(p, u, c1, R, &a0, &a1), h2 = Chord(p, u, c2, r, &b0, &b1);
        if (h1 || h2) either++;
        if (h1 && h2)
            intervals += (a1 < b0 || b1 < a0) ? 2 : 1;
        else if (h1 || h2)
            intervals += 1;
        // Convex hull = union of balls B(c(t), rad(t)), t in [0, 1]; dist(line, c(t)) - rad(t)
        // is convex in t, so a ternary search finds its minimum.
        auto f = [&](double t) {
            Vec3d c = c1 * (1 - t) + c2 * t;
            Vec3d v = c - p;
            double tc = Dot(v, u);
            return std::sqrt(std::max(0.0, LengthSquared(v) - tc * tc)) - (R * (1 - t) + r * t);
        };
        double lo = 0, hi = 1;
        for (int it = 0; it < 60; ++it) {
            double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
            if (f(m1) < f(m2))
                hi = m2;
            else
                lo = m1;
        }
        if (std::min({f(0), f(1), f(0.5 * (lo + hi))}) <= 0) hull++;
    }
    m.hitEither = double(either) / nLines;
    m.hitHull = double(hull) / nLines;
    m.intervals = double(intervals) / nLines;
    return m;
}

struct Config {
    double R, r, d;
};
const Config kConfigs[] = {{1, 1, 0.5}, {1, 1, 1.5}, {1, 0.5, 0.8}, {1, 0.25, 2.0}, {1, 0.7, 3.0}};

TEST(GssaEstimators, HullMatchesMonteCarloOfConvexHull) {
    for (const Config& c : kConfigs) {
        McCounts m = MonteCarlo(c.R, c.r, c.d, 200000, 7);
        double mc = m.hitHull * m.ballArea;
        EXPECT_NEAR(GssaHull(c.R, c.r, c.d) / mc, 1.0, 0.015) << c.R << " " << c.r << " " << c.d;
    }
}

TEST(GssaEstimators, UnionMatchesMonteCarloCrossingCount) {
    for (const Config& c : kConfigs) {
        McCounts m = MonteCarlo(c.R, c.r, c.d, 200000, 11);
        double mc = m.intervals * m.ballArea;
        EXPECT_NEAR(GssaUnion(c.R, c.r, c.d) / mc, 1.0, 0.015) << c.R << " " << c.r << " " << c.d;
    }
}

TEST(GssaEstimators, ExactMatchesMonteCarloHitProbability) {
    for (const Config& c : kConfigs) {
        McCounts m = MonteCarlo(c.R, c.r, c.d, 200000, 13);
        double mc = m.hitEither * m.ballArea;
        EXPECT_NEAR(GssaExactQuadrature(c.R, c.r, c.d) / mc, 1.0, 0.015) << c.d;
        EXPECT_NEAR(GssaExact(c.R, c.r, c.d) / mc, 1.0, 0.015) << c.d;
    }
}

TEST(GssaEstimators, GeometricEstimatorsBoundTheExactMeasure) {
    for (double rho : {0.05, 0.3, 0.6, 1.0}) {
        for (double delta : {0.2, 0.7, 1.0, 1.5, 2.5, 6.0}) {
            double exact = GssaExactQuadrature(1.0, rho, delta);
            EXPECT_GE(exact, kFourPi - 1e-9);
            EXPECT_LE(exact, GssaMin(1.0, rho, delta) * (1 + 1e-9));
            EXPECT_LE(GssaMin(1.0, rho, delta), GssaSum(1.0, rho, delta) * (1 + 1e-12));
        }
    }
}

TEST(GssaEstimators, TableInterpolatesQuadrature) {
    double worst = 0;
    Rng rng(5);
    for (int i = 0; i < 2000; ++i) {
        double rho = rng.UniformD(), R = 0.1 + 3 * rng.UniformD();
        double d = R * (1 - rho) + R * 4 * rng.UniformD() * rng.UniformD();
        double q = GssaExactQuadrature(R, rho * R, d);
        worst = std::max(worst, std::fabs(GssaExact(R, rho * R, d) / q - 1));
    }
    EXPECT_LT(worst, 2e-3);
}

TEST(GssaEstimators, LimitsAreRight) {
    // Contained: the larger sphere alone; far apart: the sum; scale invariance A(sR,sr,sd)=s^2 A.
    EXPECT_DOUBLE_EQ(GssaExact(2.0, 0.5, 1.0), kFourPi * 4.0);
    EXPECT_DOUBLE_EQ(GssaUnion(2.0, 0.5, 1.0), kFourPi * 4.0);
    EXPECT_DOUBLE_EQ(GssaHull(2.0, 0.5, 1.0), kFourPi * 4.0);
    EXPECT_NEAR(GssaExactQuadrature(1.0, 0.5, 1e4) / GssaSum(1.0, 0.5, 1e4), 1.0, 1e-6);
    EXPECT_NEAR(GssaExactQuadrature(3.0, 1.5, 6.0), 9.0 * GssaExactQuadrature(1.0, 0.5, 2.0),
                1e-9 * GssaExactQuadrature(3.0, 1.5, 6.0));
    // Argument order does not matter.
    EXPECT_DOUBLE_EQ(GssaHull(0.5, 1.0, 1.2), GssaHull(1.0, 0.5, 1.2));
    // Touching unit spheres: the union's surface is the sum; the hull adds the cylinder.
    EXPECT_NEAR(GssaUnion(1, 1, 2), 8 * kPiD, 1e-12);
    EXPECT_NEAR(GssaHull(1, 1, 2), 4 * kPiD + 2 * kPiD * 2, 1e-12);
}

TEST(GssaEstimators, FitIsClampedBetweenLargerSphereAndMinOfThree) {
    for (double rho : {0.1, 0.5, 1.0}) {
        for (double delta : {0.05, 0.5, 1.0, 2.0, 5.0}) {
            double fit = GssaFit(1.0, rho, delta);
            EXPECT_GE(fit, kFourPi);
            EXPECT_LE(fit, std::max(kFourPi, GssaMin(1.0, rho, delta)) + 1e-12);
        }
    }
    // The check of the paper's fit in docs/paper_map.md#monte-carlo-gssa-and-the-papers-fit:
    // r/R = 1, d/R = 2: measured 1.846, min of three 2.0, reading 1.763.
    EXPECT_NEAR(GssaMin(1, 1, 2) / kFourPi, 2.0, 1e-12);
    EXPECT_NEAR(GssaPaperFitRaw(1, 1, 2) / kFourPi, 1.763, 0.002);
    EXPECT_NEAR(GssaExactQuadrature(1, 1, 2) / kFourPi, 1.846, 0.01);
}

TEST(GssaEstimators, OwnFitTracksTheExactMeasureBetterThanThePaperFit) {
    // The own fit (bench/gssa_fit) against the exact line measure over a grid: close
    // everywhere, and a smaller mean error than the paper's closed form as read.
    double ownErr = 0, paperErr = 0;
    int n = 0;
    for (double rho = 0.1; rho <= 1.0001; rho += 0.1) {
        for (double delta = 0.1; delta <= 5.0; delta += 0.3) {
            double exact = GssaExactQuadrature(1, rho, delta);
            double own = (GssaOwnFitRaw(1, rho, delta) - exact) / exact;
            EXPECT_LT(std::fabs(own), 0.07) << rho << " " << delta;
            ownErr += std::fabs(own);
            paperErr += std::fabs((GssaPaperFitRaw(1, rho, delta) - exact) / exact);
            ++n;
        }
    }
    EXPECT_LT(ownErr / n, 0.012);
    EXPECT_LT(ownErr, 0.7 * paperErr);
}

TEST(MergePair, KeepsContainingSphereAndWeightsCentre) {
    SphereD big{{0, 0, 0}, 2.0}, small{{0.5, 0, 0}, 0.5};
    SphereD m = MergePair(big, small, AreaEstimator::Min);
    EXPECT_EQ(m.radius, 2.0);
    EXPECT_EQ(m.centre.x, 0.0);
    // Equal spheres: centre half-way, radius from the estimator.
    SphereD a{{-1, 0, 0}, 1.0}, b{{1, 0, 0}, 1.0};
    for (AreaEstimator e : {AreaEstimator::Min, AreaEstimator::Sum, AreaEstimator::Union,
                            AreaEstimator::Hull, AreaEstimator::Fit, AreaEstimator::Exact}) {
        SphereD s = MergePair(a, b, e);
        EXPECT_NEAR(s.centre.x, 0.0, 1e-12);
        EXPECT_NEAR(4 * kPiD * s.radius * s.radius, Gssa(e, 1, 1, 2), 1e-9) << ToString(e);
        EXPECT_GE(s.radius, 1.0);
    }
    // Unequal: the centre moves towards the larger sphere.
    SphereD c{{0, 0, 0}, 1.0}, e{{1.5, 0, 0}, 0.5};
    SphereD s = MergePair(c, e, AreaEstimator::Exact);
    EXPECT_GT(s.centre.x, 0.0);
    EXPECT_LT(s.centre.x, 0.75);
}

TEST(MergeDistance, D1AndD2) {
    SphereD a{{0, 0, 0}, 2.0}, b{{3, 0, 0}, 0.5};
    EXPECT_DOUBLE_EQ(SphereDistance(MergeDistance::D1, a, b), 3.0);
    EXPECT_DOUBLE_EQ(SphereDistance(MergeDistance::D2, a, b), 1.5);
    EXPECT_DOUBLE_EQ(SphereDistance(MergeDistance::D2, b, a), 1.5);
}

TEST(MergeDistance, Cover) {
    // Two unit spheres 4 apart: by `min` (the sum here) the merged sphere has radius sqrt(2) at
    // the midpoint, so each reaches 2 + 1 - sqrt(2) beyond it; plus half of D2 = 4.
    SphereD a{{0, 0, 0}, 1.0}, b{{4, 0, 0}, 1.0};
    EXPECT_NEAR(SphereDistance(MergeDistance::Cover, a, b), 3.0 - std::sqrt(2.0) + 2.0, 1e-12);
    // Nested: the merge is the larger sphere, nothing is left uncovered: half of D2 (< 0).
    SphereD big{{0, 0, 0}, 2.0}, inner{{0.5, 0, 0}, 0.5};
    EXPECT_DOUBLE_EQ(SphereDistance(MergeDistance::Cover, big, inner), 0.5 * -1.0);
    // Never below half of D2 nor below D2 - r / 2 (the k-d tree's bounds), the same both ways to
    // the bit.
    Rng rng(7);
    for (int i = 0; i < 2000; ++i) {
        SphereD p{{rng.UniformD(), rng.UniformD(), rng.UniformD()}, 0.01 + 0.5 * rng.UniformD()};
        SphereD q{{rng.UniformD(), rng.UniformD(), rng.UniformD()}, 0.01 + 0.5 * rng.UniformD()};
        if (i % 5 == 0) q.centre = p.centre + (q.centre - p.centre) * 10.0;  // far apart
        if (i % 7 == 0) q.radius *= 0.01;                                    // very unequal
        if (i % 3 == 0) q.radius = p.radius;
        for (AreaEstimator e : {AreaEstimator::Min, AreaEstimator::Sum, AreaEstimator::Union,
                                AreaEstimator::Fit, AreaEstimator::Exact}) {
            const double pq = SphereDistance(MergeDistance::Cover, p, q, e);
            const double qp = SphereDistance(MergeDistance::Cover, q, p, e);
            ASSERT_EQ(std::memcmp(&pq, &qp, sizeof pq), 0) << i;
            const double d2 = SphereDistance(MergeDistance::D2, p, q);
            ASSERT_GE(pq, kCoverD2Weight * d2) << i;
            // The k-d tree's tighter bound for estimators no larger than the sum.
            ASSERT_GE(pq, d2 - 0.5 * std::min(p.radius, q.radius)) << i;
        }
    }
}

TEST(Parse, NamesRoundTrip) {
    AreaEstimator a;
    MergeDistance d;
    EXPECT_TRUE(ParseAreaEstimator("hull", &a));
    EXPECT_EQ(a, AreaEstimator::Hull);
    EXPECT_FALSE(ParseAreaEstimator("max", &a));
    EXPECT_TRUE(ParseMergeDistance("d1", &d));
    EXPECT_EQ(d, MergeDistance::D1);
    EXPECT_TRUE(ParseMergeDistance("cover", &d));
    EXPECT_EQ(d, MergeDistance::Cover);
    EXPECT_STREQ(ToString(d), "cover");
    EXPECT_FALSE(ParseMergeDistance("d3", &d));
}

}  // namespace
}  // namespace sphocc
