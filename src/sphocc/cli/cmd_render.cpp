// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// `sphocc render SCENE -o OUT.exr|OUT.png`: renders a scene file (paper sections 1 and 4) with
// exact, sphere or hybrid visibility, and writes the image and optionally the stats JSON.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <sphocc/cli/command.h>
#include <sphocc/cli/frames.h>
#include <sphocc/cli/render_job.h>
#include <sphocc/cli/render_tiles.h>
#include <sphocc/core/file.h>
#include <sphocc/core/log.h>
#include <sphocc/core/timer.h>
#include <sphocc/image/image_io.h>
#include <sphocc/scene/animation.h>
#include <sphocc/scene/gltf_scene.h>
#include <sphocc/scene/limits.h>
#include <sphocc/scene/scene_json.h>

namespace sphocc::cli {

namespace {

struct RenderArgs {
    std::string scene, output, stats;
    std::optional<int> width, height, photons, lightSamples, spp, maxBounces;
    std::optional<uint64_t> seed;
    std::optional<std::string> clamp;
    int threads = 0;
    float exposure = 0;
    std::string visibility = "exact", selfShadow, search = "auto";
    std::optional<int> spheres;
    std::optional<int> smallMesh;
    bool soft = false;  // the removed --soft, refused with a pointer to why
    bool noTileCulling = false;
    std::string integrator = "vpl";
    std::optional<std::string> pixelBounds, tile;  // at most one (CLI11 excludes the other)
    std::optional<int> frame;                      // at most one of frame and frames
    std::optional<std::string> frames;
    std::string camera;  // a glTF scene's camera, by name
};

// "none" (no clamp) or a number > 0.
Result<float> ParseClamp(const std::string& text) {
    if (text == "none") return std::numeric_limits<float>::infinity();
    try {
        size_t used = 0;
        float v = std::stof(text, &used);
        if (used == text.size() && std::isfinite(v) && v > 0) return v;
    } catch (...) {
    }
    return MakeError("--clamp", "expected a number > 0 or \"none\", got '" + text + "'");
}

int RunRender(const RenderArgs& a) {
    Timer wall;
    // Usage first: output formats and flag values.
    auto format = FormatFromExtension(a.output);
    if (!format) return UsageError("-o " + a.output + ": " + format.error().what);
    const bool tiled = a.pixelBounds || a.tile;
    if (tiled && *format != ImageFormat::Exr) {
        return UsageError("-o " + a.output +
                          ": a tile (--pixel-bounds, --tile) is written as "
                          ".exr only; 'sphocc assemble' writes the whole image as PNG");
    }
    if (a.soft) {
        return UsageError(
            "--soft: soft occlusion was removed: it was slower than exact rays and further from "
            "them than the binary cone test (docs/visibility.md, \"Soft occlusion\")");
    }
    RenderJob job;
    VisibilityOptions& vis = job.visibility;
    {
        auto mode = ParseVisibilityMode(a.visibility);
        if (!mode) return UsageError(mode.error().Message());
        vis.mode = *mode;
        if (!a.selfShadow.empty()) {
            auto ss = ParseSelfShadow(a.selfShadow);
            if (!ss) return UsageError(ss.error().Message());
            vis.selfShadow = *ss;
        }
        if (a.smallMesh) vis.smallMeshTriangles = size_t(*a.smallMesh);
        auto search = ParseOccluderSearch(a.search);
        if (!search) return UsageError(search.error().Message());
        vis.search = *search;
        if (a.spheres) {
            vis.spheresOverride = *a.spheres;
            if (*a.spheres == 0) {
                LogWarning("--spheres 0: objects with occluder \"spheres\" cast no sphere shadows");
            }
        }
    }
    if (a.integrator != "vpl" && a.integrator != "path") {
        return UsageError("--integrator: expected vpl or path, got '" + a.integrator + "'");
    }
    job.pathTrace = a.integrator == "path";
    if (job.pathTrace && vis.mode != VisibilityMode::Exact) {
        return UsageError(
            "--integrator path: the path tracer uses exact visibility only (leave "
            "out --visibility or give exact)");
    }
    if (job.pathTrace && (a.pixelBounds || a.tile)) {
        return UsageError(
            "--integrator path renders whole images only (no --pixel-bounds or --tile)");
    }
    job.render.threads = a.threads;
    job.render.tileCulling = !a.noTileCulling;
    std::optional<float> clamp;
    if (a.clamp) {
        auto c = ParseClamp(*a.clamp);
        if (!c) return UsageError(c.error().Message());
        clamp = *c;
    }

    // The frames: --frame N, --frames LIST (an output name with #### for the number), or the
    // scene's first frame.
    std::vector<int> frames;
    if (a.frames) {
        auto list = ParseFrameList(*a.frames);
        if (!list) return UsageError(list.error().Message());
        frames = *list;
        if (!HasFramePattern(a.output)) {
            return UsageError("-o " + a.output +
                              ": --frames needs a file name with #### for the "
                              "frame number (out_####.exr)");
        }
        if (!a.stats.empty() && !HasFramePattern(a.stats)) {
            return UsageError("--stats " + a.stats +
                              ": --frames needs a file name with #### "
                              "for the frame number");
        }
    } else if (a.frame) {
        frames = {*a.frame};
    }
    const bool framed = !frames.empty();
    auto output = [&](int f) { return framed ? FramePath(a.output, f) : a.output; };
    auto statsOut = [&](int f) { return framed ? FramePath(a.stats, f) : a.stats; };

    // Outputs must be writable before the (long) render starts, and no output may overwrite an
    // input or another output: the scene file now, its meshes and sphere files once it is read.
    std::vector<RolePath> outputs;
    for (int f : framed ? frames : std::vector<int>{0}) {
        for (const RolePath& out : {RolePath{"-o", output(f)}, RolePath{"--stats", statsOut(f)}}) {
            if (out.path.empty()) continue;
            if (Status st = CheckWritable(out.path); !st) return Fail(st.error());
            outputs.push_back(out);
        }
    }
    if (Status st = CheckDistinctPaths({{"the scene", a.scene}}, outputs); !st) {
        return Fail(st.error());
    }

    const bool gltf = IsGltfPath(a.scene);
    if (!a.camera.empty() && !gltf) {
        return UsageError("--camera: picks a camera of a glTF scene (.gltf, .glb), not of " +
                          a.scene);
    }
    auto loaded = gltf ? LoadGltfScene(a.scene, {a.camera}) : LoadScene(a.scene);
    if (!loaded) return Fail(loaded.error());
    Scene scene = std::move(loaded).value();
    // One side given: the other follows the scene camera's aspect ratio (its width and height,
    // from the scene file, a glTF camera or an imported one: docs/cli.md).
    SetImageSize(scene.camera, a.width.value_or(0), a.height.value_or(0), kMaxImageSide);
    if (Status st = CheckDistinctPaths(SceneInputFiles(scene), outputs); !st) {
        return Fail(st.error());
    }
    if (a.photons) scene.render.photons = *a.photons;
    if (a.lightSamples) scene.render.lightSamples = *a.lightSamples;
    if (a.spp) scene.render.spp = *a.spp;
    if (a.seed) scene.render.seed = *a.seed;
    if (a.maxBounces) scene.render.maxBounces = *a.maxBounces;
    if (clamp) scene.render.clamp = *clamp;
    if (Status st = ValidateSceneSettings(scene, a.scene); !st) return Fail(st.error());
    if (!framed) frames = {scene.frames ? scene.frames->start : 0};
    if (scene.frames) {
        for (int f : frames) {
            if (f < scene.frames->start || f > scene.frames->end) {
                return UsageError(
                    (a.frames ? "--frames " + *a.frames : "--frame " + std::to_string(f)) +
                    ": frame " + std::to_string(f) + " is outside the scene's frames " +
                    std::to_string(scene.frames->start) + "-" + std::to_string(scene.frames->end));
            }
        }
    }
    // A tile: its pixel range in the whole image, and what identifies the render in its header.
    ExrLayout layout;
    if (tiled) {
        const int w = scene.camera.width, h = scene.camera.height;
        auto bounds =
            a.pixelBounds ? ParsePixelBounds(*a.pixelBounds, w, h) : ParseTileSpec(*a.tile, w, h);
        if (!bounds) return UsageError(bounds.error().Message());
        auto hash = SceneHash(scene);
        if (!hash) return Fail(hash.error());
        layout.display = PixelBounds::Full(w, h);
        layout.data = *bounds;
        job.render.pixelBounds = *bounds;
        layout.attributes = RenderIdentity(scene, job, *hash, 0);
    }

    // Frame by frame: the scene at the frame (VPLs shot again, the Embree scene made again, sphere
    // sets cut in the first frame and moved in the others: job.sphereSets), then its image and
    // stats, staged: every output is renamed into place only once all are written (none is, if
    // any fails or the render is interrupted).
    StagedOutputs staged;
    std::vector<std::string> wrote;  // the "wrote" lines, printed once every output is in place
    for (int f : frames) {
        Timer frameWall;
        Scene at;
        double timeMoveS = 0;
        if (IsAnimated(scene)) {
            Timer move;
            auto moved = SceneAtFrame(scene, f);
            if (!moved) return Fail(moved.error());
            at = std::move(moved).value();
            timeMoveS = move.Seconds();
        }
        const Scene& sceneF = IsAnimated(scene) ? at : scene;
        if (tiled) layout.attributes[kAttrFrame] = std::to_string(f);
        if (framed) job.label = "frame " + std::to_string(f);
        auto outcome = RunRenderJob(sceneF, job);
        if (!outcome) return Fail(outcome.error());

        const std::string out = output(f), stats = statsOut(f);
        if (Status st = staged.Add([&] {
                return tiled ? WriteExr(out, outcome->image, layout)
                             : WriteImage(out, outcome->image, a.exposure);
            });
            !st) {
            return Fail(st.error());
        }
        if (!stats.empty()) {
            nlohmann::json j = RenderStatsJson(sceneF, *outcome, job,
                                               framed ? frameWall.Seconds() : wall.Seconds());
            j["output"] = out;
            if (tiled) {
                const PixelBounds& b = layout.data;
                j["pixel_bounds"] = {b.x0, b.x1, b.y0, b.y1};
            }
            if (framed) {
                j["frame"] = f;
                j["time_move_s"] = timeMoveS;
            }
            if (Status st = staged.Add(stats, j.dump(2) + "\n"); !st) return Fail(st.error());
        }
        const RenderStats& s = outcome->stats;
        char line[512];
        std::snprintf(line, sizeof line,
                      "sphocc: wrote %s (%dx%d, %zu VPLs, %.2f s, %.3g visibility queries, %s "
                      "visibility)",
                      out.c_str(), s.width, s.height, s.vpls, s.timeTotalS,
                      double(s.visibilityQueries), s.visibilityMode.c_str());
        wrote.push_back(line);
    }
    if (Status st = staged.Commit(); !st) return Fail(st.error());
    // Only now are the files in place (every output is renamed at the end, all or nothing).
    for (const std::string& line : wrote) LogInfo("%s", line.c_str());
    return kExitOk;
}

const CommandRegistrar kRegisterRender(
    10, "render", "Render a scene file to an EXR (linear) or PNG (sRGB) image",
    [](CLI::App& sub) -> std::function<int()> {
        auto a = std::make_shared<RenderArgs>();
        sub.add_option("scene", a->scene,
                       "Scene file (JSON, docs/scene-format.md; or glTF 2.0 .gltf/.glb, "
                       "docs/gltf.md)")
            ->required();
        sub.add_option("-o,--output", a->output, "Output image: .exr (linear float) or .png (sRGB)")
            ->required();
        sub.add_option("--width", a->width,
                       "Image width in pixels (overrides the scene; alone, the height follows the "
                       "camera's aspect ratio)")
            ->check(CLI::Range(1, kMaxImageSide));
        sub.add_option("--height", a->height,
                       "Image height in pixels (overrides the scene; alone, the width follows the "
                       "camera's aspect ratio)")
            ->check(CLI::Range(1, kMaxImageSide));
        sub.add_option("--photons", a->photons, "Photon paths (VPL sources); 0 = direct light only")
            ->check(CLI::Range(0, int(kMaxPhotons)));
        sub.add_option("--light-samples", a->lightSamples,
                       "Emitter point samples per camera sample")
            ->check(CLI::Range(0, int(kMaxLightSamples)));
        sub.add_option("--spp", a->spp, "Jittered camera rays per pixel")
            ->check(CLI::Range(1, int(kMaxSpp)));
        sub.add_option("--max-bounces", a->maxBounces, "Photon path length cap")
            ->check(CLI::Range(1, int(kMaxBouncesLimit)));
        sub.add_option("--seed", a->seed, "Random seed (the image is identical for any --threads)");
        sub.add_option("--clamp", a->clamp,
                       "VPL geometry-term clamp in 1/unit^2, or 'none' (default: from the scene "
                       "size, docs/rendering.md)");
        sub.add_option("--threads", a->threads, "Worker threads (0 = all cores)")
            ->check(CLI::Range(0, 1024));
        sub.add_option("--exposure", a->exposure, "PNG exposure in stops (pixels x 2^E)")
            ->check(CLI::Range(-64.0f, 64.0f));
        sub.add_option("--stats", a->stats, "Write render statistics JSON to this file");
        sub.add_option("--visibility", a->visibility,
                       "exact (Embree rays) | spheres (sphere occluders) | hybrid (exact direct, "
                       "spheres indirect)")
            ->capture_default_str();
        sub.add_option("--spheres", a->spheres,
                       "Sphere count of every object with occluder \"spheres\" (0 = no sphere "
                       "shadows)")
            ->check(CLI::Range(0, int(kMaxSpheresPerObject)));
        sub.add_option("--small-mesh", a->smallMesh,
                       "Objects of at most N triangles block light exactly, triangle by triangle, "
                       "instead of through spheres or rays (default " +
                           std::to_string(kSmallMeshTriangles) +
                           "; 0 = never; docs/visibility.md, \"Small meshes\")")
            ->check(CLI::Range(0, int(kMaxSmallMeshTriangles)));
        sub.add_option(
            "--self-shadow", a->selfShadow,
            "none | exclude | exact | double-radius | map (paper 4.2 and beyond; default map)");
        sub.add_option("--occluder-search", a->search, "linear | tree | auto")
            ->capture_default_str();
        // Removed (docs/visibility.md, "Soft occlusion"); hidden, and refused by name.
        sub.add_flag("--soft", a->soft)->group("");
        sub.add_option("--integrator", a->integrator,
                       "vpl (photon-mapped VPLs, the default) | path (path tracer with exact "
                       "visibility, for references: --spp paths per pixel)")
            ->capture_default_str();
        sub.add_flag("--no-tile-culling", a->noTileCulling,
                     "Answer every sphere query per point, without the per-block culling (same "
                     "image; for comparisons, docs/visibility.md)");
        auto* bounds = sub.add_option("--pixel-bounds", a->pixelBounds,
                                      "Render only pixels [X0,X1) x [Y0,Y1) of the image, as an "
                                      "EXR tile: X0,X1,Y0,Y1 (docs/distributed.md)");
        sub.add_option("--tile", a->tile,
                       "Render tile K of N (bands of rows; 0 <= K < N) as an EXR tile: K/N "
                       "(docs/distributed.md)")
            ->excludes(bounds);
        sub.add_option("--camera", a->camera,
                       "glTF scenes: the camera to look through, by name (default: the first "
                       "perspective camera)");
        auto* frame =
            sub.add_option("--frame", a->frame,
                           "Render frame N of the scene's animation (docs/scene-format.md)")
                ->check(CLI::Range(0, kMaxFrame));
        sub.add_option("--frames", a->frames,
                       "Render frames A-B[,C,...], each to -o with #### replaced by the frame "
                       "number (out_####.exr)")
            ->excludes(frame);
        return [a] { return RunRender(*a); };
    });

}  // namespace

}  // namespace sphocc::cli
