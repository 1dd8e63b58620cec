// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// TriangleOccluder (src/sphocc/visibility/triangle_occluder.h): the small meshes' segment test
// against a brute force in double precision and against Embree rays, its contract's edges
// (entries already set, near lights, NaN, short segments), and answers that do not depend on
// how the lights are batched.
#include <algorithm>
#include <bit>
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

// The scalar slab test SegmentBoxFilter reproduces (as SphereVisibility::ExactObjects had it):
// whether o + t d, 0 <= t <= 1, meets b; an axis with d = 0 keeps o's coordinate; non-finite
// input meets it.
bool SegmentMeetsBox(const Vec3f& o, const Vec3f& d, const Bounds3f& b) {
    float t0 = 0.0f, t1 = 1.0f;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0f) {
            if (o[a] < b.lower[a] || o[a] > b.upper[a]) return false;
            continue;
        }
        const float inv = 1.0f / d[a];
        float ta = (b.lower[a] - o[a]) * inv, tb = (b.upper[a] - o[a]) * inv;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) return false;
    }
    return true;
}

// SegmentBoxFilter selects what the scalar loop did, bit for bit (the same segments, directions
// and far ends, in light order), with one box and with a box around several, for lights spread
// around the boxes, on their faces and corners, level with the origin on an axis (d = 0 there),
// blocked already, near the origin, NaN and infinite.
TEST(SegmentBoxFilter, SelectsWhatTheScalarSlabTestSelects) {
    const std::vector<Bounds3f> one = {{Vec3f(-0.5f, 0.0f, -0.5f), Vec3f(0.5f, 1.0f, 0.5f)}};
    const std::vector<Bounds3f> three = {{Vec3f(-2.0f, 0.0f, -1.0f), Vec3f(2.0f, 1.0f, 1.0f)},
                                         {Vec3f(-2.0f, 0.0f, -1.0f), Vec3f(-1.0f, 1.0f, 1.0f)},
                                         {Vec3f(1.0f, 0.2f, -0.5f), Vec3f(2.0f, 0.8f, 0.5f)}};
    Rng rng(29);
    auto u = [&](float lo, float hi) { return lo + (hi - lo) * rng.Uniform(); };
    const float eps = 1e-3f, limit2 = NearLightLimit2(eps);
    size_t total = 0, kept = 0;
    for (const std::vector<Bounds3f>* boxes : {&one, &three}) {
        for (int o = 0; o < 40; ++o) {
            const Vec3f org = o % 10 == 3 ? Vec3f(0.5f, u(0, 1), u(-0.5f, 0.5f))  // on a face
                                          : Vec3f(u(-3, 3), u(-0.5f, 2), u(-3, 3));
            std::vector<Vec3f> lights;
            for (int k = 0; k < 150; ++k) lights.push_back({u(-3, 3), u(-0.5f, 2.5f), u(-3, 3)});
            for (const Bounds3f& b : *boxes) {
                lights.push_back(b.lower);
                lights.push_back(b.upper);
                lights.push_back({b.lower.x, b.upper.y, b.lower.z});
            }
            lights.push_back({org.x, org.y, org.z + 2.0f});  // d = (0, 0, 2)
            lights.push_back({org.x + 1.5f, org.y, org.z});  // d = (1.5, 0, 0)
            lights.push_back(org + Vec3f(eps, 0, 0));        // near
            lights.push_back(Vec3f(std::nanf("")));
            lights.push_back(Vec3f(std::numeric_limits<float>::infinity(), 1.0f, 0.0f));
            std::vector<uint8_t> blocked(lights.size(), 0);
            for (size_t j = 0; j < lights.size(); j += 7) blocked[j] = 1;
            // The scalar selection.
            std::vector<Vec3f> wantDirs;
            std::vector<float> wantTfar;
            std::vector<uint32_t> wantIndex;
            const std::span<const Bounds3f> all(*boxes);
            const std::span<const Bounds3f> each = all.size() > 1 ? all.subspan(1) : all;
            for (size_t j = 0; j < lights.size(); ++j) {
                if (blocked[j] || IsNearLight(lights[j], org, limit2)) continue;
                const Vec3f d = lights[j] - org;
                if (!SegmentMeetsBox(org, d, all[0]) ||
                    std::none_of(each.begin(), each.end(),
                                 [&](const Bounds3f& b) { return SegmentMeetsBox(org, d, b); })) {
                    continue;
                }
                wantDirs.push_back(d);
                wantTfar.push_back(1.0f - eps / Length(d));
                wantIndex.push_back(uint32_t(j));
            }
            std::vector<Vec3f> dirs(lights.size() + SegmentBoxFilter::kSlack);
            std::vector<float> tfar(dirs.size());
            std::vector<uint32_t> index(dirs.size());
            const size_t n = SegmentBoxFilter::Candidates(org, eps, lights, blocked, limit2, all,
                                                          dirs.data(), tfar.data(), index.data());
            ASSERT_EQ(n, wantIndex.size()) << "origin " << o;
            for (size_t k = 0; k < n; ++k) {
                ASSERT_EQ(index[k], wantIndex[k]) << k;
                EXPECT_EQ(dirs[k], wantDirs[k]) << k;
                EXPECT_EQ(std::bit_cast<uint32_t>(tfar[k]), std::bit_cast<uint32_t>(wantTfar[k]))
                    << k;
            }
            total += lights.size();
            kept += n;
        }
    }
    // Both outcomes occur often.
    EXPECT_GT(kept, total / 10);
    EXPECT_LT(kept, total * 9 / 10);
}

}  // namespace
}  // namespace sphocc
