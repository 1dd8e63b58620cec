// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Beyond the paper: coordinate descent on centres and radii that raises the line Jaccard of sphere
// sets against the mesh on random lines, for one set (RefineSpheres) or for every node of a merge
// tree that a cut of up to a given count holds (RefineTree), each checked on held-back lines
// (docs/sphere-generation.md, "Refinement of the tree").
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <sphocc/math/sphere.h>
#include <sphocc/spheres/gssa.h>
#include <sphocc/spheres/merge_tree.h>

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

// Refining the tree: cuts at a ladder of counts 1, 2, 3, 5, ... (each about `ladder` times the
// last) up to maxCount; at each, only the nodes that no smaller rung held move (the others stay
// as their rung left them), so a rung never changes the cuts below it.
struct TreeRefineOptions {
    size_t maxCount = 512;  // nodes first held by larger cuts are left as merged
    double ladder = 1.5;
    bool fineFirst = true;
    RefineOptions descent = {3, 0.2};
};

struct TreeRefineReport {
    size_t rungs = 0;          // cuts refined
    size_t rungsRejected = 0;  // ... whose held-back Jaccard fell: their nodes were put back
    size_t nodesMoved = 0;     // nodes that kept a new sphere
    size_t nodesReverted = 0;  // moved nodes put back to keep the tree's merge bounds
    size_t moves = 0;          // accepted descent moves
};

// RefineTree(tree, lines, meshHits, options): at each rung, the cut is calibrated (RadiusFactor
// on the even lines to their mesh hit rate), the new nodes are refined as in RefineSpheres on the
// even lines, divided by the factor again and written into the tree; the rung is kept only if the
// cut, calibrated the same way, loses no Jaccard on the odd lines. The tree stays one the merge
// could have made in the bounds the sphere cache checks: a node's radius between its larger
// child's and its parent's, at most its children's radii plus their distance, its centre in the
// box of the initial centres. Every later cut (and its calibration) sees the refined nodes.
// Deterministic: the result depends only on the arguments, whatever the thread count.
void RefineTree(MergeTree& tree, const LineSet& lines, std::span<const uint8_t> meshHits,
                const TreeRefineOptions& options = {}, TreeRefineReport* report = nullptr);

}  // namespace sphocc
