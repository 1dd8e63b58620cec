// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// `sphocc demo [--out DIR]`: the built-in scene (the paper's torus knot in the Cornell box under
// its ceiling light) rendered with exact Embree visibility and with the knot's sphere occluders
// (paper sections 2 and 4), the difference image, and speed-up and error side by side.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <system_error>

#include <sphocc/cli/command.h>
#include <sphocc/cli/render_job.h>
#include <sphocc/core/file.h>
#include <sphocc/core/log.h>
#include <sphocc/core/timer.h>
#include <sphocc/image/image_io.h>
#include <sphocc/image/metrics.h>
#include <sphocc/scene/builtin_scenes.h>
#include <sphocc/scene/limits.h>
#include <sphocc/scene/scene_json.h>

namespace sphocc::cli {

namespace {

namespace fs = std::filesystem;

// Defaults chosen so the two renders take well under a minute on 2 cores (docs/cli.md).
constexpr int kDemoSide = 256;
constexpr int kDemoSpheres = 100;
// The demo's self-shadow policy unless --self-shadow says otherwise: render's default.
const SelfShadowMode kDemoSelfShadow = VisibilityOptions{}.selfShadow;

struct DemoArgs {
    std::string out = "sphocc-demo";
    int width = kDemoSide, height = kDemoSide;
    std::optional<int> photons, lightSamples;
    int spheres = kDemoSpheres;
    int threads = 0;
    std::string selfShadow;
    bool exactOnly = false;
};

// Stages one render's EXR, PNG and stats in `staged`.
Status WriteRender(StagedOutputs& staged, const fs::path& dir, const std::string& name,
                   const Scene& scene, const RenderOutcome& o, const RenderJob& job, double wallS) {
    SPHOCC_TRY_STATUS(staged.Add([&] { return WriteExr(dir / (name + ".exr"), o.image); }));
    SPHOCC_TRY_STATUS(staged.Add([&] { return WritePng(dir / (name + ".png"), o.image); }));
    nlohmann::json j = RenderStatsJson(scene, o, job, wallS);
    j["output"] = (dir / (name + ".exr")).string();
    return staged.Add(dir / (name + "-stats.json"), j.dump(2) + "\n");
}

int RunDemo(const DemoArgs& a) {
    RenderJob sphereJob;
    sphereJob.label = "spheres";
    sphereJob.render.threads = a.threads;
    VisibilityOptions& sphereVis = sphereJob.visibility;
    sphereVis.mode = VisibilityMode::Spheres;
    sphereVis.spheresOverride = a.spheres;
    sphereVis.selfShadow = kDemoSelfShadow;
    if (!a.selfShadow.empty()) {
        auto ss = ParseSelfShadow(a.selfShadow);
        if (!ss) return UsageError(ss.error().Message());
        sphereVis.selfShadow = *ss;
    }

    const fs::path dir(a.out);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) {
        return Fail(MakeError(a.out, "cannot create the output folder" +
                                         (ec ? " (" + ec.message() + ")" : std::string())));
    }
    for (const char* name :
         {"exact.exr", "exact.png", "exact-stats.json", "spheres.exr", "spheres.png",
          "spheres-stats.json", "difference.png", "summary.json"}) {
        if (Status st = CheckWritable(dir / name); !st) return Fail(st.error());
    }

    Scene scene = DemoScene();
    scene.camera.width = a.width;
    scene.camera.height = a.height;
    if (a.photons) scene.render.photons = *a.photons;
    if (a.lightSamples) scene.render.lightSamples = *a.lightSamples;
    if (Status st = ValidateSceneSettings(scene, "demo"); !st) return Fail(st.error());

    // Exact visibility: Embree rays for every connection.
    RenderJob exactJob;
    exactJob.label = "exact  ";
    exactJob.render.threads = a.threads;
    Timer exactWall;
    auto exact = RunRenderJob(scene, exactJob);
    if (!exact) return Fail(exact.error());
    // Every file of the folder is staged and renamed into place at the end, together.
    StagedOutputs staged;
    if (Status st = WriteRender(staged, dir, "exact", scene, *exact, exactJob, exactWall.Seconds());
        !st) {
        return Fail(st.error());
    }

    // Sphere visibility: the knot blocks light through its sphere set. The box without its blocks
    // is convex, so its walls and light never block a connection between two points inside it
    // (the exact render tests them anyway); as in the paper, only the object is an occluder.
    Scene sphereScene = scene;
    for (SceneObject& o : sphereScene.objects) {
        o.occluder = o.name == "knot" ? OccluderMode::Spheres : OccluderMode::None;
    }
    std::optional<RenderOutcome> spheres;
    std::optional<ImageMetrics> metrics;
    if (!a.exactOnly) {
        Timer sphereWall;
        auto s = RunRenderJob(sphereScene, sphereJob);
        if (!s) {
            LogWarning("sphere visibility failed, only the exact render was made: %s",
                       s.error().Message().c_str());
        } else {
            if (Status st = WriteRender(staged, dir, "spheres", sphereScene, *s, sphereJob,
                                        sphereWall.Seconds());
                !st) {
                return Fail(st.error());
            }
            auto m = CompareImages(s->image, exact->image, "spheres", "exact");
            if (!m) return Fail(m.error());
            metrics = *m;
            PngWriteOptions png;
            png.encodeSrgb = false;
            if (Status st = staged.Add([&] {
                    return WritePng(dir / "difference.png", DifferenceImage(s->image, exact->image),
                                    png);
                });
                !st) {
                return Fail(st.error());
            }
            spheres = std::move(s).value();
        }
    }

