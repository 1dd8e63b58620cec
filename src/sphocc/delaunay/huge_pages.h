// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Big arrays of the Delaunay builder on transparent huge pages (internal, not installed).
#pragma once

#include <cstddef>
#include <cstdint>
#include <sys/mman.h>
#include <vector>

#include <sphocc/delaunay/parallel.h>

namespace sphocc::detail {

// Advises the 2 MiB-aligned interior of [data, data + bytes) for transparent huge pages. First
// touches of 4 KiB pages are expensive in a VM (measured on the development machine: 0.37 s CPU to
// zero a fresh 108 MiB array, about 13 us per page, against 0.03 s to fill it once faulted in);
// with THP in "madvise" mode only advised memory gets 2 MiB pages. Advice only; harmless where
// unsupported.
inline void AdviseHugePages(const void* data, size_t bytes) {
#ifdef MADV_HUGEPAGE
    constexpr uintptr_t kHuge = uintptr_t(2) << 20;
    if (bytes < kHuge) return;
    const uintptr_t lo = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
    const uintptr_t hi = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
    if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#endif
}

// Faults in [data, data + bytes) on `threads` threads at once (MADV_POPULATE_WRITE, Linux 5.14;
// advice only): the first touches, the expensive part of a fresh array (above), then do not all
// fall on the calling thread.
inline void PrefaultParallel(const void* data, size_t bytes, int threads) {
#ifdef MADV_POPULATE_WRITE
    constexpr uintptr_t kHuge = uintptr_t(2) << 20;
    if (threads <= 1 || bytes < 4 * kHuge) return;
    const uintptr_t lo = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
    const uintptr_t hi = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
    const uintptr_t pages = (hi - lo) / kHuge;
    RunParts(threads, [&](int part) {
        const uintptr_t i = uintptr_t(part);
        const uintptr_t a = lo + pages * i / uintptr_t(threads) * kHuge;
        const uintptr_t b = lo + pages * (i + 1) / uintptr_t(threads) * kHuge;
        if (b > a) madvise(reinterpret_cast<void*>(a), b - a, MADV_POPULATE_WRITE);
    });
#endif
}

// v becomes n copies of `value` in fresh memory advised for huge pages before its first touch
// (and faulted in on `threads` threads).
template <typename T>
void AssignHuge(std::vector<T>& v, size_t n, const T& value = T(), int threads = 1) {
    std::vector<T>().swap(v);
    v.reserve(n);
    AdviseHugePages(v.data(), n * sizeof(T));
    PrefaultParallel(v.data(), n * sizeof(T), threads);
    v.resize(n, value);
}

template <typename T>
std::vector<T> HugeVector(size_t n, const T& value = T(), int threads = 1) {
    std::vector<T> v;
    AssignHuge(v, n, value, threads);
    return v;
}

}  // namespace sphocc::detail
