// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The VPL renderer (paper sections 1 and 4): camera rays, direct light from stratified emitter
// samples, indirect light gathered from the photon-map VPLs, every connection through Visibility.
#include "render/render.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/timer.h"
#include "math/rng.h"
#include "render/photons.h"
#include "render/render_scene.h"
#include "render/tiles.h"

namespace sphocc {

namespace {

constexpr uint64_t kCameraStream = 0x63616d657261ull;  // "camera"

// Per-thread scratch buffers and counters.
struct ThreadState {
    std::vector<EmitterSample> samples;
    std::vector<uint32_t> perm;
    std::vector<Vec3f> points;
    std::vector<Vec3f> contrib;
    std::vector<uint8_t> blocked;
    uint64_t directQueries = 0, indirectQueries = 0, blockedQueries = 0;
    double visibilityS = 0, shadeS = 0;
};

// Sums the contributions of the unblocked connections and counts the queries.
Vec3f Connect(const Visibility& visibility, const ShadingPoint& sp, LightKind kind,
              ThreadState& ts) {
    if (ts.points.empty()) return Vec3f(0.0f);
    ts.blocked.assign(ts.points.size(), 0);
    Timer timer;
    visibility.Occluded(sp, ts.points, kind, ts.blocked);
    ts.visibilityS += timer.Seconds();
    (kind == LightKind::Direct ? ts.directQueries : ts.indirectQueries) += ts.points.size();
    Vec3f sum(0.0f);
    for (size_t i = 0; i < ts.points.size(); ++i) {
        if (ts.blocked[i]) {
            ++ts.blockedQueries;
        } else {
            sum += ts.contrib[i];
        }
    }
    return sum;
}

}  // namespace

Status CheckRenderable(const Scene& scene, const RenderScene* rs) {
    const std::string where = scene.file.empty() ? std::string("scene") : scene.file.string();
    const Camera& c = scene.camera;
    const RenderSettings& r = scene.render;
    if (!rs) return MakeError(where, "no prepared scene given to the renderer");
    if (rs->NumObjects() != scene.objects.size()) {
        return MakeError(where, "the prepared scene does not match the scene's objects");
    }
    if (c.width <= 0 || c.height <= 0 || c.width > 65536 || c.height > 65536) {
        return MakeError(where + ": camera", "width and height must be in [1, 65536]");
    }
    if (!(c.fovYDeg > 0 && c.fovYDeg < 180)) {
        return MakeError(where + ": camera.fov_y_deg", "must be in (0, 180) degrees");
    }
    if (!IsFinite(c.position) || !IsFinite(c.lookAt) || !IsFinite(c.up)) {
        return MakeError(where + ": camera", "position, look_at and up must be finite");
    }
    Vec3f forward = c.lookAt - c.position;
    if (!(LengthSquared(forward) > 0)) {
        return MakeError(where + ": camera", "look_at must differ from position");
    }
    Vec3f right = Cross(Normalize(forward), c.up);
    if (!(Length(right) > 1e-6f * Length(c.up))) {
        return MakeError(where + ": camera.up", "must not be parallel to the view direction");
    }
    if (r.photons < 0) return MakeError(where + ": render.photons", "must be >= 0");
    if (r.lightSamples < 0) return MakeError(where + ": render.light_samples", "must be >= 0");
    if (r.spp < 1) return MakeError(where + ": render.spp", "must be >= 1");
    if (r.maxBounces < 0) return MakeError(where + ": render.max_bounces", "must be >= 0");
    if (std::isnan(r.clamp)) return MakeError(where + ": render.clamp", "must be a number");
    return {};
}

float VplClamp(const RenderSettings& settings, const RenderScene& rs) {
    if (settings.clamp > 0) return settings.clamp;
    float d = kDefaultClampDistance * rs.Scale();
    return 1.0f / (d * d);
}

Result<Image> Render(const Scene& scene, std::shared_ptr<const RenderScene> rsPtr,
                     const Visibility& visibility, const RenderOptions& options,
                     RenderStats* stats) {
    Timer total;
    SPHOCC_TRY_STATUS(CheckRenderable(scene, rsPtr.get()));
    const RenderScene& rs = *rsPtr;
    const RenderSettings& settings = scene.render;
    const int nThreads = ResolveThreads(options.threads);
    const float clamp = VplClamp(settings, rs);

    Image image(scene.camera.width, scene.camera.height);
    std::vector<Vpl> vpls;
    std::vector<Vec3f> vplPoints;
    tbb::enumerable_thread_specific<ThreadState> threadStates;
    double timeVpl = 0, timeRender = 0;

    tbb::task_arena arena(nThreads);
    arena.execute([&] {
        // Photon paths -> VPLs (section 1).
        Timer vplTimer;
        vpls = TracePhotons(rs, settings.photons, settings.maxBounces, settings.seed);
        timeVpl = vplTimer.Seconds();

        // Camera rays, direct light and VPL gathering, tile by tile.
        Timer renderTimer;
        const CameraRays rays(scene.camera);
        const int width = scene.camera.width;
        const int spp = settings.spp;
        const int nLight = rs.HasEmitters() ? settings.lightSamples : 0;
        RenderTiles(image, options.progress, [&](int px, int py) {
            ThreadState& ts = threadStates.local();
            Timer shadeTimer;
            Vec3d sum(0.0);
            const uint64_t pixel = uint64_t(py) * width + px;
            for (int s = 0; s < spp; ++s) {
                Rng rng(HashCombine(settings.seed, pixel, uint64_t(s)), kCameraStream);
                float jx = rng.Uniform(), jy = rng.Uniform();
                Vec3f dir = rays.Direction(px + jx, py + jy);
                SurfaceHit hit;
                if (!rs.Trace(rays.Origin(), dir, &hit)) continue;
                const RenderScene::Material& m = rs.MaterialOf(hit.object);
                Vec3f L(0.0f);
                // Emitters are seen from their front side only.
                if (m.emitter && Dot(hit.ng, dir) < 0) L += m.emission;
                // Two-sided Lambertian: shade the side facing the viewer.
                const Vec3f n = Dot(hit.ng, dir) > 0 ? -hit.ng : hit.ng;
                const ShadingPoint sp{hit.p, n, hit.object};
                const Vec3f brdf = m.albedo * (1.0f / kPi);
                if (MaxComponent(m.albedo) > 0) {
                    // Direct light: area estimator over stratified emitter samples.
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
                        L += brdf * Connect(visibility, sp, LightKind::Direct, ts) *
                             (1.0f / nLight);
                    }
                    // Indirect light: every VPL, geometry term clamped.
                    if (!vpls.empty()) {
                        ts.points.clear();
                        ts.contrib.clear();
                        for (const Vpl& v : vpls) {
                            Vec3f d = v.p - hit.p;
                            float d2 = LengthSquared(d);
                            if (!(d2 > 0)) continue;
                            Vec3f w = d * (1.0f / std::sqrt(d2));
                            float cosX = Dot(n, w), cosY = -Dot(v.n, w);
                            if (cosX <= 0 || cosY <= 0) continue;
                            float g = std::min(cosX * cosY / d2, clamp);
                            ts.points.push_back(v.p);
                            ts.contrib.push_back(v.power * (g * (1.0f / kPi)));
                        }
                        L += brdf * Connect(visibility, sp, LightKind::Indirect, ts);
                    }
                }
                sum += Vec3d(L);
            }
            ts.shadeS += shadeTimer.Seconds();
            return sum / double(spp);
        });
        timeRender = renderTimer.Seconds();
    });

    if (stats) {
        RenderStats st;
        st.width = scene.camera.width;
        st.height = scene.camera.height;
        st.photons = settings.photons;
        st.vpls = vpls.size();
        st.lightSamples = settings.lightSamples;
        st.spp = settings.spp;
        st.threads = nThreads;
        st.seed = settings.seed;
        st.clamp = clamp;
        st.visibilityMode = visibility.Name();
        for (const ThreadState& ts : threadStates) {
            st.directQueries += ts.directQueries;
            st.indirectQueries += ts.indirectQueries;
            st.blockedQueries += ts.blockedQueries;
            st.timeVisibilityS += ts.visibilityS;
            st.timeRenderThreadS += ts.shadeS;
        }
        st.visibilityQueries = st.directQueries + st.indirectQueries;
        st.timeVplS = timeVpl;
        st.timeRenderS = timeRender;
        st.timeTotalS = total.Seconds();
        *stats = st;
    }
    return image;
}

}  // namespace sphocc
