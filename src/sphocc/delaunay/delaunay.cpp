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
#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <exception>
#include <mutex>
#include <new>
#include <string>
#include <sys/mman.h>
#include <thread>
#include <time.h>

#include <sphocc/core/timer.h>
#include <sphocc/delaunay/delaunay.h>
#include <sphocc/delaunay/delaunay_internal.h>
#include <sphocc/delaunay/huge_pages.h>
#include <sphocc/delaunay/parallel.h>
#include <sphocc/delaunay/predicates.h>
#include <sphocc/delaunay/predicates_filter.h>
#include <sphocc/delaunay/spatial_sort.h>

namespace sphocc {
namespace {

using detail::ParallelFor;
using detail::RunParts;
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

std::string PointName(size_t i) { return "point " + std::to_string(i); }

template <typename T>
void Release(std::vector<T>& v) {
    std::vector<T>().swap(v);
}

// CPU seconds of the calling thread (for DelaunayStats: on a shared machine wall time includes
// waiting for a core).
double ThreadCpuSeconds() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// Adds the wall and process CPU time from its construction to Stop() to a DelaunayStats phase.
class PhaseTimer {
  public:
    explicit PhaseTimer(detail::DelaunayStats::Phase& phase)
        : phase_(phase), cpu0_(ProcessCpuSeconds()) {}
    void Stop() {
        phase_.wall += wall_.Seconds();
        phase_.cpu += ProcessCpuSeconds() - cpu0_;
    }

  private:
    detail::DelaunayStats::Phase& phase_;
    Timer wall_;
    double cpu0_;
};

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

// How one insertion ended.
enum class Outcome { kInserted, kDuplicate, kPostponed };

// Per-insertion scratch and allocation state of one inserting thread (the sequential builder has
// one; a parallel pass one per zone). Aligned to its own cache lines: the zones' workers lie side
// by side in one vector, and fields written at every insertion (the walk's random state, the free
// list, the counts) must not share a line with another thread's (that made one thread of a pass
// 25% slower than the other).
struct alignas(64) Worker {
    std::vector<uint32_t> free;  // freed tetrahedron slots, reused first
    uint32_t last = 0;  // a tetrahedron made by the last insertion: where the next walk starts
    uint32_t rng = 0x9e3779b9u;
    uint32_t stamp = 0;
    struct Boundary {
        Quad v;          // the new tetrahedron: the cavity tet with vertex `face` replaced by q
        uint32_t outer;  // neighbour code of the tetrahedron outside the cavity
        int face;        // position of the new point in v
    };
    std::vector<uint32_t> cavity, outside, made;
    std::vector<Boundary> boundary;
    struct EdgeSlot {
        uint64_t key = 0;   // the edge's two vertex ids, smaller first
        uint32_t code = 0;  // the new tetrahedron and face that hold it and q
        uint32_t stamp = 0;
    };
    std::vector<EdgeSlot> edges;
    // The linking table by local vertex ids: [s * kLocalIds + d] holds the new tetrahedron and face
    // with the directed boundary edge (s, d); per boundary face, the entries of its three edges
    // reversed (where its neighbours wrote theirs).
    std::vector<uint32_t> edgeTable;
    std::vector<std::array<uint16_t, 3>> reverseEdges;
    // Parallel passes only: unused slots [blockNext, blockEnd) taken from the shared array, the
    // points to retry, counts.
    uint32_t blockNext = 0, blockEnd = 0;
    std::vector<uint32_t> postponed;
    size_t nDuplicates = 0, nDone = 0;
    size_t nHashLinked = 0;  // insertions linked by LinkHash (DelaunayStats::hashLinked)
    uint32_t NextRandom() {
        rng ^= rng << 13;
        rng ^= rng >> 17;
        rng ^= rng << 5;
        return rng;
    }
};

class Builder {
  public:
    // `points` in insertion order: vertex ids inside the builder are positions in that order, so
    // that the spatial sort also makes the coordinate accesses local.
    // With threads > 1 the reserved arrays are faulted in on that many threads up front.
    Builder(std::vector<Vec3d> points, int threads) : p_(std::move(points)) {
        detail::AssignHuge(vtag_, p_.size(), uint64_t(0), threads);
        const size_t expected = 7 * p_.size() + 64;  // about 6.5 tets per point, plus slack
        tv_.reserve(expected);
        tn_.reserve(expected);
        // Huge pages: a million points fill ~200 MiB (see huge_pages.h).
        for (std::vector<Quad>* a : {&tv_, &tn_}) {
            detail::AdviseHugePages(a->data(), a->capacity() * sizeof(Quad));
            detail::PrefaultParallel(a->data(), a->capacity() * sizeof(Quad), threads);
        }
    }

