// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The sphere-set cache: hits, misses, stale and corrupt entries, keys; and MakeVisibility's use
// of it with the real generator.
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <gtest/gtest.h>

#include <sphocc/core/file.h>
#include <sphocc/core/log.h>
#include <sphocc/math/rng.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/spheres/generate.h>
#include <sphocc/spheres/gssa.h>
#include <sphocc/visibility/sphere_cache.h>
#include <sphocc/visibility/sphere_visibility.h>
#include <sphocc/visibility/visibility_factory.h>

#include "../skip_or_fail.h"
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

// A box of the given sides (a scaled cube), for meshes far from round.
TriangleMesh Box(Vec3f sides) {
    TriangleMesh m = Cube(1);
    Transform t;
    t.scale = sides;
    ApplyTransform(m, t);
    return m;
}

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

// A cache folder holding the UV sphere's tree entry, made by FakeGenerator.
struct TreeEntry {
    TempDir dir;
    TriangleMesh mesh = UvSphere(8, 16);
    std::string key = SphereCacheKey(mesh, {});
    fs::path file = SphereCachePath(dir.Path(), key);
    int calls = 0;
    Result<MergeTree> tree;
    explicit TreeEntry(const std::string& name)
        : dir(name), tree(CachedSphereTree(mesh, {}, dir.Path(), FakeGenerator{&calls}, nullptr)) {}
    // With `bytes` as the entry, the next lookup regenerates (a miss, one more generator call, a
    // warning) and overwrites it with `good`.
    void ExpectRebuilt(const std::string& bytes, const std::string& good, const std::string& what) {
        ASSERT_TRUE(WriteFileAtomic(file, bytes).ok());
        int before = calls, warnings = WarningCount();
        bool hit = true;
        auto again = CachedSphereTree(mesh, {}, dir.Path(), FakeGenerator{&calls}, &hit);
        ASSERT_TRUE(again.ok()) << what;
        EXPECT_FALSE(hit) << what;
        EXPECT_EQ(calls, before + 1) << what;
        EXPECT_GT(WarningCount(), warnings) << what;
        auto now = ReadFile(file);
        ASSERT_TRUE(now.ok());
        EXPECT_EQ(*now, good) << what;
    }
};

TEST(SphereCache, CorruptOrStaleEntriesAreRebuilt) {
    TreeEntry e("stale");
    ASSERT_TRUE(e.tree.ok());
    auto good = ReadFile(e.file);
    ASSERT_TRUE(good.ok());

    auto replace = [](std::string s, const std::string& from, const std::string& to) {
        size_t at = s.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        if (at != std::string::npos) s.replace(at, from.size(), to);
        return s;
    };
    const std::string& key = e.key;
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
    for (size_t i = 0; i < bad.size(); ++i) e.ExpectRebuilt(bad[i], *good, std::to_string(i));
}

// A well-formed entry (right key, size and checksum) whose spheres the generator cannot have made
// for this mesh is not trusted either: regenerated and overwritten.
TEST(SphereCache, ImplausibleTreesAreRebuilt) {
    TreeEntry e("implausible");
    ASSERT_TRUE(e.tree.ok());
    EXPECT_TRUE(CheckSphereTreePlausible(*e.tree, e.mesh, "e").ok());
    auto good = ReadFile(e.file);
    ASSERT_TRUE(good.ok());
    auto edited = [&](auto edit) {
        std::vector<SphereD> initial = e.tree->Initial();
        std::vector<MergeTree::Merge> merges = e.tree->Merges();
        edit(initial, merges);
        return MergeTree(initial, merges, e.tree->Distance(), e.tree->Area());
    };
    using Initial = std::vector<SphereD>;
    using Merges = std::vector<MergeTree::Merge>;
    const std::vector<std::pair<std::string, MergeTree>> bad{
        {"a sphere far away", edited([](Initial& i, Merges&) { i[0].centre.x = 1e300; })},
        {"a huge radius", edited([](Initial& i, Merges&) { i[1].radius = 1e300; })},
        {"a merge larger than its parts allow",
         edited([](Initial&, Merges& m) { m[0].result.radius *= 1e6; })},
        {"a merge smaller than its larger part",
         edited([](Initial&, Merges& m) { m[0].result.radius = 0; })},
        {"a merge far away", edited([](Initial&, Merges& m) { m[2].result.centre.y = -1e200; })},
        {"an infinite merge distance",
         edited([](Initial&, Merges& m) { m[1].distance = HUGE_VAL; })},
    };
    for (const auto& [what, t] : bad) {
        auto check = CheckSphereTreePlausible(t, e.mesh, "entry.bin");
        ASSERT_FALSE(check.ok()) << what;
        EXPECT_NE(check.error().Message().find("entry.bin"), std::string::npos) << what;
        const std::string bytes = FormatSphereCache(t, e.key, "m");
        ASSERT_TRUE(ParseSphereCache(bytes, e.key, "e").ok()) << what;  // well formed
        e.ExpectRebuilt(bytes, *good, what);
    }
}

