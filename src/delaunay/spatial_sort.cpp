// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Hilbert keys and BRIO rounds for the Delaunay insertion order.
#include "delaunay/spatial_sort.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "math/rng.h"

namespace sphocc {

uint64_t HilbertIndex3(uint32_t x, uint32_t y, uint32_t z, int bits) {
    uint32_t X[3] = {x, y, z};
    const uint32_t m = 1u << (bits - 1);
    // Inverse undo: per level, invert or exchange the low bits.
    for (uint32_t q = m; q > 1; q >>= 1) {
        const uint32_t p = q - 1;
        for (int i = 0; i < 3; ++i) {
            if (X[i] & q) {
                X[0] ^= p;
            } else {
                const uint32_t t = (X[0] ^ X[i]) & p;
                X[0] ^= t;
                X[i] ^= t;
            }
        }
    }
    // Gray encode.
    X[1] ^= X[0];
    X[2] ^= X[1];
    uint32_t t = 0;
    for (uint32_t q = m; q > 1; q >>= 1)
        if (X[2] & q) t ^= q - 1;
    for (uint32_t& c : X) c ^= t;
    // The transposed index holds the key's bits interleaved, most significant first.
    uint64_t key = 0;
    for (int b = bits - 1; b >= 0; --b)
        for (int i = 0; i < 3; ++i) key = (key << 1) | ((X[i] >> b) & 1u);
    return key;
}

namespace {

void SortRange(std::vector<std::pair<uint64_t, uint32_t>>& keyed, size_t lo, size_t hi) {
    std::sort(keyed.begin() + lo, keyed.begin() + hi);
}

}  // namespace

std::vector<uint32_t> SpatialOrder(std::span<const Vec3d> points, bool brio, uint64_t seed) {
    const size_t n = points.size();
    Bounds3d bounds;
    for (const Vec3d& p : points) bounds.Extend(p);
    constexpr int kBits = 16;
    const double cells = double(1u << kBits);
    const Vec3d diag = n > 0 ? bounds.Diagonal() : Vec3d(0.0);
    const double extent = std::max(MaxComponent(diag), 1e-300);
    const double scale = (cells - 1.0) / extent;

    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    if (brio && n > 1) {
        Rng rng(seed, 0x5ba7u);
        for (size_t i = n - 1; i > 0; --i) {
            const uint32_t j = rng.UniformInt(uint32_t(i + 1));
            std::swap(order[i], order[j]);
        }
    }
    std::vector<std::pair<uint64_t, uint32_t>> keyed(n);
    for (size_t i = 0; i < n; ++i) {
        const Vec3d& p = points[order[i]];
        auto cell = [&](double v, double lo) {
            const double c = std::floor((v - lo) * scale);
            return uint32_t(std::clamp(c, 0.0, cells - 1.0));
        };
        keyed[i] = {HilbertIndex3(cell(p.x, bounds.lower.x), cell(p.y, bounds.lower.y),
                                  cell(p.z, bounds.lower.z), kBits),
                    order[i]};
    }
    if (brio) {
        constexpr size_t kMinRound = 64;
        size_t hi = n;
        while (hi > kMinRound) {
            const size_t lo = hi / 4;
            SortRange(keyed, lo, hi);
            hi = lo;
        }
        SortRange(keyed, 0, hi);
    } else {
        SortRange(keyed, 0, n);
    }
    for (size_t i = 0; i < n; ++i) order[i] = keyed[i].second;
    return order;
}

}  // namespace sphocc
