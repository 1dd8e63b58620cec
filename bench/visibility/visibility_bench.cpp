// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Renders one mesh on a floor under a large area light with exact visibility and with sphere
// visibility (each count, each self-shadow policy, hybrid) and prints time and error against the
// exact image (the paper's figure 10/11 measurement; results in docs/visibility.md).
//
//   visibility_bench [--mesh file.off] [--size 96] [--photons 500] [--light-samples 100]
//                    [--threads 2] [--spheres 10,25,50,100,250,1000] [--modes all|default]
//                    [--samples N] [--cache DIR] [--repeat 3]
//                    [--search linear|tree|auto]
//                    [--self-shadow none|exclude|exact|double-radius|map]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <sphocc/core/log.h>
#include <sphocc/core/timer.h>
#include <sphocc/image/metrics.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/render/exact_visibility.h>
#include <sphocc/render/render.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/visibility/visibility_factory.h>

using namespace sphocc;

namespace {

struct Args {
    std::string mesh;  // empty: the built-in torus knot
    int size = 96, photons = 500, lightSamples = 100, threads = 2;
    std::vector<int> spheres{10, 25, 50, 100, 250, 1000};
    bool allModes = true;
    std::optional<SelfShadowMode> selfShadow;  // --self-shadow: only that policy, spheres mode
    size_t samples = 0;
    std::string cache = "visibility-bench-cache";
    OccluderSearch search = OccluderSearch::Auto;
    int repeat = 3;  // each render this many times; the fastest counts (shared, noisy machines)
};

std::vector<int> ParseList(const char* s) {
    std::vector<int> out;
    for (const char* p = s; *p;) {
        out.push_back(std::atoi(p));
        while (*p && *p != ',') ++p;
        if (*p) ++p;
    }
    return out;
}

// The mesh scaled to height 1 standing on the floor y = 0, centred on the y axis.
Scene MakeScene(TriangleMesh mesh, const Args& a) {
    Bounds3f b = mesh.Bounds();
    Vec3f d = b.Diagonal();
    Transform t;
    float s = 1.0f / std::max(d.y, 1e-6f);
    t.scale = Vec3f(s);
    t.translate = Vec3f(-b.Centre().x * s, -b.lower.y * s, -b.Centre().z * s);
    Scene scene;
    SceneObject obj;
    obj.name = "object";
    obj.mesh = std::move(mesh);
    ApplyTransform(obj.mesh, t);
    obj.transform = t;
    obj.occluder = OccluderMode::Spheres;
    obj.albedo = Vec3f(0.75f);
    SceneObject floor;
    floor.name = "floor";
    floor.mesh = Quad();
    Transform tf;
    tf.scale = Vec3f(8.0f, 1.0f, 8.0f);
    ApplyTransform(floor.mesh, tf);
    floor.transform = tf;
    floor.occluder = OccluderMode::None;  // a plane cannot block light between points above it
    floor.albedo = Vec3f(0.7f);
    SceneObject light;
    light.name = "light";
    light.mesh = Quad();
    Transform tl;
    tl.scale = Vec3f(2.0f);
    tl.rotateDeg = Vec3f(180.0f, 0.0f, 0.0f);
    tl.translate = Vec3f(0.0f, 2.5f, 0.0f);
    ApplyTransform(light.mesh, tl);
    light.transform = tl;
    light.occluder = OccluderMode::None;
    light.emission = Vec3f(4.0f);
    scene.objects = {std::move(obj), std::move(floor), std::move(light)};
    scene.camera.position = Vec3f(0.0f, 1.4f, 2.6f);
    scene.camera.lookAt = Vec3f(0.0f, 0.4f, 0.0f);
    scene.camera.fovYDeg = 45.0f;
    scene.camera.width = scene.camera.height = a.size;
    scene.render.photons = a.photons;
    scene.render.lightSamples = a.lightSamples;
    scene.render.seed = 1;
    return scene;
}

struct Row {
    std::string label;
    size_t spheres = 0;
    double tRender = 0, tVis = 0, relMse = 0, ssim = 1;
};

}  // namespace