    // Builds the first tetrahedron from four non-coplanar points and its four infinite
    // neighbours. Returns false when no such four points exist (error text in `why`).
    bool Init(std::string& why, std::vector<uint8_t>& used);
    void Insert(uint32_t pi) {
        if (InsertT<false>(pi, seq_, 0) == Outcome::kDuplicate) ++nDuplicates;
    }
    // Inserts the points of positions [lo, hi) not yet `used` (one BRIO round, ascending Hilbert
    // keys `keys`) with `threads` threads; see InsertParallel below.
    void InsertParallel(size_t lo, size_t hi, const std::vector<uint8_t>& used,
                        const std::vector<uint64_t>& keys, int threads,
                        const detail::DelaunayTuning& tuning, detail::DelaunayStats& stats);
    // Output arrays in canonical order; `group` (or null: the identity) maps each vertex to the
    // first position of its duplicate group, `canon` such a first position to an input index.
    void Finish(Tetrahedralization& out, const std::vector<uint32_t>* group,
                const std::vector<uint32_t>& canon, int threads);

    std::vector<uint32_t> rep;  // rep[i]: the inserted vertex point i coincides with
    size_t nDuplicates = 0;
    size_t SequentialHashLinked() const { return seq_.nHashLinked; }

  private:
    using Boundary = Worker::Boundary;
    using EdgeSlot = Worker::EdgeSlot;
    bool IsInfinite(uint32_t t) const {
        const Quad& v = tv_[t];
        return v[0] == kInf || v[1] == kInf || v[2] == kInf || v[3] == kInf;
    }
    const Vec3d& P(uint32_t v) const { return p_[v]; }
    template <bool kPar>
    uint32_t NewTet(Worker& w, const Quad& v) {
        if (!w.free.empty()) {
            const uint32_t t = w.free.back();
            w.free.pop_back();
            tv_[t] = v;
            return t;
        }
        if constexpr (kPar) {
            const uint32_t t = w.blockNext++;  // Reserve made room
            tv_[t] = v;
            return t;
        } else {
            tv_.push_back(v);
            tn_.emplace_back();
            return uint32_t(tv_.size() - 1);
        }
    }
    bool InCavity(uint32_t t) const { return tv_[t][0] & kFlag; }
    bool Outside(uint32_t t) const { return tv_[t][1] & kFlag; }
    void Link(uint32_t t, int i, uint32_t u, int j) {
        tn_[t][i] = u << 2 | uint32_t(j);
        tn_[u][j] = t << 2 | uint32_t(i);
    }
    // Parallel passes: a thread may change only tetrahedra whose four vertices all lie in its
    // zone (flags masked). The infinite vertex counts as in every zone: still no tetrahedron has
    // three vertices in each of two zones (that would take three finite vertices in each).
    bool Owned(uint32_t t, uint8_t zone) const {
        const Quad& v = tv_[t];
        for (int i = 0; i < 4; ++i) {
            const uint32_t x = v[i] & kIdMask;
            if (x == kInf) continue;
            if (x >= zone_.size() || zone_[x] != zone) return false;
        }
        return true;
    }
    template <bool kPar>
    Outcome InsertT(uint32_t pi, Worker& w, uint8_t zone);
    bool Reserve(Worker& w, size_t extra);
    void RunZone(uint8_t zone, Worker& w, std::span<const uint32_t> points);
    uint32_t Locate(uint32_t start, const Vec3d& q, Worker& w);
    uint32_t LocateOwned(uint32_t start, const Vec3d& q, Worker& w, uint8_t zone);
    template <bool kOwned>
    uint32_t Walk(uint32_t start, const Vec3d& q, Worker& w, uint8_t zone);
    uint32_t LocateBruteForce(const Vec3d& q);
    bool ConflictFinite(uint32_t t, const Vec3d& q) const;
    bool Conflict(uint32_t t, const Vec3d& q) const;

