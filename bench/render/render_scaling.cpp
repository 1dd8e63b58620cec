// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Thread scaling and the non-visibility cost of the renderer: the built-in scene (the
// torus knot in the Cornell box, paper settings: 500 photons, 100 light samples) rendered with
// exact visibility, with the knot's sphere occluders (double-radius self-shadowing, as `sphocc
// demo`) and with a visibility that blocks nothing and costs nothing ("none": what every render
// spends outside Visibility), at each thread count. Prints wall and CPU seconds (fastest of
// --repeat), speed-ups over exact and parallel efficiency, then one JSON line.
//   render_scaling [--width W] [--height H] [--photons N] [--light-samples M] [--spheres S]
//                  [--threads-max T] [--repeat R] [--mode exact|spheres|none]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <time.h>
#include <vector>

#include <sphocc/core/timer.h>
#include <sphocc/render/render.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/scene/builtin_scenes.h>
#include <sphocc/visibility/visibility_factory.h>

#include "bench_flags.h"

using namespace sphocc;

namespace {

// Blocks nothing: the renderer's cost without any visibility work.
class NoVisibility final : public Visibility {
  public:
    void Occluded(const ShadingPoint&, std::span<const Vec3f>, LightKind,
                  std::span<uint8_t>) const override {}
    const char* Name() const override { return "none"; }
};

struct Timing {
    double wallS = 0, cpuS = 0, visibilityS = 0;
};

}  // namespace

int main(int argc, char** argv) {
    int width = 256, height = 256, photons = 500, lightSamples = 100, spheres = 100;
    int threadsMax = 2, repeat = 3;
    std::string only;  // --mode: one of exact, spheres, none (default: all three)
    if (!bench::ParseFlags(argc, argv, "render_scaling",
                           {{"--width", &width},
                            {"--height", &height},
                            {"--photons", &photons},
                            {"--light-samples", &lightSamples},
                            {"--spheres", &spheres},
                            {"--threads-max", &threadsMax},
                            {"--repeat", &repeat}},
                           {{"--mode", &only}})) {
        return 2;
    }
    Scene scene = DemoScene();
    scene.camera.width = width;
    scene.camera.height = height;
    scene.render.photons = photons;
    scene.render.lightSamples = lightSamples;
    // As `sphocc demo`: only the knot is a sphere occluder; the convex box blocks nothing.
    Scene sphereScene = scene;
    for (SceneObject& o : sphereScene.objects) {
        o.occluder = o.name == "knot" ? OccluderMode::Spheres : OccluderMode::None;
    }

    auto rs = PrepareScene(scene);
    if (!rs) {
        std::fprintf(stderr, "render_scaling: %s\n", rs.error().Message().c_str());
        return 1;
    }
    VisibilityOptions exactOpt, sphereOpt;
    sphereOpt.mode = VisibilityMode::Spheres;
    sphereOpt.spheresOverride = spheres;
    sphereOpt.selfShadow = SelfShadowMode::DoubleRadius;
    auto exactVis = MakeVisibility(*rs, scene, exactOpt);
    auto sphereVis = MakeVisibility(*rs, sphereScene, sphereOpt);
    if (!exactVis || !sphereVis) {
        std::fprintf(stderr, "render_scaling: %s\n",
                     (!exactVis ? exactVis.error() : sphereVis.error()).Message().c_str());
        return 1;
    }
    NoVisibility none;
    const std::vector<std::pair<const char*, const Visibility*>> modes = {
        {"exact", exactVis->get()}, {"spheres", sphereVis->get()}, {"none", &none}};

    // timings[mode][threads - 1], the fastest of `repeat` renders by wall time.
    std::vector<std::vector<Timing>> timings(modes.size());
    size_t vpls = 0;
    for (int t = 1; t <= threadsMax; ++t) {
        for (size_t m = 0; m < modes.size(); ++m) {
            Timing best;
            if (!only.empty() && only != modes[m].first) {
                timings[m].push_back(best);
                continue;
            }
            for (int r = 0; r < std::max(1, repeat); ++r) {
                RenderOptions options;
                options.threads = t;
                RenderStats stats;
                const double cpu0 = ProcessCpuSeconds();
                auto image =
                    Render(m == 1 ? sphereScene : scene, *rs, *modes[m].second, options, &stats);
                const double cpuS = ProcessCpuSeconds() - cpu0;
                if (!image) {
                    std::fprintf(stderr, "render_scaling: %s\n", image.error().Message().c_str());
                    return 1;
                }
                vpls = stats.vpls;
                if (r == 0 || stats.timeTotalS < best.wallS)
                    best = {stats.timeTotalS, cpuS, stats.timeVisibilityS};
            }
            timings[m].push_back(best);
        }
    }

    std::printf(
        "render_scaling: knot in the Cornell box, %dx%d, %d photons (%zu VPLs), %d light "
        "samples, %d spheres (double-radius), fastest of %d\n",
        width, height, photons, vpls, lightSamples, spheres, repeat);
    std::printf("%-8s %7s %9s %9s %11s %9s %8s %9s %10s\n", "mode", "threads", "wall s", "CPU s",
                "visib. s", "speed-up", "CPU x", "vis. x", "par. eff.");
    nlohmann::json rows = nlohmann::json::array();
    for (size_t m = 0; m < modes.size(); ++m) {
        for (int t = 1; t <= threadsMax; ++t) {
            const Timing& x = timings[m][t - 1];
            const Timing& e = timings[0][t - 1];
            const double speedup = e.wallS / x.wallS;
            const double cpuX = e.cpuS / x.cpuS;
            const double visX = x.visibilityS > 0 ? e.visibilityS / x.visibilityS : 0;
            const double eff = timings[m][0].wallS / (t * x.wallS);
            std::printf("%-8s %7d %9.3f %9.3f %11.3f %8.2fx %7.2fx %8.2fx %9.0f%%\n",
                        modes[m].first, t, x.wallS, x.cpuS, x.visibilityS, speedup, cpuX, visX,
                        100 * eff);
            rows.push_back({{"mode", modes[m].first},
                            {"threads", t},
                            {"time_wall_s", x.wallS},
                            {"time_cpu_s", x.cpuS},
                            {"time_visibility_thread_s", x.visibilityS},
                            {"speedup_vs_exact", speedup},
                            {"cpu_speedup_vs_exact", cpuX},
                            {"visibility_speedup_vs_exact", visX},
                            {"parallel_efficiency", eff}});
        }
    }
    std::printf(
        "(visib. s: wall time inside Visibility summed over threads; speed-up (wall) and CPU x "
        "(CPU time of all threads) over exact at the same thread count; par. eff.: 1-thread wall "
        "/ (threads x wall))\n");
    nlohmann::json j = {
        {"bench", "render_scaling"}, {"width", width}, {"height", height},
        {"photons", photons},        {"vpls", vpls},   {"light_samples", lightSamples},
        {"spheres", spheres},        {"rows", rows}};
    std::printf("%s\n", j.dump().c_str());
    return 0;
}
