// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// `sphocc spheres`: mesh -> sphere sets of one or more counts cut from one merge tree (paper 3).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include <sphocc/cli/command.h>
#include <sphocc/cli/component_quality.h>
#include <sphocc/core/file.h>
#include <sphocc/core/log.h>
#include <sphocc/core/timer.h>
#include <sphocc/math/rng.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/spheres/generate.h>
#include <sphocc/spheres/gssa.h>
#include <sphocc/spheres/sphere_file.h>

namespace sphocc::cli {
namespace {

struct SpheresOptions {
    std::string mesh;
    std::string counts;
    std::string out;
    long long samples = 0;
    std::string distance = "d2";
    std::string area;
    uint64_t seed = 1;
    std::string stats;
    long long lines = 200000;
    bool noCalibrate = false;
    bool refine = false;
    bool noAdaptiveSampling = false;
    double protrusion = -2;
    int threads = 1;
};

// "1000,250,10" -> {1000, 250, 10}; false on anything but positive integers.
bool ParseCounts(const std::string& text, std::vector<size_t>* out) {
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        if (item.empty() || item.find_first_not_of("0123456789") != std::string::npos) {
            return false;
        }
        if (item.size() > 9) return false;
        size_t n = std::stoul(item);
        if (n == 0) return false;
        out->push_back(n);
    }
    return !out->empty();
}

// out.json + 100 -> out.100.json (any other extension: appended before it the same way).
std::filesystem::path OutputFor(const std::filesystem::path& out, size_t n, bool several) {
    if (!several) return out;
    std::filesystem::path p = out;
    std::string ext = p.has_extension() ? p.extension().string() : std::string(".json");
    p.replace_extension();
    p += "." + std::to_string(n) + ext;
    return p;
}

nlohmann::json StatsJson(const SphereGenStats& st) {
    const OrientationReport& o = st.orientation;
    return {
        {"triangles", st.nTriangles},
        {"mesh_prep",
         {{"welded", o.nWelded},
          {"components", o.nComponents},
          {"boundary_edges", o.nBoundaryEdges},
          {"non_manifold_edges", o.nNonManifoldEdges},
          {"orientation_conflicts", o.nConflicts},
          {"flipped", o.nFlipped},
          {"holes_capped", o.nHoles}}},
        {"samples", st.nSamples},
        {"duplicate_samples", st.nDuplicates},
        {"tetrahedra", st.nTets},
        {"hull_tetrahedra", st.nHullTets},
        {"normal_test_passed", st.nNormalTest},
        {"filtered",
         {{"non_finite", st.nNonFinite},
          {"outside_box", st.nOutsideBox},
          {"protruding", st.nProtruding},
          {"outside_mesh", st.nOutside}}},
        {"initial_spheres", st.nInitial},
        {"time_s",
         {{"prepare", st.tPrepare},
          {"sample", st.tSample},
          {"delaunay", st.tDelaunay},
          {"filter", st.tFilter},
          {"merge", st.tMerge},
          {"refine", st.tRefine},
          {"calibrate", st.tCalibrate},
          {"total", st.tTotal}}},
        {"cpu_s",
         {{"prepare", st.cpuPrepare},
          {"sample", st.cpuSample},
          {"delaunay", st.cpuDelaunay},
          {"filter", st.cpuFilter},
          {"merge", st.cpuMerge},
          {"refine", st.cpuRefine},
          {"calibrate", st.cpuCalibrate},
          {"total", st.cpuTotal}}},
    };
}

int Run(const SpheresOptions& o) {
    std::vector<size_t> counts;
    if (!ParseCounts(o.counts, &counts)) {
        return UsageError("-n: expected positive integers separated by commas, got '" + o.counts +
                          "'");
    }
    SphereGenParams params;
    if (!ParseMergeDistance(o.distance.c_str(), &params.distance)) {
        return UsageError("--distance: expected d1, d2 or cover, got '" + o.distance + "'");
    }
    if (!o.area.empty() && !ParseAreaEstimator(o.area.c_str(), &params.area)) {
        return UsageError("--area: expected min, sum, union, hull, fit or exact, got '" + o.area +
                          "'");
    }
    if (o.lines < 1 || o.lines > 100'000'000) {
        return UsageError("--lines: expected 1 to 100000000, got " + std::to_string(o.lines));
    }
    if (o.samples < 0 || (o.samples > 0 && o.samples < 4) || o.samples > 10'000'000) {
        return UsageError("--samples: expected 4 to 10000000, got " + std::to_string(o.samples));
    }
    if (!(o.protrusion >= -2 && o.protrusion <= 1)) {
        return UsageError("--protrusion: expected a number <= 1");
    }
    params.nSamples = size_t(o.samples);
    params.seed = o.seed;
    params.calibrate = !o.noCalibrate;
    params.refine = o.refine;
    params.adaptiveSampling = !o.noAdaptiveSampling;
    params.threads = o.threads;
    if (o.protrusion > -2) params.protrusion = o.protrusion;
    const bool several = counts.size() > 1;
    std::filesystem::path out = o.out;
    // With several counts the files are named after -o (out.100.json, beside it), and -o itself
    // must still name a file: a device, FIFO or folder there (-o /dev/null) is refused as for one
    // count, instead of writing /dev/null.100.json.
    if (several) {
        if (auto target = ResolveOutputPath(out); !target) return Fail(target.error());
    }
    for (size_t n : counts) {
        if (Status st = CheckWritable(OutputFor(out, n, several)); !st) return Fail(st.error());
    }
    if (!o.stats.empty()) {
        if (Status st = CheckWritable(o.stats); !st) return Fail(st.error());
    }
    std::vector<RolePath> outputs;  // every file -o names (one per count), and --stats
    for (size_t n : counts) {
        outputs.push_back({several ? "-o (count " + std::to_string(n) + ")" : std::string("-o"),
                           OutputFor(out, n, several)});
    }
    outputs.push_back({"--stats", o.stats});
    if (Status st = CheckDistinctPaths({{"the mesh", o.mesh}}, outputs); !st) {
        return Fail(st.error());
    }

    Timer timer;
    auto mesh = LoadMesh(o.mesh);
    if (!mesh) return Fail(mesh.error());
    double tLoad = timer.Seconds();
    if (mesh->name.empty()) mesh->name = std::filesystem::path(o.mesh).filename().string();
    auto gen = GenerateSpheres(*mesh, params);
    if (!gen) return Fail(gen.error());
    const MergeTree& tree = gen->tree;
    LogInfo("%s: %zu triangles -> %zu samples -> %zu tetrahedra -> %zu initial spheres (%.2f s)",
            mesh->name.c_str(), gen->stats.nTriangles, gen->stats.nSamples, gen->stats.nTets,
            gen->stats.nInitial, gen->stats.tTotal);

    // Quality on lines independent of the calibration lines.
    Timer tMeasure;
    auto meter = GssaMeter::Build(*mesh, size_t(o.lines), HashCombine(o.seed, 0x9551ull),
                                  /*perComponent=*/true);
    if (!meter) return Fail(meter.error());

    nlohmann::json stats = StatsJson(gen->stats);
    stats["mesh"] = mesh->name;
    stats["time_s"]["load"] = tLoad;
    stats["gssa_lines"] = o.lines;
    stats["gssa_p_mesh"] = meter->MeshProbability();
    nlohmann::json perCount = nlohmann::json::array();
    nlohmann::json parameters = {
        {"samples", gen->stats.nSamples},  {"distance", ToString(params.distance)},
        {"area", ToString(params.area)},   {"seed", params.seed},
        {"protrusion", params.protrusion}, {"calibrated", params.calibrate},
        {"refined", params.refine},        {"adaptive_sampling", params.adaptiveSampling}};
    // Every sphere file and the stats are staged and renamed into place together at the end:
    // a failed write or an interruption leaves all of them as they were.
    StagedOutputs staged;
    std::vector<std::string> wrote;  // the per-file lines, printed once every output is in place
    for (size_t n : counts) {
        size_t nGot = std::min(n, tree.InitialCount());
        if (n > tree.InitialCount()) {
            LogWarning(
                "%s: only %zu initial spheres, fewer than the %zu asked for; writing all "
                "of them",
                mesh->name.c_str(), tree.InitialCount(), n);
        }
        double factor = 1;
        std::vector<Sphere> spheres = gen->Spheres(nGot, &factor);
        GssaResult q = meter->Measure(spheres);
        nlohmann::json c = {{"requested", n},          {"spheres", spheres.size()},
                            {"radius_factor", factor}, {"gssa_ratio", q.ratio},
                            {"jaccard", q.jaccard},    {"p_spheres", q.pSpheres}};
        if (q.jaccard < kLowJaccard) {
            // One line naming the object, the figure and a count of the same tree that
            // reaches kTargetJaccard on cheap lines (docs/cli.md, "sphocc spheres").
            auto found = SearchCountForJaccard(*mesh, tree, spheres.size());
            if (!found) return Fail(found.error());
            const std::string text =
                LowJaccardText(spheres.size(), q.jaccard, *found,
                               std::min(JaccardSearchParams{}.maxCount, tree.InitialCount()));
            LogWarning("%s: %s%s", mesh->name.c_str(), text.c_str(),
                       found->count > 0 ? "" : ": try more --samples");
            if (found->count > 0) c["count_for_jaccard_0.9"] = found->count;
        }
        // A part left without spheres can hide behind a good whole-mesh figure.
        std::vector<ComponentQuality> parts = meter->MeasureComponents(spheres);
        WarnMissedComponents(mesh->name, parts);
        c["components"] = ComponentsJson(parts);
        perCount.push_back(c);
        SphereFile file;
        file.mesh = mesh->name;
        file.parameters = parameters;
        file.parameters["count"] = spheres.size();
        file.stats = {{"gssa_ratio", q.ratio},
                      {"jaccard", q.jaccard},
                      {"gssa_lines", o.lines},
                      {"radius_factor", factor},
                      {"initial_spheres", tree.InitialCount()}};
        file.spheres = std::move(spheres);
        std::filesystem::path path = OutputFor(out, n, several);
        if (Status st = staged.Add([&] { return WriteSphereSet(path, file); }); !st)
            return Fail(st.error());
        char line[1024];
        std::snprintf(line, sizeof line, "%s: %zu spheres, GSSA ratio %.3f, line Jaccard %.3f",
                      path.string().c_str(), file.spheres.size(), q.ratio, q.jaccard);
        wrote.push_back(line);
    }
    stats["counts"] = perCount;
    stats["time_s"]["measure"] = tMeasure.Seconds();
    if (!o.stats.empty()) {
        if (Status st = staged.Add(o.stats, stats.dump(2) + "\n"); !st) return Fail(st.error());
    }
    if (Status st = staged.Commit(); !st) return Fail(st.error());
    // Only now are the files in place (all of them renamed at the end, or none).
    for (const std::string& l : wrote) LogInfo("%s", l.c_str());
    return kExitOk;
}

const CommandRegistrar registrar(
    30, "spheres", "Generate sphere sets approximating a mesh (paper section 3)",
    [](CLI::App& sub) {
        auto o = std::make_shared<SpheresOptions>();
        sub.add_option("MESH", o->mesh, "Triangle mesh (OBJ, PLY, OFF, STL, glTF, ...)")
            ->required();
        sub.add_option("-n,--count", o->counts,
                       "Sphere count, or several separated by commas (e.g. 1000,250,100,25,10), "
                       "all cut from one merge tree")
            ->required();
        sub.add_option("-o,--output", o->out,
                       "Output sphere file: .json (sphocc's, with parameters and quality), .sph "
                       "(spheretree's), or .obj, .ply or .glb (the spheres as icosphere meshes, "
                       "for viewing); with several counts each goes to OUT with the count before "
                       "the extension, e.g. out.100.json")
            ->required();
        sub.add_option(
            "--samples", o->samples,
            "Surface samples (default: scales with the mesh, at most 7500; 5000 above 25000 "
            "triangles)");
        sub.add_option("--distance", o->distance, "Merge distance d1, d2 (paper 3.2) or cover")
            ->capture_default_str();
        sub.add_option("--area", o->area,
                       "Merged radius estimator: min, sum, union, hull, fit or exact (paper 3.3; "
                       "default min, see docs/sphere-generation.md)");
        sub.add_option("--seed", o->seed, "Random seed")->capture_default_str();
        sub.add_option("--stats", o->stats, "Write stage counts, times and quality as JSON");
        sub.add_option("--lines", o->lines, "Random lines for the quality measurement")
            ->capture_default_str();
        sub.add_flag("--no-calibrate", o->noCalibrate,
                     "Do not scale each set's radii to the mesh's random-line hit probability");
        sub.add_flag("--refine", o->refine,
                     "Refine the merge tree's spheres for line Jaccard on random lines (beyond "
                     "the paper; docs/sphere-generation.md, \"Refinement\")");
        sub.add_flag("--no-adaptive-sampling", o->noAdaptiveSampling,
                     "Place the surface samples by area alone, not weighted up on thin parts "
                     "(docs/sphere-generation.md, \"Adaptive sampling\")");
        sub.add_option("--protrusion", o->protrusion,
                       "Drop initial spheres reaching more than this fraction of r beyond the "
                       "surface (default 0.15; negative: off)");
        sub.add_option("--threads", o->threads,
                       "Delaunay threads (0 = all cores; parallel from about 40000 samples; the "
                       "files are identical for any value)")
            ->capture_default_str()
            ->check(CLI::Range(0, 1024));
        return [o]() { return Run(*o); };
    });

}  // namespace
}  // namespace sphocc::cli
