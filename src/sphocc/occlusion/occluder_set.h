// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// OccluderSet: the spheres of a scene as packed SoA arrays with an object id each, plus a
// bounding-ball hierarchy over them for culled searches (paper sections 2 and 4.1).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <span>
#include <string>
#include <vector>

#include <sphocc/core/cache_line.h>
#include <sphocc/core/error.h>
#include <sphocc/math/sphere.h>
#include <sphocc/math/vec.h>

namespace sphocc {

// SoA arrays and per-thread query scratch: blocks that start on a 128-byte boundary and span
// whole 128-byte granules (core/cache_line.h), so that arrays can be loaded with aligned vector
// loads and a buffer owns its cache lines (docs/occlusion.md, "Per-thread scratch").
template <typename T>
using AlignedVector = CacheLineVector<T>;

// A node of the sphere hierarchy: a ball that contains every sphere below it. Children of an
// inner node are at index + 1 and at `right`; a leaf holds `count` entries of the order array
// starting at `first`.
struct SphereNode {
    float cx, cy, cz, radius;
    uint32_t first;  // leaf: first entry in Order(); inner: index of the right child
    uint32_t count;  // leaf: number of spheres (> 0); inner: 0
};

inline constexpr uint32_t kNoObject = 0xffffffffu;

// The spheres of every occluding object. Indices are those of the input span; sphere i belongs to
// object ObjectId(i). The SoA arrays are 64-byte aligned and padded to a multiple of 16 entries
// with zero-radius spheres (which block nothing). Immutable after Create; safe to share between
// threads.
class OccluderSet {
  public:
    OccluderSet() = default;

    // Spheres must have finite centres and finite radii >= 0 (radius 0 blocks nothing).
    // objectIds is empty (every sphere gets object 0) or one id per sphere. `where` names the
    // source (a file) in errors.
    static Result<OccluderSet> Create(std::span<const Sphere> spheres,
                                      std::span<const uint32_t> objectIds = {},
                                      const std::string& where = "spheres");

    size_t Size() const { return size_; }
    bool Empty() const { return size_ == 0; }
    Sphere At(size_t i) const { return {{cx_[i], cy_[i], cz_[i]}, r_[i]}; }
    uint32_t ObjectId(size_t i) const { return object_[i]; }
    // The object ids in input order, padded like the SoA arrays (with kNoObject).
    const uint32_t* ObjectIds() const { return object_.data(); }

    const float* Cx() const { return cx_.data(); }
    const float* Cy() const { return cy_.data(); }
    const float* Cz() const { return cz_.data(); }
    const float* Radius() const { return r_.data(); }

    // The hierarchy: node 0 is the root (absent when the set is empty).
    std::span<const SphereNode> Nodes() const { return nodes_; }
    std::span<const uint32_t> Order() const { return order_; }

    // Clusters: the hierarchy's leaves (at most kClusterSize spheres each, spatially close), as
    // a second SoA copy of the spheres in which cluster c occupies lanes [c * kClusterSize,
    // (c + 1) * kClusterSize), padded with zero-radius spheres (index kNoObject). The cluster
    // balls (centre, radius; each contains its spheres) are SoA too, padded to a multiple of 16
    // with radius 0. Used by the Tree search (docs/occlusion.md).
    static constexpr size_t kClusterSize = 16;
    size_t NumClusters() const { return nClusters_; }
    const float* ClusterSphereCx() const { return kcx_.data(); }
    const float* ClusterSphereCy() const { return kcy_.data(); }
    const float* ClusterSphereCz() const { return kcz_.data(); }
    const float* ClusterSphereRadius() const { return kr_.data(); }
    // The input index of each cluster lane (kNoObject for padding).
    const uint32_t* ClusterSphereIndex() const { return kIndex_.data(); }
    // The object id of each cluster lane (kNoObject for padding).
    const uint32_t* ClusterSphereObject() const { return kObject_.data(); }
    const float* ClusterCx() const { return bx_.data(); }
    const float* ClusterCy() const { return by_.data(); }
    const float* ClusterCz() const { return bz_.data(); }
    const float* ClusterRadius() const { return br_.data(); }

    // Cluster groups: the hierarchy's nodes of at most kGroupClusters clusters whose parent has
    // more (or the root), in depth-first order: group g holds clusters [GroupFirst()[g],
    // GroupFirst()[g + 1]) and its ball (the node's) contains their spheres. SoA balls padded to
    // a multiple of 16 with radius 0. Used by the tile search (OccludedTile) to pass over a
    // group's clusters with one cone test.
    static constexpr size_t kGroupClusters = 8;
    size_t NumGroups() const { return nGroups_; }
    const uint32_t* GroupFirst() const { return groupFirst_.data(); }
    // The group of each cluster.
    const uint32_t* ClusterGroup() const { return clusterGroup_.data(); }
    const float* GroupCx() const { return gx_.data(); }
    const float* GroupCy() const { return gy_.data(); }
    const float* GroupCz() const { return gz_.data(); }
    const float* GroupRadius() const { return gr_.data(); }

  private:
    void BuildTree();
    uint32_t BuildNode(uint32_t begin, uint32_t end);
    uint32_t BuildGroups(uint32_t node);

    size_t size_ = 0;
    AlignedVector<float> cx_, cy_, cz_, r_;
    std::vector<uint32_t> object_;
    std::vector<SphereNode> nodes_;
    std::vector<uint32_t> order_;
    size_t nClusters_ = 0;
    AlignedVector<float> kcx_, kcy_, kcz_, kr_, bx_, by_, bz_, br_;
    std::vector<uint32_t> kIndex_, kObject_;
    size_t nGroups_ = 0;
    AlignedVector<float> gx_, gy_, gz_, gr_;
    std::vector<uint32_t> groupFirst_, clusterGroup_;
};

}  // namespace sphocc
