// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The renderer (paper sections 1 and 4): direct light from area-light point samples plus indirect
// light by indirect photon mapping (photon hits become VPLs), every connection through Visibility.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include <sphocc/core/error.h>
#include <sphocc/image/image.h>
#include <sphocc/render/visibility.h>
#include <sphocc/scene/scene.h>

namespace sphocc {

class ExactScene;

struct RenderOptions {
    int threads = 0;  // 0 = all hardware threads
    // Tile culling (docs/rendering.md, "Tile culling"): let the back-end share work between the
    // shading points of a block of pixels. Off or on, the image is the same bit for bit.
    bool tileCulling = true;
    // Called from the rendering threads (serialised) with the fraction done in [0, 1].
    std::function<void(double)> progress;
};

struct RenderStats {
    int width = 0, height = 0;
    int photons = 0;
    size_t vpls = 0;
    int lightSamples = 0;
    int spp = 0;
    int threads = 0;
    uint64_t seed = 0;
    double timeTotalS = 0, timeVplS = 0, timeRenderS = 0, timeVisibilityS = 0;
    uint64_t visibilityQueries = 0;
    uint64_t blockedQueries = 0;
    std::string visibilityMode;
    // Added by the renderer module: the split of the queries by kind, the VPL geometry-term clamp
    // used, and the time summed over threads (timeVisibilityS is also a sum over threads; its
    // share of the shading work is timeVisibilityS / timeRenderThreadS).
    uint64_t directQueries = 0, indirectQueries = 0;
    float clamp = 0;
    double timeRenderThreadS = 0;
};

// Scene geometry prepared for rendering: an Embree scene of every object (geomId = object index)
// used for camera rays and photon tracing whatever the visibility mode, plus light sampling data.
class RenderScene;
Result<std::shared_ptr<const RenderScene>> PrepareScene(const Scene& scene);
const ExactScene& GetExactScene(const RenderScene& rs);

// The clamp of the VPL geometry term cos x cos / d^2 that Render uses: settings.clamp when > 0
// (+inf disables clamping), else 1 / (kDefaultClampDistance x rs.Scale())^2 (docs/rendering.md).
inline constexpr float kDefaultClampDistance = 0.05f;
float VplClamp(const RenderSettings& settings, const RenderScene& rs);

// Embree occlusion of the connections from x to each light against `scene`, with the renderer's
// self-intersection offsets (docs/rendering.md): blocked[i] = 1 where blocked; segments shorter
// than 2 x offset are unblocked. Returns the number of rays cast. Thread-safe.
uint64_t OccludedExact(const ExactScene& scene, float offset, const ShadingPoint& x,
                       std::span<const Vec3f> lights, std::span<uint8_t> blocked);

// The exact back-end: Embree occlusion rays against every object.
std::unique_ptr<Visibility> MakeExactVisibility(std::shared_ptr<const RenderScene> rs);

// Renders scene.camera's image. Deterministic for scene.render.seed whatever options.threads.
Result<Image> Render(const Scene& scene, std::shared_ptr<const RenderScene> rs,
                     const Visibility& visibility, const RenderOptions& options,
                     RenderStats* stats = nullptr);

}  // namespace sphocc