int main(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        auto next = [&]() -> const char* {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "visibility_bench: %s needs a value\n", argv[i]);
                std::exit(2);
            }
            return argv[++i];
        };
        if (!std::strcmp(argv[i], "--mesh"))
            a.mesh = next();
        else if (!std::strcmp(argv[i], "--size"))
            a.size = std::atoi(next());
        else if (!std::strcmp(argv[i], "--photons"))
            a.photons = std::atoi(next());
        else if (!std::strcmp(argv[i], "--light-samples"))
            a.lightSamples = std::atoi(next());
        else if (!std::strcmp(argv[i], "--threads"))
            a.threads = std::atoi(next());
        else if (!std::strcmp(argv[i], "--spheres"))
            a.spheres = ParseList(next());
        else if (!std::strcmp(argv[i], "--modes"))
            a.allModes = std::strcmp(next(), "default") != 0;
        else if (!std::strcmp(argv[i], "--samples"))
            a.samples = size_t(std::atol(next()));
        else if (!std::strcmp(argv[i], "--cache"))
            a.cache = next();
        else if (!std::strcmp(argv[i], "--search")) {
            auto v = ParseOccluderSearch(next());
            if (!v) {
                std::fprintf(stderr, "%s\n", v.error().Message().c_str());
                return 2;
            }
            a.search = *v;
        } else if (!std::strcmp(argv[i], "--self-shadow")) {
            auto v = ParseSelfShadow(next());
            if (!v) {
                std::fprintf(stderr, "%s\n", v.error().Message().c_str());
                return 2;
            }
            a.selfShadow = *v;
        } else if (!std::strcmp(argv[i], "--repeat"))
            a.repeat = std::max(1, std::atoi(next()));
        else {
            std::fprintf(stderr, "visibility_bench: unknown argument %s\n", argv[i]);
            return 2;
        }
    }
    TriangleMesh mesh;
    if (a.mesh.empty()) {
        mesh = TorusKnot();
        mesh.name = "torus_knot";
    } else {
        auto m = LoadMesh(a.mesh);
        if (!m) {
            std::fprintf(stderr, "%s\n", m.error().Message().c_str());
            return 1;
        }
        mesh = std::move(m).value();
    }
    Scene scene = MakeScene(std::move(mesh), a);
    auto rs = PrepareScene(scene);
    if (!rs) {
        std::fprintf(stderr, "%s\n", rs.error().Message().c_str());
        return 1;
    }
    RenderOptions ro;
    ro.threads = a.threads;

    // Fastest of a.repeat renders: *seconds its wall time, *st its stats.
    auto render = [&](const Visibility& vis, RenderStats* st, double* seconds) {
        Image best;
        *seconds = 1e30;
        for (int r = 0; r < a.repeat; ++r) {
            RenderStats s;
            Timer t;
            auto img = Render(scene, *rs, vis, ro, &s);
            double dt = t.Seconds();
            if (!img) {
                std::fprintf(stderr, "%s\n", img.error().Message().c_str());
                std::exit(1);
            }
            if (dt < *seconds) {
                *seconds = dt;
                *st = s;
                best = std::move(img).value();
            }
        }
        return best;
    };
    // Exact reference (the scene's floor and light are geometry too: exact rays test them).
    auto exact = MakeExactVisibility(*rs);
    RenderStats est;
    double tExact = 0;
    Image ref = render(*exact, &est, &tExact);
    std::printf("# mesh %s, %zu triangles, %dx%d, %d photons, %d light samples, %d threads\n",
                scene.objects[0].mesh.name.c_str(), scene.objects[0].mesh.NumTriangles(), a.size,
                a.size, a.photons, a.lightSamples, a.threads);
    std::printf(
        "# exact: render %.3f s, visibility %.3f s (thread sum), %llu queries, %.1f%% "
        "blocked\n",
        tExact, est.timeVisibilityS, (unsigned long long)est.visibilityQueries,
        100.0 * double(est.blockedQueries) / double(std::max<uint64_t>(1, est.visibilityQueries)));

    std::vector<std::pair<std::string, VisibilityOptions>> configs;
    auto add = [&](const char* label, VisibilityMode m, SelfShadowMode s) {
        VisibilityOptions o;
        o.mode = m;
        o.selfShadow = s;
        o.cacheDir = a.cache;
        o.nSamples = a.samples;
        o.search = a.search;
        configs.emplace_back(label, o);
    };
    if (a.selfShadow) {
        add((std::string("spheres/") + ToString(*a.selfShadow)).c_str(), VisibilityMode::Spheres,
            *a.selfShadow);
    } else if (a.allModes) {
        add("spheres/none", VisibilityMode::Spheres, SelfShadowMode::None);
        add("spheres/exclude", VisibilityMode::Spheres, SelfShadowMode::Exclude);
        add("spheres/exact", VisibilityMode::Spheres, SelfShadowMode::Exact);
        add("spheres/double-radius", VisibilityMode::Spheres, SelfShadowMode::DoubleRadius);
        add("spheres/map", VisibilityMode::Spheres, SelfShadowMode::Map);
        add("hybrid/exact", VisibilityMode::Hybrid, SelfShadowMode::Exact);
        add("hybrid/double-radius", VisibilityMode::Hybrid, SelfShadowMode::DoubleRadius);
    } else {
        add("spheres/default", VisibilityMode::Spheres, VisibilityOptions{}.selfShadow);
    }
    std::printf("%-24s %7s %9s %9s %8s %8s %8s %7s\n", "mode", "spheres", "render_s", "vis_s",
                "speedup", "vis_spd", "relMSE", "SSIM");
    for (int n : a.spheres) {
        for (auto& [label, opt] : configs) {
            opt.spheresOverride = n;
            VisibilityInfo info;
            auto vis = MakeVisibility(*rs, scene, opt, &info);
            if (!vis) {
                std::fprintf(stderr, "%s\n", vis.error().Message().c_str());
                return 1;
            }
            RenderStats st;
            double tr = 0;
            Image img = render(**vis, &st, &tr);
            // The exact render again right beside it, so the ratio sees the same machine load.
            RenderStats est2;
            double tExact2 = 0;
            render(*exact, &est2, &tExact2);
            tExact2 = std::min(tExact2, tExact);
            double tVisExact = std::min(est2.timeVisibilityS, est.timeVisibilityS);
            auto m = CompareImages(img, ref, label, "exact");
            size_t ns = info.spheresPerObject.empty() ? 0 : info.spheresPerObject[0].second;
            std::printf("%-24s %7zu %9.3f %9.3f %8.2f %8.2f %8.4f %7.4f\n", label.c_str(), ns, tr,
                        st.timeVisibilityS, tExact2 / tr,
                        tVisExact / std::max(1e-9, st.timeVisibilityS), m ? m->relMse : -1.0,
                        m ? m->ssim : -1.0);
            std::fflush(stdout);
        }
    }
    return 0;
}
