// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Quality of a sphere set: how often isotropic random lines hit it compared with the mesh.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <sphocc/core/error.h>
#include <sphocc/exact/exact_scene.h>
#include <sphocc/math/sphere.h>
#include <sphocc/math/vec.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/spheres/mesh_prep.h>

namespace sphocc {

// Isotropic uniform random lines through a ball: each joins two independent uniform points on
// the ball's sphere (paper 3.3.5), so a concentric ball k times smaller is hit with probability
// k^2. Line i depends only on (seed, i).
struct LineSet {
    Vec3d centre;
    double radius = 0;
    std::vector<Vec3f> a, b;  // end points
    static LineSet Random(const Vec3d& centre, double radius, size_t nLines, uint64_t seed);
    size_t Size() const { return a.size(); }
};

// The ball the lines are drawn through for a mesh: around its bounding box, 1% larger.
void EnclosingBall(const TriangleMesh& mesh, Vec3d* centre, double* radius);

// hit[i] = 1 when segment a[i]-b[i] meets a sphere (closed balls); a BVH for large sets.
std::vector<uint8_t> SphereHits(const LineSet& lines, std::span<const Sphere> spheres);

struct GssaResult {
    size_t nLines = 0;
    size_t nMesh = 0, nSpheres = 0, nBoth = 0;
    double pMesh = 0, pSpheres = 0;  // probabilities of a hit
    double ratio = 0;                // pSpheres / pMesh: GSSA(spheres) / GSSA(mesh)
    double jaccard = 0;              // |both| / |either| over the lines
};
GssaResult CompareHits(std::span<const uint8_t> meshHits, std::span<const uint8_t> sphereHits);

// A sphere set's quality on one connected component c of the mesh (FindComponents;
// docs/sphere-generation.md, "Quality per component"). A line belongs to c when it meets one
// of c's triangles (a line can belong to several components); spheres belong to the component
// of the triangle nearest their centre.
struct ComponentQuality {
    size_t component = 0;
    size_t triangles = 0;
    Bounds3f bounds;
    size_t nLines = 0;    // lines meeting c's triangles
    size_t nBoth = 0;     // of those, the lines that meet some sphere of the whole set
    size_t nFalse = 0;    // lines missing the whole mesh that meet one of c's spheres
    size_t nSpheres = 0;  // c's spheres
    double share = 0;     // nLines / the lines meeting the mesh
    double missRate = 0;  // (nLines - nBoth) / nLines: c's lines that no sphere blocks
    double jaccard = 0;   // nBoth / (nLines + nFalse); 1 when both are 0
};
// A component is reported as missed (warned about) when it holds at least kComponentMinShare of
// the mesh's line hits and more than kComponentMaxMissRate of its lines miss every sphere.
inline constexpr double kComponentMinShare = 0.01;
inline constexpr double kComponentMaxMissRate = 0.5;
inline bool ComponentMissed(const ComponentQuality& q) {
    return q.share >= kComponentMinShare && q.missRate > kComponentMaxMissRate;
}

// The one-line warning for a missed component (ComponentMissed) of `object` (a mesh or scene
// object's name), without the log prefix: its index, triangles, bounding box and miss rate.
std::string MissedComponentWarning(const std::string& object, const ComponentQuality& q,
                                   size_t nComponents);

// Measures sphere sets against one mesh on a fixed line set (mesh hits computed once, in
// parallel; results independent of thread count).
class GssaMeter {
  public:
    // perComponent: also find each line's components (FindComponents; the successive closest
    // hits along the line, for a mesh of several components), for MeasureComponents.
    static Result<GssaMeter> Build(const TriangleMesh& mesh, size_t nLines, uint64_t seed,
                                   bool perComponent = false);
    GssaResult Measure(std::span<const Sphere> spheres) const;
    // One entry per component, in component order; empty unless built perComponent. For a mesh
    // of one component its figures are Measure's (the same counts).
    std::vector<ComponentQuality> MeasureComponents(std::span<const Sphere> spheres) const;
    const LineSet& Lines() const { return lines_; }
    const std::vector<uint8_t>& MeshHits() const { return meshHits_; }
    const MeshComponents& Components() const { return components_; }
    double MeshProbability() const;

  private:
    // Closest hits searched per line before its components are taken as found.
    static constexpr int kMaxLineHits = 1024;
    void FindLineComponents(const TriangleMesh& mesh, const ExactScene& scene);

    LineSet lines_;
    std::vector<uint8_t> meshHits_;
    // With perComponent: line i meets components lineComponents_[lineStart_[i] .. lineStart_[i+1]).
    MeshComponents components_;
    std::vector<uint32_t> lineStart_, lineComponents_;
    std::shared_ptr<const TriangleBvh> triangles_;  // nearest triangles, several components only
};

// Fewest line hits a target probability must stand for before RadiusFactor trusts it (the
// relative standard error of the target is about 1/sqrt(hits): 5% here).
inline constexpr size_t kMinCalibrationHits = 400;

// The factor s such that scaling every radius by s makes the set's hit probability on `lines`
// equal to `targetProbability` (docs/paper_map.md#radius-calibration: one global radius factor
// per set). Exact for the line set: line i is hit at scale s iff s >= min_j dist(line i, c_j) /
// r_j. Returns 1 (no scaling) when targetProbability x lines stands for fewer than
// kMinCalibrationHits lines: a mesh that few lines of its enclosing sphere meet, such as two
// small parts far apart, cannot be calibrated this way, and a target of 0 hits would scale every
// radius to 0.
double RadiusFactor(const LineSet& lines, std::span<const Sphere> spheres,
                    double targetProbability);

}  // namespace sphocc
