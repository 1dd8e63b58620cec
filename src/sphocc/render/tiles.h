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
#include <sphocc/image/pixel_bounds.h>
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

// Calls tile(x0, y0, x1, y1) for every kTileSize x kTileSize tile of the image `full` (origin 0,0)
// (clipped to the image) that overlaps `region`, in any order, from any thread of the current
// arena; the callback writes the pixels it owns itself. Tiles are fixed regions of the whole
// image, whatever `region` is, so work shared within a tile depends neither on scheduling nor on
// the region. `progress` (may be empty) is called serialised after each tile.
template <typename TileFn>
void RenderTileRegions(const PixelBounds& full, const PixelBounds& region,
                       const std::function<void(double)>& progress, TileFn&& tile) {
    const int width = full.x1, height = full.y1;
    const int tilesX = (width + kTileSize - 1) / kTileSize;
    const int tilesY = (height + kTileSize - 1) / kTileSize;
    // The tiles that overlap the region: columns [cx0, cx1), rows [cy0, cy1).
    const int cx0 = std::clamp(region.x0, 0, width) / kTileSize;
    const int cy0 = std::clamp(region.y0, 0, height) / kTileSize;
    const int cx1 = std::min(tilesX, (std::clamp(region.x1, 0, width) + kTileSize - 1) / kTileSize);
    const int cy1 =
        std::min(tilesY, (std::clamp(region.y1, 0, height) + kTileSize - 1) / kTileSize);
    const int nX = std::max(0, cx1 - cx0), nTiles = nX * std::max(0, cy1 - cy0);
    int done = 0;  // guarded by progressMutex
    std::mutex progressMutex;
    tbb::parallel_for(tbb::blocked_range<int>(0, nTiles, 1), [&](const tbb::blocked_range<int>& r) {
        for (int t = r.begin(); t != r.end(); ++t) {
            const int x0 = (cx0 + t % nX) * kTileSize, y0 = (cy0 + t / nX) * kTileSize;
            tile(x0, y0, std::min(x0 + kTileSize, width), std::min(y0 + kTileSize, height));
            if (progress) {
                std::lock_guard<std::mutex> lock(progressMutex);
                progress(double(++done) / nTiles);
            }
        }
    });
}

// The same over the whole of `image`.
template <typename TileFn>
void RenderTileRegions(Image& image, const std::function<void(double)>& progress, TileFn&& tile) {
    const PixelBounds full = PixelBounds::Full(image.width, image.height);
    RenderTileRegions(full, full, progress, std::forward<TileFn>(tile));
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
