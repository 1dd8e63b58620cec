// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The Bowyer-Watson builder's state, shared by its files (internal, not installed): the
// sequential insertion (delaunay_insert.cpp), the parallel passes (delaunay_parallel.cpp), the
// canonical output order (delaunay_canonical.cpp) and the driver (delaunay.cpp).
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
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <sphocc/core/timer.h>
#include <sphocc/delaunay/delaunay.h>
#include <sphocc/delaunay/delaunay_internal.h>
#include <sphocc/delaunay/huge_pages.h>
#include <sphocc/math/vec.h>

// Hidden symbols: the builder is internal to this module, and a symbol that cannot be interposed
// lets the compiler inline its members (the conflict tests in the cavity loop) across their
// definitions as in one file's anonymous namespace (position-independent code otherwise assumes
// interposition and keeps every call).
#pragma GCC visibility push(hidden)
namespace sphocc::detail::delaunay {

using Quad = std::array<uint32_t, 4>;

constexpr uint32_t kInf = 0x7fffffffu;   // the infinite vertex
constexpr uint32_t kDead = 0x7ffffffeu;  // vertex 0 of a tetrahedron on the free list
// During one insertion, the top bit of vertex word 0 marks a tetrahedron in the cavity and that of
// word 1 one tested and found outside: the flags live in the cache line the in-sphere test reads
// anyway. Both are clear between insertions.
constexpr uint32_t kFlag = 0x80000000u;
constexpr uint32_t kIdMask = 0x7fffffffu;

template <typename T>
void Release(std::vector<T>& v) {
    std::vector<T>().swap(v);
}

// Adds the wall and process CPU time from its construction to Stop() to a DelaunayStats phase.
class PhaseTimer {
  public:
    explicit PhaseTimer(DelaunayStats::Phase& phase) : phase_(phase), cpu0_(ProcessCpuSeconds()) {}
    void Stop() {
        phase_.wall += wall_.Seconds();
        phase_.cpu += ProcessCpuSeconds() - cpu0_;
    }

  private:
    DelaunayStats::Phase& phase_;
    Timer wall_;
    double cpu0_;
};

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

// One parallel pass's zones (delaunay_parallel.cpp).
struct PassZones;

class Builder {
  public:
    // `points` in insertion order: vertex ids inside the builder are positions in that order, so
    // that the spatial sort also makes the coordinate accesses local.
    // With threads > 1 the reserved arrays are faulted in on that many threads up front.
    Builder(std::vector<Vec3d> points, int threads) : p_(std::move(points)) {
        AssignHuge(vtag_, p_.size(), uint64_t(0), threads);
        const size_t expected = 7 * p_.size() + 64;  // about 6.5 tets per point, plus slack
        tv_.reserve(expected);
        tn_.reserve(expected);
        // Huge pages: a million points fill ~200 MiB (see huge_pages.h).
        for (std::vector<Quad>* a : {&tv_, &tn_}) {
            AdviseHugePages(a->data(), a->capacity() * sizeof(Quad));
            PrefaultParallel(a->data(), a->capacity() * sizeof(Quad), threads);
        }
    }

    // Builds the first tetrahedron from four non-coplanar points and its four infinite
    // neighbours. Returns false when no such four points exist (error text in `why`).
    bool Init(std::string& why, std::vector<uint8_t>& used);
    void Insert(uint32_t pi) {
        if (InsertT<false>(pi, seq_, 0) == Outcome::kDuplicate) ++nDuplicates;
    }
    // Inserts the points of positions [lo, hi) not yet `used` (one BRIO round, ascending Hilbert
    // keys `keys`) with `threads` threads (delaunay_parallel.cpp).
    void InsertParallel(size_t lo, size_t hi, const std::vector<uint8_t>& used,
                        const std::vector<uint64_t>& keys, int threads,
                        const DelaunayTuning& tuning, DelaunayStats& stats);
    // Output arrays in canonical order (delaunay_canonical.cpp); `group` (or null: the identity)
    // maps each vertex to the first position of its duplicate group, `canon` such a first
    // position to an input index.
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
    // delaunay_insert.cpp: one insertion, the walks, the conflict tests, the linking.
    template <bool kPar>
    Outcome InsertT(uint32_t pi, Worker& w, uint8_t zone);
    uint32_t Locate(uint32_t start, const Vec3d& q, Worker& w);
    uint32_t LocateOwned(uint32_t start, const Vec3d& q, Worker& w, uint8_t zone);
    template <bool kOwned>
    uint32_t Walk(uint32_t start, const Vec3d& q, Worker& w, uint8_t zone);
    uint32_t LocateBruteForce(const Vec3d& q);
    bool ConflictFinite(uint32_t t, const Vec3d& q) const;
    bool Conflict(uint32_t t, const Vec3d& q) const;
    bool LinkLocal(Worker& w, uint32_t pi);
    void LinkHash(Worker& w);

    // delaunay_parallel.cpp: the zones' allocation and passes.
    bool Reserve(Worker& w, size_t extra);
    void RunZone(uint8_t zone, Worker& w, std::span<const uint32_t> points);
    void BeginParallelRound(size_t hi, size_t nLeft, size_t maxZones, size_t blockSize,
                            size_t slotsPerPoint);
    void AssignZones(const PassZones& zones, size_t hi, const std::vector<uint64_t>& keys,
                     int threads);
    void FindZoneStarts(const PassZones& zones);
    void RunPass(const PassZones& zones, int threads, DelaunayStats& stats);
    size_t CollectPass(size_t nZones, std::vector<uint32_t>& next, DelaunayStats& stats);
    void EndParallelRound();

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

}  // namespace sphocc::detail::delaunay
#pragma GCC visibility pop
