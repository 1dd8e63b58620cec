// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The render job shared by `sphocc render` and `sphocc demo`: the memory check, the visibility
// back-end, the render with its progress bar, and the stats JSON of docs/cli.md.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include <sphocc/core/error.h>
#include <sphocc/image/image.h>
#include <sphocc/render/render.h>
#include <sphocc/scene/scene.h>
#include <sphocc/visibility/visibility_factory.h>

namespace sphocc::cli {

// What a command sets for one render of a scene (whose own settings, command-line overrides
// applied, ValidateSceneSettings has checked): the options of each stage.
struct RenderJob {
    // The visibility back-end. Its seed is the scene's render.seed: RunRenderJob sets it, so one
    // --seed drives the render and the sphere sets it generates.
    VisibilityOptions visibility;
    // The renderer: threads and tile culling. RunRenderJob sets progress (the bar).
    RenderOptions render;
    std::string label = "render";  // the progress bar's label
    // Generated sphere sets cut so far, reused by every render of this job (the frames of an
    // animation cut each object's set once and move it; MakeVisibility).
    std::shared_ptr<SphereSetMemo> sphereSets = std::make_shared<SphereSetMemo>();
    // The integrator: false, the VPL renderer (Render); true, the path tracer with next-event
    // estimation and exact visibility (RenderPathTraced, for references): scene.render.spp paths
    // per pixel, one emitter sample per vertex; photons and light samples unused.
    bool pathTrace = false;
};

// One render's image, stats and timings.
struct RenderOutcome {
    Image image;
    RenderStats stats;
    VisibilityInfo visibility;
    VisibilityCounters counters;
    double timePrepareS = 0;  // PrepareScene (Embree build, emitters)
    double timeSpheresS = 0;  // MakeVisibility (sphere sets: read, generate or cache)
};

// Refuses work whose memory estimate (docs/robustness.md, "Limits") exceeds what the machine has,
// before anything large is allocated.
Status CheckRenderMemory(const Scene& scene, int threads);

// Checks the memory, prepares the scene, builds the visibility back-end, renders.
Result<RenderOutcome> RunRenderJob(const Scene& scene, const RenderJob& job);

// The stats JSON of docs/cli.md ("sphocc-render-stats", version kRenderStatsVersion).
inline constexpr int kRenderStatsVersion = 2;
nlohmann::json RenderStatsJson(const Scene& scene, const RenderOutcome& outcome,
                               const RenderJob& job, double timeWallS);

}  // namespace sphocc::cli
