// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// OccluderQuery: analytic cases through every search and batch path, Linear == Tree ==
// OccludedReference on random scenes, the self-shadow policies (paper section 4.2) and soft
// transmittance.
#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <string>
#include <vector>

#include <sphocc/math/rng.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/occlusion/occluder_set.h>

#include "random_scene.h"

namespace sphocc {
namespace {

OccluderSet MakeSet(const std::vector<Sphere>& spheres, const std::vector<uint32_t>& ids = {}) {
    auto set = OccluderSet::Create(spheres, ids);
    EXPECT_TRUE(set.ok());
    return std::move(set.value());
}

// Answers of one query through every path: the reference, Linear and Tree, each one light at a
// time and as one batch. Fails the test when they differ; returns the reference answers.
std::vector<uint8_t> AllPaths(const OccluderSet& set, Vec3f x, Vec3f n, QueryOptions o,
                              const std::vector<Vec3f>& lights, const std::string& what) {
    std::vector<uint8_t> expect(lights.size());
    for (size_t i = 0; i < lights.size(); ++i) {
        expect[i] = OccludedReference(set, x, n, o, lights[i]) ? 1 : 0;
    }
    for (OccluderSearch search :
         {OccluderSearch::Linear, OccluderSearch::Tree, OccluderSearch::Auto}) {
        o.search = search;
        OccluderQuery q(set, x, n, o);
        std::vector<uint8_t> batch(lights.size(), 9);
        q.Occluded(lights, batch);
        for (size_t i = 0; i < lights.size(); ++i) {
            EXPECT_EQ(batch[i], expect[i]) << what << ": batch, search "
                                           << (search == OccluderSearch::Tree ? "tree" : "linear")
                                           << ", light " << i << " of " << lights.size();
            EXPECT_EQ(q.Occluded(lights[i]) ? 1 : 0, expect[i])
                << what << ": single light " << i << ", search "
                << (search == OccluderSearch::Tree ? "tree" : "linear");
        }
    }
    return expect;
}

// A batch that repeats one light among degenerate ones (at x itself, never blocked), so the SIMD
// paths see it in a full vector; returns the answer for that light.
// Two batch sizes: 37 lights (Tree culls per light vector) and 101 (Tree buckets the lights by
// cone, BucketTreeBatch).
bool Batched(const OccluderSet& set, Vec3f x, Vec3f n, Vec3f y, QueryOptions o = {}) {
    bool answer = false;
    for (int size : {37, 101}) {
        std::vector<Vec3f> lights;
        for (int i = 0; i < size; ++i) lights.push_back(i % 5 == 2 ? y : x);
        std::vector<uint8_t> r = AllPaths(set, x, n, o, lights, "batched");
        for (int i = 0; i < size; ++i) {
            EXPECT_EQ(r[i], i % 5 == 2 ? r[2] : 0);  // the light at x itself is degenerate
        }
        if (size == 37) answer = r[2] != 0;
        EXPECT_EQ(r[2] != 0, answer) << "batch size " << size;
    }
    return answer;
}

Vec3f AtAngle(float angle, float distance) {
    return {distance * std::sin(angle), 0.0f, distance * std::cos(angle)};
}

TEST(OccluderQuery, AnalyticCasesInEveryPath) {
    OccluderSet set = MakeSet({{{0, 0, 5}, 1.0f}});
    Vec3f x(0, 0, 0), n(0, 0, 1);
    float gamma = std::asin(1.0f / 5.0f);
    EXPECT_TRUE(Batched(set, x, n, {0, 0, 10}));                    // straight behind
    EXPECT_TRUE(Batched(set, x, n, AtAngle(gamma * 0.999f, 10)));   // just inside the cone
    EXPECT_FALSE(Batched(set, x, n, AtAngle(gamma * 1.001f, 10)));  // just outside
    EXPECT_FALSE(Batched(set, x, n, {0, 0, 4.9f}));  // inside the sphere, in front of the centre
    EXPECT_TRUE(Batched(set, x, n, {0, 0, 5.0f}));   // at the centre: z >= t
    // Behind the tangent plane: rejected even though the light lies behind it too.
    OccluderSet below = MakeSet({{{0, 0, -5}, 1.0f}});
    EXPECT_FALSE(Batched(below, x, n, {0, 0, -10}));
    EXPECT_TRUE(Batched(below, x, Vec3f(0.0f), {0, 0, -10}));  // n = 0: no rejection
    // x inside a sphere: every light at least as far as the centre is blocked.
    EXPECT_TRUE(Batched(set, {0.3f, 0, 4.5f}, Vec3f(0.0f), {0, 10, 4.5f}));
    EXPECT_TRUE(Batched(set, {0.3f, 0, 4.5f}, Vec3f(0.0f), {-3, 0, 6}));
    EXPECT_FALSE(Batched(set, {0.3f, 0, 4.5f}, Vec3f(0.0f), {0.3f, 0, 4.6f}));
}

// Random scenes: spheres in the unit cube; shading points on a floor below them, on random
// surfaces and inside spheres; lights on an area light above (coherent vectors), random, and
// aimed at cone edges so that rounding decides.
struct Scene {
    std::vector<Sphere> spheres;
    std::vector<uint32_t> ids;
};

Scene RandomScene(Rng& rng, size_t nSpheres, float rMin, float rMax) {
    Scene s;
    s.spheres = testing::RandomSpheres(rng, nSpheres, rMin, rMax);
    for (size_t i = 0; i < nSpheres; ++i) s.ids.push_back(uint32_t(i % 4));
    return s;
}

std::vector<Vec3f> RandomLights(Rng& rng, const std::vector<Sphere>& spheres, Vec3f x,
                                size_t nLights, int kind) {
    std::vector<Vec3f> lights;
    // Area light patch, stratified in 4 x 4 blocks so that each vector of 16 is close together.
    Vec3f corner = testing::RandomIn(rng, Vec3f(-1, -1, 1.4f), Vec3f(1.5f, 1.5f, 1.6f));
    for (size_t i = 0; i < nLights; ++i) {
        Vec3f y;
        if (kind == 0) {
            size_t block = i / 16, cell = i % 16;
            float gx = float((block % 4) * 4 + cell % 4), gy = float((block / 4) * 4 + cell / 4);
            y = corner + Vec3f((gx + rng.Uniform()) * 0.05f, (gy + rng.Uniform()) * 0.05f, 0);
        } else if (kind == 3 && i % 16 != 0) {
            // Each vector of 16 repeats its first light, so the per-vector culls are as tight as
            // the cone test itself.
            y = lights[i - i % 16];
        } else if (kind == 1 || spheres.empty()) {
            y = testing::RandomIn(rng, Vec3f(-1), Vec3f(2));
        } else {
            const Sphere& s = spheres[rng.UniformInt(uint32_t(spheres.size()))];
            float t = Distance(s.centre, x);
            if (t <= s.radius) {
                y = s.centre;
            } else {
                Vec3f u = (s.centre - x) / t;
                float gamma = std::asin(s.radius / t);
                float angle = gamma * (1.0f + 1e-3f * (rng.Uniform() - 0.5f));
                float dist = rng.Uniform() < 0.3f ? t * (1.0f + 1e-4f * (rng.Uniform() - 0.5f))
                                                  : t * (1.0f + 2.0f * rng.Uniform());
                y = x + testing::DirectionAtAngle(u, angle, rng) * dist;
            }
        }
        if (i % 53 == 7 && kind != 3) y = x;  // degenerate
        lights.push_back(y);
    }
    return lights;
}

void CheckRandomScenes(size_t nSpheres, int nPoints, uint64_t seed) {
    Rng rng(seed, nSpheres);
    Scene scene = RandomScene(rng, nSpheres, 0.3f / std::sqrt(float(nSpheres)),
                              1.5f / std::sqrt(float(nSpheres)));
    OccluderSet set = MakeSet(scene.spheres, scene.ids);
    size_t blocked = 0, total = 0;
    // 128 and 700 lights take Tree's bucketed path (700: as many as the demo's VPL batches).
    const size_t batchSizes[] = {1, 5, 16, 37, 128, 700};
    for (int p = 0; p < nPoints; ++p) {
        Vec3f x, n;
        switch (p % 4) {
            case 0:
                x = testing::RandomIn(rng, Vec3f(-0.5f, -0.5f, -0.3f), Vec3f(1.5f, 1.5f, -0.3f));
                n = {0, 0, 1};
                break;
            case 1:
                x = testing::RandomIn(rng, Vec3f(0), Vec3f(1));
                n = testing::RandomUnit(rng);
                break;
            case 2: {  // on or inside a sphere
                const Sphere& s = scene.spheres[rng.UniformInt(uint32_t(nSpheres))];
                Vec3f d = testing::RandomUnit(rng);
                x = s.centre + d * (s.radius * (p % 8 == 2 ? 0.5f : 1.0f));
                n = d;
                break;
            }
            default:
                x = testing::RandomIn(rng, Vec3f(0), Vec3f(1));
                n = Vec3f(0.0f);
        }
        QueryOptions o;
        o.selfShadow = SelfShadow((p / 4) % 3);
        o.object = uint32_t(p % 5);
        size_t nl = batchSizes[p % 6];
        std::vector<Vec3f> lights = RandomLights(rng, scene.spheres, x, nl, (p + p / 4) % 4);
        std::vector<uint8_t> r =
            AllPaths(set, x, n, o, lights,
                     std::to_string(nSpheres) + " spheres, point " + std::to_string(p));
        // Soft occlusion agrees with the hard test where they must: a blocked light is at least
        // half covered, a fully covered one is blocked.
        OccluderQuery soft(set, x, n, o);
        std::vector<float> tr(lights.size());
        soft.Transmittance(lights, tr);
        for (size_t i = 0; i < lights.size(); ++i) {
            EXPECT_TRUE(!r[i] || tr[i] <= 0.5f + 1e-6f) << "point " << p << " light " << i;
            EXPECT_TRUE(tr[i] != 0.0f || r[i]) << "point " << p << " light " << i;
            EXPECT_GE(tr[i], 0.0f);
            EXPECT_LE(tr[i], 1.0f);
        }
        if (::testing::Test::HasFailure()) return;
        for (uint8_t b : r) blocked += b;
        total += r.size();
    }
    EXPECT_GT(blocked, total / 20) << "the workload must block some lights";
    EXPECT_LT(blocked, total * 19 / 20) << "and leave some unblocked";
}

// CountNearLights counts what IsNearLight calls near, at the active instruction set (this test
// also runs under SPHOCC_ISA=avx2 and scalar): lights on both sides of the limit, on it, NaN.
TEST(OccluderQuery, CountNearLightsCountsWhatIsNearLightSays) {
    Rng rng(4);
    const Vec3f org(0.3f, -0.2f, 1.1f);
    const float eps = 1e-3f, limit2 = NearLightLimit2(eps);
    std::vector<Vec3f> lights;
    for (int k = 0; k < 333; ++k) {
        const Vec3f d(rng.Uniform() - 0.5f, rng.Uniform() - 0.5f, rng.Uniform() - 0.5f);
        const float len = k % 3 == 0 ? 2 * eps : (k % 3 == 1 ? 1.9f : 2.1f) * eps;
        lights.push_back(org + d * (len / Length(d)));
    }
    lights.push_back(Vec3f(std::nanf("")));
    lights.push_back(org);
    size_t want = 0;
    for (const Vec3f& y : lights) want += IsNearLight(y, org, limit2);
    EXPECT_GT(want, lights.size() / 4);
    EXPECT_LT(want, lights.size());
    EXPECT_EQ(OccluderQuery::CountNearLights(lights, org, limit2), want);
    for (size_t n : {size_t(0), size_t(1), size_t(17)}) {
        size_t part = 0;
        for (size_t j = 0; j < n; ++j) part += IsNearLight(lights[j], org, limit2);
        EXPECT_EQ(OccluderQuery::CountNearLights(std::span(lights).first(n), org, limit2), part);
    }
}

TEST(OccluderQuery, TreeAndLinearMatchReferenceFewSpheres) { CheckRandomScenes(10, 300, 1); }
TEST(OccluderQuery, TreeAndLinearMatchReference100Spheres) { CheckRandomScenes(100, 300, 2); }
TEST(OccluderQuery, TreeAndLinearMatchReferenceManySpheres) { CheckRandomScenes(3000, 60, 3); }

TEST(OccluderQuery, TreeTestsFewerSpheresOnLargeSets) {
    // Not a timing: the hierarchy and cone culls must cut the number of sphere-light tests.
    Rng rng(9);
    Scene scene = RandomScene(rng, 2000, 0.003f, 0.02f);
    OccluderSet set = MakeSet(scene.spheres);
    QueryOptions linear, tree;
    linear.search = OccluderSearch::Linear;
    tree.search = OccluderSearch::Tree;
    OccluderQuery ql, qt;
    std::vector<uint8_t> bl(256), bt(256);
    for (int p = 0; p < 20; ++p) {
        Vec3f x = testing::RandomIn(rng, Vec3f(-0.5f, -0.5f, -0.3f), Vec3f(1.5f, 1.5f, -0.3f));
        std::vector<Vec3f> lights = RandomLights(rng, scene.spheres, x, 256, 0);
        ql.Reset(set, x, {0, 0, 1}, linear);
        qt.Reset(set, x, {0, 0, 1}, tree);
        ql.Occluded(lights, bl);
        qt.Occluded(lights, bt);
        EXPECT_EQ(bl, bt);
    }
    EXPECT_LT(qt.Tests() * 4, ql.Tests());
}

TEST(OccluderQuery, BucketedTreeKeepsLightsOnTheConeEdge) {
    // A lone sphere is its own cluster, so the cluster and group cones are as tight as the
    // sphere's cone: lights within 2e-4 (relative) of the cone's edge, both sides, must get the
    // linear scan's answers in a batch large enough for BucketTreeBatch.
    for (float r : {0.5f, 0.01f}) {
        OccluderSet set = MakeSet({{{0.3f, -0.2f, 2.0f}, r}});
        Rng rng(21, uint64_t(r * 1000));
        const Vec3f x(0.05f, 0.1f, -0.1f);
        const Vec3f c(0.3f, -0.2f, 2.0f);
        const float t = Distance(c, x);
        const Vec3f u = (c - x) / t;
        const float gamma = std::asin(r / t);
        std::vector<Vec3f> lights(700);
        for (Vec3f& y : lights) {
            float angle = gamma * (1.0f + 4e-4f * (rng.Uniform() - 0.5f));
            y = x + testing::DirectionAtAngle(u, angle, rng) * (t * (1.0f + rng.Uniform()));
        }
        std::vector<uint8_t> r1 = AllPaths(set, x, {0, 0, 1}, {}, lights, "cone edge");
        size_t blocked = 0;
        for (uint8_t b : r1) blocked += b;
        EXPECT_GT(blocked, 100u);
        EXPECT_LT(blocked, 600u);
    }
}

TEST(OccluderQuery, TreeTestsFewerSpheresOnWideBatches) {
    // Not a timing: lights in every direction (as VPLs spread over a scene, in no particular
    // order) cull badly per light vector; bucketing them by cone must still cut the tests to a
    // fraction, with the same answers as the linear scan.
    for (size_t nSpheres : {100, 1000}) {
        Rng rng(11, nSpheres);
        Scene scene = RandomScene(rng, nSpheres, 0.3f / std::sqrt(float(nSpheres)),
                                  1.0f / std::sqrt(float(nSpheres)));
        OccluderSet set = MakeSet(scene.spheres);
        QueryOptions linear, tree;
        linear.search = OccluderSearch::Linear;
        tree.search = OccluderSearch::Tree;
        OccluderQuery ql, qt;
        size_t blocked = 0;
        for (int p = 0; p < 10; ++p) {
            // Points around the sphere cloud, lights spread over a large box around both.
            Vec3f x = testing::RandomIn(rng, Vec3f(-1.0f), Vec3f(2.0f));
            std::vector<Vec3f> lights(900);
            for (Vec3f& y : lights) y = testing::RandomIn(rng, Vec3f(-3.0f), Vec3f(4.0f));
            std::vector<uint8_t> bl(lights.size()), bt(lights.size());
            ql.Reset(set, x, {0, 0, 0}, linear);
            qt.Reset(set, x, {0, 0, 0}, tree);
            ql.Occluded(lights, bl);
            qt.Occluded(lights, bt);
            ASSERT_EQ(bl, bt) << nSpheres << " spheres, point " << p;
            for (uint8_t b : bl) blocked += b;
        }
        EXPECT_GT(blocked, 100u) << "the workload must block some lights";
        EXPECT_LT(qt.Tests() * 3, ql.Tests()) << nSpheres << " spheres";
    }
}

TEST(OccluderQuery, ResetReusesBuffersAcrossSetsAndPoints) {
    Rng rng(4);
    Scene big = RandomScene(rng, 500, 0.01f, 0.05f), small = RandomScene(rng, 7, 0.1f, 0.3f);
    OccluderSet a = MakeSet(big.spheres), b = MakeSet(small.spheres);
    for (OccluderSearch search : {OccluderSearch::Linear, OccluderSearch::Tree}) {
        QueryOptions o;
        o.search = search;
        OccluderQuery reused;
        for (int p = 0; p < 40; ++p) {
            const OccluderSet& set = p % 2 ? a : b;
            Vec3f x = testing::RandomIn(rng, Vec3f(0), Vec3f(1));
            std::vector<Vec3f> lights =
                RandomLights(rng, p % 2 ? big.spheres : small.spheres, x, 20 + p * 3, p % 3);
            reused.Reset(set, x, Vec3f(0.0f), o);
            OccluderQuery fresh(set, x, Vec3f(0.0f), o);
            std::vector<uint8_t> r1(lights.size()), r2(lights.size());
            reused.Occluded(lights, r1);
            fresh.Occluded(lights, r2);
            EXPECT_EQ(r1, r2);
        }
    }
}

TEST(OccluderQuery, AutoPicksTreeFromTheMeasuredCount) {
    EXPECT_EQ(ResolveSearch(OccluderSearch::Auto, kAutoTreeMinSpheres - 1), OccluderSearch::Linear);
    EXPECT_EQ(ResolveSearch(OccluderSearch::Auto, kAutoTreeMinSpheres), OccluderSearch::Tree);
    EXPECT_EQ(ResolveSearch(OccluderSearch::Linear, 100000), OccluderSearch::Linear);
    EXPECT_EQ(ResolveSearch(OccluderSearch::Tree, 1), OccluderSearch::Tree);
}

// Section 4.2. x lies on the surface of sphere A (object 7) with its outward normal, so A
// contains x and, tested, blocks every light beyond its centre: the self-shadowing artefact.
// Sphere C (object 9, t = 1.5 r) also blocks the light straight up; sphere B (object 9) is far
// (t > 2 r) and blocks a second light.
TEST(OccluderQuery, SelfShadowPolicies) {
    OccluderSet set =
        MakeSet({{{0, 0, 0}, 1.0f}, {{1, 0, 1.5f}, 1.0f}, {{1, 0, 5}, 0.5f}}, {7, 9, 9});
    OccluderSet onlyA = MakeSet({{{0, 0, 0}, 1.0f}}, {7});
    Vec3f x(1, 0, 0), n(1, 0, 0);
    Vec3f up(1, 0, 3), far(1, 0, 10), side(1, 3, 0.5f);
    auto with = [](SelfShadow mode, uint32_t object) {
        QueryOptions o;
        o.selfShadow = mode;
        o.object = object;
        return o;
    };
    // None: A alone blocks everything at least 1 away (side), C and B block up and far.
    EXPECT_TRUE(Batched(onlyA, x, n, side, with(SelfShadow::None, 7)));
    EXPECT_TRUE(Batched(set, x, n, up, with(SelfShadow::None, 7)));
    EXPECT_TRUE(Batched(set, x, n, far, with(SelfShadow::None, 7)));
    // ExcludeObject: A's own object is skipped; another object's spheres still count.
    EXPECT_FALSE(Batched(onlyA, x, n, side, with(SelfShadow::ExcludeObject, 7)));
    EXPECT_TRUE(Batched(onlyA, x, n, side, with(SelfShadow::ExcludeObject, 9)));
    EXPECT_TRUE(Batched(set, x, n, up, with(SelfShadow::ExcludeObject, 7)));   // by C
    EXPECT_TRUE(Batched(set, x, n, up, with(SelfShadow::ExcludeObject, 9)));   // by A
    EXPECT_TRUE(Batched(set, x, n, far, with(SelfShadow::ExcludeObject, 7)));  // by B
    EXPECT_TRUE(Batched(set, x, n, far, with(SelfShadow::ExcludeObject, 9)));  // by A
    OccluderSet onlyC = MakeSet({{{1, 0, 1.5f}, 1.0f}}, {9});
    EXPECT_FALSE(Batched(onlyC, x, n, up, with(SelfShadow::ExcludeObject, 9)));
    // DoubleRadius: the query object's spheres nearer than 2 r are skipped (A at t = r, C at
    // t = 1.5 r), other objects' spheres are tested as under None; with no object named, every
    // near sphere is skipped. B (t > 2 r) is always kept.
    EXPECT_FALSE(Batched(onlyA, x, n, side, with(SelfShadow::DoubleRadius, 7)));
    EXPECT_TRUE(Batched(onlyA, x, n, side, with(SelfShadow::DoubleRadius, 9)));
    EXPECT_FALSE(Batched(onlyA, x, n, side, with(SelfShadow::DoubleRadius, kNoObject)));
    EXPECT_FALSE(Batched(onlyC, x, n, up, with(SelfShadow::DoubleRadius, 9)));
    EXPECT_TRUE(Batched(onlyC, x, n, up, with(SelfShadow::DoubleRadius, 7)));
    EXPECT_TRUE(Batched(set, x, n, up, with(SelfShadow::DoubleRadius, 7)));  // by C
    EXPECT_TRUE(Batched(set, x, n, up, with(SelfShadow::DoubleRadius, 9)));  // by A
    EXPECT_FALSE(Batched(set, x, n, up, with(SelfShadow::DoubleRadius, kNoObject)));
    EXPECT_TRUE(Batched(set, x, n, far, with(SelfShadow::DoubleRadius, kNoObject)));
    // Exactly at t = 2 r the sphere is kept (the skip is t < 2 r).
    OccluderSet atTwo = MakeSet({{{1, 0, 2}, 1.0f}});
    EXPECT_TRUE(Batched(atTwo, x, n, up, with(SelfShadow::DoubleRadius, kNoObject)));
}

TEST(OccluderQuery, TransmittanceLimitsAndMonotone) {
    OccluderSet set = MakeSet({{{0, 0, 5}, 1.0f}});
    Vec3f x(0, 0, 0), n(0, 0, 1);
    float gamma = std::asin(1.0f / 5.0f);
    for (float softness : {0.1f, 0.25f, 0.6f}) {
        QueryOptions o;
        o.softness = softness;
        OccluderQuery q(set, x, n, o);
        EXPECT_EQ(q.Transmittance({0, 0, 10}), 0.0f);                 // deep inside the cone
        EXPECT_EQ(q.Transmittance(AtAngle(gamma * 0.3f, 10)), 0.0f);  // still deep
        EXPECT_EQ(q.Transmittance(AtAngle(gamma * 3.0f, 10)), 1.0f);  // far outside
        EXPECT_EQ(q.Transmittance({0, 0, 4.0f}), 1.0f);               // in front of the centre
        float previous = 0.0f;
        for (int i = 0; i <= 200; ++i) {
            float value = q.Transmittance(AtAngle(gamma * 2.0f * float(i) / 200.0f, 10));
            EXPECT_GE(value, previous) << "softness " << softness << " step " << i;
            EXPECT_GE(value, 0.0f);
            EXPECT_LE(value, 1.0f);
            previous = value;
        }
        // At the hard edge, half covered.
        EXPECT_NEAR(q.Transmittance(AtAngle(gamma, 10)), 0.5f, 0.02f);
    }
    // Two overlapping spheres multiply; the batch form agrees with the single form.
    OccluderSet two = MakeSet({{{0, 0, 5}, 1.0f}, {{0, 0, 7}, 1.4f}});
    OccluderQuery q(two, x, n);
    std::vector<Vec3f> lights;
    for (int i = 0; i < 50; ++i) lights.push_back(AtAngle(gamma * 0.05f * float(i), 10));
    std::vector<float> batch(lights.size());
    q.Transmittance(lights, batch);
    OccluderQuery q1(set, x, n);
    for (size_t i = 0; i < lights.size(); ++i) {
        EXPECT_EQ(batch[i], q.Transmittance(lights[i]));
        EXPECT_LE(batch[i], q1.Transmittance(lights[i]));
    }
}

}  // namespace
}  // namespace sphocc
