// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Tests for OccluderSet: validation of bad spheres, SoA packing, and the hierarchy's invariants.
#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <limits>
#include <memory>
#include <vector>

#include <sphocc/math/rng.h>
#include <sphocc/occlusion/occluder_set.h>

#include "random_scene.h"

namespace sphocc {
namespace {

TEST(OccluderSet, RejectsNonFiniteAndNegativeRadii) {
    std::vector<Sphere> s = {{{0, 0, 0}, 1.0f}, {{1, 0, 0}, -0.5f}};
    auto bad = OccluderSet::Create(s, {}, "knot.spheres.json");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().Message().find("knot.spheres.json: sphere 1"), std::string::npos);
    s[1].radius = std::numeric_limits<float>::quiet_NaN();
    EXPECT_FALSE(OccluderSet::Create(s).ok());
    s[1].radius = 1.0f;
    s[1].centre.y = std::numeric_limits<float>::infinity();
    EXPECT_FALSE(OccluderSet::Create(s).ok());
}

TEST(OccluderSet, RejectsMismatchedObjectIds) {
    std::vector<Sphere> s = {{{0, 0, 0}, 1.0f}, {{1, 0, 0}, 1.0f}};
    std::vector<uint32_t> ids = {0};
    EXPECT_FALSE(OccluderSet::Create(s, ids).ok());
}

TEST(OccluderSet, PacksAlignedPaddedSoA) {
    Rng rng(3);
    auto spheres = testing::RandomSpheres(rng, 37, 0.01f, 0.05f);
    std::vector<uint32_t> ids(spheres.size());
    for (size_t i = 0; i < ids.size(); ++i) ids[i] = uint32_t(i % 3);
    auto set = OccluderSet::Create(spheres, ids);
    ASSERT_TRUE(set.ok());
    EXPECT_EQ(set->Size(), 37u);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(set->Cx()) % 64, 0u);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(set->Radius()) % 64, 0u);
    for (size_t i = 0; i < spheres.size(); ++i) {
        EXPECT_EQ(set->At(i).centre, spheres[i].centre);
        EXPECT_EQ(set->At(i).radius, spheres[i].radius);
        EXPECT_EQ(set->ObjectId(i), i % 3);
    }
    // Padding up to a multiple of 16 holds zero radii.
    for (size_t i = 37; i < 48; ++i) EXPECT_EQ(set->Radius()[i], 0.0f);
}

TEST(OccluderSet, TreeNodesContainTheirSpheresAndCoverAll) {
    Rng rng(5);
    auto spheres = testing::RandomSpheres(rng, 1000, 0.001f, 0.1f);
    auto set = OccluderSet::Create(spheres);
    ASSERT_TRUE(set.ok());
    auto nodes = set->Nodes();
    auto order = set->Order();
    ASSERT_FALSE(nodes.empty());
    std::vector<int> seen(spheres.size(), 0);
    // Walk the tree, checking each sphere lies in every ancestor's ball.
    struct Item {
        uint32_t node;
        std::vector<uint32_t> ancestors;
    };
    std::vector<Item> stack = {{0, {}}};
    while (!stack.empty()) {
        Item item = stack.back();
        stack.pop_back();
        const SphereNode& n = nodes[item.node];
        item.ancestors.push_back(item.node);
        if (n.count == 0) {
            stack.push_back({item.node + 1, item.ancestors});
            stack.push_back({n.first, item.ancestors});
            continue;
        }
        for (uint32_t k = n.first; k < n.first + n.count; ++k) {
            uint32_t i = order[k];
            seen[i]++;
            for (uint32_t a : item.ancestors) {
                const SphereNode& an = nodes[a];
                double d = Length(Vec3d(spheres[i].centre) - Vec3d(an.cx, an.cy, an.cz));
                EXPECT_LE(d + spheres[i].radius, an.radius);
            }
        }
    }
    for (int s : seen) EXPECT_EQ(s, 1);
}

TEST(OccluderSet, ClusterGroupsPartitionTheClustersAndContainTheirSpheres) {
    // Groups of at most kGroupClusters consecutive clusters, covering every cluster once, in
    // order; each group's ball contains every sphere of its clusters (the tile search skips a
    // group's clusters on its cone alone); padded with radius 0.
    for (size_t n : {1, 17, 1000}) {
        Rng rng(6, n);
        auto spheres = testing::RandomSpheres(rng, n, 0.001f, 0.1f);
        auto set = OccluderSet::Create(spheres);
        ASSERT_TRUE(set.ok());
        const size_t nGroups = set->NumGroups();
        ASSERT_GT(nGroups, 0u);
        EXPECT_EQ(set->GroupFirst()[0], 0u);
        EXPECT_EQ(set->GroupFirst()[nGroups], set->NumClusters());
        for (size_t g = 0; g < nGroups; ++g) {
            const uint32_t c0 = set->GroupFirst()[g], c1 = set->GroupFirst()[g + 1];
            ASSERT_LT(c0, c1);
            EXPECT_LE(c1 - c0, OccluderSet::kGroupClusters);
            const Vec3d centre(set->GroupCx()[g], set->GroupCy()[g], set->GroupCz()[g]);
            for (uint32_t c = c0; c < c1; ++c) {
                EXPECT_EQ(set->ClusterGroup()[c], g);
                for (size_t k = 0; k < OccluderSet::kClusterSize; ++k) {
                    const size_t lane = c * OccluderSet::kClusterSize + k;
                    if (set->ClusterSphereIndex()[lane] == kNoObject) continue;
                    const Sphere& s = spheres[set->ClusterSphereIndex()[lane]];
                    EXPECT_LE(Length(Vec3d(s.centre) - centre) + s.radius, set->GroupRadius()[g]);
                }
            }
        }
        for (size_t g = nGroups; g % 16 != 0; ++g) EXPECT_EQ(set->GroupRadius()[g], 0.0f);
    }
}

TEST(OccluderSet, EmptySetIsValid) {
    auto set = OccluderSet::Create({});
    ASSERT_TRUE(set.ok());
    EXPECT_TRUE(set->Empty());
    EXPECT_TRUE(set->Nodes().empty());
    EXPECT_EQ(set->NumGroups(), 0u);
}

}  // namespace
}  // namespace sphocc
