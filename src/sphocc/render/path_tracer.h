// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// A converged reference: a path tracer with next-event estimation and exact visibility, no clamp,
// against which the VPL renderer's accuracy is measured (docs/rendering.md, "Accuracy").
#pragma once

#include <memory>

#include <sphocc/core/error.h>
#include <sphocc/image/image.h>
#include <sphocc/render/render.h>
#include <sphocc/scene/scene.h>

namespace sphocc {

struct PathTracerOptions {
    int spp = 256;            // paths per pixel
    int lightSamples = 1;     // stratified emitter samples per path vertex (next-event estimation)
    bool directOnly = false;  // only emission seen plus direct light at the camera hit
    int maxBounces = -1;      // diffuse bounces after the camera hit; < 0 = scene.render.maxBounces
};

// Renders scene.camera's image by path tracing: emission is counted where the camera ray hits an
// emitter's front and otherwise only through next-event estimation at every vertex, so the light
// transport (at most maxBounces reflections before the camera hit) is exactly the VPL renderer's
// without its clamp. Deterministic for scene.render.seed whatever options.threads; the
// visibility counters in *stats count the next-event shadow rays.
Result<Image> RenderPathTraced(const Scene& scene, std::shared_ptr<const RenderScene> rs,
                               const PathTracerOptions& ptOptions, const RenderOptions& options,
                               RenderStats* stats = nullptr);

}  // namespace sphocc
