// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Quality of a sphere set: how often isotropic random lines hit it compared with the mesh.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <sphocc/core/error.h>
#include <sphocc/exact/exact_scene.h>
#include <sphocc/math/sphere.h>
#include <sphocc/math/vec.h>
#include <sphocc/mesh/triangle_mesh.h>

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

// Measures sphere sets against one mesh on a fixed line set (mesh hits computed once, in
// parallel; results independent of thread count).
class GssaMeter {
  public:
    static Result<GssaMeter> Build(const TriangleMesh& mesh, size_t nLines, uint64_t seed);
    GssaResult Measure(std::span<const Sphere> spheres) const;
    const LineSet& Lines() const { return lines_; }
    const std::vector<uint8_t>& MeshHits() const { return meshHits_; }
    double MeshProbability() const;

  private:
    LineSet lines_;
    std::vector<uint8_t> meshHits_;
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
