// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Region-by-region comparison of two renders.
#include <cmath>

#include <sphocc/render/region_compare.h>

namespace sphocc {

namespace {

struct Accum {
    Vec3d a, b;
    size_t n = 0;
};

RegionComparison Finish(std::string name, const Accum& acc) {
    RegionComparison r;
    r.name = std::move(name);
    r.pixels = acc.n;
    r.meanA = acc.a / double(std::max<size_t>(acc.n, 1));
    r.meanB = acc.b / double(std::max<size_t>(acc.n, 1));
    double ma = (r.meanA.x + r.meanA.y + r.meanA.z) / 3,
           mb = (r.meanB.x + r.meanB.y + r.meanB.z) / 3;
    r.relDiff = mb > 0 ? (ma - mb) / mb : 0;
    for (int c = 0; c < 3; ++c)
        r.relDiffRgb[c] = r.meanB[c] > 0 ? (r.meanA[c] - r.meanB[c]) / r.meanB[c] : 0;
    return r;
}

}  // namespace

std::vector<RegionComparison> CompareObjectRegions(const Image& a, const Image& b,
                                                   std::span<const uint32_t> ids,
                                                   const Scene& scene, size_t minPixels) {
    std::vector<Accum> acc(scene.objects.size());
    for (int y = 0; y < a.height; ++y) {
        for (int x = 0; x < a.width; ++x) {
            uint32_t id = ids[size_t(y) * a.width + x];
            if (id >= acc.size()) continue;
            acc[id].a += Vec3d(a.At(x, y));
            acc[id].b += Vec3d(b.At(x, y));
            ++acc[id].n;
        }
    }
    std::vector<RegionComparison> out;
    for (size_t i = 0; i < acc.size(); ++i) {
        if (acc[i].n < minPixels) continue;
        out.push_back(Finish(
            scene.objects[i].name.empty() ? "object " + std::to_string(i) : scene.objects[i].name,
            acc[i]));
    }
    return out;
}

std::vector<RegionComparison> CompareGridRegions(const Image& a, const Image& b, int n,
                                                 double minMean) {
    std::vector<RegionComparison> out;
    for (int by = 0; by < n; ++by) {
        for (int bx = 0; bx < n; ++bx) {
            Accum acc;
            for (int y = by * a.height / n; y < (by + 1) * a.height / n; ++y) {
                for (int x = bx * a.width / n; x < (bx + 1) * a.width / n; ++x) {
                    acc.a += Vec3d(a.At(x, y));
                    acc.b += Vec3d(b.At(x, y));
                    ++acc.n;
                }
            }
            RegionComparison r =
                Finish("block " + std::to_string(bx) + "," + std::to_string(by), acc);
            if ((r.meanB.x + r.meanB.y + r.meanB.z) / 3 >= minMean) out.push_back(r);
        }
    }
    return out;
}

double MaxAbsRelDiff(std::span<const RegionComparison> regions) {
    double m = 0;
    for (const RegionComparison& r : regions) m = std::max(m, std::abs(r.relDiff));
    return m;
}

}  // namespace sphocc
