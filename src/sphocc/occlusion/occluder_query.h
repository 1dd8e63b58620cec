// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// OccluderQuery: the sphere-occluder visibility test for one shading point (paper sections 2, 4).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <sphocc/math/vec.h>
#include <sphocc/occlusion/occluder_set.h>
#include <sphocc/simd/isa.h>

namespace sphocc {

// Self-shadowing policies (paper section 4.2). The renderer's "exact rays against the own object"
// mode is ExcludeObject here plus its own exact ray.
enum class SelfShadow {
    None,           // test every sphere
    ExcludeObject,  // skip the spheres whose object id is QueryOptions::object
    DoubleRadius,   // skip the spheres of QueryOptions::object (of every object when it is
                    // kNoObject) whose centre is closer to x than twice their radius
};

// How a query finds the spheres to test. Every search gives the same answers bit for bit.
enum class OccluderSearch {
    Linear,  // test every sphere that survives the per-point rejections
    Tree,    // cone culls through the hierarchy's leaves (clusters of <= 16 spheres): large batches
             // bucket the lights by group and cluster cone, then test each cluster's bucket
             // against its spheres; small ones cull per vector of N lights (docs/occlusion.md)
    Auto,    // Tree from kAutoTreeMinSpheres spheres on, else Linear; and Linear for small
             // batches (under 8 light vectors) whose first light vectors are wide
};

// Sphere count from which Auto picks Tree: the crossover on the demo's VPL batches (25 spheres:
// Linear faster, 50: even; area-light batches cross earlier; measured: docs/occlusion.md).
inline constexpr size_t kAutoTreeMinSpheres = 40;

struct QueryOptions {
    SelfShadow selfShadow = SelfShadow::None;
    uint32_t object = kNoObject;  // the shading point's object, for ExcludeObject
    OccluderSearch search = OccluderSearch::Auto;
    // Reset prepares for OccludedTile only (no per-point search structures): Occluded() must not
    // be called.
    bool tileOnly = false;
    // Width of the soft edge for Transmittance(), as a fraction of the cone's chord, in (0, 1).
    float softness = 0.25f;
};

OccluderSearch ResolveSearch(OccluderSearch search, size_t nSpheres);

// The near-light rule, written once here: a light y within 2 eps of the query origin org
// (|y - org| <= 2 eps, eps the renderer's ray offset) stays unblocked, as the exact back-end
// leaves a segment shorter than twice its offset unblocked. |y - org|^2 is formed with the fused
// multiply-adds of fma(dz, dz, fma(dx, dx, dy * dy)), so every use and every vectorisation of a
// loop over lights gives the same answer; a NaN distance counts as near. The scalar uses
// (src/sphocc/visibility/sphere_visibility.cpp) call IsNearLight; TileCull::Scatter repeats the
// same arithmetic lane-wise over its SoA lights (the one vector form).
// (In the instruction set's namespace: the kernels inline them, isa.h.)
inline namespace SPHOCC_ISA_NAMESPACE {
inline float NearLightLimit2(float eps) { return 4.0f * eps * eps; }
inline bool IsNearLight(Vec3f y, Vec3f org, float limit2) {
    const float dx = y.x - org.x, dy = y.y - org.y, dz = y.z - org.z;
    return !(std::fma(dz, dz, std::fma(dx, dx, dy * dy)) > limit2);
}
}  // namespace SPHOCC_ISA_NAMESPACE

class TileCull;  // tile_cull.h

// Per shading point x with unit normal n (n = 0 disables the tangent-plane rejection): the
// precomputed u, t and cone chord per sphere (blocking_rule.h), then any number of light queries.
// Reset() reuses the buffers, so one query per thread serves every shading point without
// allocating. Not thread-safe (scratch buffers); the OccluderSet must outlive it.
class OccluderQuery {
  public:
    OccluderQuery() = default;
    OccluderQuery(const OccluderSet& set, Vec3f x, Vec3f n, const QueryOptions& options = {}) {
        Reset(set, x, n, options);
    }
    void Reset(const OccluderSet& set, Vec3f x, Vec3f n, const QueryOptions& options = {});

    // How many of the lights IsNearLight(y, org, limit2) calls near (the same answer, with the
    // fused multiply-adds inlined at every instruction set but the baseline's).
    static size_t CountNearLights(std::span<const Vec3f> lights, Vec3f org, float limit2);

