// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Bowyer-Watson insertion (paper section 3, [Fil96]) with an infinite vertex, exact filtered
// predicates and symbolic perturbation for cospherical points: the first tetrahedron, the walks,
// the conflict tests, one insertion and the linking of its new tetrahedra. The layout and the
// orientation convention are described in delaunay_builder.h.
#include <algorithm>
#include <bit>

#include <sphocc/core/error.h>
#include <sphocc/delaunay/delaunay_builder.h>
#include <sphocc/delaunay/predicates.h>
#include <sphocc/delaunay/predicates_filter.h>

namespace sphocc::detail::delaunay {
namespace {

// kOtherThan[f]: the three positions other than f; kEdgeOf[f][k]: the two positions other than
// f and k (k != f).
constexpr int kOtherThan[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
constexpr auto kEdgeOf = [] {
    std::array<std::array<std::array<int, 2>, 4>, 4> e{};
    for (int f = 0; f < 4; ++f)
        for (int k = 0; k < 4; ++k) {
            int n = 0;
            for (int x = 0; x < 4; ++x)
                if (x != f && x != k && n < 2) e[f][k][n++] = x;
        }
    return e;
}();

// kDirEdge[f][k]: the two positions other than f and k in the order (x, y) that makes (f, x, y, k)
// an even permutation of (0, 1, 2, 3). For a positively oriented tetrahedron with the new point q
// at f, the face opposite k is (q, v[x], v[y]) seen from v[k]; the tetrahedron across that face
// sees the same edge the other way round, (v[y], v[x]) (a consistently oriented complex).
constexpr auto kDirEdge = [] {
    std::array<std::array<std::array<int, 2>, 4>, 4> e{};
    for (int f = 0; f < 4; ++f)
        for (int k = 0; k < 4; ++k) {
            if (k == f) continue;
            int x = -1, y = -1;
            for (int i = 0; i < 4; ++i)
                if (i != f && i != k) (x < 0 ? x : y) = i;
            const int perm[4] = {f, x, y, k};
            int inversions = 0;
            for (int i = 0; i < 4; ++i)
                for (int j = i + 1; j < 4; ++j) inversions += perm[i] > perm[j];
            e[f][k] = inversions % 2 == 0 ? std::array<int, 2>{x, y} : std::array<int, 2>{y, x};
        }
    return e;
}();

// Local ids of the cavity boundary's vertices for the linking table (id 0: the infinite vertex);
// the table has room for the ids a face past the limit can get (LinkLocal).
constexpr uint32_t kLocalIds = 64;
constexpr uint32_t kEdgeTableSize = (kLocalIds + 4) * kLocalIds;  // ids up to kLocalIds + 2

}  // namespace

bool Builder::Init(std::string& why, std::vector<uint8_t>& used) {
    const size_t n = p_.size();
    const uint32_t a = 0;
    size_t ib = 1;
    while (ib < n && P(uint32_t(ib)) == P(a)) ++ib;
    if (ib == n) {
        why = "degenerate input: fewer than four distinct points (all coincide)";
        return false;
    }
    const uint32_t b = uint32_t(ib);
    size_t ic = ib + 1;
    while (ic < n && Collinear(P(a), P(b), P(uint32_t(ic)))) ++ic;
    if (ic == n) {
        why = "degenerate input: all points are collinear";
        return false;
    }
    uint32_t c = uint32_t(ic);
    size_t id = ic + 1;
    while (id < n && Orient3D(P(a), P(b), P(c), P(uint32_t(id))) == 0) ++id;
    if (id == n) {
        why = "degenerate input: all points are coplanar";
        return false;
    }
    uint32_t d = uint32_t(id);
    if (Orient3D(P(a), P(b), P(c), P(d)) < 0) std::swap(c, d);
    used[a] = used[b] = used[c] = used[d] = 1;

    // One finite tetrahedron and, across each of its faces, an infinite one. The infinite tet
    // across face i is the finite one with vertex i replaced by kInf, then two finite vertices
    // swapped: replacing kInf by a point beyond face i must give a positive orientation.
    tv_.resize(5);
    tn_.resize(5);
    tv_[0] = {a, b, c, d};
    for (int i = 0; i < 4; ++i) {
        Quad v = tv_[0];
        v[i] = kInf;
        const int s0 = (i + 1) & 3, s1 = (i + 2) & 3;
        std::swap(v[s0], v[s1]);
        tv_[1 + i] = v;
        Link(0, i, uint32_t(1 + i), i);
    }
    // Infinite tets share faces that hold kInf and a hull edge; match them by vertex sets.
    for (uint32_t t = 1; t < 5; ++t) {
        for (int i = 0; i < 4; ++i) {
            if (tv_[t][i] == kInf) continue;
            for (uint32_t u = 1; u < 5; ++u) {
                if (u == t) continue;
                for (int j = 0; j < 4; ++j) {
                    if (tv_[u][j] == kInf) continue;
                    // Faces match when the vertex each omits is the only one the other lacks.
                    int shared = 0;
                    for (int x = 0; x < 4; ++x) {
                        if (x == i) continue;
                        for (int y = 0; y < 4; ++y)
                            if (y != j && tv_[t][x] == tv_[u][y]) ++shared;
                    }
                    if (shared == 3) tn_[t][i] = u << 2 | uint32_t(j);
                }
            }
        }
    }
    seq_.last = 0;
    return true;
}

// Finite tetrahedron t in conflict with q: q strictly inside its circumsphere, ties broken by
// the symbolic perturbation of InSphereSoS (consistent for the whole run). t may carry flags.
bool Builder::ConflictFinite(uint32_t t, const Vec3d& q) const {
    const Quad& v = tv_[t];
    const Vec3d &a = P(v[0] & kIdMask), &b = P(v[1] & kIdMask), &c = P(v[2]), &d = P(v[3]);
    const int s = InSphereFiltered(a, b, c, d, q);
    if (s != 0) return s > 0;
    return InSphereTieBreak(a, b, c, d, q) > 0;
}

// Infinite tetrahedra are in conflict when q is strictly beyond their hull face. When q lies in
// the face's plane the limit sphere is the face's circumcircle, which is also where the sphere of
// the finite tetrahedron across the face meets that plane, so the finite neighbour decides:
// both sides of a hull face then always agree for coplanar q and the cavity never gets a flat
// boundary face.
bool Builder::Conflict(uint32_t t, const Vec3d& q) const {
    const Quad& v = tv_[t];
    int k = -1;
    for (int i = 0; i < 4; ++i)
        if (v[i] == kInf) k = i;
    if (k < 0) return ConflictFinite(t, q);
    const Vec3d* w[4];
    for (int i = 0; i < 4; ++i) w[i] = i == k ? &q : &P(v[i]);
    const int o = Orient3DFiltered(*w[0], *w[1], *w[2], *w[3]);
    if (o != 0) return o > 0;
    return ConflictFinite(tn_[t][k] >> 2, q);
}

// Visibility walk (stochastic: the first face tried is random, so it ends with probability 1
// even where a fixed face order could cycle) from `start`
// to a finite tetrahedron whose closure holds q, or to an infinite tetrahedron whose hull face q
// sees strictly (which is then in conflict with q).
//
// kOwned: the same walk inside a parallel pass, from a tetrahedron owned by `zone`: it steps only
// into owned tetrahedra and gives up (kNoTet) where it would leave the zone. Every tetrahedron it
// reads is owned or shares a face with an owned one, so no other thread writes it (see
// InsertParallel, delaunay_parallel.cpp).
template <bool kOwned>
uint32_t Builder::Walk(uint32_t start, const Vec3d& q, Worker& w, uint8_t zone) {
    uint32_t t = start;
    if (IsInfinite(t)) {
        for (int i = 0; i < 4; ++i)
            if (tv_[t][i] == kInf) t = tn_[t][i] >> 2;
        if constexpr (kOwned) {
            if (!Owned(t, zone)) return kNoTet;
        }
    }
    uint32_t prev = kNoTet;
    const size_t maxSteps = 4 * tv_.size() + 64;
    for (size_t step = 0; step < maxSteps; ++step) {
        if (IsInfinite(t)) return t;
        const Quad& v = tv_[t];
        const uint32_t r = w.NextRandom();
        bool moved = false;
        for (int k = 0; k < 4; ++k) {
            const int i = int((r + uint32_t(k)) & 3u);
            const uint32_t u = tn_[t][i] >> 2;
            if (u == prev) continue;
            const Vec3d* x[4] = {&P(v[0]), &P(v[1]), &P(v[2]), &P(v[3])};
            x[i] = &q;
            if (Orient3DFiltered(*x[0], *x[1], *x[2], *x[3]) < 0) {
                if constexpr (kOwned) {
                    if (!Owned(u, zone)) return kNoTet;
                }
                prev = t;
                t = u;
                moved = true;
                break;
            }
        }
        if (!moved) {
            // The face we came through was skipped; q is on its inner side by construction.
            return t;
        }
    }
    // Not expected for a Delaunay tetrahedralisation; stay correct rather than loop (a parallel
    // walk gives up and the point is retried).
    if constexpr (kOwned) return kNoTet;
    return LocateBruteForce(q);
}

uint32_t Builder::Locate(uint32_t start, const Vec3d& q, Worker& w) {
    return Walk<false>(start, q, w, 0);
}

uint32_t Builder::LocateOwned(uint32_t start, const Vec3d& q, Worker& w, uint8_t zone) {
    return Walk<true>(start, q, w, zone);
}

// Finite tetrahedra first, so that a duplicate of a vertex is found as such.
uint32_t Builder::LocateBruteForce(const Vec3d& q) {
    for (uint32_t t = 0; t < tv_.size(); ++t) {
        // (Slots past the end of a parallel round's taken range are zero: skipped as degenerate.)
        if (tv_[t][0] == kDead || tv_[t][0] == tv_[t][1] || IsInfinite(t)) continue;
        bool inside = true;
        for (int i = 0; i < 4 && inside; ++i) {
            const Vec3d* w[4] = {&P(tv_[t][0]), &P(tv_[t][1]), &P(tv_[t][2]), &P(tv_[t][3])};
            w[i] = &q;
            inside = Orient3D(*w[0], *w[1], *w[2], *w[3]) >= 0;
        }
        if (inside) return t;
    }
    for (uint32_t t = 0; t < tv_.size(); ++t)
        if (tv_[t][0] != kDead && tv_[t][0] != tv_[t][1] && IsInfinite(t) && Conflict(t, q))
            return t;
    CHECK(false);
    return 0;
}

// One Bowyer-Watson insertion (paper section 3, [Fil96]): locate, cavity, star. With kPar (a
// parallel pass, HXT scheme) every tetrahedron of the cavity must be owned by `zone`; otherwise the
// insertion is rolled back (only flags were written) and postponed.
template <bool kPar>
Outcome Builder::InsertT(uint32_t pi, Worker& w, uint8_t zone) {
    const Vec3d& q = P(pi);

    // Locate.
    uint32_t t0;
    if constexpr (kPar) {
        t0 = LocateOwned(w.last, q, w, zone);
        if (t0 == kNoTet) return Outcome::kPostponed;
    } else {
        t0 = Locate(w.last, q, w);
    }
    if (!IsInfinite(t0)) {
        for (uint32_t v : tv_[t0]) {
            if (P(v) == q) {
                rep[pi] = v;
                return Outcome::kDuplicate;
            }
        }
    }

    // Cavity: breadth-first over the tetrahedra in conflict (cavity is the queue). t0 is in
    // conflict: q lies in its closure but is no vertex, so strictly inside its circumsphere (or
    // beyond its hull face).
    std::vector<uint32_t>& cavity = w.cavity;
    std::vector<uint32_t>& outside = w.outside;
    std::vector<Boundary>& boundary = w.boundary;
    cavity.clear();
    outside.clear();
    boundary.clear();
    cavity.push_back(t0);
    tv_[t0][0] |= kFlag;
    // Load: a tetrahedron's four neighbours' vertex words at once, so that their cache misses
    // overlap: t0's here, a conflicting tetrahedron's when it joins the cavity (its neighbour
    // codes were prefetched before its test), well before they are tested.
    for (int i = 0; i < 4; ++i) __builtin_prefetch(&tv_[tn_[t0][i] >> 2]);
    for (size_t head = 0; head < cavity.size(); ++head) {
        const uint32_t t = cavity[head];
        const Quad nt = tn_[t];
        // The new tetrahedron on each face of t: t's vertices (flag cleared) with the one
        // opposite the face replaced by q, built in registers (writing a lane of a stored Quad
        // and reading it back whole stalls on store forwarding).
        const uint32_t v0 = tv_[t][0] & kIdMask, v1 = tv_[t][1], v2 = tv_[t][2], v3 = tv_[t][3];
#pragma GCC unroll 4
        for (int i = 0; i < 4; ++i) {
            const uint32_t code = nt[size_t(i)];
            const uint32_t u = code >> 2;
            if (InCavity(u)) continue;
            if (!Outside(u)) {
                __builtin_prefetch(&tn_[u]);
                // Test: flags are clear on u here, so the predicates see plain ids.
                if (Conflict(u, q)) {
                    if constexpr (kPar) {
                        if (!Owned(u, zone)) {
                            // Roll back: clear the flags, nothing else was written.
                            for (uint32_t c : cavity) tv_[c][0] &= kIdMask;
                            for (uint32_t o : outside) tv_[o][1] &= kIdMask;
                            return Outcome::kPostponed;
                        }
                    }
                    tv_[u][0] |= kFlag;
                    cavity.push_back(u);
                    for (int j = 0; j < 4; ++j) __builtin_prefetch(&tv_[tn_[u][j] >> 2]);
                    continue;
                }
                tv_[u][1] |= kFlag;
                outside.push_back(u);
            }
            boundary.push_back(
                {{i == 0 ? pi : v0, i == 1 ? pi : v1, i == 2 ? pi : v2, i == 3 ? pi : v3},
                 code,
                 i});
        }
    }
    for (uint32_t u : outside) tv_[u][1] &= kIdMask;
    if constexpr (kPar) {
        if (boundary.size() > cavity.size() && !Reserve(w, boundary.size() - cavity.size())) {
            for (uint32_t c : cavity) tv_[c][0] &= kIdMask;
            return Outcome::kPostponed;
        }
    }

    // Star: one new tetrahedron per boundary face, reusing the cavity's slots.
    for (uint32_t t : cavity) {
        tv_[t][0] = kDead;
        w.free.push_back(t);
    }
    std::vector<uint32_t>& made = w.made;
    made.clear();
    for (const Boundary& b : boundary) {
        const uint32_t t = NewTet<kPar>(w, b.v);
        Link(t, b.face, b.outer >> 2, int(b.outer & 3u));
        made.push_back(t);
    }

    // Neighbour linking among the new tetrahedra: the face opposite vertex k (k != the new
    // point) holds q and a boundary edge; each boundary edge is in exactly two boundary faces.
    if (!LinkLocal(w, pi)) {
        LinkHash(w);
        ++w.nHashLinked;
    }
    w.last = made.back();
    return Outcome::kInserted;
}

// Links the new tetrahedra of one insertion (w.made, from w.boundary) among themselves through
// their faces that hold q: the two faces with one boundary edge. With at most kLocalIds boundary
// vertices (all but degenerate cavities), by a table of directed edges between local vertex ids:
// every such face writes its own edge, then reads the reverse one, which the neighbour wrote (no
// search, no clearing: every entry read was written by this insertion). Otherwise false.
bool Builder::LinkLocal(Worker& w, uint32_t pi) {
    const std::vector<Boundary>& boundary = w.boundary;
    const std::vector<uint32_t>& made = w.made;
    const uint64_t tag = uint64_t(pi + 1) << 8;
    w.reverseEdges.resize(made.size());
    if (w.edgeTable.empty()) w.edgeTable.assign(kEdgeTableSize, 0);
    uint32_t* table = w.edgeTable.data();
    // Without branches (whether a vertex was seen before is not predictable): the infinite
    // vertex reads and writes a local word that always holds id 0 of this insertion.
    uint64_t infTag = tag;
    uint32_t next = 1;
    for (size_t m = 0; m < made.size(); ++m) {
        const Boundary& b = boundary[m];
        const int f = b.face;
        std::array<uint32_t, 4> ids{};
        for (int j : kOtherThan[f]) {
            const uint32_t v = b.v[size_t(j)];
            uint64_t* slot = v == kInf ? &infTag : &vtag_[v];
            const uint64_t x = *slot;
            const bool seen = (x & ~uint64_t(0xff)) == tag;
            const uint64_t id = seen ? x : (tag | next);
            *slot = id;
            ids[size_t(j)] = uint32_t(id & 0xff);
            next += seen ? 0u : 1u;
        }
        // The face's three directed edges: its own written now, the reverse ones (which the
        // neighbours write) read below. Ids up to kLocalIds + 2 stay inside the table; an
        // insertion with more than kLocalIds boundary vertices is linked by LinkHash instead.
        for (int j = 0; j < 3; ++j) {
            const int k = kOtherThan[f][j];
            const uint32_t s = ids[size_t(kDirEdge[f][k][0])], d = ids[size_t(kDirEdge[f][k][1])];
            table[s * kLocalIds + d] = made[m] << 2 | uint32_t(k);
            w.reverseEdges[m][size_t(j)] = uint16_t(d * kLocalIds + s);
        }
        if (next > kLocalIds) return false;
    }
    for (size_t m = 0; m < made.size(); ++m) {
        const int f = boundary[m].face;
        const std::array<uint16_t, 3>& rev = w.reverseEdges[m];
        Quad& nb = tn_[made[m]];
        for (int j = 0; j < 3; ++j) nb[size_t(kOtherThan[f][j])] = table[rev[size_t(j)]];
    }
    return true;
}

// The same linking by a hash table of undirected edges (any number of boundary vertices).
void Builder::LinkHash(Worker& w) {
    const std::vector<Boundary>& boundary = w.boundary;
    const std::vector<uint32_t>& made = w.made;
    ++w.stamp;
    const size_t nKeys = 3 * boundary.size();
    const size_t cap = std::bit_ceil(std::max<size_t>(2 * nKeys, 64));
    if (w.edges.size() < cap) w.edges.assign(cap, EdgeSlot{});
    const size_t mask = cap - 1;
    const uint32_t stamp = w.stamp;
    for (size_t m = 0; m < made.size(); ++m) {
        const uint32_t t = made[m];
        const int f = boundary[m].face;
        const Quad& v = tv_[t];
        for (int j = 0; j < 3; ++j) {
            const int k = kOtherThan[f][j];
            // The two vertices other than q and v[k].
            const uint32_t e0 = v[kEdgeOf[f][k][0]], e1 = v[kEdgeOf[f][k][1]];
            const uint32_t lo = std::min(e0, e1), hi = std::max(e0, e1);
            const uint64_t key = uint64_t(lo) << 32 | hi;
            size_t h = size_t((key * 0x9e3779b97f4a7c15ull) >> 40) & mask;
            while (true) {
                EdgeSlot& slot = w.edges[h];
                if (slot.stamp != stamp) {
                    slot = {key, t << 2 | uint32_t(k), stamp};
                    break;
                }
                if (slot.key == key) {
                    Link(t, k, slot.code >> 2, int(slot.code & 3u));
                    break;
                }
                h = (h + 1) & mask;
            }
        }
    }
}

template Outcome Builder::InsertT<false>(uint32_t, Worker&, uint8_t);
template Outcome Builder::InsertT<true>(uint32_t, Worker&, uint8_t);

}  // namespace sphocc::detail::delaunay
