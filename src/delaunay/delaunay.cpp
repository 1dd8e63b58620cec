// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Bowyer-Watson incremental Delaunay tetrahedralisation (paper section 3, [Fil96]) with an
// infinite vertex, exact filtered predicates and symbolic perturbation for cospherical points.
//
// Layout: two flat arrays of 4 x uint32 per tetrahedron, vertices and neighbours; a neighbour is
// stored as (tet << 2 | mirror face) so that crossing a face needs no search. The convex hull is
// closed by "infinite" tetrahedra that join each hull face to a symbolic vertex at infinity; they
// make every insertion the same cavity-and-star operation. They play the part of the paper's
// enclosing initial tessellation; the output tetrahedra next to them (a face on the convex hull)
// are those with a kNoTet neighbour.
//
// Orientation: a finite tetrahedron (a, b, c, d) has Orient3D(a, b, c, d) > 0. An infinite one
// has its finite vertices ordered so that replacing the infinite vertex by any point strictly
// beyond the hull face gives a positive orientation.
#include "delaunay/delaunay.h"

#include <sys/mman.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <new>
#include <string>

#include "delaunay/predicates.h"
#include "delaunay/predicates_filter.h"
#include "delaunay/spatial_sort.h"

namespace sphocc {
namespace {

using Quad = std::array<uint32_t, 4>;

constexpr uint32_t kInf = 0x7fffffffu;   // the infinite vertex
constexpr uint32_t kDead = 0x7ffffffeu;  // vertex 0 of a tetrahedron on the free list
// During one insertion, the top bit of vertex word 0 marks a tetrahedron in the cavity and that of
// word 1 one tested and found outside: the flags live in the cache line the in-sphere test reads
// anyway. Both are clear between insertions.
constexpr uint32_t kFlag = 0x80000000u;
constexpr uint32_t kIdMask = 0x7fffffffu;
// Neighbour codes are tet << 2 | face, so tetrahedra are limited to 2^30; with about 6.5 tets per
// point that is well above this point limit.
constexpr size_t kMaxPoints = size_t(100) * 1000 * 1000;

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

std::string PointName(size_t i) { return "point " + std::to_string(i); }

class Builder {
  public:
    // `points` in insertion order: vertex ids inside the builder are positions in that order, so
    // that the spatial sort also makes the coordinate accesses local.
    explicit Builder(std::vector<Vec3d> points) : p_(std::move(points)) {
        const size_t expected = 7 * p_.size() + 64;  // about 6.5 tets per point, plus slack
        tv_.reserve(expected);
        tn_.reserve(expected);
        AdviseHugePages(tv_.data(), tv_.capacity() * sizeof(Quad));
        AdviseHugePages(tn_.data(), tn_.capacity() * sizeof(Quad));
    }

    // Builds the first tetrahedron from four non-coplanar points and its four infinite
    // neighbours. Returns false when no such four points exist (error text in `why`).
    bool Init(std::string& why, std::vector<uint8_t>& used);
    void Insert(uint32_t pi);
    void Finish(Tetrahedralization& out);

    std::vector<uint32_t> rep;  // rep[i]: the inserted vertex point i coincides with
    size_t nDuplicates = 0;

  private:
    bool IsInfinite(uint32_t t) const {
        const Quad& v = tv_[t];
        return v[0] == kInf || v[1] == kInf || v[2] == kInf || v[3] == kInf;
    }
    const Vec3d& P(uint32_t v) const { return p_[v]; }
    // Transparent huge pages for the big arrays: a million points fill ~200 MiB, and 4 KiB page
    // faults cost more than the predicates. Advice only; harmless where unsupported.
    static void AdviseHugePages(void* data, size_t bytes) {
#ifdef MADV_HUGEPAGE
        constexpr uintptr_t kHuge = uintptr_t(2) << 20;
        const uintptr_t lo = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
        const uintptr_t hi = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
        if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#endif
    }
    uint32_t NewTet(const Quad& v) {
        if (!free_.empty()) {
            const uint32_t t = free_.back();
            free_.pop_back();
            tv_[t] = v;
            return t;
        }
        tv_.push_back(v);
        tn_.emplace_back();
        return uint32_t(tv_.size() - 1);
    }
    bool InCavity(uint32_t t) const { return tv_[t][0] & kFlag; }
    bool Outside(uint32_t t) const { return tv_[t][1] & kFlag; }
    void Link(uint32_t t, int i, uint32_t u, int j) {
        tn_[t][i] = u << 2 | uint32_t(j);
        tn_[u][j] = t << 2 | uint32_t(i);
    }
    uint32_t Locate(uint32_t start, const Vec3d& q);
    uint32_t LocateBruteForce(const Vec3d& q);
    bool ConflictFinite(uint32_t t, const Vec3d& q) const;
    bool Conflict(uint32_t t, const Vec3d& q) const;
    uint32_t NextRandom() {
        rng_ ^= rng_ << 13;
        rng_ ^= rng_ >> 17;
        rng_ ^= rng_ << 5;
        return rng_;
    }

