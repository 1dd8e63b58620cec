// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Indirect photon mapping (paper section 1): photon paths from the emitters whose diffuse hits
// become virtual point lights (VPLs).
#pragma once

#include <cstdint>
#include <vector>

#include <sphocc/math/vec.h>
#include <sphocc/render/render_scene.h>

namespace sphocc {

// A VPL: a diffuse hit of a photon path, `p` lifted off the surface by its offset along `n`
// (RenderScene::OffsetAt; docs/rendering.md, "Self-intersection offsets"). `power` is the flux it
// re-emits (the photon's incident flux times the surface albedo, already divided by the number of
// photon paths), radiated with intensity power x cos / pi around `n`, the unit geometric normal
// facing the side the photon arrived from. `depth` is 1 for a photon's first hit.
struct Vpl {
    Vec3f p;
    Vec3f n;
    Vec3f power;
    uint32_t object = 0;
    int depth = 1;
};

// Shoots nPhotons photon paths (positions by area x radiance and cosine-distributed directions,
// their four coordinates a randomly shifted Hammersley set across the paths), with Russian roulette
// by the largest albedo component after each hit and at most maxBounces hits per path. The emitter
// point itself is not a VPL (direct light is sampled separately); every diffuse hit, the first
// included, is. Deterministic for a seed whatever the thread count (each path has its own random
// stream and the VPLs are listed in path order). Call inside the task arena that should run it.
std::vector<Vpl> TracePhotons(const RenderScene& rs, int nPhotons, int maxBounces, uint64_t seed);

// Reorders the VPLs along a Hilbert curve through their bounding box (21 bits per axis), ties in
// their given order, so that consecutive VPLs lie close together: the sphere back-end's occluder
// search culls a whole vector of lights with one bounding ball (docs/rendering.md). Keyed on the
// positions only, so deterministic for the same VPLs whatever the thread count. The sum over VPLs
// is order-independent in exact arithmetic; only its float rounding changes.
void OrderVplsSpatially(std::vector<Vpl>& vpls);

}  // namespace sphocc
