// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Validating speed run of sphere-set generation (paper section 3) on the meshes of --data DIR
// (default $SPHOCC_DATA; none when unset): per-stage times on one thread, and the GSSA ratio and
// line Jaccard and miss rate (per connected component too, for a mesh of several)
// (mesh hits that miss every sphere) of the sets cut at 1000, 450, 250, 100, 64, 25 and 10 spheres.
//   spheres_bench [--data DIR] [--area A] [--distance D] [--samples S] [--seed N] [--threads T]
//                 [--lines L] [--protrusion P] [--calibrate 0|1] [--refine 0|1] [--json FILE]
//                 [--merge-repeat N] [MESH...]
// --merge-repeat N: the merge alone again N times on the same initial spheres (each checked to
// give the same tree), its smallest and median CPU time: a steadier figure on a loaded machine.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <tbb/global_control.h>
#include <vector>

#include <sphocc/core/log.h>
#include <sphocc/core/timer.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/spheres/generate.h>
#include <sphocc/spheres/gssa.h>

using namespace sphocc;

// Coverage gaps: the fraction of the lines that hit the mesh and miss every sphere.
static double MissRate(const GssaResult& r) {
    return r.nMesh > 0 ? double(r.nMesh - r.nBoth) / double(r.nMesh) : 0.0;
}

// Whether two merge trees hold the same merges, bit for bit.
static bool SameMerges(const MergeTree& a, const MergeTree& b) {
    auto same = [](const SphereD& x, const SphereD& y) {
        return std::memcmp(&x, &y, sizeof(SphereD)) == 0;
    };
    if (a.Merges().size() != b.Merges().size()) return false;
    for (size_t k = 0; k < a.Merges().size(); ++k) {
        const auto &p = a.Merges()[k], &q = b.Merges()[k];
        if (p.a != q.a || p.b != q.b || p.distance != q.distance || !same(p.result, q.result))
            return false;
    }
    return true;
}

