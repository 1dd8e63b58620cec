// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Wall-clock timing for stats.
#pragma once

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

}  // namespace sphocc
