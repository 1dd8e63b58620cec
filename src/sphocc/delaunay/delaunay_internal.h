// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Internal knobs of the parallel Delaunay insertion, for tests and benchmarks (not installed).
#pragma once

#include <cstddef>
#include <span>

#include <sphocc/delaunay/delaunay.h>

namespace sphocc::detail {

struct DelaunayTuning {
    // Rounds of the insertion order that start before this many points run on one thread.
    size_t parallelFrom = 10000;
    // Fewest points per zone of a parallel pass; a round with fewer than two zones' worth of
    // points left finishes on one thread.
    size_t minChunk = 1024;
    // Zones per thread in one pass (more zones: smaller ones, more conflicts at their borders).
    int zonesPerThread = 1;
    // Parallel passes per round before the rest is inserted on one thread; a pass that inserts
    // less than minPassShare of its points also ends the round's passes.
    int maxPasses = 6;
    double minPassShare = 0.1;
    // Slots a zone takes from the shared tetrahedron array at a time.
    size_t blockSize = 4096;
    // Room made in the shared array for a parallel round: this many slots per point of the round
    // plus one block per zone (within the reserved capacity). A zone that finds the array full
    // postpones its points; 0 forces that often (a test of that path).
    size_t slotsPerPoint = 8;
};

struct DelaunayStats {
    size_t parallelInserted = 0;  // points inserted (or found duplicate) in parallel passes
    size_t postponed = 0;         // insertions rolled back and retried later
    size_t passes = 0;            // parallel passes
    size_t sequentialTail = 0;    // points of parallel rounds left to one thread
    size_t hashLinked = 0;        // insertions with over 63 cavity boundary vertices (LinkHash)
    // CPU seconds of the parallel passes: all threads together, and the sum over the passes of
    // the busiest thread's (what the passes would take on dedicated cores, load aside).
    double passCpuSeconds = 0.0;
    double passCriticalSeconds = 0.0;
    // Wall and process CPU seconds of the phases (the whole call is their sum): validation, spatial
    // order and the builder's set-up; the insertion (of which `passPhase` in parallel passes); the
    // output (canonical order, renumbering).
    struct Phase {
        double wall = 0.0, cpu = 0.0;
    };
    Phase order, insert, passPhase, finish;
};

Result<Tetrahedralization> Delaunay3DTuned(std::span<const Vec3d> points,
                                           const DelaunayOptions& options,
                                           const DelaunayTuning& tuning,
                                           DelaunayStats* stats = nullptr);

}  // namespace sphocc::detail
