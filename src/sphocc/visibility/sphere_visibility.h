// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// SphereVisibility: the sphere-occluder Visibility back-end (paper sections 2 and 4), with exact
// Embree rays for the objects that stay exact and for the hybrid mode's direct light.
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <sphocc/exact/exact_scene.h>
#include <sphocc/math/sphere.h>
#include <sphocc/occlusion/occluder_set.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/visibility/self_visibility.h>
#include <sphocc/visibility/supporting_planes.h>
#include <sphocc/visibility/triangle_occluder.h>
#include <sphocc/visibility/visibility_factory.h>

namespace sphocc {

class SphereVisibility final : public Visibility {
  public:
    // spheres[i]: the world-space sphere set of scene object i (ignored unless its occluder is
    // "spheres"; empty: it casts no sphere shadows). asExact[i] = 1 (MakeSphereSets'
    // exactFallback; missing entries are 0): object i blocks light as an "exact" object does,
    // whatever its occluder. opt.mode must be Spheres or Hybrid. rs must be PrepareScene(scene).
    // Errors: non-finite spheres, Embree failures.
    static Result<std::unique_ptr<SphereVisibility>> Create(
        std::shared_ptr<const RenderScene> rs, const Scene& scene,
        const std::vector<std::vector<Sphere>>& spheres, const VisibilityOptions& opt,
        std::span<const uint8_t> asExact = {});

    // Spheres mode, or Hybrid's Indirect queries: the sphere test (offset origin x.p + n eps, the
    // segment shorter than 2 eps unblocked, as the exact back-end), then for the lights it left
    // unblocked an exact ray against the "exact" objects (only where the segment meets a box
    // around them: the same answers, fewer rays) and, on a sphere object, the own object:
    // under SelfShadowMode::Exact rays against its own triangles, under Map its self-visibility
    // map (rays for split votes and for points it cannot answer). Hybrid's Direct queries: exact
    // rays against every object, as MakeExactVisibility.
    void Occluded(const ShadingPoint& x, std::span<const Vec3f> lights, LightKind kind,
                  std::span<uint8_t> blocked) const override;
    const char* Name() const override;

    // Tile culling (docs/visibility.md, "Tile culling"): a context when the indirect queries are
    // answered by the sphere test (not SelfShadowMode::Exact, a non-empty set; the "exact"
    // objects' rays and, under Map, the own object's map answer after it); else null.
    std::unique_ptr<VisibilityTile> NewTile() const override;
    void BeginTile(VisibilityTile& tile, const Sphere& bound, std::span<const Vec3f> lights,
                   const Sphere& emitters) const override;
    void OccludedInTile(VisibilityTile& tile, const ShadingPoint& x, std::span<const Vec3f> lights,
                        std::span<const uint32_t> selected, LightKind kind,
                        std::span<uint8_t> blocked) const override;

    VisibilityCounters Counters() const;
    const OccluderSet& Set() const { return set_; }
    // Self-visibility maps read from the cache folder / built (and written there) by Create.
    size_t MapCacheHits() const { return mapCacheHits_; }
    size_t MapCacheMisses() const { return mapCacheMisses_; }
    // How many meshes' own-object BVHs and supporting planes instances share (Create).
    size_t OwnMeshesShared() const { return ownMeshesShared_; }

  private:
    SphereVisibility() = default;
    // Occluded, and its counts; small as SphereQuery's.
    void OccludedCounted(const ShadingPoint& x, std::span<const Vec3f> lights, LightKind kind,
                         std::span<uint8_t> blocked, bool small) const;
    // Returns the exact rays it shot and adds its sphere tests to *sphereTests, its map
    // lookups to *lookups and its small-mesh segments to *segments.
    // small = false: the small "exact" meshes cannot block any of the lights (a tile's cull),
    // and are not tested.
    uint64_t SphereQuery(const ShadingPoint& x, std::span<const Vec3f> lights,
                         std::span<uint8_t> blocked, uint64_t* sphereTests, uint64_t* lookups,
                         uint64_t* segments, bool small = true) const;

