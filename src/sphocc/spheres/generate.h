// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The paper's section 3 end to end: mesh -> samples -> Delaunay -> inner spheres -> merge tree.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include <sphocc/core/error.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/spheres/gssa.h>
#include <sphocc/spheres/merge_tree.h>
#include <sphocc/spheres/mesh_prep.h>
#include <sphocc/spheres/refine.h>

namespace sphocc {

// Default surface samples: the mesh module's count (it scales with the triangles), capped at
// 7500, or at 5000 for meshes of more than kLargeMeshTriangles triangles. More samples fill the
// thin parts (legs, horns) with inner spheres and raise the line Jaccard at 64-1000 spheres,
// but merging time grows faster than linearly; the caps keep the whole pipeline from the mesh
// file within about a second on one thread (docs/sphere-generation.md, "Sample count").
inline constexpr size_t kDefaultSphereSamples = 7500;
inline constexpr size_t kDefaultSphereSamplesLarge = 5000;
inline constexpr size_t kLargeMeshTriangles = 25000;
// Random lines of the tree refinement (half drive it, half check it), independent of the
// calibration's and of any evaluation lines.
inline constexpr size_t kRefineLines = 60000;
size_t DefaultSphereSamples(const TriangleMesh& mesh);

// Adaptive sampling (beyond the paper; docs/sphere-generation.md, "Adaptive sampling"): each
// triangle's share of the samples is its area x clamp((kThinScale x median thickness /
// thickness)^kThinExponent, 1, kThinWeightCap), so triangles on parts thinner than half the
// mesh's median thickness get up to four times their area's share, at the same total count.
inline constexpr double kThinScale = 0.5;
inline constexpr double kThinExponent = 1.0;
inline constexpr double kThinWeightCap = 4.0;
// Local thickness of each triangle of `oriented` (wound outward): the distance from its centroid
// along its inward normal to the nearest other triangle of `bvh`, which holds the triangles of
// `oriented` under the same indices (and may hold more after them: the caps of CapHoles).
// Infinity when the ray escapes or the triangle has no normal (zero area).
std::vector<double> LocalThickness(const TriangleMesh& oriented, const TriangleBvh& bvh);
// The factor each triangle's area is weighted by (see above); the median is weighted by area
// over the triangles of finite thickness; a triangle of infinite thickness gets 1.
std::vector<double> ThicknessWeights(const TriangleMesh& oriented,
                                     std::span<const double> thickness);

struct SphereGenParams {
    size_t nSamples = 0;                         // 0: DefaultSphereSamples(mesh)
    MergeDistance distance = MergeDistance::D2;  // D2 beat D1 in every measurement
    AreaEstimator area = AreaEstimator::Min;     // the paper's; see docs/sphere-generation.md
    uint64_t seed = 1;
    // Filters on the inner tetrahedra's circumspheres (docs/sphere-generation.md). A sphere is
    // dropped when its centre is outside the mesh (winding number < 0.5, holes capped) or when
    // it reaches more than `protrusion` x r beyond the triangles (distance from the centre to
    // the nearest triangle < (1 - protrusion) r). protrusion < 0 turns that test off.
    double protrusion = 0.15;
    bool insideTest = true;
    bool capHoles = true;
    // Beyond the paper (docs/sphere-generation.md, "Adaptive sampling"): samples weighted by
    // local thickness (ThicknessWeights) instead of by area alone, at the same total count.
    bool adaptiveSampling = true;
    // docs/paper_map.md#radius-calibration: one global radius factor per cut, chosen so that the
    // set's hit probability on `calibrationLines` isotropic random lines (independent of any
    // evaluation lines) equals the mesh's. Applied by GeneratedSpheres::Spheres, not stored in the
    // tree.
    bool calibrate = true;
    size_t calibrationLines = 100000;
    // Beyond the paper (docs/sphere-generation.md, "Refinement of the tree"): the merge tree's
    // nodes refined for line Jaccard (RefineTree) on kRefineLines random lines of their own seed,
    // so that every cut of up to TreeRefineOptions::maxCount spheres sees them. Part of the tree
    // (and of the sphere cache key). Off by default: up to 0.009 of Jaccard at 64-1000 spheres
    // (none on some meshes) for 0.8-1.0 s of CPU, more than the pipeline's budget.
    bool refine = false;
    // Threads of the Delaunay tetrahedralisation (DelaunayOptions::threads: 0 all cores; it runs
    // in parallel from about 40 000 samples on). Its output, hence the tree, is the same for
    // every value (no part of the sphere cache key). The other stages use TBB's threads.
    int threads = 1;
};

// What each stage kept and how long it took (seconds, wall clock).
struct SphereGenStats {
    size_t nTriangles = 0;
    OrientationReport orientation;
    size_t nSamples = 0, nDuplicates = 0;
    size_t nTets = 0;
    size_t nHullTets = 0;    // finite tetrahedra with a face on the convex hull
    size_t nNormalTest = 0;  // passed the normal test at all four nodes (section 3.1)
    size_t nNonFinite = 0;   // of those: circumcentre not finite
    size_t nOutsideBox = 0;  // ... centre outside the mesh's bounding box ("far off")
    size_t nProtruding = 0;  // ... reaching beyond the triangles by more than the bound
    size_t nOutside = 0;     // ... centre outside the mesh (winding number)
    size_t nInitial = 0;     // initial spheres = survivors
    double tPrepare = 0, tSample = 0, tDelaunay = 0, tFilter = 0, tMerge = 0, tRefine = 0,
           tCalibrate = 0;
    double tTotal = 0;
    // The same stages in process CPU seconds (all threads; on one thread, the work itself even
    // on a shared, loaded machine).
    double cpuPrepare = 0, cpuSample = 0, cpuDelaunay = 0, cpuFilter = 0, cpuMerge = 0,
           cpuRefine = 0, cpuCalibrate = 0, cpuTotal = 0;
    TreeRefineReport refine;  // when SphereGenParams::refine
};

struct GeneratedSpheres {
    MergeTree tree;
    SphereGenStats stats;
    // Lines and mesh hits for the radius calibration; null when params.calibrate is false.
    std::shared_ptr<const GssaMeter> calibration;

