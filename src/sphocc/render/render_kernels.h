// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The VPL renderer's SIMD loops (render_kernels.cpp), compiled once per instruction set like the
// occluder kernels (docs/api.md, "Instruction sets"), and the per-thread state they share with
// render.cpp. Internal to the render module.
#pragma once

#include <cstdint>
#include <memory>

#include <sphocc/core/cache_line.h>
#include <sphocc/math/rng.h>
#include <sphocc/math/vec.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/render/visibility.h>

namespace sphocc {

// A camera sample's primary hit, traced before the block is shaded.
struct PrimaryHit {
    SurfaceHit hit;
    Vec3f dir;
    Rng rng;             // the sample's camera stream past the jitter, for its shading
    Vec3f albedo{0.0f};  // RenderScene::AlbedoAt(hit), looked up once when traced
    bool ok = false;
};

// Per-thread scratch buffers and counters of a render.
struct ThreadState {
    LightArrays emitterSamples;
    // The kept connections: light points (for Visibility) and the contributions in
    // structure-of-arrays form, zero-padded to a multiple of the SIMD width.
    CacheLineVector<Vec3f> points;
    CacheLineVector<float> cx, cy, cz;
    CacheLineVector<uint8_t> blocked;
    size_t count = 0;  // connections in points and cx, cy, cz
    // Tile culling: the back-end's context (null: none), the block's primary hits, and the
    // VPLs kept by Gather as bits (bit i % 32 of word i / 32).
    std::unique_ptr<VisibilityTile> tile;
    bool tileTried = false;
    CacheLineVector<PrimaryHit> hits;
    CacheLineVector<Vec3f> shadedPoints;  // the block's hits that get shaded
    CacheLineVector<uint32_t> selected;
    uint64_t directQueries = 0, indirectQueries = 0, blockedQueries = 0;
    uint64_t visibilityTicks = 0;  // Ticks() inside Visibility calls
    double shadeS = 0;
};

// Makes room in ts for n connections plus padding for any width (never shrinks); count = 0.
// Compiled once, in the baseline: the kernels call it, and so does the baseline code that fills
// connections itself (the punctual lights).
void ReserveConnections(ThreadState& ts, size_t n);

// The loops at width W (16: AVX-512, 8: AVX2, 1: the baseline); each instruction set's
// compilation of render_kernels.cpp instantiates its own, render.cpp calls the active one. Every
// width gives the same results bit for bit.
struct RenderKernels {
    // The connections of shading point x (normal n) to the lights into ts (points, cx, cy, cz),
    // W lights at a time: d = y - x, kept when |d|^2 > 0, cos_x = n.d / |d| > 0 and
    // cos_y = -n_y.d / |d| > 0, contribution weight * min(cos_x cos_y / |d|^2, clamp) * scale
    // (VPLs: power, the clamp, 1 / pi; emitter samples: radiance / pdf, no clamp (+inf), 1). With
    // `select`, also ts.selected: bit i % 32 of word i / 32 set for each light i kept.
    template <int W>
    static void Gather(const LightArrays& lights, Vec3f x, Vec3f n, float clamp, float scale,
                       ThreadState& ts, bool select);
    // Sums the contributions of the unblocked connections (the first ts.count of ts.points and
    // ts.cx, cy, cz) and counts the queries (tile: the block's culling context, or null).
    template <int W>
    static Vec3f Connect(const Visibility& visibility, const ShadingPoint& sp, LightKind kind,
                         ThreadState& ts, VisibilityTile* tile);
};

}  // namespace sphocc
