// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The renderer's speed with exact (Embree) visibility on the built-in scene (the torus knot in the
// Cornell box) at the paper's settings (500 photons, 100 light samples) and reduced resolution:
// visibility queries per second and how the time splits. Prints a table and one JSON line.
//   render_bench [--width W] [--height H] [--photons N] [--light-samples M] [--threads T]
//                [--repeat R]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <time.h>

#include <sphocc/core/timer.h>
#include <sphocc/render/exact_visibility.h>
#include <sphocc/render/render.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/scene/builtin_scenes.h>

#include "bench_flags.h"

using namespace sphocc;

int main(int argc, char** argv) {
    int width = 96, height = 96, photons = 500, lightSamples = 100, threads = 0, repeat = 3;
    if (!bench::ParseFlags(argc, argv, "render_bench",
                           {{"--width", &width},
                            {"--height", &height},
                            {"--photons", &photons},
                            {"--light-samples", &lightSamples},
                            {"--threads", &threads},
                            {"--repeat", &repeat}})) {
        return 2;
    }
    Scene scene = DemoScene();
    scene.camera.width = width;
    scene.camera.height = height;
    scene.render.photons = photons;
    scene.render.lightSamples = lightSamples;

    Timer prepareTimer;
    auto rs = PrepareScene(scene);
    if (!rs) {
        std::fprintf(stderr, "render_bench: %s\n", rs.error().Message().c_str());
        return 1;
    }
    const double prepareS = prepareTimer.Seconds();
    auto vis = MakeExactVisibility(*rs);
    RenderOptions options;
    options.threads = threads;

    // The fastest of `repeat` runs (the first also warms caches).
    RenderStats best;
    double bestCpuS = 0;
    for (int r = 0; r < std::max(1, repeat); ++r) {
        RenderStats stats;
        const double cpu0 = ProcessCpuSeconds();
        auto image = Render(scene, *rs, *vis, options, &stats);
        const double cpuS = ProcessCpuSeconds() - cpu0;
        if (!image) {
            std::fprintf(stderr, "render_bench: %s\n", image.error().Message().c_str());
            return 1;
        }
        if (r == 0 || stats.timeTotalS < best.timeTotalS) {
            best = stats;
            bestCpuS = cpuS;
        }
    }
    const RenderStats& s = best;
    const double qps = double(s.visibilityQueries) / s.timeRenderS;
    const double qpsThread = double(s.visibilityQueries) / s.timeVisibilityS;
    const double share = s.timeVisibilityS / s.timeRenderThreadS;
    std::printf(
        "render_bench: knot in the Cornell box, %dx%d, %d photons (%zu VPLs), %d light "
        "samples, %d threads, exact visibility\n",
        s.width, s.height, s.photons, s.vpls, s.lightSamples, s.threads);
    std::printf("  prepare (Embree build)   %8.3f s\n", prepareS);
    std::printf("  photons -> VPLs          %8.3f s\n", s.timeVplS);
    std::printf("  render (wall)            %8.3f s\n", s.timeRenderS);
    std::printf("  visibility share         %8.1f %% of the shading threads' time\n", 100 * share);
    std::printf(
        "  queries                  %8.3g (direct %.3g, indirect %.3g, %.1f %% blocked)\n",
        double(s.visibilityQueries), double(s.directQueries), double(s.indirectQueries),
        100.0 * double(s.blockedQueries) / double(std::max<uint64_t>(1, s.visibilityQueries)));
    std::printf("  queries / s (render wall) %7.3g\n", qps);
    std::printf("  queries / s per thread   %8.3g (inside Visibility)\n", qpsThread);
    std::printf("  CPU time                 %8.3f s (all threads); %.3g queries per CPU second\n",
                bestCpuS, double(s.visibilityQueries) / bestCpuS);
    nlohmann::json j = {{"bench", "render"},
                        {"width", s.width},
                        {"height", s.height},
                        {"photons", s.photons},
                        {"vpls", s.vpls},
                        {"light_samples", s.lightSamples},
                        {"threads", s.threads},
                        {"time_prepare_s", prepareS},
                        {"time_vpl_s", s.timeVplS},
                        {"time_render_s", s.timeRenderS},
                        {"time_visibility_thread_s", s.timeVisibilityS},
                        {"time_shading_thread_s", s.timeRenderThreadS},
                        {"visibility_share", share},
                        {"visibility_queries", s.visibilityQueries},
                        {"queries_per_s", qps},
                        {"queries_per_s_per_thread", qpsThread}};
    j["time_cpu_s"] = bestCpuS;
    j["queries_per_cpu_s"] = double(s.visibilityQueries) / bestCpuS;
    std::printf("%s\n", j.dump().c_str());
    return 0;
}
