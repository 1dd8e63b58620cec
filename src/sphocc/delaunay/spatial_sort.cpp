// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Hilbert keys and BRIO rounds for the Delaunay insertion order.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include <sphocc/core/error.h>
#include <sphocc/delaunay/huge_pages.h>
#include <sphocc/delaunay/parallel.h>
#include <sphocc/delaunay/spatial_sort.h>
#include <sphocc/math/hilbert.h>
#include <sphocc/math/rng.h>

namespace sphocc {

namespace {

// Hilbert grid resolution: 2^12 cells per axis (2^36 cells) is far finer than any point set this
// module accepts needs for locality, and keeps the keys to 36 bits.
constexpr int kBits = 12;
// A sort entry: the Hilbert key above the point index (indices below 2^27 > the module's point
// limit), so one 64-bit word carries both.
constexpr int kIndexBits = 27;
constexpr uint64_t kIndexMask = (uint64_t(1) << kIndexBits) - 1;

// Stable LSD radix sort of v[lo, hi) by the key bits (3 passes of 12 bits); small ranges by
// std::sort of the whole words (equal keys, which are rare, then by index). Deterministic. With
// several parts each pass counts per part and each part scatters into its own ranges of the
// buckets (part order inside a bucket): the same stable result for every part count.
void SortRange(std::vector<uint64_t>& v, std::vector<uint64_t>& tmp, size_t lo, size_t hi,
               int threads) {
    const size_t n = hi - lo;
    if (n < 1024) {
        std::sort(v.begin() + lo, v.begin() + hi);
        return;
    }
    constexpr int kDigit = 12;
    constexpr size_t kBuckets = size_t(1) << kDigit;
    const int parts = detail::PartsFor(threads, n);
    std::vector<std::vector<uint32_t>> count(static_cast<size_t>(parts),
                                             std::vector<uint32_t>(kBuckets));
    uint64_t* src = v.data() + lo;
    uint64_t* dst = tmp.data() + lo;
    for (int pass = 0; pass < 3 * kBits / kDigit; ++pass) {
        const int shift = kIndexBits + pass * kDigit;
        detail::RunParts(parts, [&](int c) {
            std::vector<uint32_t>& cnt = count[size_t(c)];
            std::fill(cnt.begin(), cnt.end(), 0u);
            for (size_t i = detail::PartBegin(n, c, parts), e = detail::PartBegin(n, c + 1, parts);
                 i < e; ++i)
                ++cnt[(src[i] >> shift) & (kBuckets - 1)];
        });
        uint32_t sum = 0;
        for (size_t b = 0; b < kBuckets; ++b)
            for (int c = 0; c < parts; ++c) {
                const uint32_t k = count[size_t(c)][b];
                count[size_t(c)][b] = sum;
                sum += k;
            }
        detail::RunParts(parts, [&](int c) {
            std::vector<uint32_t>& next = count[size_t(c)];
            for (size_t i = detail::PartBegin(n, c, parts), e = detail::PartBegin(n, c + 1, parts);
                 i < e; ++i)
                dst[next[(src[i] >> shift) & (kBuckets - 1)]++] = src[i];
        });
        std::swap(src, dst);
    }
    // Three passes: the result is in tmp; equal keys keep their shuffled order (stable).
    if (src != v.data() + lo) {
        detail::ParallelFor(threads, n, [&](size_t i0, size_t i1) {
            std::copy(src + i0, src + i1, v.data() + lo + i0);
        });
    }
}

}  // namespace

// The round rule below (the last 3/4 form the final round, recursively down to 64 points).
constexpr size_t kMinRound = 64;

std::vector<size_t> BrioRoundStarts(size_t n) {
    std::vector<size_t> starts = {n};
    size_t hi = n;
    while (hi > kMinRound) {
        hi = hi / 4;
        starts.push_back(hi);
    }
    if (starts.back() != 0) starts.push_back(0);
    std::reverse(starts.begin(), starts.end());
    return starts;
}

std::vector<uint32_t> SpatialOrder(std::span<const Vec3d> points, bool brio, uint64_t seed,
                                   std::vector<uint64_t>* keys, int threads) {
    const size_t n = points.size();
    CHECK(n <= kIndexMask + 1);
    const int parts = detail::PartsFor(threads, n);
    std::vector<Bounds3d> partBounds(static_cast<size_t>(parts));
    detail::RunParts(parts, [&](int c) {
        for (size_t i = detail::PartBegin(n, c, parts), e = detail::PartBegin(n, c + 1, parts);
             i < e; ++i)
            partBounds[size_t(c)].Extend(points[i]);
    });
    Bounds3d bounds;
    for (const Bounds3d& b : partBounds) bounds.Extend(b);
    const double cells = double(1u << kBits);
    const Vec3d diag = n > 0 ? bounds.Diagonal() : Vec3d(0.0);
    const double extent = std::max(MaxComponent(diag), 1e-300);
    const double scale = (cells - 1.0) / extent;

    // Keys in input order (sequential reads of the points), then the shuffle.
    std::vector<uint64_t> key = detail::HugeVector<uint64_t>(n, 0, threads);
    detail::ParallelFor(threads, n, [&](size_t i0, size_t i1) {
        for (size_t i = i0; i < i1; ++i) {
            const Vec3d& p = points[i];
            auto cell = [&](double v, double lo) {
                const double c = std::floor((v - lo) * scale);
                return uint32_t(std::clamp(c, 0.0, cells - 1.0));
            };
            key[i] = HilbertKey3(cell(p.x, bounds.lower.x), cell(p.y, bounds.lower.y),
                                 cell(p.z, bounds.lower.z), kBits)
                     << kIndexBits;
        }
    });
    std::vector<uint32_t> order = detail::HugeVector<uint32_t>(n);
    std::iota(order.begin(), order.end(), 0u);
    if (brio && n > 1) {
        Rng rng(seed, 0x5ba7u);
        for (size_t i = n - 1; i > 0; --i) {
            const uint32_t j = rng.UniformInt(uint32_t(i + 1));
            std::swap(order[i], order[j]);
        }
    }
    std::vector<uint64_t> keyed = detail::HugeVector<uint64_t>(n, 0, threads);
    std::vector<uint64_t> tmp = detail::HugeVector<uint64_t>(n, 0, threads);
    detail::ParallelFor(threads, n, [&](size_t i0, size_t i1) {
        for (size_t i = i0; i < i1; ++i) keyed[i] = key[order[i]] | order[i];
    });
    key = {};
    if (brio) {
        size_t hi = n;
        while (hi > kMinRound) {
            const size_t lo = hi / 4;
            SortRange(keyed, tmp, lo, hi, threads);
            hi = lo;
        }
        SortRange(keyed, tmp, 0, hi, threads);
    } else {
        SortRange(keyed, tmp, 0, n, threads);
    }
    if (keys) detail::AssignHuge(*keys, n, uint64_t(0), threads);
    detail::ParallelFor(threads, n, [&](size_t i0, size_t i1) {
        for (size_t i = i0; i < i1; ++i) order[i] = uint32_t(keyed[i] & kIndexMask);
        if (keys)
            for (size_t i = i0; i < i1; ++i) (*keys)[i] = keyed[i] >> kIndexBits;
    });
    return order;
}

}  // namespace sphocc
