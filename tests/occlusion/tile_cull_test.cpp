// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Tile culling (docs/occlusion.md, "Tile culling"): OccludedTile must give the scalar reference's
// answers for every point of the tile's ball, and the cull must drop most (light, cluster) pairs
// on a tight tile.
#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <span>
#include <string>
#include <vector>

#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/occlusion/tile_cull.h>

#include "random_scene.h"

namespace sphocc {
namespace {

// A point uniformly in the ball (b, rho).
Vec3f InBall(Rng& rng, Vec3f b, float rho) {
    for (;;) {
        Vec3f d = testing::RandomIn(rng, Vec3f(-1), Vec3f(1));
        if (LengthSquared(d) <= 1) return b + d * rho;
    }
}

// Lights: anywhere around the cube, just inside and outside the cone edges of the spheres seen
// from b, and straight behind sphere centres.
std::vector<Vec3f> TileLights(Rng& rng, const std::vector<Sphere>& spheres, Vec3f b, size_t n) {
    std::vector<Vec3f> lights;
    for (size_t i = 0; i < n; ++i) {
        const Sphere& s = spheres[rng.UniformInt(uint32_t(spheres.size()))];
        const float t = Distance(s.centre, b);
        switch (i % 3) {
            case 0:
                lights.push_back(testing::RandomIn(rng, Vec3f(-1), Vec3f(2)));
                break;
            case 1: {
                if (!(t > s.radius)) {
                    lights.push_back(testing::RandomIn(rng, Vec3f(-1), Vec3f(2)));
                    break;
                }
                const Vec3f u = (s.centre - b) / t;
                const float gamma = std::asin(s.radius / t);
                const float angle = gamma * (1.0f + 4e-4f * (rng.Uniform() - 0.5f));
                lights.push_back(b + testing::DirectionAtAngle(u, angle, rng) *
                                         (t * (1.0f + 2.0f * rng.Uniform())));
                break;
            }
            default:
                lights.push_back(b + (s.centre - b) * (1.0f + 2.0f * rng.Uniform()));
        }
    }
    return lights;
}

// nSpheres random spheres sized so that they cover the unit cube about once, with object ids
// 0, 1, 2 in turn (for the exclude policy).
struct RandomSphereSet {
    std::vector<Sphere> spheres;
    Result<OccluderSet> set;
};
RandomSphereSet MakeRandomSet(Rng& rng, size_t nSpheres) {
    const float rMax = 1.2f / std::sqrt(float(nSpheres));
    std::vector<Sphere> spheres = testing::RandomSpheres(rng, nSpheres, 0.2f * rMax, rMax);
    std::vector<uint32_t> ids(nSpheres);
    for (size_t i = 0; i < nSpheres; ++i) ids[i] = uint32_t(i % 3);
    auto set = OccluderSet::Create(spheres, ids);
    return {std::move(spheres), std::move(set)};
}

// Many small objects (the many-object scene's case: most clusters far from a tile, whole cluster
// groups outside a point's cone): nObjects tight blobs of perObject spheres on a jittered grid
// over the unit square, at random heights, object id = blob.
RandomSphereSet MakeManyObjects(Rng& rng, size_t nObjects, size_t perObject) {
    std::vector<Sphere> spheres;
    std::vector<uint32_t> ids;
    const size_t side = size_t(std::ceil(std::sqrt(float(nObjects))));
    for (size_t o = 0; o < nObjects; ++o) {
        const Vec3f centre(
            (float(o % side) + 0.5f) / float(side) + 0.2f * (rng.Uniform() - 0.5f) / float(side),
            (float(o / side) + 0.5f) / float(side), 0.5f * rng.Uniform());
        const float extent = 0.4f / float(side);
        for (size_t k = 0; k < perObject; ++k) {
            const Vec3f c = centre + testing::RandomIn(rng, Vec3f(-extent), Vec3f(extent));
            spheres.push_back({c, extent * (0.1f + 0.3f * rng.Uniform())});
            ids.push_back(uint32_t(o));
        }
    }
    auto set = OccluderSet::Create(spheres, ids);
    return {std::move(spheres), std::move(set)};
}

// OccludedTile against the reference on tiles around and inside the set, every self-shadow
// policy and search, random kept masks (objects 0 .. nObjects - 1).
void CheckTileSet(const RandomSphereSet& made, uint32_t nObjects, Rng& rng) {
    const std::vector<Sphere>& spheres = made.spheres;
    const Result<OccluderSet>& set = made.set;
    const size_t nSpheres = spheres.size();
    ASSERT_TRUE(bool(set));
    TileCull tile;
    OccluderQuery query;
    size_t blocked = 0, total = 0;
    for (int k = 0; k < 12; ++k) {
        const float rho = k % 3 == 0 ? 1e-3f : k % 3 == 1 ? 0.05f : 0.4f;
        // Tile balls around the cube, one around a sphere's centre (points inside spheres).
        Vec3f b = k % 4 == 3 ? spheres[rng.UniformInt(uint32_t(nSpheres))].centre
                             : testing::RandomIn(rng, Vec3f(-0.3f), Vec3f(1.3f));
        std::vector<Vec3f> lights = TileLights(rng, spheres, b, 200 + 37 * size_t(k));
        tile.Reset(*set, b, rho, lights);
        const size_t nWords = tile.NumWords();
        std::vector<uint32_t> kept(nWords), out(nWords);
        for (int p = 0; p < 24; ++p) {
            const Vec3f x = p == 0 ? b : InBall(rng, b, rho);
            const Vec3f n = p % 5 == 4 ? Vec3f(0.0f) : testing::RandomUnit(rng);
            QueryOptions o;
            o.selfShadow = SelfShadow(p % 3);
            // An object of the set, or none (p % 4 == 3 with 3 objects).
            o.object = nObjects == 3 ? uint32_t(p % 4) : rng.UniformInt(nObjects);
            o.search = OccluderSearch(p % 3);  // Linear, Tree, Auto: OccludedTile serves any
            o.tileOnly = p % 4 == 1;
            for (size_t w = 0; w < nWords; ++w) {
                kept[w] = 0;
                for (size_t j = 0; j < TileCull::kWord; ++j) {
                    const size_t i = w * TileCull::kWord + j;
                    if (i < lights.size() && (p % 2 == 0 || rng.Uniform() < 0.7f)) {
                        kept[w] |= 1u << j;
                    }
                }
            }
            query.Reset(*set, x, n, o);
            query.OccludedTile(tile, kept, out);
            for (size_t i = 0; i < lights.size(); ++i) {
                const bool isKept = (kept[i / 16] >> (i % 16)) & 1u;
                const bool got = (out[i / 16] >> (i % 16)) & 1u;
                if (!isKept) {
                    ASSERT_FALSE(got) << "light " << i << " was not asked for";
                    continue;
                }
                const bool want = OccludedReference(*set, x, n, o, lights[i]);
                ASSERT_EQ(got, want)
                    << nSpheres << " spheres, tile " << k << ", point " << p << ", light " << i;
                blocked += want;
                ++total;
            }
        }
    }
    EXPECT_GT(blocked, total / 50) << "the workload must block some lights";
    EXPECT_LT(blocked, total * 19 / 20) << "and leave some unblocked";
}

void CheckTiles(size_t nSpheres, uint64_t seed) {
    Rng rng(seed, nSpheres);
    CheckTileSet(MakeRandomSet(rng, nSpheres), 3, rng);
}

// OccludedTile against the reference for points of the ball (b, rho), every light kept.
void CheckPoints(const TileCull& tile, const OccluderSet& set, Vec3f b, float rho,
                 const std::vector<Vec3f>& lights, Rng& rng, const std::string& what,
                 size_t* blocked) {
    OccluderQuery query;
    const size_t nWords = tile.NumWords();
    std::vector<uint32_t> kept(nWords, 0), out(nWords);
    for (size_t i = 0; i < lights.size(); ++i) kept[i / 16] |= 1u << (i % 16);
    for (int p = 0; p < 8; ++p) {
        const Vec3f x = p == 0 ? b : InBall(rng, b, rho);
        QueryOptions o;
        o.selfShadow = SelfShadow(p % 3);
        o.object = uint32_t(p % 4);
        query.Reset(set, x, Vec3f(0.0f), o);
        query.OccludedTile(tile, kept, out);
        for (size_t i = 0; i < lights.size(); ++i) {
            const bool got = (out[i / 16] >> (i % 16)) & 1u;
            const bool want = OccludedReference(set, x, Vec3f(0.0f), o, lights[i]);
            ASSERT_EQ(got, want) << what << ", point " << p << ", light " << i;
            *blocked += want;
        }
    }
}

TEST(TileCull, WordBallsOfOrderedReusedAndChangedLights) {
    // Lights sorted along x, so that a word's 16 lights are close together and the word balls
    // (TileCull::Reset's first test) drop whole words; the same array for several tiles (the
    // word balls are kept), then the same number of lights moved (they must be derived again),
    // and a word with a NaN light (never skipped: its other lights still get their answers).
    Rng rng(12);
    auto [spheres, set] = MakeRandomSet(rng, 100);
    ASSERT_TRUE(bool(set));
    const Vec3f b0 = testing::RandomIn(rng, Vec3f(-0.3f), Vec3f(1.3f));
    std::vector<Vec3f> lights = TileLights(rng, spheres, b0, 320);
    std::sort(lights.begin(), lights.end(), [](Vec3f p, Vec3f q) { return p.x < q.x; });
    TileCull tile;
    size_t blocked = 0;
    for (int k = 0; k < 6; ++k) {
        if (k == 3) {
            for (Vec3f& y : lights) y = y * 0.8f + Vec3f(0.1f, 0.3f, -0.05f);
        }
        if (k == 5) lights[37] = Vec3f(std::nanf(""), 0.5f, 0.5f);
        const float rho = k % 2 ? 0.02f : 0.15f;
        const Vec3f b = k == 0 ? b0 : testing::RandomIn(rng, Vec3f(-0.3f), Vec3f(1.3f));
        tile.Reset(*set, b, rho, lights);
        CheckPoints(tile, *set, b, rho, lights, rng, "tile " + std::to_string(k), &blocked);
    }
    EXPECT_GT(blocked, 100u) << "the workload must block some lights";
}

TEST(TileCull, MatchesReference10Spheres) { CheckTiles(10, 1); }
TEST(TileCull, MatchesReference100Spheres) { CheckTiles(100, 2); }
TEST(TileCull, MatchesReference1000Spheres) { CheckTiles(1000, 3); }
TEST(TileCull, MatchesReferenceManyObjects) {
    // 100 objects of 40 spheres: the cluster groups' cones (OccludedTile's first level) must
    // keep every light that a sphere of the group blocks.
    Rng rng(4);
    const RandomSphereSet made = MakeManyObjects(rng, 100, 40);
    ASSERT_TRUE(bool(made.set));
    EXPECT_GT(made.set->NumGroups(), 20u);
    CheckTileSet(made, 100, rng);
}

TEST(TileCull, TightTileDropsMostPairs) {
    // Not a timing: a small tile among small spheres must leave far fewer candidate
    // (light, cluster) pairs than lights x clusters, and a light whose capsule misses every
    // sphere must have no candidate.
    Rng rng(7);
    std::vector<Sphere> spheres = testing::RandomSpheres(rng, 500, 0.005f, 0.02f);
    auto set = OccluderSet::Create(spheres);
    ASSERT_TRUE(bool(set));
    std::vector<Vec3f> lights;
    for (int i = 0; i < 500; ++i) lights.push_back(testing::RandomIn(rng, Vec3f(0), Vec3f(1)));
    lights.push_back(Vec3f(5, 5, 5));  // the segment (5,5,5)-(6,5,5) is far from every sphere
    TileCull tile;
    tile.Reset(*set, Vec3f(6, 5, 5), 0.01f, lights);
    EXPECT_LT(tile.Candidates() * 4, lights.size() * set->NumClusters());
    for (size_t c = 0; c < set->NumClusters(); ++c) EXPECT_FALSE(tile.MayBlock(c, 500));
}

TEST(TileCull, AnySphereMayBlockIsConservative) {
    // Whenever it says no sphere can block between two balls, no pair of points from them is
    // blocked (every self-shadow policy, random normals); and it does say so for some pairs.
    for (size_t nSpheres : {10, 100, 1000}) {
        Rng rng(11, nSpheres);
        const float rMax = 1.2f / std::sqrt(float(nSpheres));
        std::vector<Sphere> spheres = testing::RandomSpheres(rng, nSpheres, 0.2f * rMax, rMax);
        auto set = OccluderSet::Create(spheres);
        ASSERT_TRUE(bool(set));
        int free = 0, mayBlock = 0;
        for (int k = 0; k < 300; ++k) {
            const Sphere a{testing::RandomIn(rng, Vec3f(-0.5f), Vec3f(1.5f)),
                           0.2f * rng.Uniform() * rng.Uniform()};
            const Sphere b{testing::RandomIn(rng, Vec3f(-0.5f), Vec3f(1.5f)),
                           0.3f * rng.Uniform() * rng.Uniform()};
            if (AnySphereMayBlock(*set, a, b)) {
                ++mayBlock;
                continue;
            }
            ++free;
            for (int p = 0; p < 20; ++p) {
                // Points on the balls' surfaces (the hardest case) and inside.
                const Vec3f x = p % 2 ? a.centre + testing::RandomUnit(rng) * a.radius
                                      : InBall(rng, a.centre, a.radius);
                const Vec3f y = p % 3 ? b.centre + testing::RandomUnit(rng) * b.radius
                                      : InBall(rng, b.centre, b.radius);
                QueryOptions o;
                o.selfShadow = SelfShadow(p % 3);
                ASSERT_FALSE(OccludedReference(*set, x, testing::RandomUnit(rng), o, y))
                    << nSpheres << " spheres, pair " << k;
            }
        }
        EXPECT_GT(free, 10) << nSpheres;
        EXPECT_GT(mayBlock, 10) << nSpheres;
    }
}

TEST(TileCull, OccludedAmongTheHullsSpheresMatchesReference) {
    // Points in ball a, lights in ball b: the query over SpheresMayBlock(a, b)'s spheres alone
    // gives the reference's answers (every policy); over every sphere too.
    for (size_t nSpheres : {10, 100, 1000}) {
        Rng rng(13, nSpheres);
        auto [spheres, set] = MakeRandomSet(rng, nSpheres);
        ASSERT_TRUE(bool(set));
        AlignedVector<uint32_t> among;
        std::vector<uint32_t> every(nSpheres);
        for (size_t i = 0; i < nSpheres; ++i) every[i] = uint32_t(i);
        OccluderQuery q;
        size_t blocked = 0, total = 0;
        for (int k = 0; k < 40; ++k) {
            const Sphere a{testing::RandomIn(rng, Vec3f(-0.2f), Vec3f(1.2f)), 0.1f * rng.Uniform()};
            const Sphere b{testing::RandomIn(rng, Vec3f(-0.2f), Vec3f(1.2f)), 0.3f * rng.Uniform()};
            SpheresMayBlock(*set, a, b, among);
            std::vector<Vec3f> lights(1 + k % 40);
            for (Vec3f& y : lights) y = InBall(rng, b.centre, b.radius);
            std::vector<uint8_t> got(lights.size()), all(lights.size());
            for (int p = 0; p < 4; ++p) {
                const Vec3f x = InBall(rng, a.centre, a.radius);
                const Vec3f n = testing::RandomUnit(rng);
                QueryOptions o;
                o.selfShadow = SelfShadow(p % 3);
                o.object = uint32_t(p % 3);
                q.Reset(*set, x, n, o);
                q.OccludedAmong(among, lights, got);
                q.OccludedAmong(every, lights, all);
                for (size_t i = 0; i < lights.size(); ++i) {
                    const bool want = OccludedReference(*set, x, n, o, lights[i]);
                    ASSERT_EQ(bool(got[i]), want) << nSpheres << " spheres, pair " << k;
                    ASSERT_EQ(bool(all[i]), want) << nSpheres << " spheres, pair " << k;
                    blocked += want;
                    ++total;
                }
            }
        }
        EXPECT_GT(blocked, 0u) << nSpheres;
        EXPECT_LT(blocked, total) << nSpheres;
    }
}

TEST(TileCull, ScatterCompactsAndDropsNearLights) {
    // Scatter's bytes, in the order of the kept lights, against a scalar loop over IsNearLight
    // (the near-light rule's one definition); a tenth of the lights sit within the near distance
    // of the origin and must come out unblocked, and a tenth within a few ulps of it, where the
    // vector form must round exactly as the scalar one.
    Rng rng(3);
    std::vector<Sphere> spheres = {{{0.5f, 0.5f, 0.5f}, 0.1f}};
    auto set = OccluderSet::Create(spheres);
    ASSERT_TRUE(bool(set));
    const Vec3f org(0.2f, 0.3f, 0.4f);
    const float eps = 5e-4f, minD2 = NearLightLimit2(eps);
    EXPECT_EQ(minD2, 4.0f * eps * eps);
    size_t nNear = 0, nFar = 0;
    for (size_t nLights : {1, 15, 16, 17, 100, 333}) {
        std::vector<Vec3f> lights(nLights);
        for (Vec3f& y : lights) {
            const float u = rng.Uniform();
            if (u < 0.1f) {
                y = org + Vec3f(1e-4f, 0, 0);
            } else if (u < 0.2f) {
                // |y - org| = 2 eps, give or take an ulp or two of each coordinate.
                const Vec3f d = Normalize(testing::RandomIn(rng, Vec3f(-1), Vec3f(1))) * (2 * eps);
                y = org + d;
                for (int k = 0; k < 3; ++k) {
                    for (int step = int(rng.Uniform() * 5) - 2; step != 0;
                         step += step > 0 ? -1 : 1) {
                        y[k] = std::nextafter(y[k], step > 0 ? 1e9f : -1e9f);
                    }
                }
                (IsNearLight(y, org, minD2) ? nNear : nFar)++;
            } else {
                y = testing::RandomIn(rng, Vec3f(0), Vec3f(1));
            }
        }
        TileCull tile;
        tile.Reset(*set, Vec3f(0.5f), 1.0f, lights);
        std::vector<uint32_t> kept(tile.NumWords(), 0), blocked(tile.NumWords(), 0);
        std::vector<uint8_t> want;
        for (size_t i = 0; i < nLights; ++i) {
            if (rng.Uniform() < 0.3f) continue;
            kept[i / 16] |= 1u << (i % 16);
            const bool b = rng.Uniform() < 0.5f;
            if (b) blocked[i / 16] |= 1u << (i % 16);
            const Vec3f d = lights[i] - org;
            const float d2 = std::fma(d.z, d.z, std::fma(d.x, d.x, d.y * d.y));
            EXPECT_EQ(IsNearLight(lights[i], org, minD2), !(d2 > minD2));
            want.push_back(b && !IsNearLight(lights[i], org, minD2));
        }
        std::vector<uint8_t> out(want.size() + 16, 7);
        const size_t count =
            tile.Scatter(kept, blocked, org, minD2, std::span(out).first(want.size()));
        out.resize(want.size());
        EXPECT_EQ(out, want) << nLights << " lights";
        size_t ones = 0;
        for (uint8_t b : want) ones += b;
        EXPECT_EQ(count, ones);
    }
    // The boundary lights fell on both sides of it.
    EXPECT_GT(nNear, 0u);
    EXPECT_GT(nFar, 0u);
}

TEST(TileCull, EmptySetAndNoLights) {
    auto set = OccluderSet::Create(std::vector<Sphere>{});
    ASSERT_TRUE(bool(set));
    TileCull tile;
    std::vector<Vec3f> lights = {{1, 2, 3}};
    tile.Reset(*set, Vec3f(0.0f), 1.0f, lights);
    OccluderQuery q(*set, Vec3f(0.0f), Vec3f(0, 0, 1));
    std::vector<uint32_t> kept = {1u}, out = {7u};
    q.OccludedTile(tile, kept, out);
    EXPECT_EQ(out[0], 0u);
    tile.Reset(*set, Vec3f(0.0f), 1.0f, {});
    EXPECT_EQ(tile.NumWords(), 0u);
}

}  // namespace
}  // namespace sphocc