int main(int argc, char** argv) {
    const char* env = std::getenv("SPHOCC_DATA");  // the development meshes, when given
    std::filesystem::path data = env ? env : "";
    std::vector<std::string> meshes;
    SphereGenParams params;
    int threads = 1;
    size_t nLines = 200000;
    std::string jsonOut;
    int mergeRepeat = 0;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto next = [&]() -> const char* {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "missing value after %s\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--help" || a == "-h") {
            std::printf(
                "usage: spheres_bench [--data DIR] [--area min|sum|union|hull|fit|exact]\n"
                "       [--distance d1|d2|cover] [--samples S] [--seed N] [--threads T] [--lines "
                "L]\n"
                "       [--protrusion P] [--calibrate 0|1] [--refine 0|1] [--adaptive 0|1]\n"
                "       [--json FILE] [--merge-repeat N] [MESH...]\n"
                "Generates sphere sets (1000, 450, 250, 100, 64, 25, 10) from each mesh (default: "
                "the\n"
                "OFF meshes in --data, default $SPHOCC_DATA) and prints per-stage CPU times, GSSA "
                "ratio, line\n"
                "Jaccard and miss rate (mesh hits missing every sphere) on L random lines.\n"
                "--merge-repeat N: runs the merge alone N more times on the same initial spheres\n"
                "(checked to give the same tree) and prints its smallest and median CPU time.\n");
            return 0;
        }
        if (a == "--data")
            data = next();
        else if (a == "--area") {
            if (!ParseAreaEstimator(next(), &params.area)) return 2;
        } else if (a == "--distance") {
            if (!ParseMergeDistance(next(), &params.distance)) return 2;
        } else if (a == "--samples")
            params.nSamples = std::strtoull(next(), nullptr, 10);
        else if (a == "--seed")
            params.seed = std::strtoull(next(), nullptr, 10);
        else if (a == "--threads")
            threads = std::atoi(next());
        else if (a == "--lines")
            nLines = std::strtoull(next(), nullptr, 10);
        else if (a == "--protrusion")
            params.protrusion = std::atof(next());
        else if (a == "--calibrate")
            params.calibrate = std::atoi(next()) != 0;
        else if (a == "--refine")
            params.refine = std::atoi(next()) != 0;
        else if (a == "--adaptive")
            params.adaptiveSampling = std::atoi(next()) != 0;
        else if (a == "--json")
            jsonOut = next();
        else if (a == "--merge-repeat")
            mergeRepeat = std::atoi(next());
        else if (a.size() > 1 && a[0] == '-') {
            std::fprintf(stderr, "spheres_bench: unknown option %s (see --help)\n", a.c_str());
            return 2;
        } else
            meshes.push_back(a);
    }
    if (meshes.empty()) {
        for (const char* m : {"knot1", "fandisk", "cow", "bull", "bunny00"}) {
            auto p = data / (std::string(m) + ".off");
            if (std::filesystem::exists(p)) meshes.push_back(p.string());
        }
    }
    if (meshes.empty()) {
        std::printf("spheres_bench: no meshes (looked in %s); nothing to do\n", data.c_str());
        return 0;
    }
    SetLogLevel(LogLevel::Warning);
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    std::printf("# spheres_bench: compiler %s, %d thread(s), area %s, distance %s, lines %zu\n",
                __VERSION__, threads, ToString(params.area), ToString(params.distance), nLines);
    std::printf("# tree refinement (RefineTree) %s, adaptive sampling %s\n",
                params.refine ? "on" : "off", params.adaptiveSampling ? "on" : "off");
    nlohmann::json all = nlohmann::json::array();
    const size_t counts[] = {1000, 450, 250, 100, 64, 25, 10};
    for (const std::string& path : meshes) {
        Timer load;
        auto mesh = LoadMesh(path);
        if (!mesh) {
            std::fprintf(stderr, "%s\n", mesh.error().Message().c_str());
            continue;
        }
        double tLoad = load.Seconds();
        if (mesh->name.empty()) mesh->name = std::filesystem::path(path).filename().string();
        double cpu0 = ProcessCpuSeconds();
        auto gen = GenerateSpheres(*mesh, params);
        double cpu = ProcessCpuSeconds() - cpu0;
        if (!gen) {
            std::fprintf(stderr, "%s\n", gen.error().Message().c_str());
            continue;
        }
        Timer cut;
        auto s100 = gen->tree.Cut(100);
        double tCut = cut.Seconds();
        const SphereGenStats& st = gen->stats;
        std::printf(
            "\n## %s: %zu triangles, %zu samples, %zu tets (%zu on hull), %zu pass the "
            "normal test, filtered: %zu non-finite, %zu outside box, %zu protruding, "
            "%zu outside; %zu initial spheres\n",
            std::filesystem::path(path).filename().c_str(), st.nTriangles, st.nSamples, st.nTets,
            st.nHullTets, st.nNormalTest, st.nNonFinite, st.nOutsideBox, st.nProtruding,
            st.nOutside, st.nInitial);
        std::printf(
            "time (s): load %.3f prepare %.3f sample %.3f delaunay %.3f filter %.3f merge "
            "%.3f refine %.3f calibrate %.3f | pipeline %.3f (+ load = %.3f), process CPU %.3f, "
            "cut(100) %.4f\n",
            tLoad, st.tPrepare, st.tSample, st.tDelaunay, st.tFilter, st.tMerge, st.tRefine,
            st.tCalibrate, st.tTotal, st.tTotal + tLoad, cpu, tCut);
        std::printf(
            "process CPU (s): prepare %.3f sample %.3f delaunay %.3f filter %.3f merge %.3f "
            "refine %.3f calibrate %.3f | pipeline %.3f\n",
            st.cpuPrepare, st.cpuSample, st.cpuDelaunay, st.cpuFilter, st.cpuMerge, st.cpuRefine,
            st.cpuCalibrate, cpu);
        if (mergeRepeat > 0 && !params.refine) {
            std::vector<double> times;
            bool same = true;
            for (int k = 0; k < mergeRepeat; ++k) {
                double t0 = ProcessCpuSeconds();
                MergeTree again = GreedyMerge(gen->tree.Initial(), params.distance, params.area);
                times.push_back(ProcessCpuSeconds() - t0);
                same = same && SameMerges(again, gen->tree);
            }
            std::sort(times.begin(), times.end());
            std::printf("merge again x%d: CPU min %.4f median %.4f (s), %s tree\n", mergeRepeat,
                        times.front(), times[times.size() / 2], same ? "the same" : "ANOTHER");
            if (!same) return 1;
        }
        if (params.refine) {
            std::printf(
                "refine: %zu rungs (%zu rejected), %zu nodes moved, %zu put back, %zu "
                "moves\n",
                st.refine.rungs, st.refine.rungsRejected, st.refine.nodesMoved,
                st.refine.nodesReverted, st.refine.moves);
        }
        auto meter = GssaMeter::Build(*mesh, nLines, 12345, /*perComponent=*/true);
        if (!meter) return 1;
        nlohmann::json rec = {{"mesh", std::filesystem::path(path).stem().string()},
                              {"triangles", st.nTriangles},
                              {"initial", st.nInitial},
                              {"time_load", tLoad},
                              {"time_pipeline", st.tTotal},
                              {"time_delaunay", st.tDelaunay},
                              {"time_filter", st.tFilter},
                              {"time_merge", st.tMerge},
                              {"cpu_pipeline", cpu},
                              {"cpu_delaunay", st.cpuDelaunay},
                              {"cpu_filter", st.cpuFilter},
                              {"cpu_merge", st.cpuMerge},
                              {"cpu_refine", st.cpuRefine}};
        GssaResult r0 = meter->Measure(gen->tree.Cut(gen->tree.InitialCount()));
        std::printf(
            "| count | GSSA ratio | Jaccard | miss rate | cut + calibrate (s) |\n"
            "|---|---|---|---|---|\n| %zu (initial) | %.3f | %.3f | %.4f | - |\n",
            st.nInitial, r0.ratio, r0.jaccard, MissRate(r0));
        for (size_t n : counts) {
            if (n > gen->tree.InitialCount()) continue;
            double cpuCut = ProcessCpuSeconds();
            std::vector<Sphere> set = gen->Spheres(n);
            cpuCut = ProcessCpuSeconds() - cpuCut;
            GssaResult r = meter->Measure(set);
            std::printf("| %zu | %.3f | %.3f | %.4f | %.3f |\n", n, r.ratio, r.jaccard, MissRate(r),
                        cpuCut);
            if (meter->Components().count > 1) {
                // Per component (docs/sphere-generation.md, "Quality per component").
                for (const ComponentQuality& c : meter->MeasureComponents(set)) {
                    if (c.share < kComponentMinShare) continue;
                    std::printf(
                        "|   component %zu (%zu triangles, share %.3f) | | %.3f | %.4f | %s |\n",
                        c.component, c.triangles, c.share, c.jaccard, c.missRate,
                        ComponentMissed(c) ? "missed" : "");
                    rec["components"][std::to_string(n)].push_back({{"component", c.component},
                                                                    {"share", c.share},
                                                                    {"jaccard", c.jaccard},
                                                                    {"miss_rate", c.missRate}});
                }
            }
            rec["ratio"][std::to_string(n)] = r.ratio;
            rec["jaccard"][std::to_string(n)] = r.jaccard;
            rec["miss_rate"][std::to_string(n)] = MissRate(r);
            rec["cpu_cut"][std::to_string(n)] = cpuCut;
        }
        all.push_back(rec);
        std::fflush(stdout);
    }
    if (!jsonOut.empty()) std::ofstream(jsonOut) << all.dump(2) << "\n";
    return 0;
}
