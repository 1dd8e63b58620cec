// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// MakeVisibility: builds the Visibility back-end a render uses (exact rays, sphere occluders or
// the hybrid of the two, paper sections 2 and 4) from the scene's per-object occluder settings.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <sphocc/core/error.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/render/render.h>
#include <sphocc/render/visibility.h>
#include <sphocc/scene/scene.h>
#include <sphocc/spheres/generate.h>

namespace sphocc {

// Which back-end answers which queries (paper figure 10).
enum class VisibilityMode {
    Exact,    // Embree rays against every object, for every query (MakeExactVisibility)
    Spheres,  // per object: "spheres" objects through their sphere set, "exact" objects through
              // Embree rays, "none" objects cast no shadow; for direct and indirect light alike
    Hybrid,   // LightKind::Direct as Exact, LightKind::Indirect as Spheres
};

// Self-shadowing of sphere objects (paper section 4.2): what a shading point on a "spheres"
// object does with its own object's spheres. Points on other objects always test every sphere.
enum class SelfShadowMode {
    None,          // test every sphere, the own object's included
    Exclude,       // skip the own object's spheres: the object never shadows itself
    Exact,         // skip the own object's spheres and cast an exact ray against the own
                   // object's triangles only (Embree, that one geometry)
    DoubleRadius,  // skip any sphere whose centre is closer to the point than twice its radius
    Map,           // skip the own object's spheres and look the own object up in its
                   // precomputed self-visibility map (self_visibility.h; beyond the paper)
};

// Sphere count of a "spheres" object that gives neither "spheres" nor "spheres_file".
inline constexpr int kDefaultSpheresPerObject = 100;

// The default of VisibilityOptions::smallMeshTriangles (measured on the scene suite:
// docs/visibility.md, "Small meshes"), and the most it may be (kMaxSmallMeshTriangles).
inline constexpr size_t kSmallMeshTriangles = 64;
inline constexpr size_t kMaxSmallMeshTriangles = 4096;

struct VisibilityOptions {
    VisibilityMode mode = VisibilityMode::Exact;
    // >= 0: the sphere count of every "spheres" object, overriding "spheres" and "spheres_file"
    // (sets are then generated). 0: those objects cast no sphere shadows (a warning is logged).
    // -1: as the scene says.
    int spheresOverride = -1;
    // The default is the mode measured best against exact renders (docs/visibility.md).
    SelfShadowMode selfShadow = SelfShadowMode::Map;
    OccluderSearch search = OccluderSearch::Auto;
    // Where generated sphere sets are cached. Empty: <scene dir>/.sphocc-cache/ when that can be
    // written, else $XDG_CACHE_HOME/sphocc or ~/.cache/sphocc; built-in scenes (no scene file)
    // use the user cache directly. When no cache directory is writable, sets are regenerated
    // every time (a warning is logged).
    std::filesystem::path cacheDir;
    // Sphere-generation seed and surface sample count (0: the generator's default), both part of
    // the cache key.
    uint64_t seed = 1;
    size_t nSamples = 0;
    // A "spheres" object whose mesh has at most this many triangles, and whose set would be
    // generated (no spheres_file, or --spheres N), blocks light exactly, triangle by triangle,
    // instead of through spheres: cheaper and exact (docs/visibility.md, "Small meshes"); so do
    // the "exact" objects that small, instead of by Embree rays, and a small sphere object's own
    // triangles under the exact and map policies. 0: never (Embree rays for all of them).
    size_t smallMeshTriangles = kSmallMeshTriangles;
};

// What MakeVisibility did, for the render stats (JSON).
struct VisibilityInfo {
    std::string mode;  // "exact", "spheres" or "hybrid"
    // (object name, spheres used) for every object with occluder "spheres", in scene order
    // (0 when it casts no sphere shadows). Empty in Exact mode.
    std::vector<std::pair<std::string, size_t>> spheresPerObject;
    double tSpheresS = 0;  // wall time spent reading, generating and caching sphere sets
    // Wall time spent building the back-end from the sets: the own-object Embree scenes of the
    // "exact" and "map" self-shadow policies and the self-visibility maps.
    double tBackendS = 0;
    size_t cacheHits = 0, cacheMisses = 0;  // merge trees read from / written to the cache
    // Of cacheHits, the sets read as calibrated cuts (.cut entries: no tree and no factor read;
    // each also counts as a calibration hit when calibrated).
    size_t cutCacheHits = 0;
    // Generated sets taken, already cut and calibrated, from the SphereSetMemo (an instance of a
    // mesh met before in the scene, or an object of an earlier frame): no tree read, no cut.
    size_t setsReused = 0;
    // Of tSpheresS, the wall time spent moving sets from mesh coordinates to world space.
    double tMoveSpheresS = 0;
    // Per-cut radius factors read from the cache / computed (GssaMeter lines; a miss, or no
    // cache directory). Neither for uncalibrated and empty cuts.
    size_t calibrationHits = 0, calibrationMisses = 0;
    // Self-visibility maps ("map" policy) read from the cache / built and written there.
    size_t mapCacheHits = 0, mapCacheMisses = 0;
    // The "spheres" objects that block light by exact rays instead, in scene order: no set could
    // be generated, or the set cannot stand for the object (ExactFallbackReason).
    std::vector<std::string> exactFallbacks;
    // The "spheres" objects tested exactly as small meshes instead (at most
    // VisibilityOptions::smallMeshTriangles triangles), in scene order; no warning.
    std::vector<std::string> smallMeshObjects;
};

// A "spheres" object whose sphere set cannot stand for it blocks light by exact rays instead
// (docs/visibility.md, "Exact fallback"): when its mesh gives no sphere set at all (no volume: a
// flat or nearly flat surface), or when its set's line Jaccard is below kLowJaccard and no count
// of its tree reaches kLowJaccard either (a thin open sheet: cloth, a leaf, a curved panel). A set
// that is poor only because few spheres were asked for keeps its spheres (the low-Jaccard warning
// names a count that does better). Generated sets that enclose the camera or a quarter of another
// object's surface (a room seen from inside, a container with things in it) fall back too.
// Why a cut of `count` spheres with line Jaccard `jaccard`, whose tree reaches at best
// `bestJaccard`, cannot stand for its object; empty when it can.
std::string ExactFallbackReason(size_t count, double jaccard, double bestJaccard);

// Query counters of a back-end made by MakeVisibility, summed over threads (relaxed atomics).
// The renderer's RenderStats counts queries itself; these add the split of sphere vs exact work.
struct VisibilityCounters {
    uint64_t directQueries = 0, indirectQueries = 0;  // light points queried, by kind
    uint64_t blocked = 0;                             // of those, reported blocked
    uint64_t sphereQueries = 0;                       // answered by the sphere test
    uint64_t exactRays = 0;                           // Embree rays cast (own-object ones too)
    uint64_t mapLookups = 0;  // light points answered by a self-visibility map (policy `map`)
    // Segments tested triangle by triangle against small meshes (TriangleOccluder: the small
    // "exact" objects, and small sphere objects' own triangles), without rays.
    uint64_t smallMeshSegments = 0;
};

// Generated sphere sets in the coordinates they were generated in, cut from their merge trees
// and calibrated, kept across MakeVisibility calls so that the frames of an animation cut each
// object's set once and then only move it (docs/scene-format.md, "Animation"). A set is keyed by
// its tree's cache key (SphereCacheKey: the mesh and the generation parameters), the count and
// the calibration settings, so a hit is the set a cut would give, bit for bit. Not thread-safe.
class SphereSetMemo {
  public:
    struct Set {
        std::vector<Sphere> spheres;
        size_t available = 0;  // the tree's initial count (fewer than asked: a warning)
        // Non-empty: the object blocks light by exact rays instead, for this reason
        // (ExactFallbackReason, or the generator's error); `spheres` is then unused.
        std::string fallback;
    };
    // SphereCacheKey(*mesh, params), hashed once per (mesh, parameters): a shared object mesh
    // is immutable and held here, so its address stands for its content.
    const std::string& TreeKey(const std::shared_ptr<const TriangleMesh>& mesh,
                               const SphereGenParams& params);
    const Set* Find(const std::string& key) const;
    void Add(const std::string& key, Set set);
    size_t Size() const { return sets_.size(); }

