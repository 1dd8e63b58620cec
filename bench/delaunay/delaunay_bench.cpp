// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Delaunay3D speed and peak memory on uniform random points and mesh surface samples, optionally
// against CGAL's Delaunay_triangulation_3 (single thread) on the same points.
//
//   delaunay_bench [--sizes 10000,100000,1000000] [--data DIR] [--no-cgal] [--repeat K]
//                  [--cases uniform,grid,cubefaces,fibsphere,bunny00,knot1] [--threads T,...]
//                  [--parallel-from N] [--min-chunk N] [--max-passes P] [--min-pass-share F]
//                  [--zones-per-thread Z]
//
// --threads: Delaunay3D's thread counts to run (0 = all cores), each a row; wall_s and cpu_s (all
// threads) are both reported. The last four set detail::DelaunayTuning's fields of those names.
//
// Each case runs in a forked child so that its peak RSS (getrusage) is its own.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include <sphocc/core/timer.h>
#include <sphocc/delaunay/delaunay.h>
#include <sphocc/delaunay/delaunay_internal.h>
#include <sphocc/math/rng.h>
#include <sphocc/mesh/surface_sampling.h>
#include <sphocc/mesh/triangle_mesh.h>

#ifdef SPHOCC_HAVE_CGAL
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#endif

namespace {

using namespace sphocc;

struct Case {
    std::string name;  // "uniform", "grid" (n^3 lattice), "cubefaces" (a cube's faces on a grid),
                       // "fibsphere" (a Fibonacci sphere)
    std::string mesh;  // a mesh file: its surface samples
    size_t n;
};

std::vector<Vec3d> MakePoints(const Case& c) {
    std::vector<Vec3d> p;
    if (c.name == "grid" || c.name == "cubefaces") {
        // Degenerate inputs: every lattice cube cospherical; the faces coplanar too.
        const int k = c.name == "grid" ? int(std::lround(std::cbrt(double(c.n))))
                                       : int(std::lround(std::sqrt(double(c.n) / 6.0)));
        for (int x = 0; x <= k; ++x)
            for (int y = 0; y <= k; ++y)
                for (int z = 0; z <= k; ++z) {
                    const bool face = x == 0 || x == k || y == 0 || y == k || z == 0 || z == k;
                    if (c.name == "grid" || face) p.push_back(Vec3d(x, y, z));
                }
        return p;
    }
    if (c.name == "fibsphere") {
        // Nearly cospherical: a Fibonacci lattice on the unit sphere in doubles (inexact
        // coordinate differences, determinants at rounding-noise level).
        p.resize(c.n);
        const double golden = M_PI * (3.0 - std::sqrt(5.0));
        for (size_t i = 0; i < c.n; ++i) {
            const double z = 1.0 - 2.0 * (double(i) + 0.5) / double(c.n);
            const double r = std::sqrt(1.0 - z * z);
            p[i] = Vec3d(r * std::cos(golden * double(i)), r * std::sin(golden * double(i)), z);
        }
        return p;
    }
    if (c.mesh.empty()) {
        Rng rng(12345);
        p.resize(c.n);
        for (auto& q : p) q = Vec3d(rng.UniformD(), rng.UniformD(), rng.UniformD());
        return p;
    }
    auto mesh = LoadMesh(c.mesh);
    if (!mesh) {
        std::fprintf(stderr, "%s\n", mesh.error().Message().c_str());
        std::exit(1);
    }
    for (const SurfaceSample& s : SampleSurface(*mesh, c.n, 1)) p.push_back(Vec3d(s.position));
    return p;
}

// User + system CPU seconds of this process: on a shared machine the honest speed measure.
double CpuSeconds() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
           1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

double PeakRssMiB() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return double(ru.ru_maxrss) / 1024.0;
}

// Runs in the child: one library (0 = sphocc, 1 = CGAL), prints one table row.
detail::DelaunayTuning gTuning;  // --parallel-from ... --zones-per-thread

