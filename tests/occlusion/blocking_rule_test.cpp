// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Analytic cases of the occluder cone test (paper section 2) and its agreement with exact
// segment-sphere intersection.
#include <cmath>
#include <gtest/gtest.h>
#include <vector>

#include <sphocc/math/rng.h>
#include <sphocc/occlusion/blocking_rule.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/occlusion/occluder_set.h>

#include "random_scene.h"

namespace sphocc {
namespace {

// One sphere of radius 1 at distance 5 straight above the origin.
OccluderSet OneSphere(Vec3f centre = {0, 0, 5}, float radius = 1.0f) {
    std::vector<Sphere> s = {{centre, radius}};
    return std::move(OccluderSet::Create(s).value());
}

Vec3f AtAngle(float angle, float distance) {
    return {distance * std::sin(angle), 0.0f, distance * std::cos(angle)};
}

TEST(BlockingRule, LightStraightBehindSphereIsBlocked) {
    OccluderSet set = OneSphere();
    OccluderQuery q(set, {0, 0, 0}, {0, 0, 1});
    EXPECT_TRUE(q.Occluded({0, 0, 10}));
    EXPECT_TRUE(q.Occluded({0, 0, 6.5f}));
}

TEST(BlockingRule, LightJustOutsideTheConeIsNotBlocked) {
    OccluderSet set = OneSphere();
    OccluderQuery q(set, {0, 0, 0}, {0, 0, 1});
    float gamma = std::asin(1.0f / 5.0f);
    EXPECT_TRUE(q.Occluded(AtAngle(gamma - 1e-3f, 10)));
    EXPECT_FALSE(q.Occluded(AtAngle(gamma + 1e-3f, 10)));
    EXPECT_FALSE(q.Occluded(AtAngle(-gamma - 1e-3f, 10)));
}

TEST(BlockingRule, TinyDistantSphereKeepsItsConeWidth) {
    // r/t = 1e-4: cos(gamma) = 1 - 5e-9 is 1 in float; the chord form still resolves the cone.
    OccluderSet set = OneSphere({0, 0, 1000}, 0.1f);
    OccluderQuery q(set, {0, 0, 0}, {0, 0, 1});
    float gamma = 1e-4f;
    EXPECT_TRUE(q.Occluded(AtAngle(gamma * 0.98f, 2000)));
    EXPECT_FALSE(q.Occluded(AtAngle(gamma * 1.02f, 2000)));
}

TEST(BlockingRule, LightInFrontOfTheCentreIsNotBlocked) {
    OccluderSet set = OneSphere();
    OccluderQuery q(set, {0, 0, 0}, {0, 0, 1});
    EXPECT_FALSE(q.Occluded({0, 0, 4.5f}));  // inside the sphere, nearer than the centre
    EXPECT_FALSE(q.Occluded({0, 0, 3.0f}));  // in front of the sphere
    EXPECT_TRUE(q.Occluded({0, 0, 5.0f}));   // exactly at the centre: z >= t
}

TEST(BlockingRule, SphereBehindTheTangentPlaneIsRejected) {
    OccluderSet set = OneSphere({0, 0, -5});
    // The light lies behind the plane too; the paper's rejection still drops the sphere.
    EXPECT_FALSE(OccluderQuery(set, {0, 0, 0}, {0, 0, 1}).Occluded({0, 0, -10}));
    EXPECT_TRUE(OccluderQuery(set, {0, 0, 0}, {0, 0, 0}).Occluded({0, 0, -10}));
    // A sphere straddling the plane is kept.
    OccluderSet straddle = OneSphere({3, 0, -0.5f});
    EXPECT_TRUE(OccluderQuery(straddle, {0, 0, 0}, {0, 0, 1}).Occluded({6, 0, -1}));
}

TEST(BlockingRule, PointInsideSphereBlocksLightsBeyondTheCentre) {
    OccluderSet set = OneSphere();
    OccluderQuery q(set, {0, 0, 4.5f}, {0, 0, 0});
    EXPECT_TRUE(q.Occluded({0, 10, 4.5f}));
    EXPECT_FALSE(q.Occluded({0, 0, 4.7f}));  // nearer than the centre
}

TEST(BlockingRule, DegenerateInputsNeverBlock) {
    OccluderSet zero = OneSphere({0, 0, 5}, 0.0f);
    EXPECT_FALSE(OccluderQuery(zero, {0, 0, 0}, {0, 0, 1}).Occluded({0, 0, 10}));
    OccluderSet set = OneSphere();
    OccluderQuery q(set, {0, 0, 0}, {0, 0, 1});
    EXPECT_FALSE(q.Occluded({0, 0, 0}));  // light at the shading point
    OccluderSet empty = std::move(OccluderSet::Create({}).value());
    EXPECT_FALSE(OccluderQuery(empty, {0, 0, 0}, {0, 0, 1}).Occluded({0, 0, 10}));
}

// Exact (double) segment-sphere intersection.
bool SegmentHitsSphere(Vec3d x, Vec3d y, Vec3d c, double r) {
    Vec3d d = y - x;
    double s = std::clamp(Dot(c - x, d) / Dot(d, d), 0.0, 1.0);
    return LengthSquared(x + d * s - c) <= r * r;
}

TEST(BlockingRule, NeverBlocksWhatTheExactSphereWouldNot) {
    // The cone test with the disk condition only blocks segments that cross the sphere
    // (docs/paper_map.md#cone-test); float rounding may add lights within ~1e-6 t of the
    // silhouette, allowed here.
    Rng rng(11);
    size_t coneBlocked = 0, exactBlocked = 0, both = 0, violations = 0, edge = 0;
    for (int trial = 0; trial < 200000; ++trial) {
        Vec3f c = testing::RandomIn(rng, Vec3f(-1), Vec3f(1));
        float r = 0.002f + 0.3f * rng.Uniform();
        Vec3f x = c + testing::RandomUnit(rng) * (r * (1.01f + 20.0f * rng.Uniform()));
        Vec3f y = x + testing::RandomUnit(rng) * (0.1f + 5.0f * rng.Uniform());
        if (trial % 2 == 0) {
            // Aim near the cone's edge.
            Vec3f u = Normalize(c - x);
            float gamma = std::asin(std::min(1.0f, r / Distance(c, x)));
            y = x + testing::DirectionAtAngle(u, gamma * (0.9f + 0.2f * rng.Uniform()), rng) *
                        (Distance(c, x) * (0.8f + 3.0f * rng.Uniform()));
        }
        SphereTerms s = DeriveSphere(x, c.x, c.y, c.z, r);
        LightTerms l = DeriveLight(x, y);
        bool cone = ConeBlocks(s, l);
        bool exact = SegmentHitsSphere(Vec3d(x), Vec3d(y), Vec3d(c), r);
        coneBlocked += cone;
        exactBlocked += exact;
        both += cone && exact;
        if (cone && !exact) {
            double t = Distance(Vec3d(c), Vec3d(x));
            if (SegmentHitsSphere(Vec3d(x), Vec3d(y), Vec3d(c), r + 1e-6 * t)) {
                ++edge;
            } else {
                ++violations;
            }
        }
    }
    EXPECT_EQ(violations, 0u);
    EXPECT_LT(edge, coneBlocked / 1000 + 1);
    // The disk misses the lights inside the sphere nearer than its centre, and nothing else.
    double agreement = double(both) / double(exactBlocked);
    EXPECT_GT(agreement, 0.7);
    EXPECT_GT(coneBlocked, 20000u);
    RecordProperty("cone_blocked", int(coneBlocked));
    RecordProperty("exact_blocked", int(exactBlocked));
    RecordProperty("float_edge_cases", int(edge));
}

TEST(BlockingRule, ConeAndExactAgreeForLightsFarBeyondTheSphere) {
    // When the light is far beyond the sphere, the cone is the sphere's exact shadow.
    Rng rng(12);
    size_t disagree = 0, n = 100000;
    for (size_t trial = 0; trial < n; ++trial) {
        Vec3f c = testing::RandomIn(rng, Vec3f(-1), Vec3f(1));
        float r = 0.01f + 0.2f * rng.Uniform();
        Vec3f x = c + testing::RandomUnit(rng) * (r * (1.5f + 10.0f * rng.Uniform()));
        float t = Distance(c, x);
        Vec3f u = Normalize(c - x);
        float gamma = std::asin(r / t);
        Vec3f y = x + testing::DirectionAtAngle(u, gamma * 2.0f * rng.Uniform(), rng) *
                          (t + 2 * r + 3.0f);
        bool cone = ConeBlocks(DeriveSphere(x, c.x, c.y, c.z, r), DeriveLight(x, y));
        bool exact = SegmentHitsSphere(Vec3d(x), Vec3d(y), Vec3d(c), r);
        disagree += cone != exact;
    }
    EXPECT_LT(double(disagree) / double(n), 1e-3);
}

}  // namespace
}  // namespace sphocc
