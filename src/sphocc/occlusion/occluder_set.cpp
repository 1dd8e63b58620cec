// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// OccluderSet: validation, SoA packing and the bounding-ball hierarchy build.
#include <algorithm>
#include <cmath>
#include <string>

#include <sphocc/occlusion/occluder_set.h>

namespace sphocc {

namespace {

constexpr size_t kPad = 16;
constexpr uint32_t kLeafSize = uint32_t(OccluderSet::kClusterSize);

}  // namespace

Result<OccluderSet> OccluderSet::Create(std::span<const Sphere> spheres,
                                        std::span<const uint32_t> objectIds,
                                        const std::string& where) {
    if (!objectIds.empty() && objectIds.size() != spheres.size()) {
        return MakeError(where, "object ids: " + std::to_string(objectIds.size()) + " given for " +
                                    std::to_string(spheres.size()) + " spheres");
    }
    for (size_t i = 0; i < spheres.size(); ++i) {
        const Sphere& s = spheres[i];
        if (!IsFinite(s.centre)) {
            return MakeError(where + ": sphere " + std::to_string(i), "centre is not finite");
        }
        if (!std::isfinite(s.radius) || s.radius < 0) {
            return MakeError(where + ": sphere " + std::to_string(i),
                             "radius must be finite and >= 0, got " + std::to_string(s.radius));
        }
    }
    OccluderSet set;
    set.size_ = spheres.size();
    size_t padded = (spheres.size() + kPad - 1) / kPad * kPad;
    set.cx_.assign(padded, 0.0f);
    set.cy_.assign(padded, 0.0f);
    set.cz_.assign(padded, 0.0f);
    set.r_.assign(padded, 0.0f);
    set.object_.assign(padded, kNoObject);
    for (size_t i = 0; i < spheres.size(); ++i) {
        set.cx_[i] = spheres[i].centre.x;
        set.cy_[i] = spheres[i].centre.y;
        set.cz_[i] = spheres[i].centre.z;
        set.r_[i] = spheres[i].radius;
        set.object_[i] = objectIds.empty() ? 0 : objectIds[i];
    }
    set.BuildTree();
    return set;
}

void OccluderSet::BuildTree() {
    nodes_.clear();
    order_.resize(size_);
    for (size_t i = 0; i < size_; ++i) order_[i] = uint32_t(i);
    if (size_ == 0) return;
    nodes_.reserve(4 * size_ / kLeafSize + 2);
    BuildNode(0, uint32_t(size_));

    // The leaves become the clusters, in depth-first order (neighbours stay close in memory).
    nClusters_ = 0;
    for (const SphereNode& node : nodes_) nClusters_ += node.count > 0;
    size_t lanes = nClusters_ * kClusterSize, padded = (nClusters_ + kPad - 1) / kPad * kPad;
    kcx_.assign(lanes, 0.0f), kcy_.assign(lanes, 0.0f), kcz_.assign(lanes, 0.0f);
    kr_.assign(lanes, 0.0f), kIndex_.assign(lanes, kNoObject), kObject_.assign(lanes, kNoObject);
    bx_.assign(padded, 0.0f), by_.assign(padded, 0.0f), bz_.assign(padded, 0.0f);
    br_.assign(padded, 0.0f);
    size_t c = 0;
    for (const SphereNode& node : nodes_) {
        if (node.count == 0) continue;
        bx_[c] = node.cx, by_[c] = node.cy, bz_[c] = node.cz, br_[c] = node.radius;
        for (uint32_t k = 0; k < node.count; ++k) {
            uint32_t i = order_[node.first + k];
            size_t lane = c * kClusterSize + k;
            kcx_[lane] = cx_[i], kcy_[lane] = cy_[i], kcz_[lane] = cz_[i], kr_[lane] = r_[i];
            kIndex_[lane] = i;
            kObject_[lane] = object_[i];
        }
        ++c;
    }
    // The cluster groups (BuildGroups), padded like the cluster balls.
    gx_.clear(), gy_.clear(), gz_.clear(), gr_.clear();
    groupFirst_.assign(1, 0u);
    BuildGroups(0);
    nGroups_ = gr_.size();
    const size_t groupsPadded = (nGroups_ + kPad - 1) / kPad * kPad;
    gx_.resize(groupsPadded, 0.0f), gy_.resize(groupsPadded, 0.0f);
    gz_.resize(groupsPadded, 0.0f), gr_.resize(groupsPadded, 0.0f);
    clusterGroup_.resize(nClusters_);
    for (size_t g = 0; g < nGroups_; ++g) {
        std::fill(clusterGroup_.begin() + groupFirst_[g],
                  clusterGroup_.begin() + groupFirst_[g + 1], uint32_t(g));
    }
}

// The groups below `node` (the node itself when its subtree has at most kGroupClusters leaves),
// appended in depth-first order, so each group's clusters follow the previous group's. Returns
// the number of leaves below the node.
uint32_t OccluderSet::BuildGroups(uint32_t node) {
    auto leaves = [&](auto&& self, uint32_t i) -> uint32_t {
        const SphereNode& nd = nodes_[i];
        return nd.count > 0 ? 1u : self(self, i + 1) + self(self, nd.first);
    };
    const uint32_t n = leaves(leaves, node);
    if (n <= kGroupClusters) {
        const SphereNode& nd = nodes_[node];
        gx_.push_back(nd.cx), gy_.push_back(nd.cy), gz_.push_back(nd.cz);
        gr_.push_back(nd.radius);
        groupFirst_.push_back(groupFirst_.back() + n);
        return n;
    }
    BuildGroups(node + 1);
    BuildGroups(nodes_[node].first);
    return n;
}

// Top-down median split of the centres along the widest axis. The node ball is centred on the
// box of the spheres and its radius is rounded up, so it contains every sphere below it.
uint32_t OccluderSet::BuildNode(uint32_t begin, uint32_t end) {
    Bounds3d box, centres;
    for (uint32_t i = begin; i < end; ++i) {
        uint32_t s = order_[i];
        Vec3d c(cx_[s], cy_[s], cz_[s]);
        centres.Extend(c);
        box.Extend(c - Vec3d(r_[s]));
        box.Extend(c + Vec3d(r_[s]));
    }
    Vec3d mid = box.Centre();
    Vec3f midF(mid);
    double radius = 0;
    for (uint32_t i = begin; i < end; ++i) {
        uint32_t s = order_[i];
        Vec3d c(cx_[s], cy_[s], cz_[s]);
        radius = std::max(radius, Length(c - Vec3d(midF)) + double(r_[s]));
    }
    float radiusF = float(radius * (1.0 + 1e-6)) + 1e-30f;

    uint32_t index = uint32_t(nodes_.size());
    nodes_.push_back({midF.x, midF.y, midF.z, radiusF, begin, end - begin});
    if (end - begin <= kLeafSize) return index;

    Vec3d extent = centres.Diagonal();
    int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
    const float* key = axis == 0 ? cx_.data() : (axis == 1 ? cy_.data() : cz_.data());
    uint32_t half = begin + (end - begin) / 2;
    std::nth_element(
        order_.begin() + begin, order_.begin() + half, order_.begin() + end,
        [key](uint32_t a, uint32_t b) { return key[a] < key[b] || (key[a] == key[b] && a < b); });
    BuildNode(begin, half);
    uint32_t right = BuildNode(half, end);
    nodes_[index].first = right;
    nodes_[index].count = 0;
    return index;
}

}  // namespace sphocc
