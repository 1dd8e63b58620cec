// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The stderr progress bar of long renders (header-only).
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>
#include <unistd.h>
#include <utility>

#include <sphocc/core/timer.h>

namespace sphocc::cli {

// A one-line bar on stderr: drawn only when stderr is a terminal, --quiet is off, and the work
// has run for more than kDelayS seconds (short renders print nothing). Update() must be called
// serialised (RenderOptions::progress is).
class ProgressBar {
  public:
    static constexpr double kDelayS = 1.0;

    ProgressBar(std::string label, bool enabled)
        : label_(std::move(label)), enabled_(enabled && isatty(STDERR_FILENO) == 1) {}
    ~ProgressBar() { Finish(); }

    void Update(double fraction) {
        if (!enabled_) return;
        const double t = timer_.Seconds();
        if (t < kDelayS) return;
        if (fraction < 1.0 && shown_ && t - lastDraw_ < 0.1) return;
        lastDraw_ = t;
        Draw(fraction, t);
    }

    // Ends the line if the bar was drawn.
    void Finish() {
        if (shown_) {
            std::fputc('\n', stderr);
            std::fflush(stderr);
            shown_ = false;
        }
        enabled_ = false;
    }

  private:
    void Draw(double fraction, double t) {
        constexpr int kWidth = 30;
        fraction = std::clamp(fraction, 0.0, 1.0);
        const int filled = int(fraction * kWidth + 0.5);
        std::string bar(size_t(filled), '#');
        bar.append(size_t(kWidth - filled), ' ');
        std::fprintf(stderr, "\r%s [%s] %3d%%  %.1f s", label_.c_str(), bar.c_str(),
                     int(fraction * 100 + 0.5), t);
        std::fflush(stderr);
        shown_ = true;
    }

    std::string label_;
    bool enabled_;
    bool shown_ = false;
    double lastDraw_ = 0;
    Timer timer_;
};

}  // namespace sphocc::cli