    std::vector<Vec3d> p_;
    std::vector<Quad> tv_;  // vertices
    std::vector<Quad> tn_;  // neighbour codes
    std::vector<uint32_t> free_;
    uint32_t stamp_ = 0;
    uint32_t last_ = 0;  // a tetrahedron made by the last insertion: where the next walk starts
    uint32_t rng_ = 0x9e3779b9u;

    // Per-insertion scratch, kept to avoid allocation.
    struct Boundary {
        Quad v;          // the new tetrahedron: the cavity tet with vertex `face` replaced by q
        uint32_t outer;  // neighbour code of the tetrahedron outside the cavity
        int face;        // position of the new point in v
    };
    std::vector<uint32_t> cavity_, outside_, made_;
    std::vector<Boundary> boundary_;
    struct EdgeSlot {
        uint64_t key = 0;   // the edge's two vertex ids, smaller first
        uint32_t code = 0;  // the new tetrahedron and face that hold it and q
        uint32_t stamp = 0;
    };
    std::vector<EdgeSlot> edges_;
};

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
    last_ = 0;
    return true;
}

// Finite tetrahedron t in conflict with q: q strictly inside its circumsphere, ties broken by
// the symbolic perturbation of InSphereSoS (consistent for the whole run). t may carry flags.
bool Builder::ConflictFinite(uint32_t t, const Vec3d& q) const {
    const Quad& v = tv_[t];
    const Vec3d &a = P(v[0] & kIdMask), &b = P(v[1] & kIdMask), &c = P(v[2]), &d = P(v[3]);
    const int s = detail::InSphereFiltered(a, b, c, d, q);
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
    const int o = detail::Orient3DFiltered(*w[0], *w[1], *w[2], *w[3]);
    if (o != 0) return o > 0;
    return ConflictFinite(tn_[t][k] >> 2, q);
}

// Visibility walk (stochastic: the first face tried is random, so it ends with probability 1
// even where a fixed face order could cycle) from `start`
// to a finite tetrahedron whose closure holds q, or to an infinite tetrahedron whose hull face q
// sees strictly (which is then in conflict with q).
uint32_t Builder::Locate(uint32_t start, const Vec3d& q) {
    uint32_t t = start;
    if (IsInfinite(t)) {
        for (int i = 0; i < 4; ++i)
            if (tv_[t][i] == kInf) t = tn_[t][i] >> 2;
    }
    uint32_t prev = kNoTet;
    const size_t maxSteps = 4 * tv_.size() + 64;
    for (size_t step = 0; step < maxSteps; ++step) {
        if (IsInfinite(t)) return t;
        const Quad& v = tv_[t];
        const uint32_t r = NextRandom();
        bool moved = false;
        for (int k = 0; k < 4; ++k) {
            const int i = int((r + uint32_t(k)) & 3u);
            const uint32_t u = tn_[t][i] >> 2;
            if (u == prev) continue;
            const Vec3d* w[4] = {&P(v[0]), &P(v[1]), &P(v[2]), &P(v[3])};
            w[i] = &q;
            if (detail::Orient3DFiltered(*w[0], *w[1], *w[2], *w[3]) < 0) {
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
    // Not expected for a Delaunay tetrahedralisation; stay correct rather than loop.
    return LocateBruteForce(q);
}

// Finite tetrahedra first, so that a duplicate of a vertex is found as such.
uint32_t Builder::LocateBruteForce(const Vec3d& q) {
    for (uint32_t t = 0; t < tv_.size(); ++t) {
        if (tv_[t][0] == kDead || IsInfinite(t)) continue;
        bool inside = true;
        for (int i = 0; i < 4 && inside; ++i) {
            const Vec3d* w[4] = {&P(tv_[t][0]), &P(tv_[t][1]), &P(tv_[t][2]), &P(tv_[t][3])};
            w[i] = &q;
            inside = Orient3D(*w[0], *w[1], *w[2], *w[3]) >= 0;
        }
        if (inside) return t;
    }
    for (uint32_t t = 0; t < tv_.size(); ++t)
        if (tv_[t][0] != kDead && IsInfinite(t) && Conflict(t, q)) return t;
    CHECK(false);
    return 0;
}

void Builder::Insert(uint32_t pi) {
    const Vec3d& q = P(pi);

    // Locate.
    const uint32_t t0 = Locate(last_, q);
    if (!IsInfinite(t0)) {
        for (uint32_t v : tv_[t0]) {
            if (P(v) == q) {
                rep[pi] = v;
                ++nDuplicates;
                return;
            }
        }
    }

    // Cavity: breadth-first over the tetrahedra in conflict (cavity_ is the queue). t0 is in
    // conflict: q lies in its closure but is no vertex, so strictly inside its circumsphere (or
    // beyond its hull face).
    ++stamp_;
    cavity_.clear();
    outside_.clear();
    boundary_.clear();
    cavity_.push_back(t0);
    tv_[t0][0] |= kFlag;
    for (size_t head = 0; head < cavity_.size(); ++head) {
        const uint32_t t = cavity_[head];
        // Load: the four neighbours' vertex words at once, so their cache misses overlap.
        for (int i = 0; i < 4; ++i) __builtin_prefetch(&tv_[tn_[t][i] >> 2]);
        for (int i = 0; i < 4; ++i) {
            const uint32_t code = tn_[t][i];
            const uint32_t u = code >> 2;
            if (InCavity(u)) continue;
            if (!Outside(u)) {
                // Test: flags are clear on u here, so the predicates see plain ids.
                if (Conflict(u, q)) {
                    tv_[u][0] |= kFlag;
                    cavity_.push_back(u);
                    continue;
                }
                tv_[u][1] |= kFlag;
                outside_.push_back(u);
            }
            Boundary b{tv_[t], code, i};
            b.v[0] &= kIdMask;
            b.v[i] = pi;
            boundary_.push_back(b);
        }
    }
    for (uint32_t u : outside_) tv_[u][1] &= kIdMask;

    // Star: one new tetrahedron per boundary face, reusing the cavity's slots.
    for (uint32_t t : cavity_) {
        tv_[t][0] = kDead;
        free_.push_back(t);
    }
    made_.clear();
    for (const Boundary& b : boundary_) {
        const uint32_t t = NewTet(b.v);
        Link(t, b.face, b.outer >> 2, int(b.outer & 3u));
        made_.push_back(t);
    }

    // Neighbour linking among the new tetrahedra: the face opposite vertex k (k != the new
    // point) holds q and a boundary edge; each boundary edge is in exactly two boundary faces.
    const size_t nKeys = 3 * boundary_.size();
    const size_t cap = std::bit_ceil(std::max<size_t>(2 * nKeys, 64));
    if (edges_.size() < cap) edges_.assign(cap, EdgeSlot{});
    const size_t mask = cap - 1;
    for (size_t m = 0; m < made_.size(); ++m) {
        const uint32_t t = made_[m];
        const int f = boundary_[m].face;
        const Quad& v = tv_[t];
        for (int j = 0; j < 3; ++j) {
            const int k = kOtherThan[f][j];
            // The two vertices other than q and v[k].
            const uint32_t e0 = v[kEdgeOf[f][k][0]], e1 = v[kEdgeOf[f][k][1]];
            const uint32_t lo = std::min(e0, e1), hi = std::max(e0, e1);
            const uint64_t key = uint64_t(lo) << 32 | hi;
            size_t h = size_t((key * 0x9e3779b97f4a7c15ull) >> 40) & mask;
            while (true) {
                EdgeSlot& slot = edges_[h];
                if (slot.stamp != stamp_) {
                    slot = {key, t << 2 | uint32_t(k), stamp_};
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
    last_ = made_.back();
}

void Builder::Finish(Tetrahedralization& out) {
    const size_t nt = tv_.size();
    // New ids for the finite tetrahedra, kNoTet for infinite and freed ones.
    std::vector<uint32_t> id(nt, kNoTet);
    uint32_t nFinite = 0;
    for (size_t t = 0; t < nt; ++t)
        if (tv_[t][0] != kDead && !IsInfinite(uint32_t(t))) id[t] = nFinite++;
    free_ = {};
    // Compact in place (id[t] <= t), turning neighbour codes into tetrahedron ids.
    for (size_t t = 0; t < nt; ++t) {
        const uint32_t nid = id[t];
        if (nid == kNoTet) continue;
        Quad nb;
        for (int i = 0; i < 4; ++i) nb[i] = id[tn_[t][i] >> 2];
        tv_[nid] = tv_[t];
        tn_[nid] = nb;
    }
    tv_.resize(nFinite);
    tn_.resize(nFinite);
    out.tets = std::move(tv_);
    out.neighbours = std::move(tn_);
}

}  // namespace

namespace {

Result<Tetrahedralization> Build(std::span<const Vec3d> points, const DelaunayOptions& options) {
    const size_t n = points.size();
    // Validate: the predicates are exact only inside their coordinate range (predicates.h).
    if (n > kMaxPoints) {
        return MakeError("Delaunay3D", std::to_string(n) + " points exceed the limit of " +
                                           std::to_string(kMaxPoints));
    }
    for (size_t i = 0; i < n; ++i) {
        const Vec3d& p = points[i];
        for (int c = 0; c < 3; ++c) {
            if (!PredicateCoordinateOk(p[c])) {
                const char* axis = c == 0 ? "x" : (c == 1 ? "y" : "z");
                const std::string what =
                    std::isfinite(p[c])
                        ? "coordinate " + std::string(axis) + " = " + std::to_string(p[c]) +
                              " is outside the supported magnitude range (0 or 1e-40 .. 1e40)"
                        : "coordinate " + std::string(axis) + " is not finite";
                return MakeError(PointName(i), what);
            }
        }
    }
    if (n < 4) {
        return MakeError("Delaunay3D",
                         "degenerate input: fewer than four points (" + std::to_string(n) + ")");
    }

    std::vector<uint32_t> order;
    if (options.spatialSort) {
        order = SpatialOrder(points, true, 0);
    } else {
        order.resize(n);
        for (size_t i = 0; i < n; ++i) order[i] = uint32_t(i);
    }

    std::vector<Vec3d> sorted(n);
    for (size_t k = 0; k < n; ++k) sorted[k] = points[order[k]];
    Builder builder(std::move(sorted));
    builder.rep.resize(n);
    for (size_t k = 0; k < n; ++k) builder.rep[k] = uint32_t(k);
    std::vector<uint8_t> used(n, 0);
    std::string why;
    if (!builder.Init(why, used)) return MakeError("Delaunay3D", why);

    // Insert (section 3: Bowyer-Watson), in spatial order.
    for (uint32_t k = 0; k < n; ++k)
        if (!used[k]) builder.Insert(k);

    Tetrahedralization out;
    builder.Finish(out);
    out.nDuplicates = builder.nDuplicates;

    // Back to input indices. The kept copy of a duplicated point is the one inserted first;
    // report the smallest input index of each group instead, in the tetrahedra too.
    const std::vector<uint32_t>& rep = builder.rep;  // by insertion position
    std::vector<uint32_t> canon(n);                  // insertion position -> input index
    for (size_t k = 0; k < n; ++k) canon[k] = order[k];
    if (out.nDuplicates > 0)
        for (size_t k = 0; k < n; ++k) canon[rep[k]] = std::min(canon[rep[k]], order[k]);
    out.representative.resize(n);
    for (size_t k = 0; k < n; ++k) out.representative[order[k]] = canon[rep[k]];
    for (auto& t : out.tets)
        for (uint32_t& v : t) v = canon[v];
    return out;
}

}  // namespace

Result<Tetrahedralization> Delaunay3D(std::span<const Vec3d> points,
                                      const DelaunayOptions& options) {
    // About 300 bytes per point at the peak; a failed allocation is an error, not a crash.
    try {
        return Build(points, options);
    } catch (const std::bad_alloc&) {
        return MakeError("Delaunay3D",
                         "out of memory for " + std::to_string(points.size()) + " points");
    }
}

}  // namespace sphocc
