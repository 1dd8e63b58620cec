// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Wall-clock and process CPU timing for stats.
#pragma once

#include <time.h>

#include <chrono>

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

// CPU seconds of the whole process, all threads (on a shared machine wall time includes waiting
// for a core; CPU time does not).
inline double ProcessCpuSeconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

}  // namespace sphocc
