// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The self-visibility map (the "map" self-shadow policy): its octahedral directions, agreement
// with exact rays against the mesh on a self-shadowing shape, no false shadows on a convex one,
// independence of the thread count, and the policy on constructed cases.
#include <fstream>
#include <gtest/gtest.h>
#include <optional>
#include <random>

#include <sphocc/core/log.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/render/render.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/visibility/self_visibility.h>
#include <sphocc/visibility/sphere_visibility.h>

#include "visibility_test_util.h"

namespace sphocc {
namespace {

using namespace test;

TEST(SelfVisibilityMap, OctahedralDirectionsRoundTrip) {
    std::mt19937 gen(3);
    std::normal_distribution<float> g;
    for (int k = 0; k < 10000; ++k) {
        const Vec3f d = Normalize(Vec3f(g(gen), g(gen), g(gen)));
        const Vec2f e = SelfVisibilityMap::Encode(d);
        ASSERT_GE(e.x, 0.0f);
        ASSERT_LE(e.x, 1.0f);
        ASSERT_GE(e.y, 0.0f);
        ASSERT_LE(e.y, 1.0f);
        const Vec3f back = SelfVisibilityMap::Decode(e.x, e.y);
        ASSERT_LT(Length(back - d), 1e-5f) << k;
        // The map is scale-free: an unnormalised direction lands on the same point.
        const Vec2f e3 = SelfVisibilityMap::Encode(d * 3.7f);
        ASSERT_NEAR(e3.x, e.x, 1e-6f);
        ASSERT_NEAR(e3.y, e.y, 1e-6f);
    }
}

// Random points on a mesh (triangle, barycentrics, the outward normal) and lights around it;
// the map's answers against exact rays from the same offset origin.
struct Agreement {
    size_t queries = 0, agree = 0, blocked = 0, found = 0, falseBlocks = 0, asked = 0;
};

Agreement Compare(const TriangleMesh& mesh, const SelfVisibilityMap& map, const ExactScene& own,
                  float offset, float minCos, uint32_t seed) {
    std::mt19937 gen(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const Bounds3f b = mesh.Bounds();
    const Vec3f c = (b.lower + b.upper) * 0.5f;
    const float r = Length(b.upper - b.lower);
    Agreement a;
    std::vector<Vec3f> lights;
    std::vector<uint8_t> got;
    for (int k = 0; k < 4000; ++k) {
        const uint32_t t = uint32_t(u(gen) * float(mesh.NumTriangles())) % mesh.NumTriangles();
        float bu = u(gen), bv = u(gen);
        if (bu + bv > 1) {
            bu = 1 - bu;
            bv = 1 - bv;
        }
        const auto& tri = mesh.triangles[t];
        const Vec3f p = mesh.positions[tri[0]] * (1 - bu - bv) + mesh.positions[tri[1]] * bu +
                        mesh.positions[tri[2]] * bv;
        const Vec3f n = Normalize(mesh.GeometricNormal(t));
        const Vec3f org = p + n * offset;
        lights.clear();
        while (lights.size() < 8) {
            const Vec3f y = c + Vec3f(u(gen) - 0.5f, u(gen) - 0.5f, u(gen) - 0.5f) * (3 * r);
            if (Dot(Normalize(y - org), n) > minCos) lights.push_back(y);
        }
        got.assign(lights.size(), 0);
        uint64_t looked = 0;
        if (!map.Occluded(t, bu, bv, n, org, lights, got, NearLightLimit2(offset), &looked)) {
            ADD_FAILURE() << "no answer on triangle " << t;
            continue;
        }
        for (size_t j = 0; j < lights.size(); ++j) {
            const Vec3f d = lights[j] - org;
            const bool exact = own.Occluded(org, d, 0.0f, 1.0f - offset / Length(d));
            ++a.queries;
            EXPECT_LE(got[j], SelfVisibilityMap::kAsk);
            if (got[j] == SelfVisibilityMap::kAsk) {  // left to a ray: the caller's is exact
                ++a.asked;
                got[j] = exact;
            }
            a.agree += exact == bool(got[j]);
            a.blocked += exact;
            a.found += exact && got[j];
            a.falseBlocks += !exact && got[j];
        }
    }
    return a;
}

// A mesh with its own Embree scene, and a map of it.
struct Mapped {
    TriangleMesh mesh;
    ExactScene own;
    SelfVisibilityMap map;
};
std::optional<Mapped> MapOf(TriangleMesh mesh, float offset,
                            const SelfVisibilityOptions& opt = {}) {
    const TriangleMesh* m = &mesh;
    auto own = ExactScene::Build(std::span(&m, 1));
    if (!own.ok()) return std::nullopt;
    auto map = SelfVisibilityMap::Build(mesh, *own, offset, opt);
    if (!map.ok()) return std::nullopt;
    return Mapped{std::move(mesh), std::move(own).value(), std::move(map).value()};
}

TEST(SelfVisibilityMap, AgreesWithExactRaysOnASelfShadowingMesh) {
    SelfVisibilityOptions opt;
    opt.resolution = 24;
    const auto k = MapOf(TorusKnot(), 1e-4f, opt);
    ASSERT_TRUE(k);
    const Agreement a = Compare(k->mesh, k->map, k->own, 1e-4f, 0.0f, 11);
    ASSERT_GT(a.blocked, a.queries / 10) << "the case must self-shadow";
    EXPECT_GT(double(a.agree) / double(a.queries), 0.95) << a.agree << " of " << a.queries;
    EXPECT_GT(double(a.found) / double(a.blocked), 0.9) << a.found << " of " << a.blocked;
    // Rays only near self-shadow edges.
    EXPECT_GT(a.asked, 0u);
    EXPECT_LT(double(a.asked) / double(a.queries), 0.15) << a.asked << " of " << a.queries;
}

TEST(SelfVisibilityMap, CastsNoShadowsOnAConvexMesh) {
    const auto b = MapOf(UvSphere(24, 48), 1e-4f);
    ASSERT_TRUE(b);
    // Lights clearly above the tangent plane: a convex mesh blocks none of them.
    const Agreement a = Compare(b->mesh, b->map, b->own, 1e-4f, 0.2f, 5);
    EXPECT_EQ(a.blocked, 0u);
    EXPECT_LE(a.falseBlocks, a.queries / 1000) << a.falseBlocks << " of " << a.queries;
}

TEST(SelfVisibilityMap, ClusteredProbesStillAgree) {
    SelfVisibilityOptions opt;
    opt.maxProbes = TorusKnot().positions.size() / 3;
    const auto k = MapOf(TorusKnot(), 1e-4f, opt);
    ASSERT_TRUE(k);
    EXPECT_LE(k->map.NumProbes(), opt.maxProbes);
    EXPECT_GT(k->map.NumProbes(), opt.maxProbes / 8);
    const Agreement a = Compare(k->mesh, k->map, k->own, 1e-4f, 0.0f, 12);
    // Coarser than one probe per vertex (a third of them here), it still answers: it makes less
    // than half the errors of a map that never blocks, and finds most blocked lights.
    const double never = double(a.queries - a.blocked) / double(a.queries);
    EXPECT_GT(double(a.agree) / double(a.queries), never + 0.5 * (1 - never))
        << a.agree << " of " << a.queries << ", blocked " << a.blocked;
    EXPECT_GT(double(a.found) / double(a.blocked), 0.8) << a.found << " of " << a.blocked;
}

TEST(SelfVisibilityMap, SameMapWhateverTheThreadCount) {
    SelfVisibilityOptions one, two;
    one.threads = 1;
    two.threads = 2;
    const auto a = MapOf(TorusKnot(), 1e-4f, one);
    const auto b = MapOf(TorusKnot(), 1e-4f, two);
    ASSERT_TRUE(a && b);
    const Agreement x = Compare(a->mesh, a->map, a->own, 1e-4f, 0.0f, 21);
    const Agreement y = Compare(b->mesh, b->map, a->own, 1e-4f, 0.0f, 21);
    EXPECT_EQ(x.agree, y.agree);
    EXPECT_EQ(x.found, y.found);
    EXPECT_EQ(x.falseBlocks, y.falseBlocks);
    EXPECT_EQ(x.asked, y.asked);
}

TEST(SelfVisibilityMap, RefusesPointsItCannotAnswer) {
    const auto b = MapOf(UvSphere(8, 16), 1e-4f);
    ASSERT_TRUE(b);
    const TriangleMesh& ball = b->mesh;
    const SelfVisibilityMap* map = &b->map;
    const Vec3f light(0, 0, 5);
    uint8_t blocked = 0;
    uint64_t looked = 0;
    const Vec3f n = Normalize(ball.GeometricNormal(0));
    // A triangle out of range, and the inside (back) of the surface.
    EXPECT_FALSE(map->Occluded(uint32_t(ball.NumTriangles()), 0.3f, 0.3f, n, Vec3f(0.0f),
                               std::span(&light, 1), std::span(&blocked, 1), 0.0f, &looked));
    EXPECT_FALSE(map->Occluded(0, 0.3f, 0.3f, -n, Vec3f(0.0f), std::span(&light, 1),
                               std::span(&blocked, 1), 0.0f, &looked));
    EXPECT_EQ(blocked, 0);
    EXPECT_EQ(looked, 0u);
    SelfVisibilityOptions bad;
    bad.resolution = 1;
    EXPECT_FALSE(SelfVisibilityMap::Build(ball, b->own, 1e-4f, bad).ok());
}

// The policy in a render back-end: two balls in one object (the right one's sphere larger than
// its mesh), a lone ball over the floor, and a camera that sees them all, so both objects get
// maps. Shading points come from camera-like rays (so they carry their triangle).
TEST(SelfVisibilityMap, MapPolicyOnConstructedCases) {
    TriangleMesh pair = UvSphere(32, 64), right = UvSphere(32, 64);
    Transform tl, tr, th;
    tl.translate = Vec3f(-2, 1.5f, 0);
    tr.translate = Vec3f(2, 1.5f, 0);
    th.translate = Vec3f(0, 1.5f, 4);
    ApplyTransform(pair, tl);
    ApplyTransform(right, tr);
    pair.Append(right);
    Scene scene;
    scene.objects.push_back(Floor(8));
    scene.objects.push_back(Object("pair", pair, OccluderMode::Spheres));
    scene.objects.push_back(Object("hover", UvSphere(32, 64), OccluderMode::Spheres, th));
    scene.objects.push_back(Lamp(9));
    scene.camera.position = Vec3f(0, 6, 14);
    scene.camera.lookAt = Vec3f(0, 1, 1);
    scene.camera.fovYDeg = 50;
    std::vector<std::vector<Sphere>> spheres(scene.objects.size());
    spheres[1] = {{{-2, 1.5f, 0}, 1.0f}, {{2, 1.5f, 0}, 1.3f}};
    spheres[2] = {{{0, 1.5f, 4}, 1.0f}};
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok()) << rs.error().Message();
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    ASSERT_EQ(opt.selfShadow, SelfShadowMode::Map) << "the default policy";
    auto vis = SphereVisibility::Create(*rs, scene, spheres, opt);
    ASSERT_TRUE(vis.ok()) << vis.error().Message();

    // The surface point where the ray from `from` towards `to` first meets the scene.
    auto at = [&](Vec3f from, Vec3f to) {
        SurfaceHit h;
        EXPECT_TRUE((*rs)->Trace(from, Normalize(to - from), &h));
        const Vec3f n = Dot(h.ng, to - from) > 0 ? -h.ng : h.ng;
        return ShadingPoint{h.p, n, h.object, h.prim, h.u, h.v};
    };
    auto query = [&](ShadingPoint x, Vec3f y) {
        uint8_t b = 9;
        (*vis)->Occluded(x, std::span<const Vec3f>(&y, 1), LightKind::Indirect, {&b, 1});
        return int(b);
    };
    // A: from the left ball's right side towards the right ball, through its centre: the own
    // object's mesh blocks (the own spheres are skipped; the map answers).
    const ShadingPoint a = at({0, 1.5f, 0}, {-2, 1.5f, 0});
    ASSERT_EQ(a.object, 1u);
    EXPECT_EQ(query(a, {5, 1.5f, 0}), 1);
    // C: from the same point past the right ball (closest approach 1.66 from its centre, 14
    // degrees outside its silhouette): the map does not blur the ball over it.
    EXPECT_EQ(query(a, {5, 5.5f, 0}), 0);
    // D: the top of the right ball, straight up: inside its own sphere, blocked by nothing.
    const ShadingPoint d = at({2, 5, 0}, {2, 1.5f, 0});
    ASSERT_EQ(d.object, 1u);
    EXPECT_EQ(query(d, {2, 6, 0}), 0);
    // B: a contact shadow from another object: the floor under "hover" through its sphere.
    EXPECT_EQ(query({{0, 0, 4}, {0, 1, 0}, 0}, {0, 5, 4}), 1);
    // E: the lone ball's own top, up: its own map, nothing above.
    const ShadingPoint e = at({0, 5, 4}, {0, 1.5f, 4});
    ASSERT_EQ(e.object, 2u);
    EXPECT_EQ(query(e, {0, 8, 4}), 0);
    // F: the lone ball's side facing the pair, towards the right ball: another object's sphere.
    const ShadingPoint f = at({1, 1.5f, 2}, {0, 1.5f, 4});
    ASSERT_EQ(f.object, 2u);
    EXPECT_EQ(query(f, {2.6f, 1.5f, -1.2f}), 1);
    const VisibilityCounters c = (*vis)->Counters();
    // A and C went through the pair's map (a split vote may still ask a ray). D and E need
    // neither map nor ray: the light lies in front of a supporting plane (SupportingPlanes; at
    // D the top of the right ball, whose plane the left ball only touches; the lone ball is
    // convex and gets no map at all).
    EXPECT_EQ(c.mapLookups, 2u);
    EXPECT_LE(c.exactRays, c.mapLookups);
}

// A render under the map policy (a torus knot over a floor, with a map): the same image bit for
// bit with and without tile culling and at 1 and 2 threads, and the map answered.
TEST(SelfVisibilityMap, RenderIsDeterministicWithAndWithoutTileCulling) {
    Scene scene;
    Transform t;
    t.scale = Vec3f(0.5f);
    t.translate = Vec3f(0, 1.2f, 0);
    scene.objects.push_back(Floor(6));
    scene.objects.back().occluder = OccluderMode::None;  // no exact objects: the tile path
    scene.objects.push_back(Object("knot", TorusKnot(), OccluderMode::Spheres, t));
    scene.objects.push_back(Lamp(6));
    scene.camera.position = Vec3f(0, 1.8f, 2.2f);
    scene.camera.lookAt = Vec3f(0, 1.1f, 0);
    scene.camera.fovYDeg = 45;
    // Large enough that the map pays for itself (MapBudget), small enough to be quick.
    scene.camera.width = 64;
    scene.camera.height = 48;
    scene.render.photons = 800;
    scene.render.lightSamples = 32;
    std::vector<std::vector<Sphere>> spheres(scene.objects.size());
    spheres[1] = {{{0, 1.2f, 0}, 0.3f}, {{0.5f, 1.2f, 0}, 0.2f}, {{-0.5f, 1.2f, 0}, 0.2f}};
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok()) << rs.error().Message();
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    opt.selfShadow = SelfShadowMode::Map;
    auto vis = SphereVisibility::Create(*rs, scene, spheres, opt);
    ASSERT_TRUE(vis.ok()) << vis.error().Message();
    ASSERT_NE((*vis)->NewTile(), nullptr) << "the map policy takes the tile path";
    std::vector<Image> images;
    for (int k = 0; k < 3; ++k) {
        RenderOptions ro;
        ro.threads = k == 2 ? 2 : 1;
        ro.tileCulling = k != 0;
        auto image = Render(scene, *rs, **vis, ro);
        ASSERT_TRUE(image.ok()) << image.error().Message();
        images.push_back(std::move(image).value());
    }
    EXPECT_EQ(images[0].rgb, images[1].rgb) << "tile culling changed the image";
    EXPECT_EQ(images[0].rgb, images[2].rgb) << "2 threads changed the image";
    const VisibilityCounters c = (*vis)->Counters();
    EXPECT_GT(c.mapLookups, 0u);
    EXPECT_LT(c.exactRays, c.mapLookups / 4) << "rays only for split votes";
}

// The cache entry: a deserialised map is the serialised one bit for bit (so it answers the same),
// and every kind of damage or mismatch is refused, naming the entry.
TEST(SelfVisibilityMap, CacheEntryRoundTripsAndRefusesDamage) {
    const auto k = MapOf(TorusKnot(), 1e-4f);
    ASSERT_TRUE(k);
    const std::string key = SelfVisibilityMap::CacheKey(k->mesh, 1e-4f, {});
    ASSERT_EQ(key.size(), 32u);
    const std::string bytes = k->map.Serialize(key);
    auto back = SelfVisibilityMap::Deserialize(bytes, key, k->mesh, 1e-4f, "entry");
    ASSERT_TRUE(back.ok()) << back.error().Message();
    EXPECT_EQ(back->Serialize(key), bytes);
    const Agreement x = Compare(k->mesh, k->map, k->own, 1e-4f, 0.0f, 31);
    const Agreement y = Compare(k->mesh, *back, k->own, 1e-4f, 0.0f, 31);
    EXPECT_EQ(x.agree, y.agree);
    EXPECT_EQ(x.asked, y.asked);
    EXPECT_EQ(x.falseBlocks, y.falseBlocks);

    auto refused = [&](const std::string& b, const std::string& k2, const TriangleMesh& mesh,
                       float offset) {
        auto r = SelfVisibilityMap::Deserialize(b, k2, mesh, offset, "entry");
        if (r.ok()) return std::string();
        EXPECT_NE(r.error().Message().find("entry: self-visibility map cache entry"),
                  std::string::npos)
            << r.error().Message();
        return r.error().Message();
    };
    EXPECT_NE(refused(bytes.substr(0, bytes.size() - 1), key, k->mesh, 1e-4f), "");
    EXPECT_NE(refused(bytes + "x", key, k->mesh, 1e-4f), "");
    EXPECT_NE(refused(bytes.substr(0, 20), key, k->mesh, 1e-4f), "");
    std::string flipped = bytes;
    flipped[bytes.size() / 2] ^= 0x10;  // a distance: only the checksum sees it
    EXPECT_NE(refused(flipped, key, k->mesh, 1e-4f).find("checksum"), std::string::npos);
    std::string magic = bytes;
    magic[0] = 'X';
    EXPECT_NE(refused(magic, key, k->mesh, 1e-4f), "");
    std::string otherKey = key;
    otherKey[0] = otherKey[0] == '0' ? '1' : '0';
    EXPECT_NE(refused(bytes, otherKey, k->mesh, 1e-4f).find("another key"), std::string::npos);
    EXPECT_NE(refused(bytes, key, UvSphere(8, 16), 1e-4f), "");  // another mesh
    EXPECT_NE(refused(bytes, key, k->mesh, 2e-4f).find("scale"), std::string::npos);
    // The key follows every input of the build.
    SelfVisibilityOptions finer;
    finer.resolution = 24;
    SelfVisibilityOptions fewer;
    fewer.maxProbes = 100;
    SelfVisibilityOptions threads;
    threads.threads = 1;
    EXPECT_NE(SelfVisibilityMap::CacheKey(k->mesh, 1e-4f, finer), key);
    EXPECT_NE(SelfVisibilityMap::CacheKey(k->mesh, 1e-4f, fewer), key);
    EXPECT_NE(SelfVisibilityMap::CacheKey(k->mesh, 2e-4f, {}), key);
    EXPECT_NE(SelfVisibilityMap::CacheKey(UvSphere(8, 16), 1e-4f, {}), key);
    EXPECT_EQ(SelfVisibilityMap::CacheKey(k->mesh, 1e-4f, threads), key);  // not an input
}

// Through a cache folder: built and written, then read (the same map bit for bit, answering
// alike); a damaged entry is rebuilt with a warning and overwritten; no folder: built every time.
TEST(SelfVisibilityMap, CachedBuildHitsAndRebuildsDamagedEntries) {
    const auto k = MapOf(TorusKnot(), 1e-4f);
    ASSERT_TRUE(k);
    TempDir dir("map-cache");
    const std::string key = SelfVisibilityMap::CacheKey(k->mesh, 1e-4f, {});
    const fs::path entry = dir.Path() / ("spheres-map-" + key + ".bin");
    bool hit = true;
    auto first = CachedSelfVisibilityMap(k->mesh, k->own, 1e-4f, {}, dir.Path(), &hit);
    ASSERT_TRUE(first.ok());
    EXPECT_FALSE(hit);
    ASSERT_TRUE(fs::exists(entry));
    EXPECT_EQ(first->Serialize(key), k->map.Serialize(key));
    auto second = CachedSelfVisibilityMap(k->mesh, k->own, 1e-4f, {}, dir.Path(), &hit);
    ASSERT_TRUE(second.ok());
    EXPECT_TRUE(hit);
    EXPECT_EQ(second->Serialize(key), k->map.Serialize(key));
    {
        std::ofstream f(entry, std::ios::binary | std::ios::trunc);
        f << "not a map";
    }
    const int warnings = WarningCount();
    auto third = CachedSelfVisibilityMap(k->mesh, k->own, 1e-4f, {}, dir.Path(), &hit);
    ASSERT_TRUE(third.ok());
    EXPECT_FALSE(hit);
    EXPECT_EQ(WarningCount(), warnings + 1);
    EXPECT_EQ(third->Serialize(key), k->map.Serialize(key));
    auto fourth = CachedSelfVisibilityMap(k->mesh, k->own, 1e-4f, {}, dir.Path(), &hit);
    ASSERT_TRUE(fourth.ok());
    EXPECT_TRUE(hit);  // the damaged entry was overwritten
    // Read into the map's own words: one byte short (an odd size) is refused too, and a whole
    // entry read that way answers as the built map.
    const std::string whole = k->map.Serialize(key);
    {
        std::ofstream f(entry, std::ios::binary | std::ios::trunc);
        f << whole.substr(0, whole.size() - 1);
    }
    const int before = WarningCount();
    auto fifth = CachedSelfVisibilityMap(k->mesh, k->own, 1e-4f, {}, dir.Path(), &hit);
    ASSERT_TRUE(fifth.ok());
    EXPECT_FALSE(hit);
    EXPECT_EQ(WarningCount(), before + 1);
    auto sixth = CachedSelfVisibilityMap(k->mesh, k->own, 1e-4f, {}, dir.Path(), &hit);
    ASSERT_TRUE(sixth.ok());
    EXPECT_TRUE(hit);
    const Agreement built = Compare(k->mesh, k->map, k->own, 1e-4f, 0.0f, 31);
    const Agreement read = Compare(k->mesh, *sixth, k->own, 1e-4f, 0.0f, 31);
    EXPECT_EQ(built.agree, read.agree);
    EXPECT_EQ(built.asked, read.asked);
    EXPECT_EQ(built.falseBlocks, read.falseBlocks);
    auto none = CachedSelfVisibilityMap(k->mesh, k->own, 1e-4f, {}, fs::path(), &hit);
    ASSERT_TRUE(none.ok());
    EXPECT_FALSE(hit);
}

}  // namespace
}  // namespace sphocc
