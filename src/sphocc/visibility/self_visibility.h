// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// SelfVisibilityMap: a precomputed answer to "does an object block a segment that starts on its
// own surface?" (the `map` self-shadow policy, beyond paper section 4.2; docs/visibility.md,
// "Self-visibility maps"). Per probe (a vertex, or one vertex standing for a cluster of nearby
// vertices with like normals), the distance to the object's surface along N x N directions of an
// octahedral map. A query on triangle t interpolates the three vertices' answers.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <sphocc/core/error.h>
#include <sphocc/exact/exact_scene.h>
#include <sphocc/math/vec.h>
#include <sphocc/mesh/triangle_mesh.h>

namespace sphocc {

struct SelfVisibilityOptions {
    int resolution = 16;        // N: N x N directions per probe
    size_t maxProbes = 12'000;  // vertices are clustered above this many
    int threads = 0;            // 0 = all hardware threads (the map does not depend on it)
};

class SelfVisibilityMap {
  public:
    // own: an ExactScene of `mesh` alone (geometry 0). offset: the renderer's self-intersection
    // offset (probe origins move that far along their normal). Deterministic for a mesh.
    static Result<SelfVisibilityMap> Build(const TriangleMesh& mesh, const ExactScene& own,
                                           float offset, const SelfVisibilityOptions& opt = {});

    // For a shading point on triangle `prim` at barycentrics (u, v) (of vertices 1 and 2), facing
    // n, with query origin org: for each light j still 0, and farther from org than the near-light
    // limit (IsNearLight(lights[j], org, nearLimit2) false), sets blocked[j] = 1 when the object
    // blocks it, kAsk when the probes' votes are split (the caller casts a ray), else leaves 0;
    // *looked counts those lights. Returns false (and changes nothing) when the map cannot
    // answer for this point (prim out of range, or no vertex of the triangle has a probe on the
    // side n faces): the caller then casts rays.
    bool Occluded(uint32_t prim, float u, float v, const Vec3f& n, const Vec3f& org,
                  std::span<const Vec3f> lights, std::span<uint8_t> blocked, float nearLimit2,
                  uint64_t* looked) const;

    // The rays Build casts per probe (the directions above its tangent plane's margin), on
    // average over probe normals: about 0.65 N^2.
    static double CastDirections(const SelfVisibilityOptions& opt);

    // Occluded's mark for a light it leaves to the caller (an exact ray).
    static constexpr uint8_t kAsk = 2;

    // The map as the cache stores it (binary, native byte order: magic, version, key, the
    // arrays bit for bit and a checksum; layout in self_visibility.cpp) and back. Deserialize
    // fails on a truncated or extended entry, another magic or version, a key other than `key`,
    // sizes that do not fit `mesh`, non-finite or non-unit normals, probe indices out of range,
    // a scale other than Build's for `mesh` and `offset`, or a checksum mismatch; the error
    // names `where`. A deserialised map answers bit for bit as the one serialised.
    std::string Serialize(const std::string& key) const;
    static Result<SelfVisibilityMap> Deserialize(std::string_view bytes, const std::string& key,
                                                 const TriangleMesh& mesh, float offset,
                                                 const std::string& where);
    // The same from an entry read into 16-bit words (nBytes of them used), whose storage the map
    // keeps for its distances instead of copying them.
    static Result<SelfVisibilityMap> FromEntry(std::vector<uint16_t>&& words, size_t nBytes,
                                               const std::string& key, const TriangleMesh& mesh,
                                               float offset, const std::string& where);
    // 128-bit key (32 hex digits) of Build(mesh, own, offset, opt): the mesh bit for bit, offset,
    // resolution and maxProbes, the build's constants and kSelfVisibilityCacheVersion.
    static std::string CacheKey(const TriangleMesh& mesh, float offset,
                                const SelfVisibilityOptions& opt);

    size_t NumProbes() const { return probeNormal_.size(); }
    int Resolution() const { return res_; }

    // Octahedral map of the unit sphere onto [0, 1]^2 and back (exposed for tests). Encode has
    // no branches, so that the query's per-light pass vectorises with it inlined.
    static Vec2f Encode(const Vec3f& d) {
        const float s = std::abs(d.x) + std::abs(d.y) + std::abs(d.z);
        const float px = d.x / s, py = d.y / s;
        const float ox = (1.0f - std::abs(py)) * (px < 0 ? -1.0f : 1.0f);
        const float oy = (1.0f - std::abs(px)) * (py < 0 ? -1.0f : 1.0f);
        return {(d.z < 0 ? ox : px) * 0.5f + 0.5f, (d.z < 0 ? oy : py) * 0.5f + 0.5f};
    }
    static Vec3f Decode(float u, float v);

  private:
    // A light counts as blocked by the object when the surface along its direction is nearer
    // than this fraction of the light's distance: the light points lie on surfaces themselves (a
    // VPL on the object's own surface is seen at about its own distance, up to the direction's
    // texel).
    static constexpr float kNearFraction = 0.9f;
    // A light whose blocking votes (weighted, as a fraction of all) lie within this far of one
    // half is marked kAsk: the probes disagree, as they do near the edge of a self-shadow, and a
    // ray decides. 0.1 asks for 2-6% of the own-object queries on the scene suite and takes the
    // map's added error on bunny00 from relMSE 0.0008 to 0.0005; 0.25 halves that again at twice
    // the rays, which on the demo scene cost more than the map saves
    // (docs/journal/visibility.md).
    static constexpr float kAskBand = 0.1f;

    // Occluded at SIMD width W (self_visibility_kernels.cpp, compiled once per instruction set).
    template <int W>
    bool OccludedAt(uint32_t prim, float u, float v, const Vec3f& n, const Vec3f& org,
                    std::span<const Vec3f> lights, std::span<uint8_t> blocked, float nearLimit2,
                    uint64_t* looked) const;

    int res_ = 0;
    float scale_ = 0;                 // distance per quantisation step
    std::vector<Vec3f> probeNormal_;  // per probe, unit
    // Per probe, res x res quantised hit distances: words_[distAt_ ...] (Build's own array, or a
    // whole cache entry read into 16-bit words, so that a read map holds its bytes once).
    std::vector<uint16_t> words_;
    size_t distAt_ = 0;
    const uint16_t* Dist() const { return words_.data() + distAt_; }
    std::vector<std::array<uint32_t, 3>> cornerProbes_;  // per triangle, its corners' probes
    static constexpr uint16_t kFar = 0xffff;
};

// Bumped whenever the map's cache layout or Build's output for the same inputs changes, so old
// entries miss instead of being trusted.
inline constexpr int kSelfVisibilityCacheVersion = 2;

// Build through the cache folder `dir` (docs/visibility.md, "Cache"): the entry
// <dir>/spheres-map-<CacheKey>.bin when it is valid (*hit = true; the entry is touched), else
// Build and write the entry atomically (*hit = false), keeping the folder within
// SphereCacheMaxBytes() like the sphere sets. A corrupt or stale entry logs a warning and is
// rebuilt and overwritten; a failed write logs a warning and still returns the map. An empty
// `dir` disables the cache. Errors: Build's.
Result<SelfVisibilityMap> CachedSelfVisibilityMap(const TriangleMesh& mesh, const ExactScene& own,
                                                  float offset, const SelfVisibilityOptions& opt,
                                                  const std::filesystem::path& dir,
                                                  bool* hit = nullptr);

}  // namespace sphocc