    // Whether the segment from x to light y is blocked (the test of blocking_rule.h).
    bool Occluded(Vec3f y) const;
    // blocked[i] = 1 if lights[i] is blocked, else 0; blocked.size() >= lights.size(). Lights are
    // tested N at a time (the active instruction set's width, isa.h); for the Tree search,
    // consecutive lights should be close to one another (each vector of N lights is culled as one
    // ball).
    void Occluded(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const;

    // Tile culling: the answers of Occluded() for lights taken from tile's light array, light i
    // when bit i % 16 of kept[i / 16] is set (kept: tile.NumWords() words of the low 16 bits):
    // blocked[w] gets the blocked lanes of word w (a subset of kept[w]). The query origin must lie
    // in the ball given to tile.Reset, whose set must be this query's; any search (the clusters
    // are used whatever Reset's search was). blocked has tile.NumWords() words.
    void OccludedTile(const TileCull& tile, std::span<const uint32_t> kept,
                      std::span<uint32_t> blocked);

    // Occluded(lights, blocked) when only the spheres with input indices `spheres` can block
    // (e.g. SpheresMayBlock's for balls around the origin and the lights): the same answers then,
    // from the linear kernel over those spheres alone (the per-point rejections applied).
    void OccludedAmong(std::span<const uint32_t> spheres, std::span<const Vec3f> lights,
                       std::span<uint8_t> blocked) const;

    // Soft occlusion: the product over spheres of (1 - coverage), coverage = 1 -
    // smoothstep(1 - w, 1 + w, |v - u| / sqrt(K)) for lights at least as far as the centre
    // (w = options.softness; coverage 1 when x is inside the sphere). 0 = fully blocked. Tests
    // every sphere that passes the rejections (no culling).
    float Transmittance(Vec3f y) const;
    void Transmittance(std::span<const Vec3f> lights, std::span<float> transmittance) const;

    OccluderSearch Search() const { return search_; }
    // Spheres (Linear) or clusters (Tree) left after the per-point rejections.
    size_t Survivors() const {
        return search_ == OccluderSearch::Linear ? nTerms_ : nLiveClusters_;
    }
    // Sphere-light tests performed so far (lanes of each vector count, padding included).
    uint64_t Tests() const { return tests_; }

  private:
    // The kernels at SIMD width N, one explicit instantiation per instruction set (N = 16, 8, 1:
    // AVX-512, AVX2, baseline); the public members above call the one of ActiveIsa() (isa.h).
    template <int N>
    void Reset(const OccluderSet& set, Vec3f x, Vec3f n, const QueryOptions& options);
    template <int N>
    static size_t CountNearLights(std::span<const Vec3f> lights, Vec3f org, float limit2);
    template <int N>
    void Occluded(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const;
    template <int N>
    void OccludedTile(const TileCull& tile, std::span<const uint32_t> kept,
                      std::span<uint32_t> blocked);
    template <int N>
    void OccludedAmong(std::span<const uint32_t> spheres, std::span<const Vec3f> lights,
                       std::span<uint8_t> blocked) const;
    template <int N>
    float Transmittance(Vec3f y) const;
    template <int N>
    void LinearBatch(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const;
    template <int N>
    void TreeBatch(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const;
    template <int N>
    void VectorTreeBatch(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const;
    template <int N>
    void BucketTreeBatch(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const;
    template <int N>
    void DeriveLights(std::span<const Vec3f> lights) const;
    template <int N>
    void DeriveLinearTerms() const;
    template <int N>
    void ResetClusters();
    void NewClusterEpoch();
    template <int N>
    void DeriveCluster(uint32_t cluster) const;
    // OccludedTile's steps (tile_cull.cpp).
    template <int N>
    void DeriveTileClusters();
    template <int N>
    void DeriveBallCones(const float* cx, const float* cy, const float* cz, const float* radius,
                         size_t n, AlignedVector<float>& out) const;
    template <int N>
    uint32_t OccludedTileWord(const TileCull& tile, size_t word, uint32_t open);

    const OccluderSet* set_ = nullptr;
    Vec3f x_, n_;
    QueryOptions options_;
    OccluderSearch search_ = OccluderSearch::Linear;

    // Linear: the surviving spheres' terms, 6 arrays of stride_ floats (ux, uy, uz, k, t,
    // sqrt(k)).
    mutable AlignedVector<float> terms_;
    mutable size_t nTerms_ = 0, stride_ = 0;
    mutable bool linearReady_ = false;
    bool autoSearch_ = false;
    // Tree: the terms of the clusters not behind the tangent plane (5 arrays of clusterStride_:
    // ux, uy, uz, sk, tMin) and their cluster ids; per cluster, its spheres' terms (6 arrays of
    // clusterLanes_), derived on first use in this point's queries (epoch_).
    AlignedVector<float> clusterTerms_;
    AlignedVector<uint32_t> clusterIds_;
    size_t nLiveClusters_ = 0, clusterStride_ = 0;
    mutable AlignedVector<float> clusterSpheres_;
    mutable AlignedVector<uint32_t> derivedEpoch_;
    mutable AlignedVector<uint32_t> clusterKeep_;  // per derived cluster: its spheres kept
    mutable size_t clusterLanes_ = 0;
    uint32_t epoch_ = 0;
    // Scratch: light terms (4 arrays of lightStride_), compacted sphere terms, candidate lists.
    mutable AlignedVector<float> lightTerms_, scratch_;
    mutable size_t lightStride_ = 0, scratchStride_ = 0;
    mutable AlignedVector<uint32_t> candidates_, clusterHits_;
    // Bucketed Tree (batches of many lights): the lights gathered for one cluster (4 arrays of
    // bucketStride_: vx, vy, vz, z), their indices, and per light vector the lanes
    // already blocked.
    mutable AlignedVector<float> bucketTerms_;
    mutable size_t bucketStride_ = 0;
    mutable AlignedVector<uint32_t> bucketIndex_, blockedBits_;
    // Tile culling: the cones of this point's clusters and cluster groups, by index (5 arrays
    // each: ux, uy, uz, the cone test's bound, tMin; DeriveBallCones).
    AlignedVector<float> tileClusterTerms_, tileGroupTerms_;
    bool tileClustersReady_ = false;
    bool clustersReady_ = false;
    bool sphereEpochReady_ = false;  // the per-cluster sphere terms belong to this point
    mutable uint64_t tests_ = 0;
};

// The plain scalar reference: every sphere, every light, one at a time, no precomputation kept.
// Defines the answers that every search and kernel must reproduce.
bool OccludedReference(const OccluderSet& set, Vec3f x, Vec3f n, const QueryOptions& options,
                       Vec3f y);

}  // namespace sphocc
