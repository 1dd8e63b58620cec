// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The stderr progress bar of long renders, and the render job shared by `sphocc render` and
// `sphocc demo` (defined in cmd_render.cpp). Header-only apart from that: src/sphocc/cli/CMakeLists.txt
// compiles main.cpp and the cmd_*.cpp files only.
#pragma once

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>

#include <sphocc/core/error.h>
#include <sphocc/core/timer.h>
#include <sphocc/image/image.h>
#include <sphocc/render/render.h>
#include <sphocc/scene/scene.h>
#include <sphocc/visibility/visibility_factory.h>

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

// One render with the visibility back-end `vis` describes, as `sphocc render` and `sphocc demo`
// run it (cmd_render.cpp).
struct RenderOutcome {
    Image image;
    RenderStats stats;
    VisibilityInfo visibility;
    VisibilityCounters counters;
    double timePrepareS = 0;  // PrepareScene (Embree build, emitters)
    double timeSpheresS = 0;  // MakeVisibility (sphere sets: read, generate or cache)
};

// Refuses work whose memory estimate (docs/cli.md, "Limits") exceeds what the machine has,
// before anything large is allocated.
Status CheckRenderMemory(const Scene& scene, int threads);

// Prepares the scene, builds the visibility back-end, renders (progress bar labelled `label`).
Result<RenderOutcome> RunRenderJob(const Scene& scene, const VisibilityOptions& vis, int threads,
                                   const std::string& label);

// The stats JSON of docs/cli.md ("sphocc-render-stats", version kRenderStatsVersion).
inline constexpr int kRenderStatsVersion = 1;
nlohmann::json RenderStatsJson(const Scene& scene, const RenderOutcome& outcome,
                               const VisibilityOptions& vis, double timeWallS);

}  // namespace sphocc::cli
