// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Warps from the unit square to the domains the renderer and sphere generator sample.
#pragma once

#include <cmath>
#include <vector>

#include <sphocc/math/vec.h>

namespace sphocc {

// Cosine-weighted direction about +z; pdf = cos(theta) / pi.
inline Vec3f SampleCosineHemisphere(float u1, float u2) {
    float r = std::sqrt(u1);
    float phi = 2.0f * kPi * u2;
    return {r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0f, 1.0f - u1))};
}

// Uniform direction on the unit sphere; pdf = 1 / (4 pi).
inline Vec3d SampleUniformSphere(double u1, double u2) {
    double z = 1.0 - 2.0 * u1;
    double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    double phi = 2.0 * kPiD * u2;
    return {r * std::cos(phi), r * std::sin(phi), z};
}

// Uniform barycentrics (b0, b1) on a triangle; b2 = 1 - b0 - b1. Area-preserving fold-free map
// (Heitz 2019 variant would also do; this one is the classic square-root map).
inline Vec2f SampleUniformTriangle(float u1, float u2) {
    float su = std::sqrt(u1);
    return {1.0f - su, u2 * su};
}

// Discrete distribution over weights (area x radiance, triangle areas, ...): O(log n) sampling.
class Distribution1D {
  public:
    Distribution1D() = default;
    explicit Distribution1D(const std::vector<double>& weights) {
        cdf_.resize(weights.size() + 1);
        cdf_[0] = 0;
        for (size_t i = 0; i < weights.size(); ++i)
            cdf_[i + 1] = cdf_[i] + std::max(0.0, weights[i]);
        total_ = cdf_.back();
    }
    size_t Size() const { return cdf_.empty() ? 0 : cdf_.size() - 1; }
    double Total() const { return total_; }
    double Pdf(size_t i) const { return (cdf_[i + 1] - cdf_[i]) / total_; }
    // Index for u in [0,1), and the remapped u in [0,1) within that bin.
    size_t Sample(double u, double* remapped = nullptr) const {
        double target = u * total_;
        size_t lo = 0, hi = Size();
        while (hi - lo > 1) {
            size_t mid = (lo + hi) / 2;
            if (cdf_[mid] <= target)
                lo = mid;
            else
                hi = mid;
        }
        // Skip zero-weight bins that the search may land on at their left edge.
        while (lo + 1 < Size() && cdf_[lo + 1] <= target) ++lo;
        if (remapped) {
            double w = cdf_[lo + 1] - cdf_[lo];
            *remapped = w > 0 ? std::min((target - cdf_[lo]) / w, 0x1.fffffffffffffp-1) : 0.0;
        }
        return lo;
    }

  private:
    std::vector<double> cdf_;
    double total_ = 0;
};

}  // namespace sphocc
