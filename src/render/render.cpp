// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The VPL renderer (paper sections 1 and 4): camera rays, direct light from stratified emitter
// samples, indirect light gathered from the photon-map VPLs, every connection through Visibility.
#include "render/render.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "core/timer.h"
#include "math/rng.h"
#include "render/photons.h"
#include "render/render_scene.h"
#include "render/tiles.h"
#include "simd/simd.h"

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
    size_t count = 0;  // connections in points/contrib (the vectors are sized for the most)
    uint64_t directQueries = 0, indirectQueries = 0, blockedQueries = 0;
    double visibilityS = 0, shadeS = 0;
};

// Sums the contributions of the unblocked connections (the first ts.count of ts.points and
// ts.contrib) and counts the queries.
Vec3f Connect(const Visibility& visibility, const ShadingPoint& sp, LightKind kind,
              ThreadState& ts) {
    const size_t n = ts.count;
    if (n == 0) return Vec3f(0.0f);
    if (ts.blocked.size() < n) ts.blocked.resize(n);
    std::fill_n(ts.blocked.begin(), n, uint8_t(0));
    Timer timer;
    visibility.Occluded(sp, std::span<const Vec3f>(ts.points.data(), n), kind,
                        std::span<uint8_t>(ts.blocked.data(), n));
    ts.visibilityS += timer.Seconds();
    (kind == LightKind::Direct ? ts.directQueries : ts.indirectQueries) += n;
    // Branch-free and in order: adding +0 for a blocked connection leaves the sum as it is (the
    // sum starts at +0 and can never become -0), so the result is the skipping loop's.
    Vec3f sum(0.0f);
    uint64_t nBlocked = 0;
    for (size_t i = 0; i < n; ++i) {
        const bool b = ts.blocked[i] != 0;
        nBlocked += b;
        const Vec3f c = ts.contrib[i];
        sum.x += b ? 0.0f : c.x;
        sum.y += b ? 0.0f : c.y;
        sum.z += b ? 0.0f : c.z;
    }
    ts.blockedQueries += nBlocked;
    return sum;
}

// Makes room for n connections in ts.points and ts.contrib (never shrinks).
void Reserve(ThreadState& ts, size_t n) {
    if (ts.points.size() < n) {
        ts.points.resize(n);
        ts.contrib.resize(n);
    }
    ts.count = 0;
}

// The VPLs in structure-of-arrays form for GatherVpls, padded to a multiple of kNativeWidth.
struct VplArrays {
    size_t n = 0;
    std::vector<float> px, py, pz, nx, ny, nz, ex, ey, ez;  // position, normal, power
    std::vector<Vec3f> p;
    explicit VplArrays(const std::vector<Vpl>& vpls) {
        n = vpls.size();
        size_t padded = (n + kNativeWidth - 1) / kNativeWidth * kNativeWidth;
        for (auto* a : {&px, &py, &pz, &nx, &ny, &nz, &ex, &ey, &ez}) a->assign(padded, 0.0f);
        p.resize(n);
        for (size_t i = 0; i < n; ++i) {
            const Vpl& v = vpls[i];
            px[i] = v.p.x, py[i] = v.p.y, pz[i] = v.p.z;
            nx[i] = v.n.x, ny[i] = v.n.y, nz[i] = v.n.z;
            ex[i] = v.power.x, ey[i] = v.power.y, ez[i] = v.power.z;
            p[i] = v.p;
        }
    }
};

// The VPL connections of shading point x (normal n) into ts.points and ts.contrib, kNativeWidth
// VPLs at a time: d = y - x, w = d / |d|, kept when |d|^2 > 0, cos_x = n.w > 0 and
// cos_y = -n_y.w > 0, contribution power * min(cos_x cos_y / |d|^2, clamp) / pi. The fused
// multiply-adds are spelled out so the result is the same at every SIMD width and compiler (the
// products summed in the order the scalar loop was compiled to before).
void GatherVpls(const VplArrays& vpls, Vec3f x, Vec3f n, float clamp, ThreadState& ts) {
    constexpr int W = kNativeWidth;
    using vf = vfloat<W>;
    Reserve(ts, vpls.n);
    Vec3f* points = ts.points.data();
    Vec3f* contrib = ts.contrib.data();
    const vf hx(x.x), hy(x.y), hz(x.z), sx(n.x), sy(n.y), sz(n.z);
    const vf zero(0.0f), one(1.0f), clampV(clamp), invPi(1.0f / kPi);
    alignas(64) float cx[W], cy[W], cz[W];
    size_t m = 0;
    for (size_t i = 0; i < vpls.n; i += W) {
        vf dx = vf::LoadU(&vpls.px[i]) - hx, dy = vf::LoadU(&vpls.py[i]) - hy;
        vf dz = vf::LoadU(&vpls.pz[i]) - hz;
        vf d2 = Fma(dz, dz, Fma(dx, dx, dy * dy));
        vf inv = one / Sqrt(d2);
        vf wx = dx * inv, wy = dy * inv, wz = dz * inv;
        vf cosX = Fma(sz, wz, Fma(sx, wx, sy * wy));
        vf dotY = Fma(vf::LoadU(&vpls.nz[i]), wz,
                      Fma(vf::LoadU(&vpls.ny[i]), wy, vf::LoadU(&vpls.nx[i]) * wx));
        vf cosY = zero - dotY;  // = -dotY except at dotY = +0, which is not kept
        vbool<W> keep = (d2 > zero) & ~(cosX <= zero) & ~(dotY >= zero);
        uint32_t bits = keep.Bits() & LowLanes<W>(int(std::min<size_t>(W, vpls.n - i)));
        if (!bits) continue;
        vf g = (cosX * cosY) / d2;
        g = Select(clampV < g, clampV, g) * invPi;
        (vf::LoadU(&vpls.ex[i]) * g).Store(cx);
        (vf::LoadU(&vpls.ey[i]) * g).Store(cy);
        (vf::LoadU(&vpls.ez[i]) * g).Store(cz);
        for (; bits; bits &= bits - 1) {
            int j = std::countr_zero(bits);
            points[m] = vpls.p[i + j];
            contrib[m] = Vec3f(cx[j], cy[j], cz[j]);
            ++m;
        }
    }
    ts.count = m;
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
        // Spatially coherent order: consecutive lights handed to Visibility::Occluded are close.
        OrderVplsSpatially(vpls);
        const VplArrays vplSoA(vpls);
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
                        Reserve(ts, ts.samples.size());
                        Vec3f* points = ts.points.data();
                        Vec3f* contrib = ts.contrib.data();
                        size_t m = 0;
                        // Branch-free compaction: every sample is written, kept ones advance m.
                        for (const EmitterSample& e : ts.samples) {
                            Vec3f d = e.p - hit.p;
                            float d2 = LengthSquared(d);
                            Vec3f w = d * (1.0f / std::sqrt(d2));
                            float cosX = Dot(n, w), cosY = -Dot(e.n, w);
                            const bool keep = (d2 > 0) & !(cosX <= 0) & !(cosY <= 0);
                            points[m] = e.p;
                            contrib[m] = e.radianceOverPdf * (cosX * cosY / d2);
                            m += keep;
                        }
                        ts.count = m;
                        L +=
                            brdf * Connect(visibility, sp, LightKind::Direct, ts) * (1.0f / nLight);
                    }
                    // Indirect light: every VPL, geometry term clamped.
                    if (!vpls.empty()) {
                        GatherVpls(vplSoA, hit.p, n, clamp, ts);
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
