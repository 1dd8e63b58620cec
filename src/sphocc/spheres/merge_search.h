// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The greedy merging loop of GreedyMerge (paper section 3.2), generic in its best-partner
// search, and the linear-scan search that serves as its exact reference
// (tests/spheres/merge_equality_test.cpp). Internal: not installed.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <sphocc/spheres/merge_tree.h>

namespace sphocc::detail {

// The merge distance of query q to a sphere (x, y, z, r), d2 = 1 for D2 (and Cover, whose
// CoverDistance takes it from here) and 0 for D1: the one expression every search uses, so that
// they agree to the bit.
inline double PairDistance(const SphereD& q, double x, double y, double z, double r, double d2) {
    const double dx = q.centre.x - x, dy = q.centre.y - y, dz = q.centre.z - z;
    return std::sqrt(dx * dx + dy * dy + dz * dz) - d2 * std::fabs(q.radius - r);
}

// A best-partner search over the live spheres, constructed as Search(spheres, capacity, distance,
// area). `spheres` grows by one per merge (reserved, never reallocated). Interface used by
// LazyGreedyMerge:
//   Nearest(id) -> {partner, distance}: the live sphere other than id with the smallest distance,
//     ties to the smallest id (kNoPartner and +inf when there is none);
//   Merged(a, b, k): a and b left, k (their merge, spheres[k]) joined;
//   Rebuild(live ids): a hint that the live set has halved since the last build.
inline constexpr uint32_t kNoPartner = 0xffffffffu;

// The reference: every live sphere is looked at. O(n) per search.
class LinearSearch {
  public:
    LinearSearch(const std::vector<SphereD>& spheres, size_t capacity, MergeDistance kind,
                 AreaEstimator area)
        : spheres_(spheres),
          d2_(kind == MergeDistance::D1 ? 0.0 : 1.0),
          cover_(kind == MergeDistance::Cover),
          area_(area),
          slot_(capacity, 0) {
        for (uint32_t i = 0; i < spheres.size(); ++i) Add(i);
    }
    std::pair<uint32_t, double> Nearest(uint32_t id) const {
        const SphereD& q = spheres_[id];
        uint32_t best = kNoPartner;
        double bestD = std::numeric_limits<double>::infinity();
        for (uint32_t j : live_) {
            if (j == id) continue;
            const SphereD& p = spheres_[j];
            double d = PairDistance(q, p.centre.x, p.centre.y, p.centre.z, p.radius, d2_);
            if (cover_) d = CoverDistance(q, p, d, area_);
            if (d < bestD || (d == bestD && j < best)) {
                bestD = d;
                best = j;
            }
        }
        return {best, bestD};
    }
    void Merged(uint32_t a, uint32_t b, uint32_t k) {
        Drop(a);
        Drop(b);
        Add(k);
    }
    void Rebuild(const std::vector<uint32_t>&) {}

  private:
    void Add(uint32_t id) {
        slot_[id] = uint32_t(live_.size());
        live_.push_back(id);
    }
    void Drop(uint32_t id) {
        const uint32_t s = slot_[id];
        live_[s] = live_.back();
        slot_[live_[s]] = s;
        live_.pop_back();
    }
    const std::vector<SphereD>& spheres_;
    double d2_;
    bool cover_;
    AreaEstimator area_;
    std::vector<uint32_t> slot_;
    std::vector<uint32_t> live_;
};

// Closest pair first, each sphere remembering its best partner, lazy updates: a popped pair
// whose partner has gone (or is no longer the remembered one) is searched again and pushed
// back; the merged sphere is searched once. The heap's order (distance, then ids) is total, so
// the merges depend only on the search's answers.
template <class Search>
MergeTree LazyGreedyMerge(std::span<const SphereD> initial, MergeDistance distance,
                          AreaEstimator area) {
    struct Candidate {
        double distance;
        uint32_t a, b;
        // Min-heap order: smallest distance first, then smallest ids.
        bool operator<(const Candidate& o) const {
            if (distance != o.distance) return distance > o.distance;
            if (a != o.a) return a > o.a;
            return b > o.b;
        }
    };
    const size_t n0 = initial.size();
    std::vector<SphereD> spheres(initial.begin(), initial.end());
    if (n0 < 2) return MergeTree(std::move(spheres), {}, distance, area);
    const size_t capacity = 2 * n0 - 1;
    spheres.reserve(capacity);  // the search holds a reference: never reallocate
    Search search(spheres, capacity, distance, area);
    std::vector<uint8_t> alive(capacity, 0);
    std::fill(alive.begin(), alive.begin() + n0, 1);
    std::vector<uint32_t> partner(capacity, 0);

    std::vector<Candidate> heap;
    heap.reserve(2 * n0);
    for (uint32_t i = 0; i < n0; ++i) {
        auto [j, d] = search.Nearest(i);
        partner[i] = j;
        heap.push_back({d, i, j});
    }
    std::make_heap(heap.begin(), heap.end());

    std::vector<MergeTree::Merge> merges;
    merges.reserve(n0 - 1);
    size_t nAlive = n0, nBuilt = n0;
    auto push = [&](uint32_t id) {
        auto [j, d] = search.Nearest(id);
        partner[id] = j;
        heap.push_back({d, id, j});
        std::push_heap(heap.begin(), heap.end());
    };
    while (nAlive > 1 && !heap.empty()) {
        std::pop_heap(heap.begin(), heap.end());
        const Candidate c = heap.back();
        heap.pop_back();
        if (!alive[c.a]) continue;
        if (!alive[c.b] || partner[c.a] != c.b) {
            push(c.a);  // lazy update: the partner disappeared since this sphere was searched
            continue;
        }
        const uint32_t k = uint32_t(spheres.size());
        spheres.push_back(MergePair(spheres[c.a], spheres[c.b], area));
        merges.push_back({c.a, c.b, spheres.back(), c.distance});
        search.Merged(c.a, c.b, k);
        alive[c.a] = alive[c.b] = 0;
        alive[k] = 1;
        --nAlive;
        if (nAlive > 1 && nAlive * 2 <= nBuilt && nAlive > 64) {
            std::vector<uint32_t> live;
            live.reserve(nAlive);
            for (uint32_t id = 0; id < spheres.size(); ++id) {
                if (alive[id]) live.push_back(id);
            }
            search.Rebuild(live);
            nBuilt = nAlive;
        }
        if (nAlive > 1) push(k);
    }
    spheres.resize(n0);
    return MergeTree(std::move(spheres), std::move(merges), distance, area);
}

// GreedyMerge with the linear-scan search: the exact greedy order by construction.
inline MergeTree ReferenceGreedyMerge(std::span<const SphereD> initial, MergeDistance distance,
                                      AreaEstimator area) {
    return LazyGreedyMerge<LinearSearch>(initial, distance, area);
}

}  // namespace sphocc::detail
