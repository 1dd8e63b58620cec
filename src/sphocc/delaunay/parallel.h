// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Fork-join helpers of the Delaunay builder (internal, not installed): fixed parts, so that work
// split by them gives the same result for every thread count where the parts' results are merged
// in part order.
#pragma once

#include <cstddef>
#include <thread>
#include <vector>

namespace sphocc::detail {

// f(part) for part in [0, parts) at once, one thread each, part 0 on the calling thread (f must
// not throw).
template <typename F>
void RunParts(int parts, const F& f) {
    std::vector<std::thread> pool;
    for (int i = 1; i < parts; ++i) pool.emplace_back(f, i);
    f(0);
    for (std::thread& t : pool) t.join();
}

// Part `part` of `parts` equal contiguous parts of [0, n): [PartBegin(n, part, parts),
// PartBegin(n, part + 1, parts)).
inline size_t PartBegin(size_t n, int part, int parts) { return n * size_t(part) / size_t(parts); }

// The parts worth using for n items of cheap work: one below 2^16 items.
inline int PartsFor(int threads, size_t n) {
    return threads <= 1 || n < (size_t(1) << 16) ? 1 : threads;
}

// f(begin, end) on `threads` contiguous parts of [0, n) at once (f must not throw); small n or one
// thread: f(0, n) here.
template <typename F>
void ParallelFor(int threads, size_t n, const F& f) {
    const int parts = PartsFor(threads, n);
    RunParts(parts, [&](int c) { f(PartBegin(n, c, parts), PartBegin(n, c + 1, parts)); });
}

}  // namespace sphocc::detail
