// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Region-by-region comparison of two renders (the accuracy check against the path tracer).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <sphocc/image/image.h>
#include <sphocc/math/vec.h>
#include <sphocc/scene/scene.h>

namespace sphocc {

// Mean radiance of one region in two images; relDiff = (meanA - meanB) / meanB of the RGB mean
// (each channel's relative difference is in relDiffRgb).
struct RegionComparison {
    std::string name;
    size_t pixels = 0;
    Vec3d meanA, meanB;
    double relDiff = 0;
    Vec3d relDiffRgb;
};

// One region per object: the pixels whose centre sees that object (ids from
// RenderScene::PixelObjects). Objects seen by fewer than minPixels pixels are left out.
std::vector<RegionComparison> CompareObjectRegions(const Image& a, const Image& b,
                                                   std::span<const uint32_t> ids,
                                                   const Scene& scene, size_t minPixels = 16);

// An n x n grid of equal blocks; blocks whose mean in b is below minMean are left out.
std::vector<RegionComparison> CompareGridRegions(const Image& a, const Image& b, int n,
                                                 double minMean = 1e-6);

// The largest |relDiff| over the regions (0 when there are none).
double MaxAbsRelDiff(std::span<const RegionComparison> regions);

}  // namespace sphocc