    std::shared_ptr<const RenderScene> rs_;
    VisibilityOptions opt_;
    OccluderSet set_;
    // The "exact" objects of more than opt.smallMeshTriangles triangles (Embree); absent when
    // none.
    std::optional<ExactScene> exactObjects_;
    // The other "exact" objects, tested triangle by triangle (docs/visibility.md, "Small
    // meshes"): cheaper than their rays.
    TriangleOccluder smallExact_;
    // Its groups' bounding spheres, for the tile path's culling (empty when none).
    OccluderSet smallBounds_;
    // Boxes around the "exact" objects (grown by the offset and by rounding): a segment that
    // meets none of them meets no exact triangle, and casts no ray (ExactObjects). The first box
    // holds all of them; per object boxes follow when there are at most kMaxExactBoxes objects.
    std::vector<Bounds3f> exactBoxes_;
    static constexpr size_t kMaxExactBoxes = 16;
    std::vector<uint8_t> hasSpheres_;  // per object: casts shadows through spheres
    // Per sphere object, its triangles alone (SelfShadowMode::Exact and Map; else null), and
    // its self-visibility map (Map only; else null).
    std::vector<std::unique_ptr<ExactScene>> ownScenes_;
    std::vector<std::unique_ptr<SelfVisibilityMap>> ownMaps_;
    // Per sphere object with an own scene, its triangles' supporting planes: the lights in front
    // of a supporting triangle's plane need neither the map nor a ray.
    std::vector<std::unique_ptr<SupportingPlanes>> ownSupport_;
    // Per sphere object of at most opt.smallMeshTriangles triangles under the exact and map
    // policies: its triangles, tested without rays (OwnObject; else null).
    std::vector<std::unique_ptr<TriangleOccluder>> ownSmall_;
    size_t ownMeshesShared_ = 0;
    size_t mapCacheHits_ = 0, mapCacheMisses_ = 0;
    // The "exact" objects' answer for the lights still 0 in `blocked` and farther from org than
    // the near-light limit: the small ones' triangle test (smallExact_), then an exact ray for
    // each segment still open that meets one of exactBoxes_. eps: the offset of the shading
    // point org was lifted from. Returns the rays cast; adds the segments tested against the
    // small meshes to *segments.
    uint64_t ExactObjects(const Vec3f& org, float eps, std::span<const Vec3f> lights,
                          std::span<uint8_t> blocked, uint64_t* segments, bool small = true) const;
    // The own object's answer for the lights still 0 in `blocked`: none for the lights in front
    // of x's triangle when it is supporting (SupportingPlanes); for the others the map when it
    // answers for x, else exact rays against the own triangles, from x lifted by OwnOffset
    // (pointOrg: x lifted by its own offset). Returns the rays cast; counts map lookups.
    uint64_t OwnObject(const ShadingPoint& x, const Vec3f& pointOrg, std::span<const Vec3f> lights,
                       std::span<uint8_t> blocked, uint64_t* lookups, uint64_t* segments) const;
    // The offset of the own object's queries (OwnObject, and its map's probes) from a point of
    // offset eps: at least twice the supporting planes' margin (SupportingPlanes::Margin, a
    // bound of the mesh's own rounding), so that their shortcut applies; the per-point offset
    // alone is smaller (docs/rendering.md, "Self-intersection offsets").
    float OwnOffset(uint32_t object, float eps) const;
    // Query counters, striped over slots of a 128-byte granule each (one per thread, modulo
    // kSlots; two 64-byte lines, as the adjacent-line prefetchers fetch them in pairs) so
    // concurrent threads do not contend for one line on every call; Counters() sums them.
    struct alignas(kCacheLinePair) CounterSlot {
        std::atomic<uint64_t> direct{0}, indirect{0}, blocked{0}, sphereQueries{0}, exactRays{0},
            mapLookups{0}, smallMeshSegments{0};
    };
    static constexpr size_t kSlots = 32;
    CounterSlot& Slot() const;
    // Adds one call's counts to this thread's slot.
    void Count(LightKind kind, uint64_t queries, uint64_t blocked, uint64_t sphereQueries,
               uint64_t rays = 0, uint64_t lookups = 0, uint64_t segments = 0) const;
    mutable std::array<CounterSlot, kSlots> counters_;
};

// World-space spheres of a sphere file given in mesh coordinates: centres through t, radii times
// the largest |scale| factor (exact for uniform scales, conservative otherwise).
std::vector<Sphere> TransformSpheres(std::span<const Sphere> spheres, const Transform& t);

}  // namespace sphocc
