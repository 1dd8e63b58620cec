// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Greedy merging with lazy best-partner updates over a dynamic k-d tree (paper section 3.2).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <sphocc/core/error.h>
#include <sphocc/spheres/merge_search.h>
#include <sphocc/spheres/merge_tree.h>

namespace sphocc {

MergeTree::MergeTree(std::vector<SphereD> initial, std::vector<Merge> merges,
                     MergeDistance distance, AreaEstimator area)
    : initial_(std::move(initial)), merges_(std::move(merges)), distance_(distance), area_(area) {}

std::vector<uint32_t> MergeTree::CutIds(size_t n) const {
    size_t n0 = initial_.size();
    n = std::clamp(n, MinCount(), n0);
    size_t nMerges = n0 - n;
    std::vector<uint8_t> dead(n0 + nMerges, 0);
    for (size_t k = 0; k < nMerges; ++k) {
        dead[merges_[k].a] = 1;
        dead[merges_[k].b] = 1;
    }
    std::vector<uint32_t> out;
    out.reserve(n);
    for (size_t id = 0; id < n0 + nMerges; ++id) {
        if (!dead[id]) out.push_back(uint32_t(id));
    }
    return out;
}

std::vector<SphereD> MergeTree::CutD(size_t n) const {
    std::vector<SphereD> out;
    for (uint32_t id : CutIds(n)) out.push_back(Node(id));
    return out;
}

void MergeTree::SetNode(uint32_t id, const SphereD& sphere) {
    (id < initial_.size() ? initial_[id] : merges_[id - initial_.size()].result) = sphere;
}

std::vector<Sphere> MergeTree::Cut(size_t n) const { return ToFloat(CutD(n)); }

std::vector<Sphere> ToFloat(std::span<const SphereD> spheres) {
    std::vector<Sphere> out(spheres.size());
    for (size_t i = 0; i < spheres.size(); ++i) {
        out[i].centre = Vec3f(spheres[i].centre);
        out[i].radius = float(spheres[i].radius);
    }
    return out;
}

namespace {

// A k-d tree whose topology is built once over the initial centres; leaves hold the live sphere
// ids that fall in them. A merged sphere joins the leaf of its larger parent and the bounds
// (centre box, radius range) grow along the path to the root; they never shrink, so they stay
// valid lower bounds for the search. Live counts let the search skip emptied subtrees.
class SphereKdTree {
  public:
    SphereKdTree(const std::vector<SphereD>& spheres, size_t capacity, MergeDistance kind,
                 AreaEstimator area)
        : spheres_(spheres),
          kind_(kind),
          area_(area),
          sumBounded_(area != AreaEstimator::Hull),
          leafOf_(capacity, kNone) {
        std::vector<uint32_t> ids(spheres.size());
        std::iota(ids.begin(), ids.end(), 0u);
        Rebuild(std::move(ids));
    }

    // A fresh topology over the given live ids: the grown bounds of a long run of merges
    // would otherwise make every search slower (measured: superlinear total time).
    void Rebuild(std::vector<uint32_t> ids) {
        nodes_.clear();
        leaves_.clear();
        nodes_.reserve(2 * ids.size() / kLeafSize + 2);
        leaves_.reserve(2 * ids.size() / kLeafSize + 2);
        if (!ids.empty()) Build(ids, 0, ids.size(), kNone);
    }

    // A leaf never holds more than it was built with: a merged sphere goes into the leaf its
    // larger parent was just removed from.
    void Insert(uint32_t id, uint32_t leaf) {
        leafOf_[id] = leaf;
        const SphereD& s = spheres_[id];
        Leaf& l = leaves_[nodes_[leaf].leaf];
        CHECK(l.count < kLeafSize);
        const uint32_t k = l.count++;
        l.x[k] = s.centre.x;
        l.y[k] = s.centre.y;
        l.z[k] = s.centre.z;
        l.r[k] = s.radius;
        l.id[k] = id;
        for (uint32_t n = leaf; n != kNone; n = nodes_[n].parent) {
            Node& node = nodes_[n];
            node.box.Extend(s.centre);
            node.ballBox.Extend(s.centre - Vec3d(s.radius));
            node.ballBox.Extend(s.centre + Vec3d(s.radius));
            node.rMin = std::min(node.rMin, s.radius);
            node.rMax = std::max(node.rMax, s.radius);
            node.live++;
        }
    }

    void Remove(uint32_t id) {
        uint32_t leaf = leafOf_[id];
        Leaf& l = leaves_[nodes_[leaf].leaf];
        uint32_t k = 0;
        while (k < l.count && l.id[k] != id) ++k;
        DCHECK(k < l.count);
        const uint32_t last = --l.count;
        l.x[k] = l.x[last];
        l.y[k] = l.y[last];
        l.z[k] = l.z[last];
        l.r[k] = l.r[last];
        l.id[k] = l.id[last];
        l.Clear(last);
        for (uint32_t n = leaf; n != kNone; n = nodes_[n].parent) nodes_[n].live--;
    }

