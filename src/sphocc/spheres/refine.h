// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Beyond the paper: coordinate descent on a cut's centres and radii that raises its line Jaccard
// against the mesh on random lines, then the GSSA calibration again (docs/sphere-generation.md,
// "Refinement").
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <sphocc/math/sphere.h>
#include <sphocc/spheres/gssa.h>

namespace sphocc {

struct RefineOptions {
    int passes = 3;     // sweeps over all spheres; the step halves after each
    double step = 0.1;  // first step, relative to the sphere's radius
};

struct RefineReport {
    double trainBefore = 0, trainAfter = 0;  // Jaccard on the even lines (optimised)
    double heldBefore = 0, heldAfter = 0;    // on the odd lines (held back): input, result
    double heldRefined = 0;                  // ... of the refined set, returned or not
    size_t moves = 0;                        // accepted moves
    bool accepted = false;                   // the refined set was returned
};

// Lines with even index drive the descent: each sphere in turn tries radius x (1 +- step) and
// centre +- step x radius along x, y and z, and keeps a move when it raises the Jaccard of those
// lines. The result is then calibrated (RadiusFactor on all lines to `targetProbability`) and
// returned only if its Jaccard on the odd lines, held back from the descent, is at least that of
// `spheres` calibrated the same way; otherwise that calibrated input is returned. Radii stay
// positive and finite (multiplicative steps). Sequential and seed-free: the result depends only
// on the arguments, whatever the thread count.
std::vector<Sphere> RefineSpheres(const LineSet& lines, std::span<const uint8_t> meshHits,
                                  std::span<const Sphere> spheres, double targetProbability,
                                  const RefineOptions& options = {},
                                  RefineReport* report = nullptr);

}  // namespace sphocc