// Trees the real generator makes pass the plausibility bounds (with and without the protrusion
// filter, which lets larger initial spheres through, and with every area estimator).
TEST(SphereCache, GeneratedTreesArePlausible) {
    const std::vector<std::pair<std::string, TriangleMesh>> meshes{
        {"cube", Cube(1)}, {"uv sphere", UvSphere(10, 20)}, {"long box", Box({8, 1, 0.5f})}};
    for (const auto& [name, mesh] : meshes) {
        for (AreaEstimator area : {AreaEstimator::Min, AreaEstimator::Sum, AreaEstimator::Union,
                                   AreaEstimator::Hull, AreaEstimator::Fit, AreaEstimator::Exact}) {
            for (double protrusion : {0.15, -1.0}) {
                SphereGenParams p;
                p.nSamples = 400;
                p.area = area;
                p.protrusion = protrusion;
                auto tree = GenerateSphereTree(mesh, p);
                if (!tree.ok()) SPHOCC_SKIP_OR_FAIL() << tree.error().Message();
                ASSERT_GT(tree->InitialCount(), 1u) << name;
                auto check = CheckSphereTreePlausible(*tree, mesh, name);
                EXPECT_TRUE(check.ok())
                    << check.error().Message() << " (" << int(area) << ", " << protrusion << ")";
            }
        }
    }
}

// The cache folder keeps to its size bound by removing the least recently used entries (oldest
// modification time; a hit touches its entry: trees, factors and cuts alike), never the one just
// written nor other files.
TEST(SphereCache, SizeBoundRemovesTheLeastRecentlyUsedEntries) {
    TempDir dir("lru");
    const auto now = fs::file_time_type::clock::now();
    auto entry = [&](const std::string& name, int ageS) {
        ASSERT_TRUE(WriteFileAtomic(dir.Path() / name, std::string(1000, 'x')).ok());
        fs::last_write_time(dir.Path() / name, now - std::chrono::seconds(ageS));
    };
    entry("spheres-a.bin", 50);
    entry("spheres-a-g.cut", 45);
    entry("spheres-a-f.factor", 40);
    entry("spheres-b.bin", 30);
    entry("spheres-c.bin", 20);
    entry("spheres-d.bin", 60);  // the oldest, but just written: kept
    entry("notes.txt", 100);     // not an entry: neither counted nor removed
    TrimSphereCache(dir.Path(), 3500, dir.Path() / "spheres-d.bin");
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(dir.Path())) {
        left.push_back(e.path().filename().string());
    }
    std::sort(left.begin(), left.end());
    EXPECT_EQ(left, (std::vector<std::string>{"notes.txt", "spheres-b.bin", "spheres-c.bin",
                                              "spheres-d.bin"}));
    TrimSphereCache(dir.Path(), 3000);  // within the bound: nothing removed
    EXPECT_EQ(std::distance(fs::directory_iterator(dir.Path()), fs::directory_iterator()), 4);
    TrimSphereCache(dir.Path(), 0);
    EXPECT_EQ(std::distance(fs::directory_iterator(dir.Path()), fs::directory_iterator()), 1);
}

TEST(SphereCache, AHitMakesTheEntryMostRecentlyUsed) {
    TreeEntry e("touch");
    ASSERT_TRUE(e.tree.ok());
    const auto old = fs::file_time_type::clock::now() - std::chrono::hours(24);
    fs::last_write_time(e.file, old);
    bool hit = false;
    ASSERT_TRUE(CachedSphereTree(e.mesh, {}, e.dir.Path(), FakeGenerator{&e.calls}, &hit).ok());
    EXPECT_TRUE(hit);
    EXPECT_GT(fs::last_write_time(e.file), old + std::chrono::hours(23));
}

// The bound from $SPHOCC_CACHE_MAX: bytes or K/M/G; 0 keeps nothing; garbage falls back.
TEST(SphereCache, SizeBoundFromTheEnvironment) {
    unsetenv("SPHOCC_CACHE_MAX");
    EXPECT_EQ(SphereCacheMaxBytes(), kDefaultSphereCacheMaxBytes);
    const std::vector<std::pair<const char*, uint64_t>> values{
        {"12345", 12345},
        {"0", 0},
        {"4K", 4096},
        {"3M", 3u << 20},
        {"2G", 2ull << 30},
        {"", kDefaultSphereCacheMaxBytes},
        {"1.5G", kDefaultSphereCacheMaxBytes},
        {"-1", kDefaultSphereCacheMaxBytes},
        {"12T", kDefaultSphereCacheMaxBytes},
        {"99999999999999G", kDefaultSphereCacheMaxBytes},
    };
    for (const auto& [text, bytes] : values) {
        setenv("SPHOCC_CACHE_MAX", text, 1);
        EXPECT_EQ(SphereCacheMaxBytes(), bytes) << text;
    }
    // A bound smaller than an entry: the tree is still returned, nothing is written.
    TempDir dir("bound0");
    setenv("SPHOCC_CACHE_MAX", "0", 1);
    TriangleMesh mesh = UvSphere(8, 16);
    int calls = 0;
    ASSERT_TRUE(CachedSphereTree(mesh, {}, dir.Path(), FakeGenerator{&calls}, nullptr).ok());
    EXPECT_TRUE(fs::is_empty(dir.Path()));
    // Room for exactly one tree: a second mesh's entry replaces the first.
    unsetenv("SPHOCC_CACHE_MAX");
    ASSERT_TRUE(CachedSphereTree(mesh, {}, dir.Path(), FakeGenerator{&calls}, nullptr).ok());
    const uint64_t one = fs::file_size(SphereCachePath(dir.Path(), SphereCacheKey(mesh, {})));
    setenv("SPHOCC_CACHE_MAX", std::to_string(one + one / 2).c_str(), 1);
    TriangleMesh other = UvSphere(8, 17);
    ASSERT_TRUE(CachedSphereTree(other, {}, dir.Path(), FakeGenerator{&calls}, nullptr).ok());
    EXPECT_FALSE(fs::exists(SphereCachePath(dir.Path(), SphereCacheKey(mesh, {}))));
    EXPECT_TRUE(fs::exists(SphereCachePath(dir.Path(), SphereCacheKey(other, {}))));
    unsetenv("SPHOCC_CACHE_MAX");
}

