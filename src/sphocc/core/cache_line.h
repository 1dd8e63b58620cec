// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Heap buffers that own their cache lines, for per-thread scratch written while other threads
// render or query (docs/rendering.md, "Two threads in one fresh process"): the renderer's
// buffers and the occlusion module's AlignedVector.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace sphocc {

// The granule a buffer owns: two 64-byte lines, since the adjacent-line prefetchers fetch lines
// in aligned pairs (oneTBB pads to 128 bytes for the same reason).
inline constexpr std::size_t kCacheLinePair = 128;

// std::allocator whose blocks start on a kCacheLinePair boundary and span whole granules, so no
// other heap block (another thread's scratch, or data every thread reads) shares a line with
// them. malloc packs small blocks side by side, and the main thread's scratch comes from the
// same arena as the scene data it allocated before the render: a line written on every shading
// point by one thread and read by another bounces between the cores.
template <typename T>
struct CacheLineAllocator {
    using value_type = T;
    CacheLineAllocator() = default;
    template <typename U>
    CacheLineAllocator(const CacheLineAllocator<U>&) {}
    static std::size_t Bytes(std::size_t n) {
        const std::size_t bytes = (n * sizeof(T) + kCacheLinePair - 1) & ~(kCacheLinePair - 1);
        return bytes == 0 ? kCacheLinePair : bytes;
    }
    T* allocate(std::size_t n) {
        return static_cast<T*>(::operator new(Bytes(n), std::align_val_t(kCacheLinePair)));
    }
    void deallocate(T* p, std::size_t n) {
        ::operator delete(p, Bytes(n), std::align_val_t(kCacheLinePair));
    }
    template <typename U>
    bool operator==(const CacheLineAllocator<U>&) const {
        return true;
    }
};

// A std::vector whose buffer owns its cache lines (CacheLineAllocator).
template <typename T>
using CacheLineVector = std::vector<T, CacheLineAllocator<T>>;

}  // namespace sphocc
