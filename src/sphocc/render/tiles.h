// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Image-space work split: 16x16-pixel tiles run by oneTBB, progress reported per tile.
#pragma once

#include <algorithm>
#include <functional>
#include <mutex>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <sphocc/image/image.h>
#include <sphocc/math/vec.h>

namespace sphocc {

inline constexpr int kTileSize = 16;

// The thread count a RenderOptions::threads value means (0 = all hardware threads). A count above
// oneTBB's limit (by default the hardware threads) is capped to it: an arena asking for more would
// run with the limit anyway, and oneTBB would print a warning of its own on stderr.
inline int ResolveThreads(int threads) {
    const int limit = std::max(
        1, int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
    return threads > 0 ? std::min(threads, limit) : std::max(1, tbb::info::default_concurrency());
}

// Calls tile(x0, y0, x1, y1) for every kTileSize x kTileSize tile (clipped to the image), in any
// order, from any thread of the current arena; the callback writes the tile's pixels into
// `image` itself. Tiles are fixed image regions, so work shared within a tile does not depend on
// scheduling. `progress` (may be empty) is called serialised after each tile.
template <typename TileFn>
void RenderTileRegions(Image& image, const std::function<void(double)>& progress, TileFn&& tile) {
    const int tilesX = (image.width + kTileSize - 1) / kTileSize;
    const int tilesY = (image.height + kTileSize - 1) / kTileSize;
    const int nTiles = tilesX * tilesY;
    int done = 0;  // guarded by progressMutex
    std::mutex progressMutex;
    tbb::parallel_for(tbb::blocked_range<int>(0, nTiles, 1), [&](const tbb::blocked_range<int>& r) {
        for (int t = r.begin(); t != r.end(); ++t) {
            const int x0 = (t % tilesX) * kTileSize, y0 = (t / tilesX) * kTileSize;
            tile(x0, y0, std::min(x0 + kTileSize, image.width),
                 std::min(y0 + kTileSize, image.height));
            if (progress) {
                std::lock_guard<std::mutex> lock(progressMutex);
                progress(double(++done) / nTiles);
            }
        }
    });
}

// Calls pixel(x, y) for every pixel (in any order, from any thread of the current arena) and
// stores the returned radiance in `image`. Each pixel's value depends only on (x, y), so the image
// does not depend on scheduling.
template <typename PixelFn>
void RenderTiles(Image& image, const std::function<void(double)>& progress, PixelFn&& pixel) {
    RenderTileRegions(image, progress, [&](int x0, int y0, int x1, int y1) {
        for (int y = y0; y < y1; ++y) {
            for (int x = x0; x < x1; ++x) image.Set(x, y, Vec3f(pixel(x, y)));
        }
    });
}

}  // namespace sphocc