    // Summary: the table on stdout and summary.json.
    const RenderStats& e = exact->stats;
    nlohmann::json summary;
    summary["format"] = "sphocc-demo-summary";
    summary["version"] = 1;
    summary["width"] = e.width;
    summary["height"] = e.height;
    summary["photons"] = e.photons;
    summary["vpls"] = e.vpls;
    summary["light_samples"] = e.lightSamples;
    summary["threads"] = e.threads;
    summary["exact"] = {{"time_render_s", e.timeTotalS},
                        {"time_visibility_s", e.timeVisibilityS},
                        {"visibility_queries", e.visibilityQueries}};
    std::printf(
        "sphocc demo: torus knot in the Cornell box, %dx%d, %d photons (%zu VPLs), %d light "
        "samples, %d threads\n\n",
        e.width, e.height, e.photons, e.vpls, e.lightSamples, e.threads);
    std::printf("%-24s %14s", "", "exact");
    if (spheres) std::printf(" %18s", ("spheres (" + std::to_string(a.spheres) + ")").c_str());
    std::printf("\n%-24s %12.2f s", "render time", e.timeTotalS);
    if (spheres) std::printf(" %16.2f s", spheres->stats.timeTotalS);
    std::printf("\n%-24s %12.2f s", "visibility (thread sum)", e.timeVisibilityS);
    if (spheres) std::printf(" %16.2f s", spheres->stats.timeVisibilityS);
    if (spheres) {
        const RenderStats& s = spheres->stats;
        const double speedup = s.timeTotalS > 0 ? e.timeTotalS / s.timeTotalS : 0;
        const double visSpeedup = s.timeVisibilityS > 0 ? e.timeVisibilityS / s.timeVisibilityS : 0;
        std::printf("\n%-24s %14s %17.1fx", "render speed-up", "1.0x", speedup);
        std::printf("\n%-24s %14s %17.1fx", "visibility speed-up", "1.0x", visSpeedup);
        std::printf("\n%-24s %14s %18.5f", "relMSE vs exact", "0", metrics->relMse);
        std::printf("\n%-24s %14s %18.4f", "SSIM vs exact", "1", metrics->ssim);
        summary["spheres"] = {{"spheres", a.spheres},
                              {"self_shadow", ToString(sphereVis.selfShadow)},
                              {"time_render_s", s.timeTotalS},
                              {"time_visibility_s", s.timeVisibilityS},
                              {"visibility_queries", s.visibilityQueries},
                              {"speedup_render", speedup},
                              {"speedup_visibility", visSpeedup},
                              {"relmse", metrics->relMse},
                              {"ssim", metrics->ssim},
                              {"rmse", metrics->rmse}};
    }
    std::printf("\n\n");
    if (Status st = staged.Add(dir / "summary.json", summary.dump(2) + "\n"); !st) {
        return Fail(st.error());
    }
    if (Status st = staged.Commit(); !st) return Fail(st.error());
    std::printf("wrote %s/: exact.png exact.exr exact-stats.json", dir.string().c_str());
    if (spheres) std::printf(" spheres.png spheres.exr spheres-stats.json difference.png");
    std::printf(" summary.json\n");
    return kExitOk;
}

const CommandRegistrar kRegisterDemo(
    0, "demo",
    "Render the built-in torus knot in the Cornell box with exact and sphere visibility and "
    "compare them",
    [](CLI::App& sub) -> std::function<int()> {
        auto a = std::make_shared<DemoArgs>();
        sub.add_option("--out", a->out, "Folder for the images and stats")->capture_default_str();
        sub.add_option("--width", a->width, "Image width")
            ->check(CLI::Range(1, kMaxImageSide))
            ->capture_default_str();
        sub.add_option("--height", a->height, "Image height")
            ->check(CLI::Range(1, kMaxImageSide))
            ->capture_default_str();
        sub.add_option("--photons", a->photons, "Photon paths (default 500, as in the paper)")
            ->check(CLI::Range(0, int(kMaxPhotons)));
        sub.add_option("--light-samples", a->lightSamples,
                       "Emitter samples per pixel (default 100, as in the paper)")
            ->check(CLI::Range(0, int(kMaxLightSamples)));
        sub.add_option("--spheres", a->spheres, "Spheres for the knot")
            ->check(CLI::Range(0, int(kMaxSpheresPerObject)))
            ->capture_default_str();
        sub.add_option("--self-shadow", a->selfShadow,
                       "none | exclude | exact | double-radius | map (default map, as render)");
        sub.add_option("--threads", a->threads, "Worker threads (0 = all cores)")
            ->check(CLI::Range(0, 1024));
        sub.add_flag("--exact-only", a->exactOnly, "Only the exact render");
        return [a] { return RunDemo(*a); };
    });

}  // namespace

}  // namespace sphocc::cli
