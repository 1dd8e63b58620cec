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
#include <sphocc/image/pixel_bounds.h>
#include <sphocc/render/visibility.h>
#include <sphocc/scene/scene.h>

namespace sphocc {

class RenderScene;  // render_scene.h

struct RenderOptions {
    int threads = 0;  // 0 = all hardware threads
    // Tile culling (docs/rendering.md, "Tile culling"; off with `sphocc render --no-tile-culling`):
    // let the back-end share work between the shading points of a block of pixels. Off or on, the
    // image is the same bit for bit.
    bool tileCulling = true;
    // The pixels to render (`sphocc render --pixel-bounds`, docs/distributed.md): empty = the whole
    // image, else a non-empty rectangle inside it. Each pixel gets the value it has in the whole
    // image, bit for bit: the VPLs come from the seed alone, the camera samples from the seed and
    // the pixel, and the tile-culling blocks stay those of the whole image.
    PixelBounds pixelBounds;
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

// The clamp of the VPL geometry term cos x cos / d^2 that Render uses: settings.clamp when > 0
// (+inf disables clamping), else 1 / (kDefaultClampDistance x rs.Scale())^2 (docs/rendering.md).
inline constexpr float kDefaultClampDistance = 0.05f;
float VplClamp(const RenderSettings& settings, const RenderScene& rs);

// Checks the camera and render settings (the image size against CheckImageSize's limits) and
// that rs was prepared from this scene; errors name the scene file and field.
Status CheckRenderable(const Scene& scene, const RenderScene* rs);

// Renders scene.camera's image, or the part options.pixelBounds names (an image of that size).
// Deterministic for scene.render.seed whatever options.threads and options.pixelBounds.
Result<Image> Render(const Scene& scene, std::shared_ptr<const RenderScene> rs,
                     const Visibility& visibility, const RenderOptions& options,
                     RenderStats* stats = nullptr);

}  // namespace sphocc