    // The merged sphere k takes the place of its larger parent (a on equal radii).
    void Merged(uint32_t a, uint32_t b, uint32_t k) {
        const uint32_t bigger = spheres_[a].radius >= spheres_[b].radius ? a : b;
        const uint32_t leaf = leafOf_[bigger];
        Remove(a);
        Remove(b);
        Insert(k, leaf);
    }

    // Best partner of `id` among live spheres: smallest distance, ties to the smallest id.
    std::pair<uint32_t, double> Nearest(uint32_t id) {
        const SphereD& q = spheres_[id];
        uint32_t best = kNone;
        double bestD = std::numeric_limits<double>::infinity();
        stack_.clear();
        stack_.push_back({0, -std::numeric_limits<double>::infinity()});
        while (!stack_.empty()) {
            auto [n, bound] = stack_.back();
            stack_.pop_back();
            if (bound > bestD) continue;
            const Node& node = nodes_[n];
            if (node.live == 0) continue;
            if (node.leaf != kNone) {
                // All kLeafSize slots at once (empty ones are infinitely far), then the
                // smallest in slot order with ties to the smallest id. The same arithmetic as
                // the reference search (detail::PairDistance), on the copy held in the leaf.
                const Leaf& l = leaves_[node.leaf];
                alignas(64) double d[kLeafSize];
                const double d2 = kind_ == MergeDistance::D1 ? 0.0 : 1.0;
                for (size_t k = 0; k < kLeafSize; ++k) {
                    d[k] = detail::PairDistance(q, l.x[k], l.y[k], l.z[k], l.r[k], d2);
                }
                const bool cover = kind_ == MergeDistance::Cover;
                for (uint32_t k = 0; k < l.count; ++k) {
                    const uint32_t j = l.id[k];
                    if (j == id) continue;
                    double dk = d[k];
                    if (cover) {
                        // The trial merge (the costly part) only for partners that the bound
                        // does not rule out.
                        const double low = CoverBound(dk, std::min(q.radius, l.r[k]), l.r[k]);
                        if (low > bestD || (low == bestD && j > best)) continue;
                        dk = CoverDistance(q, {Vec3d(l.x[k], l.y[k], l.z[k]), l.r[k]}, dk, area_);
                    }
                    if (dk < bestD || (dk == bestD && j < best)) {
                        bestD = dk;
                        best = j;
                    }
                }
                continue;
            }
            double b0 = Bound(q, nodes_[node.left]), b1 = Bound(q, nodes_[node.right]);
            // Push the farther child first so the nearer one is searched first.
            if (b0 <= b1) {
                stack_.push_back({node.right, b1});
                stack_.push_back({node.left, b0});
            } else {
                stack_.push_back({node.left, b0});
                stack_.push_back({node.right, b1});
            }
        }
        return {best, bestD};
    }

  private:
    static constexpr uint32_t kNone = 0xffffffffu;
    static constexpr size_t kLeafSize = 16;
    struct Node {
        Bounds3d box;      // of the centres
        Bounds3d ballBox;  // of the balls
        double rMin = std::numeric_limits<double>::infinity();
        double rMax = -std::numeric_limits<double>::infinity();
        uint32_t live = 0;
        uint32_t left = kNone, right = kNone, parent = kNone;
        uint32_t leaf = kNone;  // index into leafItems_ for leaves
    };

    double Bound(const SphereD& q, const Node& node) const {
        if (node.live == 0) return std::numeric_limits<double>::infinity();
        const double dist = BoxDistance(q.centre, node.box);
        if (kind_ == MergeDistance::D1) return dist;
        const double d2 = BoundD2(q, node, dist);
        if (kind_ == MergeDistance::Cover) {
            return CoverBound(d2, std::min(q.radius, node.rMax), node.rMax);
        }
        return d2;
    }

    // A lower bound of Cover from one of D2 (d2) and the smaller radius's largest value (rSmall;
    // rOther: the partner's largest). Cover >= kCoverD2Weight x D2 always. With R >= r and an
    // estimator no larger than the sum (all but hull), the merged radius is at most
    // sqrt(R^2 + r^2) and its centre lies between the two, so the farther one reaches at least
    // (d + R + r) / 2 and u >= D2 / 2 + R - sqrt(R^2 + r^2) >= D2 / 2 - r / 2: Cover >= D2 - r / 2
    // (with kCoverD2Weight = 1/2). In exact arithmetic Cover exceeds that by at least about
    // min(r (R - r) / (2R), 0.08 R, D2 / 2) where D2 > 0; the slack, far below that, keeps the
    // bound below the rounded Cover.
    double CoverBound(double d2, double rSmall, double rOther) const {
        static_assert(kCoverD2Weight == 0.5);
        const double half = kCoverD2Weight * d2;
        if (!sumBounded_) return half;
        const double slack = 1e-9 * (std::fabs(d2) + rSmall + rOther);
        return std::max(half, d2 - 0.5 * rSmall - slack);
    }

