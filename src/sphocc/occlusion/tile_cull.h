// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Tile culling: the lights that the spheres of each cluster may block from some point of a ball
// (TileCull), and the spheres that may block a segment between two balls (SpheresMayBlock).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include <sphocc/math/sphere.h>
#include <sphocc/math/vec.h>
#include <sphocc/occlusion/occluder_set.h>

namespace sphocc {

// Whether some sphere of the set may block a segment from a point of ball a to a point of ball
// b (conservative: false only when no sphere meets the convex hull of the two balls, with a
// margin for the cone test's rounding). For tile culling of the area-light samples.
bool AnySphereMayBlock(const OccluderSet& set, const Sphere& a, const Sphere& b);
// The same test, collecting the input indices of every sphere that may block into `out`
// (cleared first); returns their count.
size_t SpheresMayBlock(const OccluderSet& set, const Sphere& a, const Sphere& b,
                       AlignedVector<uint32_t>& out);

// Tile culling (docs/occlusion.md, "Tile culling"): for query origins inside the ball (b, rho)
// (the shading points of an image tile) and lights taken from one fixed array (the VPLs), the
// lights that a cluster's spheres may block from some origin of the ball. A sphere (c, r) that
// blocks x -> y by the cone test makes the segment x-y meet the ball (c, r) (up to the test's
// rounding, covered by a margin), and every segment from a point of ball(b, rho) to y lies in the
// capsule of radius rho around the segment b-y; a sphere farther than r + rho (+ margin) from b-y
// cannot block y from any origin of the tile. Per cluster, the lights (in words of 16) that some
// sphere of the cluster does not rule out this way; a ball of each word's lights rules out whole
// words first (per cluster, then per sphere). Reset() reuses the buffers and keeps the word balls
// while the lights stay the same.
class TileCull {
  public:
    static constexpr size_t kWord = 16;  // lights per mask word

    void Reset(const OccluderSet& set, Vec3f b, float rho, std::span<const Vec3f> lights);
    const OccluderSet* Set() const { return set_; }
    size_t NumLights() const { return nLights_; }
    size_t NumWords() const { return nWords_; }
    // The answers of OccludedTile in the caller's compacted order: out[j] = 1 when the j-th kept
    // light (kept and blocked: TileCull::kWord lights per word) is blocked and not
    // IsNearLight(light, org, minD2), else 0, for j < out.size() (the number of kept lights).
    // Returns the count of ones.
    size_t Scatter(std::span<const uint32_t> kept, std::span<const uint32_t> blocked, Vec3f org,
                   float minD2, std::span<uint8_t> out) const;
    // The lanes of word w (lights w * kWord + lane) that some sphere may block from some
    // origin of the ball: 0 when none.
    uint32_t WordLanes(size_t w) const { return wordAny_[w]; }
    // Candidate (light, cluster) pairs after the cull, for stats and tests.
    size_t Candidates() const { return nCandidates_; }
    // Whether light i may be blocked by a sphere of cluster c (tests).
    bool MayBlock(size_t cluster, size_t light) const;

  private:
    friend class OccluderQuery;
    // Reset and Scatter at SIMD width N (one instantiation per instruction set; the public
    // members call the one of ActiveIsa(), isa.h), and Reset's steps (tile_cull.cpp).
    template <int N>
    void Reset(const OccluderSet& set, Vec3f b, float rho, std::span<const Vec3f> lights);
    template <int N>
    size_t Scatter(std::span<const uint32_t> kept, std::span<const uint32_t> blocked, Vec3f org,
                   float minD2, std::span<uint8_t> out) const;
    template <int N>
    void SetLights(std::span<const Vec3f> lights);
    template <int N>
    float DeriveShafts();
    template <int N>
    void DeriveWordTerms(float extent);
    template <int N>
    void CullCluster(size_t cluster);
    template <int N>
    uint32_t ShaftLanes(size_t word, Vec3f c, float r, uint32_t lanes) const;
    template <int N>
    uint32_t SpheresNearWord(size_t cluster, size_t word) const;
    template <int N>
    void AddEntry(size_t cluster, size_t word, uint32_t lights, uint32_t near);
    void OrderClusters();
    void IndexByWord();

    const OccluderSet* set_ = nullptr;
    // The block's ball (b_, rho_) and the margins of the shaft and word tests, as last given.
    Vec3f b_;
    float rho_ = 0, margin_ = 0, wordMargin_ = 0;
    size_t nLights_ = 0, nWords_ = 0, nCandidates_ = 0;
    // The lights, SoA, padded to nWords_ * kWord with zeros, as last given (cachedLights_), and
    // per word of lights a ball containing them (SoA: centre x, y, z, radius; radius -1: keep).
    AlignedVector<float> px_, py_, pz_, wordBall_;
    AlignedVector<Vec3f> cachedLights_;
    // Per word, relative to the block's ball: the hull test's terms (7 arrays: D, L^2, 1 / L^2,
    // L^2 - sigma^2, sigma).
    AlignedVector<float> wordTerms_;
    // Per light, for the shaft test: y - b, |y - b|^2, its inverse, |y - b|^2 - rho^2.
    AlignedVector<float> dx_, dy_, dz_, dd_, inv_, lw_;
    // The clusters in search order (OrderClusters), and the cluster groups' keys and order.
    AlignedVector<uint32_t> clusterOrder_, groupOrder_;
    AlignedVector<float> groupKey_;
    // The entries, cluster by cluster in clusterOrder_: (cluster, word, lanes, spheres), the
    // lanes != 0 of the word that some sphere of the cluster may block, and those spheres (bit
    // k = cluster lane k).
    AlignedVector<uint32_t> entryCluster_, entryWord_, entryBits_, entrySpheres_;
    // The same entries by word, for OccludedTile (IndexByWord): word w's are [wordFirst_[w],
    // wordFirst_[w + 1]) of (cluster, lanes, spheres), in cluster order; and as runs of one
    // cluster group each (OccluderSet::ClusterGroup): word w's runs are [wordRuns_[w],
    // wordRuns_[w + 1]), run r holds entries [runFirst_[r], runFirst_[r + 1]) of group
    // runGroup_[r], runBits_[r] the union of their lanes.
    AlignedVector<uint32_t> wordFirst_, wordCluster_, wordBits_, wordSpheres_, cursor_;
    AlignedVector<uint32_t> wordRuns_, runFirst_, runGroup_, runBits_;
    // Per word: the lanes of all its entries (0: no cluster may block a light of the word).
    AlignedVector<uint32_t> wordAny_;
};

}  // namespace sphocc
