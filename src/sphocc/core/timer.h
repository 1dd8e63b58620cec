// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Wall-clock and process CPU timing for stats.
#pragma once

#include <chrono>
#include <cstdint>
#include <time.h>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#include <x86intrin.h>
#define SPHOCC_HAS_TSC 1
#endif

namespace sphocc {

class Timer {
  public:
    Timer() : start_(std::chrono::steady_clock::now()) {}
    void Reset() { start_ = std::chrono::steady_clock::now(); }
    double Seconds() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    }

  private:
    std::chrono::steady_clock::time_point start_;
};

// A cheap monotonic tick counter for summing the time of many short calls: the x86 time-stamp
// counter when the processor says it runs at a constant rate in every power state (CPUID
// 0x80000007, EDX bit 8, "invariant TSC"; about 13 ns a read on this project's VMs, against 29 ns
// for steady_clock), else steady_clock's count. Sums of intervals are converted to seconds with
// a TickRate measured over a longer span.
namespace detail {
inline bool InvariantTsc() {
#if defined(SPHOCC_HAS_TSC)
    unsigned a = 0, b = 0, c = 0, d = 0;
    return __get_cpuid(0x80000007u, &a, &b, &c, &d) && ((d >> 8) & 1u);
#else
    return false;
#endif
}
}  // namespace detail

inline uint64_t Ticks() {
#if defined(SPHOCC_HAS_TSC)
    static const bool tsc = detail::InvariantTsc();
    if (tsc) return __rdtsc();
#endif
    return uint64_t(std::chrono::steady_clock::now().time_since_epoch().count());
}

// Ticks() - t0, or 0 when the counter went backwards (a thread moved to a core whose counter
// lags).
inline uint64_t TicksSince(uint64_t t0) {
    const uint64_t t = Ticks();
    return t > t0 ? t - t0 : 0;
}

// Seconds per tick, measured as the steady_clock time over the Ticks() elapsed since
// construction (for a span of 0.1 s, to about 1e-7).
class TickRate {
  public:
    TickRate() : ticks0_(Ticks()), time0_(std::chrono::steady_clock::now()) {}
    double SecondsPerTick() const {
        const uint64_t ticks = Ticks() - ticks0_;
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - time0_).count();
        return ticks > 0 ? seconds / double(ticks) : 0.0;
    }

  private:
    uint64_t ticks0_;
    std::chrono::steady_clock::time_point time0_;
};

// CPU seconds of the whole process, all threads (on a shared machine wall time includes waiting
// for a core; CPU time does not).
inline double ProcessCpuSeconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

}  // namespace sphocc