    // A lower bound of D2 from q to the node's spheres (dist: from q's centre to their centres'
    // box).
    static double BoundD2(const SphereD& q, const Node& node, double dist) {
        // D2 = d - |r - r_p|. Partners larger than q: d - r_p + r, where d - r_p is at least
        // dist - rMax and at least the signed distance to the box of the balls: outside it the
        // distance to the box (q's centre is then outside every ball), inside it minus the
        // distance to its nearest face (for a face with outward normal u,
        // d - r_p >= u.(q - c) - r_p >= u.q - max(u.c + r_p)). Smaller partners:
        // d + r_p - r >= dist + rMin - r. The smaller of the two cases that can occur.
        double bound = std::numeric_limits<double>::infinity();
        if (node.rMax >= q.radius) {
            bound =
                std::max(dist - node.rMax, SignedBoxDistance(q.centre, node.ballBox)) + q.radius;
        }
        if (node.rMin < q.radius) bound = std::min(bound, dist + node.rMin - q.radius);
        return bound;
    }

    static double BoxDistance(const Vec3d& p, const Bounds3d& box) {
        Vec3d lo = box.lower - p, hi = p - box.upper;
        return Length(Max(Max(lo, hi), Vec3d(0.0)));
    }

    // Outside the box: the distance to it. Inside: minus the distance to the nearest face.
    static double SignedBoxDistance(const Vec3d& p, const Bounds3d& box) {
        const Vec3d m = Max(box.lower - p, p - box.upper);
        const double inside = std::max(std::max(m.x, m.y), m.z);
        return inside > 0 ? Length(Max(m, Vec3d(0.0))) : inside;
    }

    uint32_t Build(std::vector<uint32_t>& ids, size_t begin, size_t end, uint32_t parent) {
        uint32_t n = uint32_t(nodes_.size());
        nodes_.push_back({});
        nodes_[n].parent = parent;
        if (end - begin <= kLeafSize) {
            nodes_[n].leaf = uint32_t(leaves_.size());
            leaves_.emplace_back();
            for (size_t i = begin; i < end; ++i) Insert(ids[i], n);
            return n;
        }
        // Split in (x, y, z, r): D2 counts a radius difference like a centre distance, so
        // nodes with a narrow radius range give tight bounds (a node holding one large sphere
        // among small ones would otherwise be opened by every query within that radius).
        Bounds3d box;
        double rLo = std::numeric_limits<double>::infinity(), rHi = -rLo;
        for (size_t i = begin; i < end; ++i) {
            box.Extend(spheres_[ids[i]].centre);
            rLo = std::min(rLo, spheres_[ids[i]].radius);
            rHi = std::max(rHi, spheres_[ids[i]].radius);
        }
        Vec3d ext = box.Diagonal();
        int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
        if (kind_ != MergeDistance::D1 && rHi - rLo > ext[axis]) axis = 3;
        auto key = [&](uint32_t i) {
            return axis == 3 ? spheres_[i].radius : spheres_[i].centre[axis];
        };
        size_t mid = (begin + end) / 2;
        std::nth_element(ids.begin() + begin, ids.begin() + mid, ids.begin() + end,
                         [&](uint32_t a, uint32_t b) {
                             double ca = key(a), cb = key(b);
                             return ca < cb || (ca == cb && a < b);
                         });
        uint32_t left = Build(ids, begin, mid, n);
        uint32_t right = Build(ids, mid, end, n);
        nodes_[n].left = left;
        nodes_[n].right = right;
        return n;
    }

    const std::vector<SphereD>& spheres_;
    MergeDistance kind_;
    AreaEstimator area_;
    bool sumBounded_;  // the estimator's area is at most the sum of the two (CoverBound)
    std::vector<Node> nodes_;
    // Live spheres per leaf, copied in as structure of arrays so that a leaf scan is a few
    // vector operations on one contiguous block. Free slots hold a far-away centre.
    struct alignas(64) Leaf {
        double x[kLeafSize], y[kLeafSize], z[kLeafSize], r[kLeafSize];
        uint32_t id[kLeafSize];
        uint32_t count = 0;
        Leaf() {
            for (uint32_t k = 0; k < kLeafSize; ++k) Clear(k);
        }
        void Clear(uint32_t k) {
            x[k] = y[k] = z[k] = kFar;
            r[k] = 0;
            id[k] = kNone;
        }
    };
    static constexpr double kFar = 1e300;  // its squared distance overflows to +inf
    std::vector<Leaf> leaves_;
    std::vector<uint32_t> leafOf_;
    std::vector<std::pair<uint32_t, double>> stack_;
};

}  // namespace

MergeTree GreedyMerge(std::span<const SphereD> initial, MergeDistance distance,
                      AreaEstimator area) {
    return detail::LazyGreedyMerge<SphereKdTree>(initial, distance, area);
}

}  // namespace sphocc
