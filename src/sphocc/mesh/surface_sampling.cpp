// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Stratified area-weighted surface sampling (paper section 3, step 1).
#include <algorithm>

#include <sphocc/math/rng.h>
#include <sphocc/math/sampling.h>
#include <sphocc/mesh/surface_sampling.h>

namespace sphocc {

size_t DefaultSampleCount(const TriangleMesh& mesh) {
    // About two samples per triangle, clamped: 10k-30k are enough after merging
    // (docs/paper_map.md#sample-count).
    return std::clamp<size_t>(2 * mesh.NumTriangles(), 10000, 30000);
}

std::vector<SurfaceSample> SampleSurface(const TriangleMesh& mesh, size_t nSamples, uint64_t seed,
                                         std::span<const double> weights) {
    std::vector<SurfaceSample> out;
    if (mesh.triangles.empty() || nSamples == 0) return out;
    // A stratified sweep over the cumulative area: sample k sits at (k + u_k) / n of the total, so
    // every triangle gets its share of samples to within one, and no region is left empty by
    // chance as with independent sampling. Positions inside each triangle are random.
    std::vector<double> cdf(mesh.triangles.size() + 1, 0.0);
    for (size_t i = 0; i < mesh.triangles.size(); ++i) {
        double share = mesh.TriangleArea(i);
        if (!weights.empty()) share *= weights[i];
        cdf[i + 1] = cdf[i] + share;
    }
    double total = cdf.back();
    if (!(total > 0)) return out;
    Rng rng(seed, 0x5a3e11ull);
    out.reserve(nSamples);
    size_t tri = 0;
    for (size_t k = 0; k < nSamples; ++k) {
        double target = (double(k) + rng.UniformD()) / double(nSamples) * total;
        while (tri + 1 < mesh.triangles.size() && cdf[tri + 1] <= target) ++tri;
        const auto& t = mesh.triangles[tri];
        Vec2f b = SampleUniformTriangle(rng.Uniform(), rng.Uniform());
        const Vec3f& p0 = mesh.positions[t[0]];
        const Vec3f& p1 = mesh.positions[t[1]];
        const Vec3f& p2 = mesh.positions[t[2]];
        Vec3f p = p0 * b.x + p1 * b.y + p2 * (1.0f - b.x - b.y);
        Vec3f n = mesh.GeometricNormal(tri);
        float len = Length(n);
        out.push_back({p, len > 0 ? n / len : Vec3f(0, 0, 1), static_cast<uint32_t>(tri)});
    }
    return out;
}

}  // namespace sphocc
