// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Parallel insertion of one BRIO round (after Marot, Pellerin, Remacle, "One machine, one minute,
// three billion tetrahedra", 2019): zones of Hilbert keys, one thread per zone, rollback and retry.
#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <time.h>

#include <sphocc/delaunay/delaunay_builder.h>
#include <sphocc/delaunay/parallel.h>

namespace sphocc::detail::delaunay {

// The zones of one pass: contiguous ranges of Hilbert keys, each zone's points in key order.
struct PassZones {
    std::vector<uint64_t> border;    // ascending keys: range z is [border[z-1], border[z])
    bool wrap = false;               // the last range and the first form zone 0
    size_t count = 0;                // zones: border.size() with wrap, else border.size() + 1
    std::vector<size_t> chunkStart;  // range z of the points: left[chunkStart[z], [z + 1])
    std::vector<std::span<const uint32_t>> points;  // each zone's points, in key order
    std::vector<uint32_t> wrapped;  // zone 0's points when it wraps around (two ranges)
};

namespace {

// CPU seconds of the calling thread (for DelaunayStats: on a shared machine wall time includes
// waiting for a core).
double ThreadCpuSeconds() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// The zones of pass `pass` over the points `left` of the round [lo, hi) (ascending keys `keys`),
// at most nz of them. Borders at equal counts of the whole round, shifted in pass p by the
// fraction f(p) of a zone, f = 0, 1/2, 1/4, 3/4, 1/8, ... (the van der Corput sequence): the
// points left over lie near the last borders, which the next ones avoid. (Equal counts of the
// points left over would put the borders back among them.)
void PlanZones(PassZones& zones, int pass, size_t nz, size_t lo, size_t hi,
               const std::vector<uint64_t>& keys, const std::vector<uint32_t>& left) {
    double shift = 0.0;
    for (unsigned b = unsigned(pass), scale = 2; b != 0; b >>= 1, scale *= 2)
        if (b & 1u) shift += 1.0 / double(scale);
    std::vector<uint64_t>& border = zones.border;
    border.clear();
    const size_t roundSize = hi - lo;
    for (size_t z = 0; z <= nz; ++z) {
        const size_t at = size_t((double(z) + shift) * double(roundSize) / double(nz));
        if (at == 0 || at >= roundSize) continue;
        const uint64_t key = keys[lo + at];
        if (border.empty() || key > border.back()) border.push_back(key);
    }
    // Shifted borders: the keys past the last border and those before the first form one zone.
    // The curve's first and last octants share a face, so that zone is compact, and a pass
    // removes the border between the ends of the curve, which contiguous ranges alone never would
    // (its points were postponed in every pass).
    zones.wrap = shift > 0.0 && border.size() >= 2;
    const size_t ranges = border.size() + 1;
    zones.count = zones.wrap ? border.size() : ranges;
    const size_t m = left.size();
    std::vector<size_t>& chunkStart = zones.chunkStart;
    chunkStart.assign(ranges + 1, m);
    chunkStart[0] = 0;
    for (size_t z = 1; z < ranges; ++z)
        chunkStart[z] =
            size_t(std::lower_bound(left.begin(), left.end(), border[z - 1],
                                    [&](uint32_t pi, uint64_t key) { return keys[pi] < key; }) -
                   left.begin());
    zones.points.resize(zones.count);
    for (size_t z = 0; z < zones.count; ++z)
        zones.points[z] = std::span(left).subspan(chunkStart[z], chunkStart[z + 1] - chunkStart[z]);
    if (zones.wrap) {
        // Zone 0: the last range, then the first (the curve goes on from its end to its start).
        zones.wrapped.assign(left.begin() + ptrdiff_t(chunkStart[ranges - 1]), left.end());
        zones.wrapped.insert(zones.wrapped.end(), left.begin(),
                             left.begin() + ptrdiff_t(chunkStart[1]));
        zones.points[0] = zones.wrapped;
    }
}

}  // namespace

// Makes room for `extra` more new tetrahedra than the cavity frees, from the zone's free list and
// block, else a new block of the shared array. False when it is full.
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

// Room for the round's new tetrahedra: the shared array grows once, within its capacity (no
// reallocation while threads run); slots past top_ are unused until the round ends. A zone that
// finds it full postpones its points.
void Builder::BeginParallelRound(size_t hi, size_t nLeft, size_t maxZones, size_t blockSize,
                                 size_t slotsPerPoint) {
    blockSize_ = std::max<size_t>(blockSize, 64);
    zone_.assign(hi, 0xff);
    const size_t size = tv_.size();
    top_.store(size, std::memory_order_relaxed);
    limit_ = std::max(
        size, std::min(tv_.capacity(), size + slotsPerPoint * nLeft + (maxZones + 1) * blockSize_));
    tv_.resize(limit_);
    tn_.resize(limit_);
}

// Every vertex [0, hi) (of this round or an earlier one) belongs to the zone its key falls in.
void Builder::AssignZones(const PassZones& zones, size_t hi, const std::vector<uint64_t>& keys,
                          int threads) {
    const std::vector<uint64_t>& border = zones.border;
    ParallelFor(threads, hi, [&](size_t v0, size_t v1) {
        for (size_t v = v0; v < v1; ++v) {
            const size_t z =
                size_t(std::upper_bound(border.begin(), border.end(), keys[v]) - border.begin());
            zone_[v] = uint8_t(zones.wrap && z == border.size() ? 0 : z);
        }
    });
}

// Starting tetrahedra, found on this thread: where the zone's middle point lies, or an owned
// tetrahedron near it; none (the zone waits for the next pass) if there is none.
void Builder::FindZoneStarts(const PassZones& zones) {
    for (size_t z = 0; z < zones.count; ++z) {
        Worker& w = par_[z];
        w.last = kNoTet;
        if (zones.points[z].empty()) continue;
        const uint32_t mid = zones.points[z][zones.points[z].size() / 2];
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
}

// The zones on min(threads, zones) threads, each taking the next zone left; an exception thrown
// on one ends the pass and is rethrown here.
void Builder::RunPass(const PassZones& zones, int threads, DelaunayStats& stats) {
    const size_t nZones = zones.count;
    const int nThreads = int(std::min<size_t>(size_t(threads), nZones));
    PhaseTimer passTimer(stats.passPhase);
    std::atomic<size_t> nextZone{0};
    std::exception_ptr failure;
    std::mutex failureMutex;
    std::vector<double> threadCpu(size_t(nThreads), 0.0);
    auto work = [&](int thread) {
        const double cpu0 = ThreadCpuSeconds();
        try {
            for (size_t z; (z = nextZone.fetch_add(1)) < nZones;)
                RunZone(uint8_t(z), par_[z], zones.points[z]);
        } catch (...) {
            std::lock_guard lock(failureMutex);
            failure = std::current_exception();
            nextZone.store(nZones);
        }
        threadCpu[size_t(thread)] = ThreadCpuSeconds() - cpu0;
    };
    RunParts(nThreads, work);  // work catches what it throws
    passTimer.Stop();
    if (failure) std::rethrow_exception(failure);
    for (double c : threadCpu) stats.passCpuSeconds += c;
    stats.passCriticalSeconds += *std::max_element(threadCpu.begin(), threadCpu.end());
}

// The zones' postponed points into `next` (zone order) and their counts; returns the points
// inserted (or found duplicate).
size_t Builder::CollectPass(size_t nZones, std::vector<uint32_t>& next, DelaunayStats& stats) {
    next.clear();
    size_t done = 0;
    for (size_t z = 0; z < nZones; ++z) {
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
    return done;
}

// Unused slots back to the free lists, the array shrinks to what was taken, and the free slots go
// to the sequential builder.
void Builder::EndParallelRound() {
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
}

// Each pass splits the points left into zones (PlanZones): contiguous ranges of Hilbert keys with
// about equal numbers of points (with shifted borders the two end ranges form one zone); every
// vertex (of this round or an earlier one) belongs to the zone its key falls in. A zone's thread
// changes only tetrahedra whose four vertices are all in its zone, and reads only those and their
// face neighbours (which have three vertices in its zone). Another thread writes a tetrahedron
// only when three of its vertices are in that thread's zone (its cavity, the outside layer it
// flags and links to), so no tetrahedron is read by one thread while another writes it: no locks,
// no atomics but the slot counter. An insertion whose walk or cavity leaves the zone is rolled
// back and postponed. The zone borders move by half a zone between passes, so points postponed at
// a border lie inside a zone in the next one; what is left after the passes (and points beyond the
// hull: infinite tetrahedra are in no zone) is inserted on one thread. The result is the unique
// Delaunay tetrahedralisation under the symbolic perturbation, whatever the order; Finish sorts
// it.
void Builder::InsertParallel(size_t lo, size_t hi, const std::vector<uint8_t>& used,
                             const std::vector<uint64_t>& keys, int threads,
                             const DelaunayTuning& tuning, DelaunayStats& stats) {
    std::vector<uint32_t> left;
    left.reserve(hi - lo);
    for (size_t k = lo; k < hi; ++k)
        if (!used[k]) left.push_back(uint32_t(k));
    const size_t minChunk = std::max<size_t>(tuning.minChunk, 1);
    const size_t maxZones =
        std::min<size_t>(250, size_t(threads) * size_t(std::max(tuning.zonesPerThread, 1)));
    BeginParallelRound(hi, left.size(), maxZones, tuning.blockSize, tuning.slotsPerPoint);
    PassZones zones;
    std::vector<uint32_t> next;
    for (int pass = 0; pass < tuning.maxPasses; ++pass) {
        const size_t m = left.size();
        const size_t nz = std::min(maxZones, m / minChunk);
        if (nz < 2) break;
        PlanZones(zones, pass, nz, lo, hi, keys, left);
        AssignZones(zones, hi, keys, threads);
        if (par_.size() < zones.count) par_.resize(zones.count);
        FindZoneStarts(zones);
        RunPass(zones, threads, stats);
        const size_t done = CollectPass(zones.count, next, stats);
        left.swap(next);
        // A pass that inserts under a tenth of its points (tuning.minPassShare): the points left
        // are those whose cavity or walk leaves every zone; they go to one thread.
        if (done == 0 || double(done) < tuning.minPassShare * double(m)) break;
    }
    EndParallelRound();
    stats.sequentialTail += left.size();
    for (uint32_t pi : left) Insert(pi);
}

}  // namespace sphocc::detail::delaunay
