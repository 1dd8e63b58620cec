// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// TriangleOccluder (src/sphocc/visibility/triangle_occluder.h): the small meshes' segment test
// against a brute force in double precision and against Embree rays, its contract's edges
// (entries already set, near lights, NaN, short segments), and answers that do not depend on
// how the lights are batched.
#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <vector>

#include <sphocc/exact/exact_scene.h>
#include <sphocc/math/rng.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/visibility/triangle_occluder.h>

namespace sphocc {
namespace {

// The segment org + t (y - org), 0 <= t <= 1 - eps / |y - org|, against every triangle in
// double precision: +1 a hit with every barycentric and t at least `delta` inside its range, 0 a
// miss by more than delta for every triangle, -1 too close to call (an edge, a corner, an end).
int BruteForce(const std::vector<const TriangleMesh*>& meshes, const Vec3f& org, const Vec3f& y,
               float eps, double delta) {
    const double ox = org.x, oy = org.y, oz = org.z;
    const double dx = double(y.x) - ox, dy = double(y.y) - oy, dz = double(y.z) - oz;
    const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double tfar = 1.0 - double(eps) / len;
    bool unsure = false;
    for (const TriangleMesh* m : meshes) {
        for (const auto& tri : m->triangles) {
            const Vec3f a = m->positions[tri[0]], b = m->positions[tri[1]],
                        c = m->positions[tri[2]];
            const double e1[3] = {double(b.x) - a.x, double(b.y) - a.y, double(b.z) - a.z};
            const double e2[3] = {double(c.x) - a.x, double(c.y) - a.y, double(c.z) - a.z};
            const double s[3] = {ox - a.x, oy - a.y, oz - a.z};
            const double d[3] = {dx, dy, dz};
            auto cross = [](const double* p, const double* q, double* r) {
                r[0] = p[1] * q[2] - p[2] * q[1];
                r[1] = p[2] * q[0] - p[0] * q[2];
                r[2] = p[0] * q[1] - p[1] * q[0];
            };
            auto dot = [](const double* p, const double* q) {
                return p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
            };
            double pv[3], qv[3];
            cross(d, e2, pv);
            const double det = dot(e1, pv);
            if (std::abs(det) < 1e-12 * len) continue;  // parallel: no crossing of interest
            cross(s, e1, qv);
            const double u = dot(s, pv) / det, v = dot(d, qv) / det, t = dot(e2, qv) / det;
            const double inside = std::min({u, v, 1.0 - u - v});
            const double along = std::min(t, tfar - t);
            if (inside > delta && along > delta) return 1;
            if (inside > -delta && along > -delta) unsure = true;
        }
    }
    return unsure ? -1 : 0;
}

// A scene of small meshes: a rotated, stretched cube, a low UV sphere, 40 random triangles, and
// a UV sphere of 960 triangles (30 groups of TriangleOccluder::kGroupTriangles).
std::vector<TriangleMesh> Meshes() {
    std::vector<TriangleMesh> m;
    Transform t;
    t.scale = Vec3f(1.2f, 0.5f, 0.8f);
    t.rotateDeg = Vec3f(20, 35, -10);
    t.translate = Vec3f(-1.0f, 0.2f, 0.3f);
    m.push_back(Cube(1));
    ApplyTransform(m.back(), t);
    m.push_back(UvSphere(4, 6));
    Transform ts;
    ts.scale = Vec3f(0.6f);
    ts.translate = Vec3f(1.2f, -0.3f, 0.0f);
    ApplyTransform(m.back(), ts);
    TriangleMesh soup;
    Rng rng(17);
    for (int k = 0; k < 40; ++k) {
        const Vec3f c(3 * rng.Uniform() - 1.5f, 3 * rng.Uniform() - 1.5f, 3 * rng.Uniform() - 1.5f);
        for (int v = 0; v < 3; ++v) {
            soup.positions.push_back(c + Vec3f(0.6f * rng.Uniform() - 0.3f,
                                               0.6f * rng.Uniform() - 0.3f,
                                               0.6f * rng.Uniform() - 0.3f));
        }
        soup.triangles.push_back({uint32_t(3 * k), uint32_t(3 * k + 1), uint32_t(3 * k + 2)});
    }
    m.push_back(std::move(soup));
    m.push_back(UvSphere(16, 32));
    Transform tb;
    tb.scale = Vec3f(0.5f);
    tb.translate = Vec3f(0.2f, 1.1f, -0.9f);
    ApplyTransform(m.back(), tb);
    return m;
}

struct Segments {
    Vec3f org;
    std::vector<Vec3f> lights;
};

// Per origin, 200 lights: random points of a box around the meshes, a few far away.
std::vector<Segments> RandomSegments(uint64_t seed, int origins) {
    Rng rng(seed);
    auto point = [&](float s) {
        return Vec3f(s * (2 * rng.Uniform() - 1), s * (2 * rng.Uniform() - 1),
                     s * (2 * rng.Uniform() - 1));
    };
    std::vector<Segments> out;
    for (int o = 0; o < origins; ++o) {
        Segments s;
        s.org = point(3.0f);
        for (int k = 0; k < 200; ++k) s.lights.push_back(k % 50 == 7 ? point(40.0f) : point(3.0f));
        out.push_back(std::move(s));
    }
    return out;
}

TEST(TriangleOccluder, MatchesADoubleBruteForceAwayFromEdges) {
    const std::vector<TriangleMesh> meshes = Meshes();
    std::vector<const TriangleMesh*> ptrs;
    size_t triangles = 0;
    for (const TriangleMesh& m : meshes) {
        ptrs.push_back(&m);
        triangles += m.NumTriangles();
    }
    const TriangleOccluder occ = TriangleOccluder::Build(ptrs);
    EXPECT_EQ(occ.NumTriangles(), triangles);
    EXPECT_GE(occ.NumGroups(), 34u);  // 1 + 2 + 2 + the big sphere's 30
    const float eps = 1e-4f;
    size_t hits = 0, misses = 0, unsure = 0;
    for (const Segments& s : RandomSegments(3, 60)) {
        std::vector<uint8_t> blocked(s.lights.size(), 0);
        const uint64_t tested = occ.Occluded(s.org, eps, s.lights, blocked, NearLightLimit2(eps));
        EXPECT_EQ(tested, s.lights.size());
        for (size_t j = 0; j < s.lights.size(); ++j) {
            const int truth = BruteForce(ptrs, s.org, s.lights[j], eps, 1e-4);
            if (truth < 0) {
                ++unsure;
                continue;
            }
            (truth ? hits : misses)++;
            ASSERT_EQ(int(blocked[j]), truth)
                << "origin " << s.org.x << " " << s.org.y << " " << s.org.z << ", light " << j;
        }
    }
    // Both answers occur often, and few segments are too close to call.
    EXPECT_GT(hits, 1000u);
    EXPECT_GT(misses, 2000u);
    EXPECT_LT(unsure, (hits + misses) / 100);
}

TEST(TriangleOccluder, AgreesWithEmbreeRays) {
    const std::vector<TriangleMesh> meshes = Meshes();
    std::vector<const TriangleMesh*> ptrs;
    for (const TriangleMesh& m : meshes) ptrs.push_back(&m);
    const TriangleOccluder occ = TriangleOccluder::Build(ptrs);
    auto embree = ExactScene::Build(ptrs);
    ASSERT_TRUE(embree.ok()) << embree.error().Message();
    const float eps = 1e-4f;
    size_t total = 0, differ = 0, hits = 0;
    for (const Segments& s : RandomSegments(11, 60)) {
        std::vector<uint8_t> blocked(s.lights.size(), 0), rays(s.lights.size(), 0);
        occ.Occluded(s.org, eps, s.lights, blocked, NearLightLimit2(eps));
        std::vector<Vec3f> dirs;
        std::vector<float> tfar;
        for (const Vec3f& y : s.lights) {
            dirs.push_back(y - s.org);
            tfar.push_back(1.0f - eps / Length(y - s.org));
        }
        embree->OccludedBatch(s.org, dirs, tfar, 0.0f, rays);
        for (size_t j = 0; j < s.lights.size(); ++j) {
            ++total;
            hits += rays[j];
            differ += blocked[j] != rays[j];
        }
    }
    EXPECT_GT(hits, total / 10);
    // Only segments through an edge or a corner may differ (each test rounds its own way).
    EXPECT_LE(differ, total / 2000) << differ << " of " << total;
}

TEST(TriangleOccluder, KeepsSetEntriesAndNeverBlocksNearOrNanLights) {
    TriangleMesh wall = Quad();  // y = 0, [-0.5, 0.5]^2
    const TriangleMesh* p = &wall;
    const TriangleOccluder occ = TriangleOccluder::Build(std::span(&p, 1));
    const float eps = 1e-3f;
    const Vec3f org(0.1f, -1.0f, 0.1f);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<Vec3f> lights = {
        {0.0f, 1.0f, 0.0f},         // through the wall: blocked
        {0.0f, 1.0f, 0.0f},         // the same, already 1: stays
        {0.0f, 1.0f, 0.0f},         // the same, another value: left as it is
        {3.0f, 1.0f, 0.0f},         // beside the wall
        {0.1f, -1.0f + eps, 0.1f},  // within 2 eps of the origin: never blocked
        {nan, 1.0f, 0.0f},          // NaN: never blocked
        {0.1f, -0.5f * eps, 0.1f},  // ends before the wall (the far end pulled back by eps)
        {0.1f, 0.5f * eps, 0.1f}};  // ends within eps past the wall: pulled back, unblocked
    std::vector<uint8_t> blocked = {0, 1, 7, 0, 0, 0, 0, 0};
    occ.Occluded(org, eps, lights, blocked, NearLightLimit2(eps));
    EXPECT_EQ(blocked, (std::vector<uint8_t>{1, 1, 7, 0, 0, 0, 0, 0}));
    // The far end pulled back by eps: a light 3 eps past the wall is blocked.
    std::vector<Vec3f> past = {{0.1f, 3.0f * eps, 0.1f}};
    std::vector<uint8_t> b(1, 0);
    occ.Occluded(org, eps, past, b, NearLightLimit2(eps));
    EXPECT_EQ(b[0], 1);
    // An origin on the wall itself (t = 0, the plane holds it): blocked towards either side,
    // as t = 0 is in [0, tfar]; beside the wall in its plane, nothing is.
    const std::vector<Vec3f> sides = {{0.2f, 1.0f, 0.3f}, {-0.2f, -1.0f, 0.1f}};
    std::vector<uint8_t> on(2, 0), beside(2, 0);
    occ.Occluded(Vec3f(0.1f, 0.0f, 0.1f), eps, sides, on, NearLightLimit2(eps));
    EXPECT_EQ(on, (std::vector<uint8_t>{1, 1}));
    occ.Occluded(Vec3f(2.0f, 0.0f, 0.1f), eps, sides, beside, NearLightLimit2(eps));
    EXPECT_EQ(beside, (std::vector<uint8_t>{0, 0}));
    // An empty occluder blocks nothing and tests nothing.
    const TriangleOccluder none = TriangleOccluder::Build({});
    EXPECT_TRUE(none.Empty());
    b[0] = 0;
    EXPECT_EQ(none.Occluded(org, eps, past, b, NearLightLimit2(eps)), 0u);
    EXPECT_EQ(b[0], 0);
}

TEST(TriangleOccluder, AnswersDoNotDependOnTheBatch) {
    const std::vector<TriangleMesh> meshes = Meshes();
    std::vector<const TriangleMesh*> ptrs;
    for (const TriangleMesh& m : meshes) ptrs.push_back(&m);
    const TriangleOccluder occ = TriangleOccluder::Build(ptrs);
    const float eps = 1e-4f;
    for (const Segments& s : RandomSegments(23, 10)) {
        std::vector<uint8_t> all(s.lights.size(), 0);
        occ.Occluded(s.org, eps, s.lights, all, NearLightLimit2(eps));
        // One light at a time (a vector of one lane and padding), and in odd-sized pieces.
        for (size_t j = 0; j < s.lights.size(); ++j) {
            uint8_t one = 0;
            occ.Occluded(s.org, eps, std::span(&s.lights[j], 1), std::span(&one, 1),
                         NearLightLimit2(eps));
            ASSERT_EQ(one, all[j]) << "light " << j;
        }
        std::vector<uint8_t> pieces(s.lights.size(), 0);
        for (size_t j = 0; j < s.lights.size(); j += 37) {
            const size_t n = std::min<size_t>(37, s.lights.size() - j);
            occ.Occluded(s.org, eps, std::span(s.lights).subspan(j, n),
                         std::span(pieces).subspan(j, n), NearLightLimit2(eps));
        }
        EXPECT_EQ(pieces, all);
    }
}

}  // namespace
}  // namespace sphocc