  private:
    std::map<std::pair<const TriangleMesh*, std::string>,
             std::pair<std::shared_ptr<const TriangleMesh>, std::string>>
        treeKeys_;
    std::map<std::string, Set> sets_;
};

// The world-space sphere set of every object (empty for objects whose occluder is not
// "spheres"), as MakeVisibility gives them to SphereVisibility::Create; sets inf's sphere
// fields (spheresPerObject, exactFallbacks, tSpheresS, tMoveSpheresS and the counts) and leaves
// the others. `exactFallback`, when given, gets one flag per scene object: 1 for a "spheres"
// object that blocks light exactly instead (its set is then empty): a fallback (a warning
// names it) or a small mesh (smallMeshObjects).
Result<std::vector<std::vector<Sphere>>> MakeSphereSets(
    const Scene& scene, const VisibilityOptions& opt, VisibilityInfo& inf,
    SphereSetMemo* memo = nullptr, std::vector<uint8_t>* exactFallback = nullptr);

// The BVH quality of PrepareScene for a mode: Low for spheres, whose shadow rays never go
// through the render scene (only camera and photon rays do), High for exact and hybrid.
inline BuildQuality RenderSceneQuality(VisibilityMode mode) {
    return mode == VisibilityMode::Spheres ? BuildQuality::Low : BuildQuality::High;
}

// Builds the back-end. rs must be PrepareScene(scene, RenderSceneQuality(opt.mode)) (any quality
// answers the same; that one is the cheapest for the mode). Exact mode needs no sphere sets and
// returns MakeExactVisibility(rs). Spheres and Hybrid (MakeSphereSets): every "spheres" object gets
// its set from "spheres_file" (read relative to the scene file, in mesh coordinates, transformed by
// the object's transform; refused with an error when that scales non-uniformly) or, when it gives
// "spheres": N (or opt.spheresOverride >= 0, or neither: kDefaultSpheresPerObject), cut from the
// merge tree of GenerateSpheres, cached on disk (docs/visibility.md): on the object's mesh in its
// own coordinates (objectMesh) when its transform is a similarity (UniformScale), the cut then
// moved like a sphere file's; else on its world-space mesh. Sets already in `memo` are reused
// without a cut, and new ones added to it; a null memo stands for an empty one kept for this call
// only (instances in one scene still share). A generated set that cannot stand for its object
// (ExactFallbackReason above) is replaced by exact rays against that object, with a warning.
// Errors name the scene file and object, or the sphere file. The returned object is thread-safe and
// deterministic (the answer depends only on the query). info may be null.
Result<std::unique_ptr<Visibility>> MakeVisibility(std::shared_ptr<const RenderScene> rs,
                                                   const Scene& scene, const VisibilityOptions& opt,
                                                   VisibilityInfo* info = nullptr,
                                                   SphereSetMemo* memo = nullptr);

// The counters of a back-end returned by MakeVisibility (all zero for Exact mode and for any
// other Visibility).
VisibilityCounters GetVisibilityCounters(const Visibility& visibility);

// CLI parsing: "exact" | "spheres" | "hybrid"; "none" | "exclude" | "exact" | "double-radius";
// "linear" | "tree" | "auto". The error names the value and lists the accepted ones.
Result<VisibilityMode> ParseVisibilityMode(std::string_view text);
Result<SelfShadowMode> ParseSelfShadow(std::string_view text);
Result<OccluderSearch> ParseOccluderSearch(std::string_view text);
const char* ToString(VisibilityMode mode);
const char* ToString(SelfShadowMode mode);
const char* ToString(OccluderSearch search);

}  // namespace sphocc
