// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The render job behind render_job.h.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>
#include <unistd.h>

#include <sphocc/cli/command.h>
#include <sphocc/cli/progress_bar.h>
#include <sphocc/cli/render_job.h>
#include <sphocc/core/timer.h>
#include <sphocc/render/path_tracer.h>
#include <sphocc/render/render_scene.h>

namespace sphocc::cli {

namespace {

double GiB(double bytes) { return bytes / double(1ull << 30); }

double PhysicalMemoryBytes() {
    long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || size <= 0) return 16.0 * double(1ull << 30);
    return double(pages) * double(size);
}

std::string SceneName(const Scene& scene) {
    return scene.file.empty() ? std::string("built-in scene") : scene.file.string();
}

}  // namespace

Status CheckRenderMemory(const Scene& scene, int threads) {
    const Camera& c = scene.camera;
    const RenderSettings& r = scene.render;
    const double pixels = double(c.width) * double(c.height);
    // Float RGB image + 8-bit PNG copy.
    const double image = pixels * (12.0 + 3.0);
    // Every photon path may leave up to maxBounces VPLs (44 bytes each) in a per-path vector.
    const double vplCount = double(r.photons) * double(std::max(1, r.maxBounces));
    const double vpls = double(r.photons) * 24.0 + vplCount * 2.0 * 44.0;
    // Per-thread scratch: points, contributions and flags for every light sample and VPL.
    const double scratch =
        double(threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency())) *
        (double(r.lightSamples) + vplCount) * 25.0;
    const double total = image + vpls + scratch;
    const double limit = 0.75 * PhysicalMemoryBytes();
    if (total > limit) {
        char buf[256];
        std::snprintf(buf, sizeof(buf),
                      "the render would need about %.1f GiB (image %dx%d, %d photons x up to %d "
                      "bounces), more than the %.1f GiB allowed (3/4 of this machine's memory)",
                      GiB(total), c.width, c.height, r.photons, r.maxBounces, GiB(limit));
        return MakeError(SceneName(scene), buf);
    }
    return {};
}

Result<RenderOutcome> RunRenderJob(const Scene& scene, const RenderJob& job) {
    SPHOCC_TRY_STATUS(CheckRenderMemory(scene, job.render.threads));
    VisibilityOptions vis = job.visibility;
    vis.seed = scene.render.seed;
    RenderOutcome out;
    Timer prepare;
    SPHOCC_TRY(std::shared_ptr<const RenderScene> rs,
               PrepareScene(scene, RenderSceneQuality(vis.mode)));
    out.timePrepareS = prepare.Seconds();
    Timer spheres;
    SPHOCC_TRY(std::unique_ptr<Visibility> visibility,
               MakeVisibility(rs, scene, vis, &out.visibility, job.sphereSets.get()));
    out.timeSpheresS = spheres.Seconds();

    ProgressBar bar(job.label, !Globals().quiet);
    RenderOptions options = job.render;
    options.progress = [&bar](double f) { bar.Update(f); };
    if (job.pathTrace) {
        PathTracerOptions pt;
        pt.spp = scene.render.spp;
        SPHOCC_TRY(out.image, RenderPathTraced(scene, rs, pt, options, &out.stats));
    } else {
        SPHOCC_TRY(out.image, Render(scene, rs, *visibility, options, &out.stats));
    }
    bar.Finish();
    out.counters = GetVisibilityCounters(*visibility);
    return out;
}

nlohmann::json RenderStatsJson(const Scene& scene, const RenderOutcome& o, const RenderJob& job,
                               double timeWallS) {
    const VisibilityOptions& vis = job.visibility;
    const RenderStats& s = o.stats;
    nlohmann::json j;
    j["format"] = "sphocc-render-stats";
    j["version"] = kRenderStatsVersion;
    j["scene"] = scene.file.empty() ? std::string("builtin:demo") : scene.file.string();
    j["width"] = s.width;
    j["height"] = s.height;
    j["photons"] = s.photons;
    j["vpls"] = s.vpls;
    j["light_samples"] = s.lightSamples;
    j["spp"] = s.spp;
    j["integrator"] = job.pathTrace ? "path" : "vpl";
    j["threads"] = s.threads;
    j["seed"] = s.seed;
    j["max_bounces"] = scene.render.maxBounces;
    j["clamp"] = std::isfinite(s.clamp) ? nlohmann::json(s.clamp) : nlohmann::json("none");
    j["time_total_s"] = s.timeTotalS;
    j["time_vpl_s"] = s.timeVplS;
    j["time_render_s"] = s.timeRenderS;
    j["time_prepare_s"] = o.timePrepareS;
    j["time_spheres_s"] = o.timeSpheresS;
    j["time_wall_s"] = timeWallS;
    j["visibility_queries"] = s.visibilityQueries;
    j["direct_queries"] = s.directQueries;
    j["indirect_queries"] = s.indirectQueries;
    j["blocked_queries"] = s.blockedQueries;
    j["blocked_fraction"] =
        s.visibilityQueries ? double(s.blockedQueries) / double(s.visibilityQueries) : 0.0;
    // Both sums over the rendering threads: their ratio is visibility's share of the shading work.
    j["time_visibility_s"] = s.timeVisibilityS;
    j["time_shading_thread_s"] = s.timeRenderThreadS;
    j["visibility_share"] = s.timeRenderThreadS > 0 ? s.timeVisibilityS / s.timeRenderThreadS : 0.0;
    j["visibility_queries_per_s"] =
        s.timeVisibilityS > 0 ? double(s.visibilityQueries) / s.timeVisibilityS : 0.0;
    nlohmann::json v;
    v["mode"] = o.visibility.mode.empty() ? std::string(ToString(vis.mode)) : o.visibility.mode;
    v["self_shadow"] = ToString(vis.selfShadow);
    v["occluder_search"] = ToString(vis.search);
    v["tile_culling"] = job.render.tileCulling;
    nlohmann::json per = nlohmann::json::object();
    for (const auto& [name, n] : o.visibility.spheresPerObject) per[name] = n;
    v["spheres_per_object"] = per;
    v["exact_fallback_objects"] = o.visibility.exactFallbacks;
    v["small_mesh_objects"] = o.visibility.smallMeshObjects;
    v["small_mesh_triangles"] = vis.smallMeshTriangles;
    v["spheres_override"] = vis.spheresOverride;
    v["time_spheres_s"] = o.visibility.tSpheresS;
    v["time_backend_s"] = o.visibility.tBackendS;
    v["sphere_cache_hits"] = o.visibility.cacheHits;
    v["sphere_cache_misses"] = o.visibility.cacheMisses;
    v["sphere_cut_cache_hits"] = o.visibility.cutCacheHits;
    v["sphere_set_memory_hits"] = o.visibility.setsReused;
    v["time_move_spheres_s"] = o.visibility.tMoveSpheresS;
    v["radius_factor_cache_hits"] = o.visibility.calibrationHits;
    v["radius_factor_cache_misses"] = o.visibility.calibrationMisses;
    v["self_map_cache_hits"] = o.visibility.mapCacheHits;
    v["self_map_cache_misses"] = o.visibility.mapCacheMisses;
    v["sphere_queries"] = o.counters.sphereQueries;
    v["exact_rays"] = o.counters.exactRays;
    v["self_map_lookups"] = o.counters.mapLookups;
    v["small_mesh_segments"] = o.counters.smallMeshSegments;
    j["visibility"] = v;
    return j;
}

}  // namespace sphocc::cli
