// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The sphere-set cache: hits, misses, stale and corrupt entries, keys; and MakeVisibility's use
// of it with the real generator.
#include "visibility/sphere_cache.h"

#include <gtest/gtest.h>

#include "core/file.h"
#include "core/log.h"
#include "render/render_scene.h"
#include "visibility/sphere_visibility.h"
#include "visibility/visibility_factory.h"
#include "visibility_test_util.h"

namespace sphocc {
namespace {

using namespace test;

// A stand-in generator: a merge tree over spheres at the mesh's vertices, counting its calls.
struct FakeGenerator {
    int* calls;
    Result<MergeTree> operator()(const TriangleMesh& mesh, const SphereGenParams& params) const {
        ++*calls;
        std::vector<SphereD> initial;
        for (size_t i = 0; i < mesh.positions.size(); i += 7) {
            initial.push_back({Vec3d(mesh.positions[i]), 0.1 + 0.001 * double(i % 13)});
        }
        return GreedyMerge(initial, params.distance, params.area);
    }
};

TEST(SphereCache, SecondCallHitsAndGivesTheSameTree) {
    TempDir dir("hit");
    TriangleMesh mesh = UvSphere(8, 16);
    int calls = 0;
    bool hit = true;
    auto t1 = CachedSphereTree(mesh, {}, dir.Path(), FakeGenerator{&calls}, &hit);
    ASSERT_TRUE(t1.ok()) << t1.error().Message();
    EXPECT_FALSE(hit);
    EXPECT_EQ(calls, 1);
    EXPECT_TRUE(fs::exists(SphereCachePath(dir.Path(), SphereCacheKey(mesh, {}))));
    auto t2 = CachedSphereTree(mesh, {}, dir.Path(), FakeGenerator{&calls}, &hit);
    ASSERT_TRUE(t2.ok()) << t2.error().Message();
    EXPECT_TRUE(hit);
    EXPECT_EQ(calls, 1);
    ASSERT_EQ(t1->InitialCount(), t2->InitialCount());
    ASSERT_EQ(t1->NumMerges(), t2->NumMerges());
    for (size_t n : {size_t(1), size_t(5), t1->InitialCount()}) {
        auto a = t1->CutD(n), b = t2->CutD(n);
        ASSERT_EQ(a.size(), b.size());
        for (size_t i = 0; i < a.size(); ++i) {
            EXPECT_EQ(a[i].centre, b[i].centre);  // bit for bit
            EXPECT_EQ(a[i].radius, b[i].radius);
        }
    }
}

TEST(SphereCache, KeyDependsOnMeshAndParameters) {
    TriangleMesh mesh = UvSphere(8, 16);
    SphereGenParams p;
    const std::string k = SphereCacheKey(mesh, p);
    EXPECT_EQ(k.size(), 32u);
    EXPECT_EQ(k, SphereCacheKey(mesh, p));
    SphereGenParams q = p;
    q.seed = 2;
    EXPECT_NE(k, SphereCacheKey(mesh, q));
    q = p;
    q.protrusion = 0.2;
    EXPECT_NE(k, SphereCacheKey(mesh, q));
    q = p;
    q.area = AreaEstimator::Exact;
    EXPECT_NE(k, SphereCacheKey(mesh, q));
    TriangleMesh moved = mesh;
    moved.positions[3].x = std::nextafter(moved.positions[3].x, 10.0f);
    EXPECT_NE(k, SphereCacheKey(moved, p));
}

// The entry with one byte changed at `offset` (from the end when negative).
std::string Flip(std::string bytes, long offset, char mask = 0x10) {
    size_t at = offset >= 0 ? size_t(offset) : bytes.size() - size_t(-offset);
    bytes[at] = char(bytes[at] ^ mask);
    return bytes;
}

TEST(SphereCache, CorruptOrStaleEntriesAreRebuilt) {
    TempDir dir("stale");
    TriangleMesh mesh = UvSphere(8, 16);
    const fs::path file = SphereCachePath(dir.Path(), SphereCacheKey(mesh, {}));
    int calls = 0;
    ASSERT_TRUE(CachedSphereTree(mesh, {}, dir.Path(), FakeGenerator{&calls}, nullptr).ok());
    auto good = ReadFile(file);
    ASSERT_TRUE(good.ok());

    auto replace = [](std::string s, const std::string& from, const std::string& to) {
        size_t at = s.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        if (at != std::string::npos) s.replace(at, from.size(), to);
        return s;
    };
    const std::string key = SphereCacheKey(mesh, {});
    // Header: magic 0-7, version 8-11, key 16-47; first initial sphere at 72-103; checksum last.
    const std::vector<std::string> bad{
        good->substr(0, good->size() / 2),          // truncated
        "",                                         // empty
        *good + "x",                                // a byte too many
        replace(*good, key, std::string(32, '0')),  // another key
        Flip(*good, 0),                             // another magic
        Flip(*good, 8, 0x01),                       // another version
        Flip(*good, 93),                            // an edited number
        Flip(*good, -1),                            // bad checksum
    };
    for (size_t i = 0; i < bad.size(); ++i) {
        ASSERT_TRUE(WriteFileAtomic(file, bad[i]).ok());
        int before = calls, warnings = WarningCount();
        bool hit = true;
        auto tree = CachedSphereTree(mesh, {}, dir.Path(), FakeGenerator{&calls}, &hit);
        ASSERT_TRUE(tree.ok()) << i;
        EXPECT_FALSE(hit) << i;
        EXPECT_EQ(calls, before + 1) << i;
        EXPECT_GT(WarningCount(), warnings) << i;
        auto now = ReadFile(file);  // overwritten with a good entry
        ASSERT_TRUE(now.ok());
        EXPECT_EQ(*now, *good) << i;
    }
}

TEST(SphereCache, ParseRejectsOutOfRangeMergeIds) {
    TriangleMesh mesh = UvSphere(8, 16);
    int calls = 0;
    auto tree = FakeGenerator{&calls}(mesh, {});
    ASSERT_TRUE(tree.ok());
    std::vector<MergeTree::Merge> merges = tree->Merges();
    merges[0].a = 100000;
    MergeTree broken(tree->Initial(), merges, tree->Distance(), tree->Area());
    auto parsed = ParseSphereCache(FormatSphereCache(broken, std::string(32, 'a'), "m"),
                                   std::string(32, 'a'), "entry.json");
    ASSERT_FALSE(parsed.ok());
    EXPECT_NE(parsed.error().Message().find("entry.json"), std::string::npos);
    EXPECT_NE(parsed.error().Message().find("merges[0]"), std::string::npos);
}

TEST(SphereCache, EmptyDirectoryDisablesCaching) {
    TriangleMesh mesh = UvSphere(8, 16);
    int calls = 0;
    bool hit = true;
    ASSERT_TRUE(CachedSphereTree(mesh, {}, {}, FakeGenerator{&calls}, &hit).ok());
    ASSERT_TRUE(CachedSphereTree(mesh, {}, {}, FakeGenerator{&calls}, &hit).ok());
    EXPECT_FALSE(hit);
    EXPECT_EQ(calls, 2);
}

TEST(SphereCache, DirectoryNextToTheSceneFile) {
    TempDir dir("dir");
    fs::path scene = dir.Path() / "scene.json";
    EXPECT_EQ(ResolveSphereCacheDir({}, scene), dir.Path() / ".sphocc-cache");
    EXPECT_TRUE(fs::is_directory(dir.Path() / ".sphocc-cache"));
    EXPECT_EQ(ResolveSphereCacheDir(dir.Path() / "mine", scene), dir.Path() / "mine");
}

// End to end with the real generator (GenerateSpheres): a cache miss, then a hit with the same
// spheres, and --spheres overriding the count from the same cached tree.
TEST(SphereCache, MakeVisibilityGeneratesOnceThenHits) {
    TriangleMesh probe = Cube(1);
    SphereGenParams few;
    few.nSamples = 200;
    auto gen = GenerateSphereTree(probe, few);
    if (!gen.ok() && gen.error().Message().find("cannot generate") != std::string::npos) {
        GTEST_SKIP() << gen.error().Message();
    }
    TempDir dir("e2e");
    Scene scene;
    scene.file = dir.Path() / "scene.json";
    scene.objects.push_back(Floor(4));
    Transform t;
    t.translate = Vec3f(0, 1.5f, 0);
    SceneObject ball = Object("ball", Cube(2), OccluderMode::Spheres, t);
    ball.nSpheres = 8;
    scene.objects.push_back(ball);
    scene.objects.push_back(Lamp(6));
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    VisibilityOptions opt;
    opt.mode = VisibilityMode::Spheres;
    opt.nSamples = 1500;
    VisibilityInfo i1, i2, i3;
    auto v1 = MakeVisibility(*rs, scene, opt, &i1);
    ASSERT_TRUE(v1.ok()) << v1.error().Message();
    EXPECT_EQ(i1.cacheMisses, 1u);
    EXPECT_EQ(i1.cacheHits, 0u);
    EXPECT_TRUE(fs::is_directory(dir.Path() / ".sphocc-cache"));
    auto v2 = MakeVisibility(*rs, scene, opt, &i2);
    ASSERT_TRUE(v2.ok()) << v2.error().Message();
    EXPECT_EQ(i2.cacheHits, 1u);
    EXPECT_EQ(i2.cacheMisses, 0u);
    ASSERT_EQ(i1.spheresPerObject.size(), 1u);
    EXPECT_EQ(i1.spheresPerObject, i2.spheresPerObject);
    EXPECT_LE(i1.spheresPerObject[0].second, 8u);
    EXPECT_GT(i1.spheresPerObject[0].second, 0u);
    // The ball blocks the light straight above the floor point under it, whatever its set.
    ShadingPoint x{{0, 0, 0}, {0, 1, 0}, 0};
    std::vector<Vec3f> lights{{0, 5, 0}, {3.5f, 0.5f, 0}};
    std::vector<uint8_t> b1(2, 9), b2(2, 9);
    (*v1)->Occluded(x, lights, LightKind::Indirect, b1);
    (*v2)->Occluded(x, lights, LightKind::Indirect, b2);
    EXPECT_EQ(b1, (std::vector<uint8_t>{1, 0}));
    EXPECT_EQ(b1, b2);
    // The same calibrated set GenerateSpheres itself gives for that count.
    SphereGenParams params;
    params.nSamples = opt.nSamples;
    auto direct = GenerateSpheres(scene.objects[1].mesh, params);
    ASSERT_TRUE(direct.ok()) << direct.error().Message();
    std::vector<Sphere> expected = direct->Spheres(8);
    const auto* sv = dynamic_cast<const SphereVisibility*>(v2->get());
    ASSERT_NE(sv, nullptr);
    ASSERT_EQ(sv->Set().Size(), expected.size());
    for (size_t i = 0; i < expected.size(); ++i) {
        EXPECT_EQ(sv->Set().At(i).centre, expected[i].centre) << i;
        EXPECT_EQ(sv->Set().At(i).radius, expected[i].radius) << i;
    }
    opt.spheresOverride = 2;
    auto v3 = MakeVisibility(*rs, scene, opt, &i3);
    ASSERT_TRUE(v3.ok());
    EXPECT_EQ(i3.cacheHits, 1u);
    EXPECT_EQ(i3.spheresPerObject[0].second, 2u);
}

}  // namespace
}  // namespace sphocc