// Only the cache folder itself is ever created: not a requested folder's parents, not a missing
// $XDG_CACHE_HOME or $HOME. $SPHOCC_CACHE_DIR comes after an explicit folder, before the rest.
TEST(SphereCache, NeverCreatesFoldersAboveTheCache) {
    TempDir dir("parents");
    EXPECT_EQ(ResolveSphereCacheDir(dir.Path() / "a" / "b", {}), fs::path());
    EXPECT_FALSE(fs::exists(dir.Path() / "a"));

    // The user's cache folders, pointed into the test's folder (and restored at the end).
    const std::string home = std::getenv("HOME") ? std::getenv("HOME") : "";
    const char* xdgWas = std::getenv("XDG_CACHE_HOME");
    const std::string xdg = xdgWas ? xdgWas : "";
    unsetenv("SPHOCC_CACHE_DIR");
    setenv("XDG_CACHE_HOME", (dir.Path() / "xdg").c_str(), 1);
    setenv("HOME", (dir.Path() / "home").c_str(), 1);
    EXPECT_EQ(ResolveSphereCacheDir({}, dir.Path() / "missing" / "scene.json"), fs::path());
    EXPECT_FALSE(fs::exists(dir.Path() / "missing"));
    EXPECT_EQ(ResolveSphereCacheDir({}, {}), fs::path());
    EXPECT_FALSE(fs::exists(dir.Path() / "xdg"));
    EXPECT_FALSE(fs::exists(dir.Path() / "home"));
    // An existing $HOME gets ~/.cache/sphocc; an existing $XDG_CACHE_HOME its sphocc folder.
    fs::create_directories(dir.Path() / "home");
    EXPECT_EQ(ResolveSphereCacheDir({}, {}), dir.Path() / "home" / ".cache" / "sphocc");
    fs::create_directories(dir.Path() / "xdg");
    EXPECT_EQ(ResolveSphereCacheDir({}, {}), dir.Path() / "xdg" / "sphocc");
    // $SPHOCC_CACHE_DIR: before the scene's folder and the user cache; its parent must exist.
    setenv("SPHOCC_CACHE_DIR", (dir.Path() / "env").c_str(), 1);
    EXPECT_EQ(ResolveSphereCacheDir({}, dir.Path() / "scene.json"), dir.Path() / "env");
    EXPECT_EQ(ResolveSphereCacheDir(dir.Path() / "mine", {}), dir.Path() / "mine");
    setenv("SPHOCC_CACHE_DIR", (dir.Path() / "no" / "env").c_str(), 1);
    EXPECT_EQ(ResolveSphereCacheDir({}, {}), fs::path());
    EXPECT_FALSE(fs::exists(dir.Path() / "no"));
    unsetenv("SPHOCC_CACHE_DIR");
    setenv("HOME", home.c_str(), 1);
    if (xdgWas) {
        setenv("XDG_CACHE_HOME", xdg.c_str(), 1);
    } else {
        unsetenv("XDG_CACHE_HOME");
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

// The radius factor cache (CalibrateCut with a directory).

// A calibrated-cut fixture: a UV sphere, a fake tree over its vertices, a cut of 5 spheres and
// fewer calibration lines than the default (fast; still thousands of mesh hits).
struct CalibrationCase {
    TriangleMesh mesh = UvSphere(8, 16);
    SphereGenParams params;
    std::string treeKey;
    std::vector<Sphere> cut;
    CalibrationCase() {
        params.calibrationLines = 20000;
        treeKey = SphereCacheKey(mesh, params);
        int calls = 0;
        auto tree = FakeGenerator{&calls}(mesh, params);
        EXPECT_TRUE(tree.ok());
        if (tree.ok()) cut = tree->Cut(5);
    }
    fs::path File(const fs::path& dir) const {
        return CalibrationCachePath(dir, treeKey, CalibrationCacheKey(treeKey, params, cut));
    }
};

void ExpectSameBits(const std::vector<Sphere>& a, const std::vector<Sphere>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(std::bit_cast<uint32_t>(a[i].centre.x), std::bit_cast<uint32_t>(b[i].centre.x));
        EXPECT_EQ(std::bit_cast<uint32_t>(a[i].centre.y), std::bit_cast<uint32_t>(b[i].centre.y));
        EXPECT_EQ(std::bit_cast<uint32_t>(a[i].centre.z), std::bit_cast<uint32_t>(b[i].centre.z));
        EXPECT_EQ(std::bit_cast<uint32_t>(a[i].radius), std::bit_cast<uint32_t>(b[i].radius)) << i;
    }
}

TEST(RadiusFactorCache, MissComputesThenHitGivesTheSameSpheresBitForBit) {
    TempDir dir("factor");
    CalibrationCase c;
    ASSERT_EQ(c.cut.size(), 5u);
    // The factor by hand, as GenerateSpheres' calibration computes it.
    auto meter =
        GssaMeter::Build(c.mesh, c.params.calibrationLines, HashCombine(c.params.seed, 0xca1ull));
    ASSERT_TRUE(meter.ok()) << meter.error().Message();
    const double f = RadiusFactor(meter->Lines(), c.cut, meter->MeshProbability());
    ASSERT_NE(f, 1.0);  // the test means something only if the radii change
    std::vector<Sphere> expected = c.cut;
    ScaleRadii(expected, f);

    CalibrationSource source = CalibrationSource::None;
    std::vector<Sphere> uncached = c.cut;
    ASSERT_TRUE(CalibrateCut(c.mesh, c.params, uncached, {}, {}, &source).ok());
    EXPECT_EQ(source, CalibrationSource::Computed);
    ExpectSameBits(uncached, expected);

    std::vector<Sphere> miss = c.cut, hit = c.cut;
    ASSERT_TRUE(CalibrateCut(c.mesh, c.params, miss, dir.Path(), c.treeKey, &source).ok());
    EXPECT_EQ(source, CalibrationSource::Computed);
    ASSERT_TRUE(fs::exists(c.File(dir.Path())));
    const int warnings = WarningCount();
    ASSERT_TRUE(CalibrateCut(c.mesh, c.params, hit, dir.Path(), c.treeKey, &source).ok());
    EXPECT_EQ(source, CalibrationSource::Cached);
    EXPECT_EQ(WarningCount(), warnings);
    ExpectSameBits(miss, expected);
    ExpectSameBits(hit, expected);
    // The file holds the double itself; an empty tree key is computed from the mesh.
    auto text = ReadFile(c.File(dir.Path()));
    ASSERT_TRUE(text.ok());
    const std::string key = CalibrationCacheKey(c.treeKey, c.params, c.cut);
    auto stored = ParseCalibrationCache(*text, key, "entry");
    ASSERT_TRUE(stored.ok()) << stored.error().Message();
    EXPECT_EQ(std::bit_cast<uint64_t>(*stored), std::bit_cast<uint64_t>(f));
    std::vector<Sphere> again = c.cut;
    ASSERT_TRUE(CalibrateCut(c.mesh, c.params, again, dir.Path(), {}, &source).ok());
    EXPECT_EQ(source, CalibrationSource::Cached);
    ExpectSameBits(again, expected);
}

TEST(RadiusFactorCache, AHitUsesTheStoredFactor) {
    // A valid entry with another factor: the spheres follow the file, so the hit is real.
    TempDir dir("factor-used");
    CalibrationCase c;
    const std::string key = CalibrationCacheKey(c.treeKey, c.params, c.cut);
    ASSERT_TRUE(WriteFileAtomic(c.File(dir.Path()), FormatCalibrationCache(0.5, key)).ok());
    std::vector<Sphere> got = c.cut, expected = c.cut;
    ScaleRadii(expected, 0.5);
    CalibrationSource source = CalibrationSource::None;
    ASSERT_TRUE(CalibrateCut(c.mesh, c.params, got, dir.Path(), c.treeKey, &source).ok());
    EXPECT_EQ(source, CalibrationSource::Cached);
    ExpectSameBits(got, expected);
}

TEST(RadiusFactorCache, KeyDependsOnTheCutTheLinesAndTheTree) {
    CalibrationCase c;
    const std::string k = CalibrationCacheKey(c.treeKey, c.params, c.cut);
    EXPECT_EQ(k.size(), 32u);
    EXPECT_EQ(k, CalibrationCacheKey(c.treeKey, c.params, c.cut));
    SphereGenParams q = c.params;
    q.calibrationLines = 20001;
    EXPECT_NE(k, CalibrationCacheKey(c.treeKey, q, c.cut));
    q = c.params;
    q.seed = 7;
    EXPECT_NE(k, CalibrationCacheKey(c.treeKey, q, c.cut));
    EXPECT_NE(k, CalibrationCacheKey(std::string(32, '0'), c.params, c.cut));
    std::vector<Sphere> nudged = c.cut;
    nudged[2].radius = std::nextafter(nudged[2].radius, 10.0f);
    EXPECT_NE(k, CalibrationCacheKey(c.treeKey, c.params, nudged));
    EXPECT_NE(k, CalibrationCacheKey(c.treeKey, c.params, std::span(c.cut).first(4)));
    // One file per cut, beside the tree's entry.
    const fs::path a = CalibrationCachePath("d", c.treeKey, k);
    EXPECT_EQ(a.parent_path(), fs::path("d"));
    EXPECT_EQ(a.filename().string().rfind("spheres-" + c.treeKey + "-", 0), 0u);
}

TEST(RadiusFactorCache, FormatRoundTripsEveryDoubleBitForBit) {
    const std::string key(32, 'c');
    for (double f :
         {1.0, 0.8, 1.25, std::nextafter(1.0, 2.0), 0.8632934093475342, 1e-300, 5e-324, 3.5e300}) {
        auto back = ParseCalibrationCache(FormatCalibrationCache(f, key), key, "e");
        ASSERT_TRUE(back.ok()) << f << ": " << back.error().Message();
        EXPECT_EQ(std::bit_cast<uint64_t>(*back), std::bit_cast<uint64_t>(f)) << f;
    }
}

TEST(RadiusFactorCache, CorruptOrStaleEntriesAreRecomputed) {
    TempDir dir("factor-stale");
    CalibrationCase c;
    std::vector<Sphere> expected = c.cut;
    ASSERT_TRUE(CalibrateCut(c.mesh, c.params, expected, dir.Path(), c.treeKey).ok());
    const fs::path file = c.File(dir.Path());
    auto good = ReadFile(file);
    ASSERT_TRUE(good.ok());
    const std::string key = CalibrationCacheKey(c.treeKey, c.params, c.cut);
    auto replace = [](std::string s, const std::string& from, const std::string& to) {
        size_t at = s.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        if (at != std::string::npos) s.replace(at, from.size(), to);
        return s;
    };
    const size_t bitsAt = good->find("bits ") + 5;
    std::string otherBits = *good;
    otherBits[bitsAt + 15] = otherBits[bitsAt + 15] == '0' ? '1' : '0';
    const std::vector<std::pair<std::string, std::string>> bad{
        {"truncated", good->substr(0, good->size() / 2)},
        {"no final newline", good->substr(0, good->size() - 1)},
        {"empty", ""},
        {"a byte too many", *good + "x"},
        {"a line too many", *good + "more 1\n"},
        {"another key", replace(*good, key, std::string(32, '0'))},
        {"another version", replace(*good, "sphocc-radius-factor 1\n", "sphocc-radius-factor 0\n")},
        {"another format", replace(*good, "sphocc-radius-factor", "sphocc-radius-factoR")},
        {"edited bits", otherBits},
        {"edited factor", replace(*good, "factor 0x", "factor -0x")},
        {"short bits", replace(*good, "bits ", "bits 0")},
        {"upper-case bits",
         FormatCalibrationCache(std::bit_cast<double>(0x3FEB91D940000000ull), key)
             .replace(bitsAt, 16, "3FEB91D940000000")},
        {"another spelling of the factor", replace(*good, "factor 0x", "factor 0X")},
        {"zero factor", FormatCalibrationCache(0.0, key)},
        {"infinite factor", FormatCalibrationCache(HUGE_VAL, key)},
        {"NaN factor", FormatCalibrationCache(std::nan(""), key)},
        // Well formed, but no factor the calibration can give (1e300 would break every later
        // render of the scene): CheckRadiusFactorPlausible.
        {"factor 1e300", FormatCalibrationCache(1e300, key)},
        {"factor 1e6", FormatCalibrationCache(1e6, key)},
        {"factor 1e-6", FormatCalibrationCache(1e-6, key)},
        {"factor 5e-324", FormatCalibrationCache(5e-324, key)},
        {"too large", std::string(5000, 'x')},
    };
    for (const auto& [what, bytes] : bad) {
        ASSERT_TRUE(WriteFileAtomic(file, bytes).ok());
        const int warnings = WarningCount();
        CalibrationSource source = CalibrationSource::None;
        std::vector<Sphere> got = c.cut;
        ASSERT_TRUE(CalibrateCut(c.mesh, c.params, got, dir.Path(), c.treeKey, &source).ok());
        EXPECT_EQ(source, CalibrationSource::Computed) << what;
        EXPECT_GT(WarningCount(), warnings) << what;
        ExpectSameBits(got, expected);
        auto now = ReadFile(file);  // overwritten with a good entry
        ASSERT_TRUE(now.ok());
        EXPECT_EQ(*now, *good) << what;
    }
}

// A factor the calibration cannot give for the cut is refused naming the entry (and such
// entries are recomputed: CorruptOrStaleEntriesAreRecomputed); exactly 1 always passes.
TEST(RadiusFactorCache, ImplausibleFactorsAreRefused) {
    CalibrationCase c;
    for (double f : {1e300, 1e6, 1e-6, 1e-300, 5e-324}) {
        auto check = CheckRadiusFactorPlausible(f, c.mesh, c.params, c.cut, "x.factor");
        ASSERT_FALSE(check.ok()) << f;
        EXPECT_NE(check.error().Message().find("x.factor"), std::string::npos);
        EXPECT_NE(check.error().Message().find("outside"), std::string::npos);
    }
    EXPECT_TRUE(CheckRadiusFactorPlausible(1.0, c.mesh, c.params, c.cut, "e").ok());
}

// The factors RadiusFactor gives are within the bounds: meshes of several shapes, cuts of one to
// many spheres (few spheres need the largest factors), spheres placed well and badly.
TEST(RadiusFactorCache, ComputedFactorsArePlausible) {
    const std::vector<TriangleMesh> meshes{UvSphere(8, 16), Cube(1), Box({10, 0.5f, 0.5f})};
    int calls = 0;
    for (size_t m = 0; m < meshes.size(); ++m) {
        SphereGenParams params;
        params.calibrationLines = 20000;
        auto tree = FakeGenerator{&calls}(meshes[m], params);
        ASSERT_TRUE(tree.ok());
        auto meter = GssaMeter::Build(meshes[m], params.calibrationLines,
                                      HashCombine(params.seed, 0xca1ull));
        ASSERT_TRUE(meter.ok()) << meter.error().Message();
        for (size_t n : {size_t(1), size_t(2), size_t(5), tree->InitialCount()}) {
            for (float shrink : {1.0f, 0.01f, 20.0f}) {
                std::vector<Sphere> cut = tree->Cut(n);
                for (Sphere& s : cut) s.radius *= shrink;
                const double f = RadiusFactor(meter->Lines(), cut, meter->MeshProbability());
                auto check = CheckRadiusFactorPlausible(f, meshes[m], params, cut, "e");
                EXPECT_TRUE(check.ok()) << "mesh " << m << ", " << n << " spheres x " << shrink
                                        << ": " << check.error().Message();
            }
        }
    }
}

TEST(RadiusFactorCache, ParseErrorsNameTheEntryAndTheLine) {
    const std::string key(32, 'a');
    auto e = ParseCalibrationCache("sphocc-radius-factor 1\nkey " + key + "\nbits 12\n", key,
                                   "x.factor");
    ASSERT_FALSE(e.ok());
    EXPECT_NE(e.error().Message().find("x.factor"), std::string::npos);
    EXPECT_NE(e.error().Message().find("truncated"), std::string::npos);
    std::string text = FormatCalibrationCache(0.75, key);
    text.replace(text.find("bits ") + 5, 1, "g");
    e = ParseCalibrationCache(text, key, "x.factor");
    ASSERT_FALSE(e.ok());
    EXPECT_NE(e.error().Message().find("line 3"), std::string::npos) << e.error().Message();
}

TEST(RadiusFactorCache, NoDirectoryOrNoCalibration) {
    TempDir dir("factor-off");
    CalibrationCase c;
    CalibrationSource source = CalibrationSource::Cached;
    std::vector<Sphere> a = c.cut, b = c.cut;
    ASSERT_TRUE(CalibrateCut(c.mesh, c.params, a, {}, c.treeKey, &source).ok());
    EXPECT_EQ(source, CalibrationSource::Computed);
    ASSERT_TRUE(CalibrateCut(c.mesh, c.params, b, {}, c.treeKey, &source).ok());
    EXPECT_EQ(source, CalibrationSource::Computed);
    ExpectSameBits(a, b);
    // Calibration off, or an empty cut: the spheres as they are, no entry written.
    SphereGenParams off = c.params;
    off.calibrate = false;
    std::vector<Sphere> same = c.cut, none;
    ASSERT_TRUE(CalibrateCut(c.mesh, off, same, dir.Path(), c.treeKey, &source).ok());
    EXPECT_EQ(source, CalibrationSource::None);
    ExpectSameBits(same, c.cut);
    ASSERT_TRUE(CalibrateCut(c.mesh, c.params, none, dir.Path(), c.treeKey, &source).ok());
    EXPECT_EQ(source, CalibrationSource::None);
    EXPECT_TRUE(fs::is_empty(dir.Path()));
}

// End to end with the real generator (GenerateSpheres): a cache miss, then a hit with the same
// spheres, and --spheres overriding the count from the same cached tree.
TEST(SphereCache, MakeVisibilityGeneratesOnceThenHits) {
    TriangleMesh probe = Cube(1);
    SphereGenParams few;
    few.nSamples = 200;
    auto gen = GenerateSphereTree(probe, few);
    if (!gen.ok() && gen.error().Message().find("cannot generate") != std::string::npos) {
        SPHOCC_SKIP_OR_FAIL() << gen.error().Message();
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
    opt.smallMeshTriangles = 0;  // spheres for the 48-triangle cube (not a small mesh)
    VisibilityInfo i1, i2, i3;
    auto v1 = MakeVisibility(*rs, scene, opt, &i1);
    ASSERT_TRUE(v1.ok()) << v1.error().Message();
    EXPECT_EQ(i1.cacheMisses, 1u);
    EXPECT_EQ(i1.cacheHits, 0u);
    EXPECT_EQ(i1.calibrationMisses, 1u);
    EXPECT_EQ(i1.calibrationHits, 0u);
    EXPECT_TRUE(fs::is_directory(dir.Path() / ".sphocc-cache"));
    auto v2 = MakeVisibility(*rs, scene, opt, &i2);
    ASSERT_TRUE(v2.ok()) << v2.error().Message();
    EXPECT_EQ(i2.cacheHits, 1u);
    EXPECT_EQ(i2.cacheMisses, 0u);
    EXPECT_EQ(i2.calibrationHits, 1u);
    EXPECT_EQ(i2.calibrationMisses, 0u);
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
    // The first render computed the factor, the second read it: the same sets bit for bit.
    const auto* sv1 = dynamic_cast<const SphereVisibility*>(v1->get());
    ASSERT_NE(sv1, nullptr);
    auto expectSet = [&](const SphereVisibility* s) {
        ASSERT_NE(s, nullptr);
        ASSERT_EQ(s->Set().Size(), expected.size());
        for (size_t i = 0; i < expected.size(); ++i) {
            EXPECT_EQ(s->Set().At(i).centre, expected[i].centre) << i;
            EXPECT_EQ(std::bit_cast<uint32_t>(s->Set().At(i).radius),
                      std::bit_cast<uint32_t>(expected[i].radius))
                << i;
        }
    };
    expectSet(sv);
    expectSet(sv1);
    // The first render wrote the calibrated cut; the second read it (no tree, no factor).
    EXPECT_EQ(i1.cutCacheHits, 0u);
    EXPECT_EQ(i2.cutCacheHits, 1u);
    opt.spheresOverride = 2;
    auto v3 = MakeVisibility(*rs, scene, opt, &i3);
    ASSERT_TRUE(v3.ok());
    EXPECT_EQ(i3.cacheHits, 1u);
    EXPECT_EQ(i3.cutCacheHits, 0u);       // another count, another cut: from the tree
    EXPECT_EQ(i3.calibrationMisses, 1u);  // another cut, another factor
    EXPECT_EQ(i3.spheresPerObject[0].second, 2u);

    // A bad cut entry (a radius made NaN, then a truncated one) is not trusted: a warning, the
    // set cut from the tree again (the same bits), and the entry written whole again.
    opt.spheresOverride = -1;
    const fs::path cache = dir.Path() / ".sphocc-cache";
    auto slurp = [](const fs::path& f) {
        auto r = ReadFile(f);
        return r ? *r : std::string();
    };
    const std::string mark = "\nspheres " + std::to_string(i1.spheresPerObject[0].second) + " of";
    fs::path cutFile;
    for (const auto& e : fs::directory_iterator(cache)) {
        if (e.path().extension() == ".cut" && slurp(e.path()).find(mark) != std::string::npos) {
            cutFile = e.path();
        }
    }
    ASSERT_FALSE(cutFile.empty()) << "no cut entry for the 8-sphere set in " << cache;
    const std::string whole = slurp(cutFile);
    std::string nanRadius = whole;
    nanRadius.replace(nanRadius.size() - 9, 8, "7fc00000");  // the last sphere's radius
    for (const std::string& bad : {nanRadius, whole.substr(0, whole.size() / 2)}) {
        ASSERT_TRUE(WriteFileAtomic(cutFile, bad).ok());
        std::vector<std::string> warnings;
        SetLogSink([&](LogLevel level, const char* m) {
            if (level == LogLevel::Warning) warnings.push_back(m);
        });
        VisibilityInfo i4;
        auto v4 = MakeVisibility(*rs, scene, opt, &i4);
        SetLogSink(nullptr);
        ASSERT_TRUE(v4.ok()) << v4.error().Message();
        EXPECT_EQ(i4.cutCacheHits, 0u);
        EXPECT_EQ(i4.cacheHits, 1u);
        EXPECT_EQ(i4.calibrationHits, 1u);
        ASSERT_EQ(warnings.size(), 1u);
        EXPECT_NE(warnings[0].find("bad sphere cut cache entry"), std::string::npos) << warnings[0];
        EXPECT_NE(warnings[0].find(cutFile.string()), std::string::npos) << warnings[0];
        expectSet(dynamic_cast<const SphereVisibility*>(v4->get()));
        EXPECT_EQ(slurp(cutFile), whole);
    }
}

// The cut entry's text: written and read back bit for bit (negative zero, subnormals and the
// largest float included, and the quality's doubles), refused when off its form, and checked
// against the mesh.
TEST(SphereCache, CutEntriesRoundTripAndRefuseBadText) {
    const std::string key(32, 'a');
    CachedCut cut;
    cut.available = 40;
    cut.jaccard = 0.1 + 0.2;  // not a short decimal
    cut.bestJaccard = 0.93;
    cut.spheres = {{Vec3f(-0.0f, 1e-40f, 0.25f), 0.5f},
                   {Vec3f(-0.3f, 0.1f, std::numeric_limits<float>::max()), 1e-30f},
                   {Vec3f(0.1f, -0.2f, 0.3f), 0.125f}};
    const std::string text = FormatCutCache(cut, key);
    auto back = ParseCutCache(text, key, "c.cut");
    ASSERT_TRUE(back.ok()) << back.error().Message();
    EXPECT_EQ(back->available, 40u);
    EXPECT_EQ(std::bit_cast<uint64_t>(back->jaccard), std::bit_cast<uint64_t>(cut.jaccard));
    EXPECT_EQ(back->bestJaccard, 0.93);
    ExpectSameBits(back->spheres, cut.spheres);

    auto refused = [&](const std::string& bad, const std::string& why) {
        auto r = ParseCutCache(bad, key, "c.cut");
        ASSERT_FALSE(r.ok()) << why;
        EXPECT_NE(r.error().Message().find("c.cut"), std::string::npos) << why;
    };
    refused("", "empty");
    refused(text.substr(0, text.size() - 1), "no final newline");
    refused(text.substr(0, text.rfind('\n', text.size() - 2) + 1), "a sphere line missing");
    refused(text + "00000000 00000000 00000000 3f800000\n", "a sphere line extra");
    refused("sphocc-sphere-cut 1" + text.substr(text.find('\n')), "another version");
    {
        // The quality line: missing, short, upper-case, or a Jaccard outside [0, 1].
        const size_t at = text.find("jaccard "), end = text.find('\n', at);
        const std::string line = text.substr(at, end - at);
        auto with = [&](const std::string& l) { return text.substr(0, at) + l + text.substr(end); };
        refused(text.substr(0, at) + text.substr(end + 1), "no quality line");
        refused(with(line.substr(0, line.size() - 1)), "a short quality number");
        std::string upper = line;
        upper[10] = 'D';
        refused(with(upper), "upper-case quality");
        CachedCut over = cut;
        over.bestJaccard = 1.5;
        refused(FormatCutCache(over, key), "a Jaccard above 1");
        over.bestJaccard = std::numeric_limits<double>::quiet_NaN();
        refused(FormatCutCache(over, key), "a NaN Jaccard");
    }
    refused("sphocc-sphere-cat 1" + text.substr(text.find('\n')), "another format");
    EXPECT_FALSE(ParseCutCache(text, std::string(32, 'b'), "c.cut").ok()) << "another key";
    std::string upper = text;
    upper.replace(upper.size() - 9, 8, "3E000000");
    refused(upper, "upper-case hex");
    std::string spaced = text;
    spaced.replace(spaced.size() - 10, 1, "  ");
    refused(spaced, "two spaces");
    std::string counts = text;
    counts.replace(counts.find("spheres 3 of 40"), 15, "spheres 3 of +40");
    refused(counts, "a count off the canonical form");

    // Plausible for a cube of side 2: min(count, available) spheres near it, radii in range.
    const TriangleMesh cube = Cube(2);
    CachedCut fits;
    fits.available = 40;
    fits.spheres = {{Vec3f(0.5f, 0, 0), 0.7f}, {Vec3f(-0.5f, 0, 0), 0.7f}, {Vec3f(0), 0.2f}};
    EXPECT_TRUE(CheckCutPlausible(fits, 3, cube, "c.cut").ok());
    EXPECT_FALSE(CheckCutPlausible(fits, 4, cube, "c.cut").ok()) << "fewer than asked";
    CachedCut few = fits;
    few.available = 3;
    EXPECT_TRUE(CheckCutPlausible(few, 8, cube, "c.cut").ok()) << "all the tree has";
    auto implausible = [&](Sphere s, const std::string& why) {
        CachedCut c = fits;
        c.spheres[1] = s;
        auto st = CheckCutPlausible(c, 3, cube, "c.cut");
        ASSERT_FALSE(st.ok()) << why;
        EXPECT_NE(st.error().Message().find("c.cut"), std::string::npos) << why;
        EXPECT_NE(st.error().Message().find("sphere 1"), std::string::npos) << why;
    };
    implausible({Vec3f(0), std::numeric_limits<float>::quiet_NaN()}, "NaN radius");
    implausible({Vec3f(0), 0.0f}, "zero radius");
    implausible({Vec3f(0), 40.0f}, "a radius of 11 diagonals");
    implausible({Vec3f(5, 0, 0), 0.5f}, "a centre beyond the box grown by the diagonal");
    implausible({Vec3f(std::numeric_limits<float>::infinity(), 0, 0), 0.5f}, "infinite centre");
    CachedCut none = fits;
    none.spheres.clear();
    none.available = 0;
    EXPECT_FALSE(CheckCutPlausible(none, 3, cube, "c.cut").ok()) << "empty";
}

}  // namespace
}  // namespace sphocc
