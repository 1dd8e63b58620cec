// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The reference path tracer: next-event estimation at every diffuse vertex, cosine-sampled
// bounces with Russian roulette, exact shadow rays.
#include <cmath>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_arena.h>
#include <vector>

#include <sphocc/core/timer.h>
#include <sphocc/math/rng.h>
#include <sphocc/math/sampling.h>
#include <sphocc/render/exact_visibility.h>
#include <sphocc/render/path_tracer.h>
#include <sphocc/render/punctual_light.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/render/tiles.h>

namespace sphocc {

namespace {

constexpr uint64_t kPathStream = 0x7061746873ull;  // "paths"

// Per-thread scratch, its buffers on cache lines of their own (cache_line.h).
struct PtThreadState {
    CacheLineVector<EmitterSample> samples;
    CacheLineVector<uint32_t> perm;
    CacheLineVector<Vec3f> points;
    CacheLineVector<Vec3f> contrib;
    CacheLineVector<uint8_t> blocked;
    std::vector<float> pcx, pcy, pcz;  // punctual connections' contributions
    uint64_t queries = 0, blockedQueries = 0;
    double visibilityS = 0, shadeS = 0;
};

// The sum of ts.contrib over the connections to ts.points that the exact shadow rays leave
// unblocked, counted in ts.
Vec3f UnblockedSum(const Visibility& visibility, const ShadingPoint& x, PtThreadState& ts) {
    ts.blocked.assign(ts.points.size(), 0);
    Timer visTimer;
    visibility.Occluded(x, ts.points, LightKind::Direct, ts.blocked);
    ts.visibilityS += visTimer.Seconds();
    ts.queries += ts.points.size();
    Vec3f direct(0.0f);
    for (size_t i = 0; i < ts.points.size(); ++i) {
        if (ts.blocked[i]) {
            ++ts.blockedQueries;
        } else {
            direct += ts.contrib[i];
        }
    }
    return direct;
}

}  // namespace

Result<Image> RenderPathTraced(const Scene& scene, std::shared_ptr<const RenderScene> rsPtr,
                               const PathTracerOptions& pt, const RenderOptions& options,
                               RenderStats* stats) {
    Timer total;
    SPHOCC_TRY_STATUS(CheckRenderable(scene, rsPtr.get()));
    if (pt.spp < 1 || pt.lightSamples < 1) {
        return MakeError("path tracer", "spp and light samples must be >= 1");
    }
    const RenderScene& rs = *rsPtr;
    const std::unique_ptr<Visibility> visibility = MakeExactVisibility(rsPtr);
    const int nThreads = ResolveThreads(options.threads);
    const int maxBounces =
        pt.directOnly ? 0 : (pt.maxBounces < 0 ? scene.render.maxBounces : pt.maxBounces);
    const uint64_t seed = scene.render.seed;

    Image image(scene.camera.width, scene.camera.height);
    tbb::enumerable_thread_specific<PtThreadState> threadStates;
    double timeRender = 0;

    tbb::task_arena arena(nThreads);
    arena.execute([&] {
        Timer renderTimer;
        const CameraRays rays(scene.camera);
        const int width = scene.camera.width;
        const int nLight = rs.HasEmitters() ? pt.lightSamples : 0;
        const std::span<const PunctualLight> punctual = rs.Punctual();
        RenderTiles(image, options.progress, [&](int px, int py) {
            PtThreadState& ts = threadStates.local();
            std::vector<float>& pcx = ts.pcx;
            std::vector<float>& pcy = ts.pcy;
            std::vector<float>& pcz = ts.pcz;
            Timer shadeTimer;
            Vec3d sum(0.0);
            const uint64_t pixel = uint64_t(py) * width + px;
            for (int s = 0; s < pt.spp; ++s) {
                Rng rng(HashCombine(seed, pixel, uint64_t(s)), kPathStream);
                Vec3f org = rays.Origin();
                Vec3f dir = rays.Direction(px + rng.Uniform(), py + rng.Uniform());
                Vec3f throughput(1.0f);
                Vec3f L(0.0f);
                for (int depth = 0; depth <= maxBounces; ++depth) {
                    SurfaceHit hit;
                    if (!rs.Trace(org, dir, &hit)) break;
                    const RenderScene::Material& m = rs.MaterialOf(hit.object);
                    if (depth == 0 && m.emitter && Dot(hit.ng, dir) < 0) L += rs.EmissionAt(hit);
                    const Vec3f n = Dot(hit.ng, dir) > 0 ? -hit.ng : hit.ng;
                    const Vec3f albedo = rs.AlbedoAt(hit);
                    if (!(MaxComponent(albedo) > 0)) break;
                    const Vec3f brdf = albedo * (1.0f / kPi);
                    const ShadingPoint x{hit.p, n, hit.object, hit.prim, hit.u, hit.v};

                    // Next-event estimation.
                    if (nLight > 0) {
                        SampleEmittersStratified(rs, nLight, rng, ts.samples, ts.perm);
                        ts.points.clear();
                        ts.contrib.clear();
                        for (const EmitterSample& e : ts.samples) {
                            Vec3f d = e.p - hit.p;
                            float d2 = LengthSquared(d);
                            if (!(d2 > 0)) continue;
                            Vec3f w = d * (1.0f / std::sqrt(d2));
                            float cosX = Dot(n, w), cosY = -Dot(e.n, w);
                            if (cosX <= 0 || cosY <= 0) continue;
                            ts.points.push_back(e.p);
                            ts.contrib.push_back(e.radianceOverPdf * (cosX * cosY / d2));
                        }
                        if (!ts.points.empty()) {
                            const Vec3f direct = UnblockedSum(*visibility, x, ts);
                            L += throughput * brdf * direct * (1.0f / nLight);
                        }
                    }
                    // The punctual lights: one connection each (render/punctual_light.h).
                    if (!punctual.empty()) {
                        ts.points.resize(punctual.size());
                        ts.contrib.resize(punctual.size());
                        pcx.resize(punctual.size());
                        pcy.resize(punctual.size());
                        pcz.resize(punctual.size());
                        const size_t m = PunctualConnections(punctual, hit.p, n, ts.points.data(),
                                                             pcx.data(), pcy.data(), pcz.data());
                        ts.points.resize(m);
                        ts.contrib.resize(m);
                        for (size_t i = 0; i < m; ++i)
                            ts.contrib[i] = Vec3f(pcx[i], pcy[i], pcz[i]);
                        if (m > 0) {
                            L += throughput * brdf * UnblockedSum(*visibility, x, ts);
                        }
                    }
                    if (depth == maxBounces) break;

                    // Cosine-sampled bounce: brdf x cos / pdf = albedo; Russian roulette by the
                    // largest albedo component.
                    float q = std::min(1.0f, MaxComponent(albedo));
                    if (rng.Uniform() >= q) break;
                    throughput *= albedo * (1.0f / q);
                    dir = Frame::FromZ(n).ToWorld(
                        SampleCosineHemisphere(rng.Uniform(), rng.Uniform()));
                    org = hit.p + n * rs.OffsetAt(x);
                }
                sum += Vec3d(L);
            }
            ts.shadeS += shadeTimer.Seconds();
            return sum / double(pt.spp);
        });
        timeRender = renderTimer.Seconds();
    });

    if (stats) {
        RenderStats st;
        st.width = scene.camera.width;
        st.height = scene.camera.height;
        st.lightSamples = pt.lightSamples;
        st.spp = pt.spp;
        st.threads = nThreads;
        st.seed = seed;
        st.visibilityMode = "exact (path tracer)";
        for (const PtThreadState& ts : threadStates) {
            st.directQueries += ts.queries;
            st.blockedQueries += ts.blockedQueries;
            st.timeVisibilityS += ts.visibilityS;
            st.timeRenderThreadS += ts.shadeS;
        }
        st.visibilityQueries = st.directQueries;
        st.timeRenderS = timeRender;
        st.timeTotalS = total.Seconds();
        *stats = st;
    }
    return image;
}

}  // namespace sphocc