    bool LinkLocal(Worker& w, uint32_t pi);
    void LinkHash(Worker& w);

    std::vector<Vec3d> p_;
    // Per vertex: (insertion tag << 8 | local id) of the last insertion whose cavity boundary held
    // it (LinkLocal). Only the zone that owns a vertex writes it in a parallel pass: the boundary
    // vertices of a cavity are vertices of its (owned) tetrahedra.
    std::vector<uint64_t> vtag_;
    std::vector<Quad> tv_;  // vertices
    std::vector<Quad> tn_;  // neighbour codes
    Worker seq_;            // the sequential insertion's state
    // Parallel passes: zone of each vertex, the zones' workers, the shared array's next free
    // slot and its end.
    std::vector<uint8_t> zone_;
    std::vector<Worker> par_;
    alignas(64) std::atomic<size_t> top_{0};
    size_t limit_ = 0;
    size_t blockSize_ = 4096;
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
    seq_.last = 0;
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
//
// kOwned: the same walk inside a parallel pass, from a tetrahedron owned by `zone`: it steps only
// into owned tetrahedra and gives up (kNoTet) where it would leave the zone. Every tetrahedron it
// reads is owned or shares a face with an owned one, so no other thread writes it (see
// InsertParallel).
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
            if (detail::Orient3DFiltered(*x[0], *x[1], *x[2], *x[3]) < 0) {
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

// Parallel passes: makes room for `extra` more new tetrahedra than the cavity frees, from the
// zone's free list and block, else a new block of the shared array. False when it is full.
bool Builder::Reserve(Worker& w, size_t extra) {
    if (w.free.size() + (w.blockEnd - w.blockNext) >= extra) return true;
    for (uint32_t s = w.blockNext; s < w.blockEnd; ++s) {
        tv_[s][0] = kDead;
        w.free.push_back(s);
    }
    w.blockNext = w.blockEnd = 0;
    const size_t size = std::max(blockSize_, extra);
    const size_t start = top_.fetch_add(size, std::memory_order_relaxed);
    const size_t end = std::min(start + size, limit_);
    if (start < end) {
        w.blockNext = uint32_t(start);
        w.blockEnd = uint32_t(end);
    }
    return w.free.size() + (w.blockEnd - w.blockNext) >= extra;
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

// One zone's points in one parallel pass, in their (Hilbert) order.
void Builder::RunZone(uint8_t zone, Worker& w, std::span<const uint32_t> points) {
    w.postponed.clear();
    w.nDuplicates = w.nDone = 0;
    bool lastOk = w.last != kNoTet;
    for (size_t k = 0; k < points.size(); ++k) {
        const uint32_t pi = points[k];
        if (!lastOk) {
            w.postponed.push_back(pi);
            continue;
        }
        const Outcome o = InsertT<true>(pi, w, zone);
        if (o == Outcome::kPostponed) {
            w.postponed.push_back(pi);
        } else {
            ++w.nDone;
            if (o == Outcome::kDuplicate) ++w.nDuplicates;
        }
    }
}

// Parallel insertion of one BRIO round (after Marot, Pellerin, Remacle, "One machine, one minute,
// three billion tetrahedra", 2019). Each pass splits the points left into zones: contiguous
// ranges of Hilbert keys with about equal numbers of points (with shifted borders the two end
// ranges form one zone); every vertex (of this round or an
// earlier one) belongs to the zone its key falls in. A zone's thread changes only tetrahedra whose
// four vertices are all in its zone, and reads only those and their face neighbours (which have
// three vertices in its zone). Another thread writes a tetrahedron only when three of its vertices
// are in that thread's zone (its cavity, the outside layer it flags and links to), so no
// tetrahedron is read by one thread while another writes it: no locks, no atomics but the slot
// counter. An insertion whose walk or cavity leaves the zone is rolled back and postponed. The
// zone borders move by half a zone between passes, so points postponed at a border lie inside a
// zone in the next one; what is left after the passes (and points beyond the hull: infinite
// tetrahedra are in no zone) is inserted on one thread. The result is the unique Delaunay
// tetrahedralisation under the symbolic perturbation, whatever the order; Finish sorts it.
void Builder::InsertParallel(size_t lo, size_t hi, const std::vector<uint8_t>& used,
                             const std::vector<uint64_t>& keys, int threads,
                             const detail::DelaunayTuning& tuning, detail::DelaunayStats& stats) {
    blockSize_ = std::max<size_t>(tuning.blockSize, 64);
    std::vector<uint32_t> left;
    left.reserve(hi - lo);
    for (size_t k = lo; k < hi; ++k)
        if (!used[k]) left.push_back(uint32_t(k));
    const size_t minChunk = std::max<size_t>(tuning.minChunk, 1);
    const size_t maxZones =
        std::min<size_t>(250, size_t(threads) * size_t(std::max(tuning.zonesPerThread, 1)));
    zone_.assign(hi, 0xff);
    // Room for the round's new tetrahedra: the shared array grows once, within its capacity (no
    // reallocation while threads run); slots past top_ are unused until the round ends. A zone
    // that finds it full postpones its points.
    const size_t size = tv_.size();
    top_.store(size, std::memory_order_relaxed);
    limit_ = std::max(size, std::min(tv_.capacity(), size + tuning.slotsPerPoint * left.size() +
                                                         (maxZones + 1) * blockSize_));
    tv_.resize(limit_);
    tn_.resize(limit_);
    std::vector<uint64_t> border;    // ascending keys: zone z is [border[z-1], border[z])
    std::vector<size_t> chunkStart;  // range z of the points: left[chunkStart[z], [z + 1])
    std::vector<std::span<const uint32_t>> zonePoints;  // each zone's points, in key order
    std::vector<uint32_t> wrapped;  // zone 0's points when it wraps around (two ranges)
    std::vector<uint32_t> next;
    for (int pass = 0; pass < tuning.maxPasses; ++pass) {
        const size_t m = left.size();
        const size_t nz = std::min(maxZones, m / minChunk);
        if (nz < 2) break;
        // Borders at equal counts of the whole round, shifted in pass p by the fraction f(p) of a
        // zone, f = 0, 1/2, 1/4, 3/4, 1/8, ... (the van der Corput sequence): the points left
        // over lie near the last borders, which the next ones avoid. (Equal counts of the points
        // left over would put the borders back among them.)
        double shift = 0.0;
        for (unsigned b = unsigned(pass), scale = 2; b != 0; b >>= 1, scale *= 2)
            if (b & 1u) shift += 1.0 / double(scale);
        border.clear();
        const size_t roundSize = hi - lo;
        for (size_t z = 0; z <= nz; ++z) {
            const size_t at = size_t((double(z) + shift) * double(roundSize) / double(nz));
            if (at == 0 || at >= roundSize) continue;
            const uint64_t key = keys[lo + at];
            if (border.empty() || key > border.back()) border.push_back(key);
        }
        // Shifted borders: the keys past the last border and those before the first form one
        // zone. The curve's first and last octants share a face, so that zone is compact, and a
        // pass removes the border between the ends of the curve, which contiguous ranges alone
        // never would (its points were postponed in every pass).
        const bool wrap = shift > 0.0 && border.size() >= 2;
        const size_t ranges = border.size() + 1;
        const size_t zones = wrap ? border.size() : ranges;
        ParallelFor(threads, hi, [&](size_t v0, size_t v1) {
            for (size_t v = v0; v < v1; ++v) {
                const size_t z = size_t(std::upper_bound(border.begin(), border.end(), keys[v]) -
                                        border.begin());
                zone_[v] = uint8_t(wrap && z == border.size() ? 0 : z);
            }
        });
        chunkStart.assign(ranges + 1, m);
        chunkStart[0] = 0;
        for (size_t z = 1; z < ranges; ++z)
            chunkStart[z] =
                size_t(std::lower_bound(left.begin(), left.end(), border[z - 1],
                                        [&](uint32_t pi, uint64_t key) { return keys[pi] < key; }) -
                       left.begin());
        zonePoints.resize(zones);
        for (size_t z = 0; z < zones; ++z)
            zonePoints[z] =
                std::span(left).subspan(chunkStart[z], chunkStart[z + 1] - chunkStart[z]);
        if (wrap) {
            // Zone 0: the last range, then the first (the curve goes on from its end to its
            // start).
            wrapped.assign(left.begin() + ptrdiff_t(chunkStart[ranges - 1]), left.end());
            wrapped.insert(wrapped.end(), left.begin(), left.begin() + ptrdiff_t(chunkStart[1]));
            zonePoints[0] = wrapped;
        }
        if (par_.size() < zones) par_.resize(zones);
        // Starting tetrahedra, found on this thread: where the zone's middle point lies, or an
        // owned tetrahedron near it; none (the zone waits for the next pass) if there is none.
        for (size_t z = 0; z < zones; ++z) {
            Worker& w = par_[z];
            w.last = kNoTet;
            if (zonePoints[z].empty()) continue;
            const uint32_t mid = zonePoints[z][zonePoints[z].size() / 2];
            const uint32_t t = Locate(seq_.last, P(mid), seq_);
            std::vector<uint32_t> near = {t};
            for (size_t k = 0; k < near.size() && k < 64; ++k) {
                if (!IsInfinite(near[k]) && Owned(near[k], uint8_t(z))) {
                    w.last = near[k];
                    break;
                }
                for (int i = 0; i < 4; ++i) near.push_back(tn_[near[k]][i] >> 2);
            }
        }

        const int nThreads = int(std::min<size_t>(size_t(threads), zones));
        PhaseTimer passTimer(stats.passPhase);
        std::atomic<size_t> nextZone{0};
        std::exception_ptr failure;
        std::mutex failureMutex;
        std::vector<double> threadCpu(size_t(nThreads), 0.0);
        auto work = [&](int thread) {
            const double cpu0 = ThreadCpuSeconds();
            try {
                for (size_t z; (z = nextZone.fetch_add(1)) < zones;)
                    RunZone(uint8_t(z), par_[z], zonePoints[z]);
            } catch (...) {
                std::lock_guard lock(failureMutex);
                failure = std::current_exception();
                nextZone.store(zones);
            }
            threadCpu[size_t(thread)] = ThreadCpuSeconds() - cpu0;
        };
        RunParts(nThreads, work);  // work catches what it throws
        passTimer.Stop();
        if (failure) std::rethrow_exception(failure);
        for (double c : threadCpu) stats.passCpuSeconds += c;
        stats.passCriticalSeconds += *std::max_element(threadCpu.begin(), threadCpu.end());

        next.clear();
        size_t done = 0;
        for (size_t z = 0; z < zones; ++z) {
            Worker& w = par_[z];
            next.insert(next.end(), w.postponed.begin(), w.postponed.end());
            nDuplicates += w.nDuplicates;
            done += w.nDone;
            stats.hashLinked += w.nHashLinked;
            w.nHashLinked = 0;
            if (w.nDone > 0) seq_.last = w.last;
        }
        stats.passes++;
        stats.parallelInserted += done;
        stats.postponed += next.size();
        left.swap(next);
        // A pass that inserts under a tenth of its points (tuning.minPassShare): the points left
        // are those whose cavity or walk leaves every zone; they go to one thread.
        if (done == 0 || double(done) < tuning.minPassShare * double(m)) break;
    }
    // Unused slots back to the free lists, the array shrinks to what was taken, and the free
    // slots go to the sequential builder.
    for (Worker& w : par_) {
        for (uint32_t s = w.blockNext; s < w.blockEnd; ++s) {
            tv_[s][0] = kDead;
            w.free.push_back(s);
        }
        w.blockNext = w.blockEnd = 0;
    }
    const size_t top = std::min(top_.load(), limit_);
    tv_.resize(top);
    tn_.resize(top);
    for (Worker& w : par_) {
        seq_.free.insert(seq_.free.end(), w.free.begin(), w.free.end());
        w.free.clear();
    }
    stats.sequentialTail += left.size();
    for (uint32_t pi : left) Insert(pi);
}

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
    const int parts = std::min(detail::PartsFor(threads, nt), 16);
    auto partBegin = [&](int c) { return detail::PartBegin(nt, c, parts); };
    // 1. Rotate, count.
    std::vector<std::vector<uint32_t>> count(static_cast<size_t>(parts));
    RunParts(parts, [&](int c) {
        std::vector<uint32_t>& cnt = count[size_t(c)];
        detail::AssignHuge(cnt, nVertices, 0u);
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
    std::vector<uint32_t> bucketEnd = detail::HugeVector<uint32_t>(nVertices);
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
    std::vector<Quad> sorted = detail::HugeVector<Quad>(nFinite, Quad{}, threads);
    RunParts(parts, [&](int c) {
        std::vector<uint32_t>& next = count[size_t(c)];
        for (size_t t = partBegin(c), end = partBegin(c + 1); t < end; ++t) {
            const Quad& v = tv_[t];
            if (v[0] != kDead) sorted[next[v[0]]++] = {uint32_t(t), v[1], v[2], v[3]};
        }
    });
    count = {};
    // 4. Sort each bucket; new ids.
    std::vector<uint32_t> newId = detail::HugeVector<uint32_t>(nt, kNoTet, threads);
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

}  // namespace

namespace {

Result<Tetrahedralization> Build(std::span<const Vec3d> points, const DelaunayOptions& options,
                                 const detail::DelaunayTuning& tuning,
                                 detail::DelaunayStats& stats) {
    const size_t n = points.size();
    PhaseTimer orderTimer(stats.order);
    // Validate: the predicates are exact only inside their coordinate range (predicates.h).
    if (n > kMaxPoints) {
        return MakeError("Delaunay3D", std::to_string(n) + " points exceed the limit of " +
                                           std::to_string(kMaxPoints));
    }
    int threads = options.threads;
    if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::min(threads, 64);
    // Parallel rounds need the BRIO rounds and the Hilbert keys.
    const bool parallel = threads > 1 && options.spatialSort;
    // Threads for the work that is not insertion (with the parallel rounds only).
    const int helpers = parallel ? threads : 1;
    {
        // The first bad point of each part, then of all (the error names the first).
        const int parts = detail::PartsFor(helpers, n);
        std::vector<size_t> firstBad(static_cast<size_t>(parts), n);
        RunParts(parts, [&](int c) {
            for (size_t i = detail::PartBegin(n, c, parts), e = detail::PartBegin(n, c + 1, parts);
                 i < e && firstBad[size_t(c)] == n; ++i)
                for (int k = 0; k < 3; ++k)
                    if (!PredicateCoordinateOk(points[i][k])) firstBad[size_t(c)] = i;
        });
        const size_t i = *std::min_element(firstBad.begin(), firstBad.end());
        if (i < n) {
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
    }
    if (n < 4) {
        return MakeError("Delaunay3D",
                         "degenerate input: fewer than four points (" + std::to_string(n) + ")");
    }

    std::vector<uint32_t> order;
    std::vector<uint64_t> keys;
    if (options.spatialSort) {
        order = SpatialOrder(points, true, 0, parallel ? &keys : nullptr, helpers);
    } else {
        detail::AssignHuge(order, n);
        for (size_t i = 0; i < n; ++i) order[i] = uint32_t(i);
    }

    std::vector<Vec3d> sorted = detail::HugeVector<Vec3d>(n, Vec3d(0.0), helpers);
    ParallelFor(helpers, n, [&](size_t k0, size_t k1) {
        for (size_t k = k0; k < k1; ++k) sorted[k] = points[order[k]];
    });
    Builder builder(std::move(sorted), helpers);
    detail::AssignHuge(builder.rep, n, 0u, helpers);
    ParallelFor(helpers, n, [&](size_t k0, size_t k1) {
        for (size_t k = k0; k < k1; ++k) builder.rep[k] = uint32_t(k);
    });
    std::vector<uint8_t> used = detail::HugeVector<uint8_t>(n, 0);
    std::string why;
    if (!builder.Init(why, used)) return MakeError("Delaunay3D", why);
    orderTimer.Stop();
    PhaseTimer insertTimer(stats.insert);

    // Insert (section 3: Bowyer-Watson), in spatial order: the first rounds on this thread, the
    // later ones in parallel when asked.
    if (parallel) {
        const std::vector<size_t> rounds = BrioRoundStarts(n);
        for (size_t r = 0; r + 1 < rounds.size(); ++r) {
            const size_t lo = rounds[r], hi = rounds[r + 1];
            if (lo >= tuning.parallelFrom && hi - lo >= 2 * tuning.minChunk) {
                builder.InsertParallel(lo, hi, used, keys, threads, tuning, stats);
            } else {
                for (size_t k = lo; k < hi; ++k)
                    if (!used[k]) builder.Insert(uint32_t(k));
            }
        }
    } else {
        for (uint32_t k = 0; k < n; ++k)
            if (!used[k]) builder.Insert(k);
    }
    Release(keys);
    Release(used);
    stats.hashLinked += builder.SequentialHashLinked();
    insertTimer.Stop();
    PhaseTimer finishTimer(stats.finish);

    // Duplicates: the kept copy of a point is the one inserted first, which in parallel rounds
    // depends on timing; the tetrahedra take the first position of the group instead.
    const std::vector<uint32_t>& rep = builder.rep;  // by insertion position
    std::vector<uint32_t> group;                     // position -> first position of its group
    if (builder.nDuplicates > 0) {
        detail::AssignHuge(group, n);
        for (size_t k = 0; k < n; ++k) group[k] = uint32_t(k);
        for (size_t k = 0; k < n; ++k) group[rep[k]] = std::min(group[rep[k]], uint32_t(k));
        for (size_t k = 0; k < n; ++k) group[k] = group[rep[k]];
    }
    // Back to input indices; duplicates to the smallest input index of their group.
    std::vector<uint32_t> canon =
        detail::HugeVector<uint32_t>(n);  // first position of a group -> input index
    ParallelFor(helpers, n, [&](size_t k0, size_t k1) {
        std::copy(order.begin() + ptrdiff_t(k0), order.begin() + ptrdiff_t(k1),
                  canon.begin() + ptrdiff_t(k0));
    });
    if (!group.empty())
        for (size_t k = 0; k < n; ++k) canon[group[k]] = std::min(canon[group[k]], order[k]);
    Tetrahedralization out;
    detail::AssignHuge(out.representative, n);
    ParallelFor(helpers, n, [&](size_t k0, size_t k1) {
        for (size_t k = k0; k < k1; ++k)
            out.representative[order[k]] = canon[group.empty() ? k : group[k]];
    });
    Release(builder.rep);
    Release(order);
    builder.Finish(out, group.empty() ? nullptr : &group, canon, helpers);
    out.nDuplicates = builder.nDuplicates;
    finishTimer.Stop();
    return out;
}

}  // namespace

Result<Tetrahedralization> Delaunay3D(std::span<const Vec3d> points,
                                      const DelaunayOptions& options) {
    return detail::Delaunay3DTuned(points, options, detail::DelaunayTuning{});
}

Result<Tetrahedralization> detail::Delaunay3DTuned(std::span<const Vec3d> points,
                                                   const DelaunayOptions& options,
                                                   const DelaunayTuning& tuning,
                                                   DelaunayStats* stats) {
    // About 300 bytes per point at the peak; a failed allocation is an error, not a crash.
    DelaunayStats ignored;
    try {
        return Build(points, options, tuning, stats ? *stats : ignored);
    } catch (const std::bad_alloc&) {
        return MakeError("Delaunay3D",
                         "out of memory for " + std::to_string(points.size()) + " points");
    }
}

}  // namespace sphocc