    // The set of n spheres cut from the tree (clamped to [tree.MinCount(), InitialCount()]),
    // radii scaled by the calibration factor when there is one (*factor receives it, else 1).
    std::vector<Sphere> Spheres(size_t n, double* factor = nullptr) const;
};

// Errors: an empty mesh, too few distinct or all-coplanar samples (the Delaunay's message), or
// no sphere surviving the filters. Open meshes give a warning (LogWarning) and are capped.
// Deterministic for a seed, whatever the thread count.
Result<GeneratedSpheres> GenerateSpheres(const TriangleMesh& mesh, const SphereGenParams& params);

// The inner-sphere stage alone (steps 3-4 and the filters), for tests and benchmarks: the
// circumspheres of the tetrahedra of `points` (with unit outward `normals`) that pass the
// normal test and the filters against `filterMesh` (oriented, holes capped), whose BVH is `bvh`
// (built here when not given).
std::vector<SphereD> InnerSpheres(std::span<const Vec3d> points, std::span<const Vec3f> normals,
                                  std::span<const std::array<uint32_t, 4>> tets,
                                  const TriangleMesh& filterMesh, const SphereGenParams& params,
                                  SphereGenStats* stats, const TriangleBvh* bvh = nullptr);

// The quality check behind `sphocc spheres`' low-Jaccard warning (docs/cli.md,
// "Low-Jaccard warning"): counts of one merge tree, each cut calibrated and measured on cheap
// lines, searched for the smallest that reaches a line Jaccard of `target`.
inline constexpr double kLowJaccard = 0.8;     // below this, `sphocc spheres` warns
inline constexpr double kTargetJaccard = 0.9;  // the count it suggests reaches this
struct JaccardSearch {
    size_t count = 0;  // smallest count found reaching the target; 0 when none up to maxCount
    size_t bestCount = 0;
    double bestJaccard = 0;  // the best measured (at bestCount)
};
struct JaccardSearchParams {
    double target = kTargetJaccard;
    size_t lines = 20000;       // for the radius factor and, with another seed, for the Jaccard
    size_t maxCount = 16384;    // counts above are not tried (a cut costs lines x count)
    uint64_t seed = 0x1a55ull;  // the lines depend only on it
};
// Counts from `from` up by doubling (to min(maxCount, tree.InitialCount())), then bisection
// between the last two on the integers (to within 3%). Errors: those of GssaMeter::Build.
Result<JaccardSearch> SearchCountForJaccard(const TriangleMesh& mesh, const MergeTree& tree,
                                            size_t from, const JaccardSearchParams& params = {});
// The low-Jaccard warning's text after its object's name: "N spheres give a line Jaccard of J
// (below 0.8); about M spheres reach 0.9", or, when the search found no count (up to
// `maxTried`), "...; no count up to K reaches 0.9 (best B at C spheres)". Shared by
// `sphocc spheres` and the renders (docs/cli.md, "Low-Jaccard warning").
std::string LowJaccardText(size_t spheres, double jaccard, const JaccardSearch& found,
                           size_t maxTried);

// Circumsphere of a tetrahedron, in double; a non-finite centre for a flat one.
SphereD Circumsphere(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d);

void ScaleRadii(std::vector<Sphere>& spheres, double factor);

}  // namespace sphocc
