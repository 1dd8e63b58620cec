// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The Delaunay's canonical output order: the tetrahedra and each one's vertices stored where the
// input alone decides, whatever the insertion order and the thread count.
#include <sphocc/delaunay/delaunay_builder.h>
#include <sphocc/delaunay/parallel.h>

namespace sphocc::detail::delaunay {
namespace {

// Canonical order (docs/delaunay.md, "Multi-threaded insertion"): the tetrahedralisation is
// unique, so fixing where each tetrahedron and each vertex of it is stored makes the arrays
// depend only on the input, not on the insertion order or the thread count.
//
// RotateCanonical: the vertices (with their opposite neighbours) rotated by an even permutation,
// which keeps the orientation: the largest vertex first, the largest of the other three second.
void RotateCanonical(Quad& v, Quad& nb) {
    static constexpr int kToFront[4][4] = {{0, 1, 2, 3}, {1, 0, 3, 2}, {2, 3, 0, 1}, {3, 2, 1, 0}};
    static constexpr int kNext[4] = {0, 2, 3, 1};
    int m = 0;
    for (int i = 1; i < 4; ++i)
        if (v[i] > v[m]) m = i;
    const int* f = kToFront[m];  // an even permutation taking position m to 0
    int r = 1;
    if (v[f[2]] > v[f[r]]) r = 2;
    if (v[f[3]] > v[f[r]]) r = 3;
    const int s1 = f[r], s2 = f[kNext[r]], s3 = f[kNext[kNext[r]]];  // a 3-cycle: even
    v = {v[m], v[s1], v[s2], v[s3]};
    nb = {nb[m], nb[s1], nb[s2], nb[s3]};
}

}  // namespace

// Canonical order (see RotateCanonical): the tetrahedra sorted by (v0, v1, v2) of their rotated
// vertices, a counting sort by v0 and an insertion sort of each bucket (about 7 tetrahedra).
// (v0, v1, v2) is unique: the two tetrahedra holding a triangle lie on opposite sides of it, and
// only one of them sees it positively oriented in that order. Every step but the prefix sum runs
// on `threads` threads over fixed parts, and the order inside a bucket is fixed by the insertion
// sort, so the result does not depend on the thread count:
//  1. each slot in place: freed and infinite tetrahedra marked dead, vertices mapped to the first
//     of their duplicate group and rotated with their neighbour codes; per-part counts of v0;
//  2. the bucket starts of every part (one prefix sum over the vertices);
//  3. each part scatters its tetrahedra into its ranges of the buckets of the new vertex array,
//     as (old slot, v1, v2, v3): v0 is the bucket's;
//  4. each bucket sorted by (v1, v2, v3) in place (contiguous: no loads elsewhere), and `newId`
//     (old slot -> new id; kNoTet for dead slots, so hull faces become kNoTet) written;
//  5. the neighbour codes gathered into the old vertex array, mapped through `newId`;
//  6. each entry's vertices mapped to input indices through `canon`, v0 put back.
// A scatter and a gather, not an in-place permutation: their memory accesses are independent and
// overlap their cache misses (an in-place permutation by cycles took about 1 s CPU for 1M points).
// One new array of the output's size is the only memory beyond the build's (a fresh page costs
// more than its copy here, see huge_pages.h).
void Builder::Finish(Tetrahedralization& out, const std::vector<uint32_t>* group,
                     const std::vector<uint32_t>& canon, int threads) {
    const size_t nt = tv_.size(), nVertices = p_.size();
    seq_.free = {};
    par_ = {};
    // The coordinates and per-vertex scratch are not needed any more: less memory at the peak
    // below.
    Release(p_);
    Release(vtag_);
    Release(zone_);
    const int parts = std::min(PartsFor(threads, nt), 16);
    auto partBegin = [&](int c) { return PartBegin(nt, c, parts); };
    // 1. Rotate, count.
    std::vector<std::vector<uint32_t>> count(static_cast<size_t>(parts));
    RunParts(parts, [&](int c) {
        std::vector<uint32_t>& cnt = count[size_t(c)];
        AssignHuge(cnt, nVertices, 0u);
        for (size_t t = partBegin(c), end = partBegin(c + 1); t < end; ++t) {
            Quad& v = tv_[t];
            if (v[0] == kDead) continue;
            if (IsInfinite(uint32_t(t))) {
                v[0] = kDead;
                continue;
            }
            if (group)
                for (uint32_t& x : v) x = (*group)[x];
            RotateCanonical(v, tn_[t]);
            ++cnt[v[0]];
        }
    });
    // 2. Bucket starts per part; `bucketEnd[v]` ends bucket v (it starts at bucketEnd[v - 1]).
    std::vector<uint32_t> bucketEnd = HugeVector<uint32_t>(nVertices);
    uint32_t nFinite = 0;
    for (size_t v = 0; v < nVertices; ++v) {
        for (int c = 0; c < parts; ++c) {
            const uint32_t k = count[size_t(c)][v];
            count[size_t(c)][v] = nFinite;
            nFinite += k;
        }
        bucketEnd[v] = nFinite;
    }
    // 3. Scatter.
    std::vector<Quad> sorted = HugeVector<Quad>(nFinite, Quad{}, threads);
    RunParts(parts, [&](int c) {
        std::vector<uint32_t>& next = count[size_t(c)];
        for (size_t t = partBegin(c), end = partBegin(c + 1); t < end; ++t) {
            const Quad& v = tv_[t];
            if (v[0] != kDead) sorted[next[v[0]]++] = {uint32_t(t), v[1], v[2], v[3]};
        }
    });
    count = {};
    // 4. Sort each bucket; new ids.
    std::vector<uint32_t> newId = HugeVector<uint32_t>(nt, kNoTet, threads);
    // (v1, v2) as one 64-bit key: unique within a bucket (see above), so v3 never decides.
    auto less = [](const Quad& x, const Quad& y) {
        return (uint64_t(x[1]) << 32 | x[2]) < (uint64_t(y[1]) << 32 | y[2]);
    };
    ParallelFor(threads, nVertices, [&](size_t v0, size_t v1) {
        for (size_t v = v0, begin = v0 == 0 ? 0 : bucketEnd[v0 - 1]; v < v1; ++v) {
            const size_t stop = bucketEnd[v];
            for (size_t k = begin + 1; k < stop; ++k) {
                const Quad x = sorted[k];
                size_t j = k;
                for (; j > begin && less(x, sorted[j - 1]); --j) sorted[j] = sorted[j - 1];
                sorted[j] = x;
            }
            for (size_t k = begin; k < stop; ++k) newId[sorted[k][0]] = uint32_t(k);
            begin = stop;
        }
    });
    // 5. Neighbours, into the vertex array (its old contents are not needed any more). The loads
    // of tn_ and of newId miss the cache: both prefetched ahead.
    ParallelFor(threads, nFinite, [&](size_t k0, size_t k1) {
        for (size_t k = k0; k < k1; ++k) {
            if (k + 32 < k1) __builtin_prefetch(&tn_[sorted[k + 32][0]]);
            if (k + 16 < k1)
                for (uint32_t c : tn_[sorted[k + 16][0]]) __builtin_prefetch(&newId[c >> 2]);
            const Quad& c = tn_[sorted[k][0]];
            tv_[k] = {newId[c[0] >> 2], newId[c[1] >> 2], newId[c[2] >> 2], newId[c[3] >> 2]};
        }
    });
    Release(newId);
    Release(tn_);
    // 6. Vertices, as input indices.
    ParallelFor(threads, nVertices, [&](size_t v0, size_t v1) {
        for (size_t v = v0, k = v0 == 0 ? 0 : bucketEnd[v0 - 1]; v < v1; ++v) {
            const uint32_t first = canon[v];
            for (const size_t stop = bucketEnd[v]; k < stop; ++k) {
                Quad& x = sorted[k];
                x = {first, canon[x[1]], canon[x[2]], canon[x[3]]};
            }
        }
    });
    tv_.resize(nFinite);
    out.tets = std::move(sorted);
    out.neighbours = std::move(tv_);
}

}  // namespace sphocc::detail::delaunay
