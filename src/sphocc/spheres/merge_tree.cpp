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

// Outward rounding of the float copies of the node bounds: Down(v) <= v <= Up(v).
float Down(double v) {
    const float f = float(v);
    return double(f) > v ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}
float Up(double v) {
    const float f = float(v);
    return double(f) < v ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

// A k-d tree whose topology is built once over the initial centres; leaves hold the live sphere
// ids that fall in them. A merged sphere joins the leaf of its larger parent and the bounds
// (centre box, radius range) grow along the path to the root; they never shrink, so they stay
// valid lower bounds for the search. Live counts let the search skip emptied subtrees.
//
// The search reads only the nodes' Bound records: one cache line each, the two children of a
// node side by side, the boxes and radii as floats rounded outward. A bound from these is
// never above the one from the doubles (every operation it takes is monotone in the box ends
// and the radii), so it prunes a subset of the nodes the doubles would: the same answers.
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
        bounds_.clear();
        parent_.clear();
        leaves_.clear();
        const size_t nodes = 4 * ids.size() / kLeafSize + 2;
        bounds_.reserve(nodes);
        parent_.reserve(nodes);
        leaves_.reserve(nodes);
        if (ids.empty()) return;
        NewNode(kNone);
        Build(ids, 0, ids.size(), 0);
    }

    // A leaf never holds more than it was built with: a merged sphere goes into the leaf its
    // larger parent was just removed from.
    void Insert(uint32_t id, uint32_t leaf) {
        leafOf_[id] = leaf;
        const SphereD& s = spheres_[id];
        Leaf& l = leaves_[bounds_[leaf].child & ~kLeafBit];
        CHECK(l.count < kLeafSize);
        const uint32_t k = l.count++;
        l.x[k] = s.centre.x;
        l.y[k] = s.centre.y;
        l.z[k] = s.centre.z;
        l.r[k] = s.radius;
        l.id[k] = id;
        float lo[3], hi[3], ballLo[3], ballHi[3];
        for (int a = 0; a < 3; ++a) {
            lo[a] = Down(s.centre[a]);
            hi[a] = Up(s.centre[a]);
            ballLo[a] = Down(s.centre[a] - s.radius);
            ballHi[a] = Up(s.centre[a] + s.radius);
        }
        const float rLo = Down(s.radius), rHi = Up(s.radius);
        for (uint32_t n = leaf; n != kNone; n = parent_[n]) {
            Bound& b = bounds_[n];
            for (int a = 0; a < 3; ++a) {
                b.lo[a] = std::min(b.lo[a], lo[a]);
                b.hi[a] = std::max(b.hi[a], hi[a]);
                b.ballLo[a] = std::min(b.ballLo[a], ballLo[a]);
                b.ballHi[a] = std::max(b.ballHi[a], ballHi[a]);
            }
            b.rMin = std::min(b.rMin, rLo);
            b.rMax = std::max(b.rMax, rHi);
            b.live++;
        }
    }

    void Remove(uint32_t id) {
        uint32_t leaf = leafOf_[id];
        Leaf& l = leaves_[bounds_[leaf].child & ~kLeafBit];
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
        for (uint32_t n = leaf; n != kNone; n = parent_[n]) bounds_[n].live--;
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
    // Nodes are pruned only when their bound exceeds the best so far, so any visiting order
    // gives the same answer.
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
            const Bound& node = bounds_[n];
            if (node.live == 0) continue;
            if (node.child & kLeafBit) {
                // The live slots, then the smallest in slot order with ties to the smallest
                // id. The same arithmetic as the reference search (detail::PairDistance), on the
                // copy held in the leaf.
                // A leaf's live count is its number of spheres, so the leaf's own count (a
                // cache line of its own) is not read here.
                const Leaf& l = leaves_[node.child & ~kLeafBit];
                const uint32_t count = node.live;
                DCHECK(count == l.count);
                alignas(64) double d[kLeafSize];
                const double d2 = kind_ == MergeDistance::D1 ? 0.0 : 1.0;
                // A plain loop over the live slots, which the compiler turns into vector
                // operations (this file is compiled without errno for sqrt): the same
                // operations in the same order as the reference's, each rounded alike.
                for (size_t k = 0; k < count; ++k) {
                    d[k] = detail::PairDistance(q, l.x[k], l.y[k], l.z[k], l.r[k], d2);
                }
                // D1 and D2: no slot can take the best (the query's own included) when the
                // smallest is above it. (Cover's trial merge can be below the D2.)
                if (kind_ != MergeDistance::Cover) {
                    double low = d[0];
                    for (size_t k = 1; k < count; ++k) low = std::min(low, d[k]);
                    if (low > bestD) continue;
                }
                const bool cover = kind_ == MergeDistance::Cover;
                for (uint32_t k = 0; k < count; ++k) {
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
            const uint32_t left = node.child, right = node.child + 1;
            const double b0 = NodeBound(q, bounds_[left]), b1 = NodeBound(q, bounds_[right]);
            // Push the farther child first so the nearer one is searched first.
            if (b0 <= b1) {
                if (b1 <= bestD) stack_.push_back({right, b1});
                if (b0 <= bestD) stack_.push_back({left, b0});
            } else {
                if (b0 <= bestD) stack_.push_back({left, b0});
                if (b1 <= bestD) stack_.push_back({right, b1});
            }
        }
        return {best, bestD};
    }

  private:
    static constexpr uint32_t kNone = 0xffffffffu;
    static constexpr uint32_t kLeafBit = 0x80000000u;
    // Large leaves: a leaf's scan is cheap (a vectorised loop, skipped after one minimum
    // when none can take the best), its bound no better than its parent's by much. Merge CPU
    // with 16, 32, 64, 128: docs/journal/sphere-generation.md, "A faster exact merge search".
    static constexpr size_t kLeafSize = 64;
    // What the search reads of a node: the box of the centres (lo, hi), the box of the balls
    // (ballLo, ballHi), the radius range, all rounded outward; the live count; the first of
    // the two children (the second follows it), or the leaf's index with kLeafBit.
    struct alignas(64) Bound {
        float lo[3] = {kFloatMax, kFloatMax, kFloatMax};
        float hi[3] = {-kFloatMax, -kFloatMax, -kFloatMax};
        float ballLo[3] = {kFloatMax, kFloatMax, kFloatMax};
        float ballHi[3] = {-kFloatMax, -kFloatMax, -kFloatMax};
        float rMin = std::numeric_limits<float>::infinity();
        float rMax = -std::numeric_limits<float>::infinity();
        uint32_t live = 0;
        uint32_t child = kNone;
    };
    static constexpr float kFloatMax = std::numeric_limits<float>::max();
    static_assert(sizeof(Bound) == 64);

    double NodeBound(const SphereD& q, const Bound& node) const {
        if (node.live == 0) return std::numeric_limits<double>::infinity();
        const double dist = BoxDistance(q.centre, node.lo, node.hi);
        if (kind_ == MergeDistance::D1) return dist;
        const double d2 = BoundD2(q, node, dist);
        if (kind_ == MergeDistance::Cover) {
            return CoverBound(d2, std::min(q.radius, double(node.rMax)), node.rMax);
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
    static double BoundD2(const SphereD& q, const Bound& node, double dist) {
        // D2 = d - |r - r_p|. Partners larger than q: d - r_p + r, where d - r_p is at least
        // dist - rMax and at least the signed distance to the box of the balls: outside it the
        // distance to the box (q's centre is then outside every ball), inside it minus the
        // distance to its nearest face (for a face with outward normal u,
        // d - r_p >= u.(q - c) - r_p >= u.q - max(u.c + r_p)). Smaller partners:
        // d + r_p - r >= dist + rMin - r. The smaller of the two cases that can occur.
        double bound = std::numeric_limits<double>::infinity();
        if (node.rMax >= q.radius) {
            bound =
                std::max(dist - node.rMax, SignedBoxDistance(q.centre, node.ballLo, node.ballHi)) +
                q.radius;
        }
        if (node.rMin < q.radius) bound = std::min(bound, dist + node.rMin - q.radius);
        return bound;
    }

    static double BoxDistance(const Vec3d& p, const float* lo, const float* hi) {
        const double x = std::max(std::max(lo[0] - p.x, p.x - hi[0]), 0.0);
        const double y = std::max(std::max(lo[1] - p.y, p.y - hi[1]), 0.0);
        const double z = std::max(std::max(lo[2] - p.z, p.z - hi[2]), 0.0);
        return std::sqrt(x * x + y * y + z * z);
    }

    // Outside the box: the distance to it. Inside: minus the distance to the nearest face.
    static double SignedBoxDistance(const Vec3d& p, const float* lo, const float* hi) {
        const double x = std::max(lo[0] - p.x, p.x - hi[0]);
        const double y = std::max(lo[1] - p.y, p.y - hi[1]);
        const double z = std::max(lo[2] - p.z, p.z - hi[2]);
        const double inside = std::max(std::max(x, y), z);
        if (!(inside > 0)) return inside;
        const double ox = std::max(x, 0.0), oy = std::max(y, 0.0), oz = std::max(z, 0.0);
        return std::sqrt(ox * ox + oy * oy + oz * oz);
    }

    uint32_t NewNode(uint32_t parent) {
        bounds_.emplace_back();
        parent_.push_back(parent);
        return uint32_t(bounds_.size() - 1);
    }

    // Fills node n with ids[begin, end): a leaf, or two children made side by side.
    void Build(std::vector<uint32_t>& ids, size_t begin, size_t end, uint32_t n) {
        if (end - begin <= kLeafSize) {
            bounds_[n].child = uint32_t(leaves_.size()) | kLeafBit;
            leaves_.emplace_back();
            for (size_t i = begin; i < end; ++i) Insert(ids[i], n);
            return;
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
        const uint32_t left = NewNode(n);
        NewNode(n);
        bounds_[n].child = left;
        Build(ids, begin, mid, left);
        Build(ids, mid, end, left + 1);
    }

    const std::vector<SphereD>& spheres_;
    MergeDistance kind_;
    AreaEstimator area_;
    bool sumBounded_;  // the estimator's area is at most the sum of the two (CoverBound)
    std::vector<Bound> bounds_;
    std::vector<uint32_t> parent_;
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
