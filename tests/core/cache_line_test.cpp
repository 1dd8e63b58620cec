// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// CacheLineVector: per-thread scratch buffers own whole cache-line pairs.
#include <cstdint>
#include <gtest/gtest.h>
#include <memory>
#include <vector>

#include <sphocc/core/cache_line.h>

namespace sphocc {
namespace {

uintptr_t Address(const void* p) { return reinterpret_cast<uintptr_t>(p); }

TEST(CacheLine, BlocksSpanWholeGranules) {
    EXPECT_EQ(CacheLineAllocator<float>::Bytes(0), kCacheLinePair);
    EXPECT_EQ(CacheLineAllocator<float>::Bytes(1), kCacheLinePair);
    EXPECT_EQ(CacheLineAllocator<float>::Bytes(32), kCacheLinePair);
    EXPECT_EQ(CacheLineAllocator<float>::Bytes(33), 2 * kCacheLinePair);
    EXPECT_EQ(CacheLineAllocator<uint8_t>::Bytes(968), 8 * kCacheLinePair);
}

TEST(CacheLine, NoOtherBlockSharesABuffersLines) {
    // Small buffers of odd sizes, interleaved with plain heap blocks (what malloc packs side by
    // side): each buffer starts on a granule boundary, and no plain block and no other buffer
    // has a byte in the granules [data, data + Bytes(capacity)) a buffer owns.
    std::vector<CacheLineVector<uint8_t>> buffers;
    std::vector<std::unique_ptr<uint8_t[]>> plain;
    std::vector<size_t> plainSize;
    for (size_t i = 1; i <= 48; ++i) {
        buffers.emplace_back(7 * i);
        plainSize.push_back(3 * i);
        plain.emplace_back(new uint8_t[plainSize.back()]);
    }
    for (size_t i = 0; i < buffers.size(); ++i) {
        const uintptr_t lo = Address(buffers[i].data());
        const uintptr_t hi = lo + CacheLineAllocator<uint8_t>::Bytes(buffers[i].capacity());
        EXPECT_EQ(lo % kCacheLinePair, 0u) << i;
        for (size_t j = 0; j < plain.size(); ++j) {
            const uintptr_t p = Address(plain[j].get());
            EXPECT_TRUE(p + plainSize[j] <= lo || p >= hi) << i << " " << j;
        }
        for (size_t j = 0; j < buffers.size(); ++j) {
            if (j == i) continue;
            const uintptr_t q = Address(buffers[j].data());
            EXPECT_TRUE(q + buffers[j].size() <= lo || q >= hi) << i << " " << j;
        }
    }
}

}  // namespace
}  // namespace sphocc
