// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Area-weighted, well-spread surface samples with normals (paper section 3, step 1).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <sphocc/math/vec.h>
#include <sphocc/mesh/triangle_mesh.h>

namespace sphocc {

struct SurfaceSample {
    Vec3f position;
    Vec3f normal;       // unit geometric normal of the triangle, after orientation
    uint32_t triangle;  // index of the triangle it lies on
};

// nSamples area-weighted samples, stratified: the samples are placed by a 1D stratified sweep
// over the triangles' cumulative area (so every triangle gets its share to within one sample)
// and a random point inside each triangle. Deterministic for a seed. With `weights` (one per
// triangle, >= 0) the sweep runs over area x weight instead of area.
std::vector<SurfaceSample> SampleSurface(const TriangleMesh& mesh, size_t nSamples, uint64_t seed,
                                         std::span<const double> weights = {});

// Default sample count: scales with the mesh's triangle count, clamped to [10k, 30k].
size_t DefaultSampleCount(const TriangleMesh& mesh);

}  // namespace sphocc