void RunCase(const Case& c, int lib, int repeat, int threads) {
    const std::vector<Vec3d> p = MakePoints(c);
    const double rssPoints = PeakRssMiB();
    double best = 1e30, bestCpu = 1e30;
    size_t nTets = 0;
    detail::DelaunayStats stats;
    for (int r = 0; r < repeat; ++r) {
        Timer timer;
        double cpu0 = CpuSeconds();
        if (lib == 0) {
            stats = {};
            auto d = detail::Delaunay3DTuned(p, {.threads = threads}, gTuning, &stats);
            if (!d) {
                std::fprintf(stderr, "%s\n", d.error().Message().c_str());
                std::exit(1);
            }
            nTets = d->tets.size();
        } else {
#ifdef SPHOCC_HAVE_CGAL
            using K = CGAL::Exact_predicates_inexact_constructions_kernel;
            std::vector<K::Point_3> cp;
            cp.reserve(p.size());
            for (const Vec3d& q : p) cp.emplace_back(q.x, q.y, q.z);
            timer.Reset();  // CGAL's input conversion is not counted
            cpu0 = CpuSeconds();
            CGAL::Delaunay_triangulation_3<K> dt(cp.begin(), cp.end());
            nTets = dt.number_of_finite_cells();
#endif
        }
        best = std::min(best, timer.Seconds());
        bestCpu = std::min(bestCpu, CpuSeconds() - cpu0);
    }
    std::printf("%-8s %-14s %9zu %7d %10zu %9.3f %9.3f %9.0f %9.0f\n", lib == 0 ? "sphocc" : "CGAL",
                c.name.c_str(), p.size(), lib == 0 ? threads : 1, nTets, best, bestCpu,
                PeakRssMiB(), PeakRssMiB() - rssPoints);
    if (lib == 0 && threads != 1) {
        // The passes' critical path: the sum over the passes of the busiest thread's CPU time,
        // i.e. what the passes would take on dedicated cores (shared caches not modelled).
        std::printf(
            "#   in parallel passes %zu of %zu points, %zu rolled back and retried, %zu "
            "passes, %zu left to one thread; passes %.3f s CPU, critical path %.3f s; %zu "
            "insertions linked by hash\n",
            stats.parallelInserted, p.size(), stats.postponed, stats.passes, stats.sequentialTail,
            stats.passCpuSeconds, stats.passCriticalSeconds, stats.hashLinked);
    }
    if (lib == 0) {
        // Phases (wall / CPU of all threads, seconds; of the last repetition).
        std::printf(
            "#   phases wall/cpu s: order %.3f/%.3f, insert %.3f/%.3f (passes %.3f/%.3f), "
            "finish %.3f/%.3f\n",
            stats.order.wall, stats.order.cpu, stats.insert.wall, stats.insert.cpu,
            stats.passPhase.wall, stats.passPhase.cpu, stats.finish.wall, stats.finish.cpu);
    }
    std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<size_t> sizes = {10000, 100000, 1000000};
    const char* env = std::getenv("SPHOCC_DATA");  // the development meshes, when given
    std::string data = env ? env : "";
    bool cgal = true;
    int repeat = 3;
    std::string only;  // comma-separated case names; empty: all
    std::vector<int> threadCounts = {1};
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--sizes" && i + 1 < argc) {
            sizes.clear();
            for (char* s = std::strtok(argv[++i], ","); s; s = std::strtok(nullptr, ","))
                sizes.push_back(size_t(std::strtoull(s, nullptr, 10)));
        } else if (a == "--data" && i + 1 < argc) {
            data = argv[++i];
        } else if (a == "--cases" && i + 1 < argc) {
            only = "," + std::string(argv[++i]) + ",";
        } else if (a == "--threads" && i + 1 < argc) {
            threadCounts.clear();
            for (char* s = std::strtok(argv[++i], ","); s; s = std::strtok(nullptr, ","))
                threadCounts.push_back(std::atoi(s));
        } else if (a == "--parallel-from" && i + 1 < argc) {
            gTuning.parallelFrom = size_t(std::strtoull(argv[++i], nullptr, 10));
        } else if (a == "--min-chunk" && i + 1 < argc) {
            gTuning.minChunk = size_t(std::strtoull(argv[++i], nullptr, 10));
        } else if (a == "--max-passes" && i + 1 < argc) {
            gTuning.maxPasses = std::atoi(argv[++i]);
        } else if (a == "--min-pass-share" && i + 1 < argc) {
            gTuning.minPassShare = std::atof(argv[++i]);
        } else if (a == "--zones-per-thread" && i + 1 < argc) {
            gTuning.zonesPerThread = std::atoi(argv[++i]);
        } else if (a == "--no-cgal") {
            cgal = false;
        } else if (a == "--repeat" && i + 1 < argc) {
            repeat = std::max(1, std::atoi(argv[++i]));
        } else {
            std::fprintf(stderr,
                         "usage: delaunay_bench [--sizes a,b,c] [--data DIR] [--no-cgal] "
                         "[--repeat K] [--cases a,b] [--threads T,...] [--parallel-from N] "
                         "[--min-chunk N] [--max-passes P] [--min-pass-share F] "
                         "[--zones-per-thread Z]\n");
            return 2;
        }
    }
#ifndef SPHOCC_HAVE_CGAL
    cgal = false;
#endif
    std::vector<Case> cases;
    for (size_t n : sizes) cases.push_back({"uniform", "", n});
    cases.push_back({"grid", "", 27000});
    cases.push_back({"cubefaces", "", 21000});
    cases.push_back({"fibsphere", "", 20000});
    cases.push_back({"fibsphere", "", 100000});
    for (const char* m : {"bunny00", "knot1"}) {
        if (data.empty()) break;  // no --data and no $SPHOCC_DATA: the generated cases only
        const std::string path = data + "/" + m + ".off";
        if (!std::filesystem::exists(path)) {
            std::printf("# %s not found, skipped\n", path.c_str());
            continue;
        }
        for (size_t n : sizes) cases.push_back({m, path, n});
    }
    std::printf(
        "# wall_s, cpu_s (all threads) = best of %d; peak = process peak RSS, delta = peak minus "
        "after making the points; CGAL single thread\n",
        repeat);
    std::printf("%-8s %-14s %9s %7s %10s %9s %9s %9s %9s\n", "library", "points", "n", "threads",
                "tets", "wall_s", "cpu_s", "peakMiB", "deltaMiB");
    std::fflush(stdout);
    for (const Case& c : cases) {
        if (!only.empty() && only.find("," + c.name + ",") == std::string::npos) continue;
        std::vector<std::pair<int, int>> runs;  // (library, threads)
        for (int t : threadCounts) runs.push_back({0, t});
        if (cgal) runs.push_back({1, 1});
        for (const auto& [lib, threads] : runs) {
            const pid_t pid = fork();
            if (pid == 0) {
                RunCase(c, lib, c.n >= 1000000 ? 1 : repeat, threads);
                std::_Exit(0);
            }
            int status = 0;
            waitpid(pid, &status, 0);
            if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
                std::fprintf(stderr, "case %s %zu failed\n", c.name.c_str(), c.n);
                return 1;
            }
        }
    }
    return 0;
}
