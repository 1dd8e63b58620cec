// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Greedy sphere merging (paper section 3.2) recorded as a merge tree that any count can be cut
// from.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <sphocc/math/sphere.h>
#include <sphocc/spheres/estimators.h>

namespace sphocc {

// Every merge of one greedy run, in order. Sphere ids: 0..InitialCount()-1 are the initial
// spheres, InitialCount() + k is the sphere made by merge k. Cut(n) reproduces the set after
// InitialCount() - n merges exactly, so one run serves every count from the initial size to 1.
class MergeTree {
  public:
    struct Merge {
        uint32_t a = 0, b = 0;  // ids of the merged spheres
        SphereD result;         // the sphere with id InitialCount() + (index of this merge)
        double distance = 0;    // the merge distance of the pair when it was merged
    };

    MergeTree() = default;
    MergeTree(std::vector<SphereD> initial, std::vector<Merge> merges, MergeDistance distance,
              AreaEstimator area);

    size_t InitialCount() const { return initial_.size(); }
    size_t NumMerges() const { return merges_.size(); }
    // The smallest count a cut can give (1 unless the input was empty).
    size_t MinCount() const { return initial_.size() - merges_.size(); }
    const std::vector<SphereD>& Initial() const { return initial_; }
    const std::vector<Merge>& Merges() const { return merges_; }
    MergeDistance Distance() const { return distance_; }
    AreaEstimator Area() const { return area_; }

    // The set of min(max(n, MinCount()), InitialCount()) spheres, ordered by id (deterministic).
    std::vector<SphereD> CutD(size_t n) const;
    std::vector<Sphere> Cut(size_t n) const;
    // The ids of that set, in the same order.
    std::vector<uint32_t> CutIds(size_t n) const;
    // The sphere with id `id` (initial or merged), and a replacement for it (RefineTree): every
    // later cut that holds the id holds the new sphere. The merges themselves stay.
    const SphereD& Node(uint32_t id) const {
        return id < initial_.size() ? initial_[id] : merges_[id - initial_.size()].result;
    }
    void SetNode(uint32_t id, const SphereD& sphere);

  private:
    std::vector<SphereD> initial_;
    std::vector<Merge> merges_;
    MergeDistance distance_ = MergeDistance::D2;
    AreaEstimator area_ = AreaEstimator::Min;
};

// Repeatedly merges the closest pair (by `distance`) until one sphere is left, each sphere
// remembering its best partner found with a k-d tree branch-and-bound search, with lazy updates
// (section 3.2): only the new sphere and spheres whose partner disappeared are searched again.
// Ties are broken by sphere id, so the result depends only on the input. Precondition: finite
// centres and radii >= 0.
MergeTree GreedyMerge(std::span<const SphereD> initial, MergeDistance distance, AreaEstimator area);

std::vector<Sphere> ToFloat(std::span<const SphereD> spheres);

}  // namespace sphocc
