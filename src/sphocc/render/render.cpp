// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The VPL renderer (paper sections 1 and 4): camera rays, direct light from stratified emitter
// samples, indirect light gathered from the photon-map VPLs, every connection through Visibility.
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <span>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_arena.h>
#include <vector>

#include <sphocc/core/cache_line.h>
#include <sphocc/core/timer.h>
#include <sphocc/image/image_io.h>
#include <sphocc/math/rng.h>
#include <sphocc/render/photons.h>
#include <sphocc/render/punctual_light.h>
#include <sphocc/render/render.h>
#include <sphocc/render/render_kernels.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/render/tiles.h>
#include <sphocc/simd/dispatch.h>

namespace sphocc {

namespace {

constexpr uint64_t kCameraStream = 0x63616d657261ull;  // "camera"

// Side of the pixel blocks whose shading points share one tile-culling bound (docs/rendering.md,
// "Tile culling"; 8 culled better than 16 on the demo: docs/occlusion.md).
constexpr int kCullTile = 8;

// The render's SIMD loops (render_kernels.h) at the active instruction set's width.
Vec3f Connect(const Visibility& visibility, const ShadingPoint& sp, LightKind kind, ThreadState& ts,
              VisibilityTile* tile = nullptr) {
    return AtActiveWidth([&](auto w) {
        return RenderKernels::Connect<decltype(w)::value>(visibility, sp, kind, ts, tile);
    });
}

void Gather(const LightArrays& lights, Vec3f x, Vec3f n, float clamp, float scale, ThreadState& ts,
            bool select = false) {
    AtActiveWidth([&](auto w) {
        RenderKernels::Gather<decltype(w)::value>(lights, x, n, clamp, scale, ts, select);
    });
}

// The direct light of the punctual lights at sp, without the BRDF: one connection per light
// (PunctualConnections), through Connect without the tile (its emitter ball holds only the
// emitter triangles; Occluded gives the same answers).
Vec3f ConnectPunctual(std::span<const PunctualLight> lights, const Visibility& visibility,
                      const ShadingPoint& sp, ThreadState& ts) {
    ReserveConnections(ts, lights.size());
    const size_t m = PunctualConnections(lights, sp.p, sp.n, ts.points.data(), ts.cx.data(),
                                         ts.cy.data(), ts.cz.data());
    for (auto* c : {&ts.cx, &ts.cy, &ts.cz})
        std::fill_n(c->begin() + ptrdiff_t(m), kMaxWidth, 0.0f);
    ts.count = m;
    return Connect(visibility, sp, LightKind::Direct, ts);
}

// The ball centred on the bounding box of the points, of radius the largest distance from that
// centre to a point (not the smallest enclosing ball, but close to it for compact sets, and
// cheap); radius -1 when there are no points.
Sphere BoxCentredBall(std::span<const Vec3f> points) {
    if (points.empty()) return Sphere{Vec3f(0.0f), -1.0f};
    Bounds3f box;
    for (const Vec3f& p : points) box.Extend(p);
    const Vec3f centre = (box.lower + box.upper) * 0.5f;
    float radius = 0;
    for (const Vec3f& p : points) radius = std::max(radius, Length(p - centre));
    return Sphere{centre, radius};
}

// What shading a camera sample needs, shared by every block of a render: Trace() a block's
// camera rays, then Shade() each of its samples.
struct BlockShader {
    const RenderScene& rs;
    const Visibility& visibility;
    const CameraRays& rays;
    const EmitterPattern& emitterPattern;
    const LightArrays& vpls;
    uint64_t seed;
    int width, spp, nLight;
    float clamp;
    bool punctual;  // the punctual lights' direct light (with light samples > 0)

    // The camera samples of pixels [x0, x1) x [y0, y1) into ts.hits, pixel by pixel in rows,
    // samples in order; returns the BoxCentredBall of the hits that get shaded (radius -1 when
    // none).
    Sphere Trace(int x0, int y0, int x1, int y1, ThreadState& ts) const {
        ts.hits.clear();
        ts.shadedPoints.clear();
        for (int py = y0; py < y1; ++py) {
            for (int px = x0; px < x1; ++px) {
                const uint64_t pixel = uint64_t(py) * uint64_t(width) + uint64_t(px);
                for (int s = 0; s < spp; ++s) {
                    Rng rng(HashCombine(seed, pixel, uint64_t(s)), kCameraStream);
                    const float jx = rng.Uniform(), jy = rng.Uniform();
                    PrimaryHit h;
                    h.rng = rng;
                    h.dir = rays.Direction(px + jx, py + jy);
                    h.ok = rs.Trace(rays.Origin(), h.dir, &h.hit);
                    if (h.ok) {
                        // The albedo once per hit: the block's bound takes the shaded hits, and
                        // Shade reads it again.
                        h.albedo = rs.AlbedoAt(h.hit);
                        if (MaxComponent(h.albedo) > 0) ts.shadedPoints.push_back(h.hit.p);
                    }
                    ts.hits.push_back(h);
                }
            }
        }
        return BoxCentredBall(ts.shadedPoints);
    }

    // The radiance of camera sample h (a hit): emission seen from the front, direct light from
    // the emitter samples, indirect light from every VPL (tile: the block's culling context, or
    // null).
    Vec3f Shade(const PrimaryHit& h, ThreadState& ts, VisibilityTile* tile) const {
        constexpr float kInf = std::numeric_limits<float>::infinity();
        Rng rng = h.rng;
        const SurfaceHit& hit = h.hit;
        const RenderScene::Material& m = rs.MaterialOf(hit.object);
        Vec3f L(0.0f);
        // Emitters are seen from their front side only.
        if (m.emitter && Dot(hit.ng, h.dir) < 0) L += rs.EmissionAt(hit);
        const Vec3f albedo = h.albedo;
        if (!(MaxComponent(albedo) > 0)) return L;
        // Two-sided Lambertian: shade the side facing the viewer.
        const Vec3f n = Dot(hit.ng, h.dir) > 0 ? -hit.ng : hit.ng;
        const ShadingPoint sp{hit.p, n, hit.object, hit.prim, hit.u, hit.v};
        const Vec3f brdf = albedo * (1.0f / kPi);
        // Direct light: area estimator over stratified emitter samples.
        if (nLight > 0) {
            emitterPattern.Sample(rng, ts.emitterSamples);
            Gather(ts.emitterSamples, hit.p, n, kInf, 1.0f, ts);
            L += brdf * Connect(visibility, sp, LightKind::Direct, ts, tile) * (1.0f / nLight);
        }
        // Direct light of the punctual lights: one connection each, intensity x cos / d^2.
        if (punctual) L += brdf * ConnectPunctual(rs.Punctual(), visibility, sp, ts);
        // Indirect light: every VPL, geometry term clamped.
        if (vpls.n > 0) {
            Gather(vpls, hit.p, n, clamp, 1.0f / kPi, ts, tile != nullptr);
            L += brdf * Connect(visibility, sp, LightKind::Indirect, ts, tile);
        }
        return L;
    }
};

}  // namespace

Status CheckRenderable(const Scene& scene, const RenderScene* rs) {
    const std::string where = scene.file.empty() ? std::string("scene") : scene.file.string();
    const Camera& c = scene.camera;
    const RenderSettings& r = scene.render;
    if (!rs) return MakeError(where, "no prepared scene given to the renderer");
    if (rs->NumObjects() != scene.objects.size()) {
        return MakeError(where, "the prepared scene does not match the scene's objects");
    }
    SPHOCC_TRY_STATUS(CheckImageSize(c.width, c.height, where + ": camera"));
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
    const TickRate tickRate;  // converts the visibility ticks summed per thread
    SPHOCC_TRY_STATUS(CheckRenderable(scene, rsPtr.get()));
    const RenderScene& rs = *rsPtr;
    const RenderSettings& settings = scene.render;
    const int nThreads = ResolveThreads(options.threads);
    const float clamp = VplClamp(settings, rs);

    const PixelBounds full = PixelBounds::Full(scene.camera.width, scene.camera.height);
    const PixelBounds bounds = options.pixelBounds.Empty() ? full : options.pixelBounds;
    if (!full.Contains(bounds)) {
        return MakeError("pixel bounds", "must lie inside the " + std::to_string(full.x1) + " x " +
                                             std::to_string(full.y1) + " image");
    }
    Image image(bounds.Width(), bounds.Height());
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
        LightArrays vplArrays;
        vplArrays.Resize(vpls.size());
        vplPoints.resize(vpls.size());
        for (size_t i = 0; i < vpls.size(); ++i) {
            vplArrays.Set(i, vpls[i].p, vpls[i].n, vpls[i].power);
            vplPoints[i] = vpls[i].p;
        }
        timeVpl = vplTimer.Seconds();

        // Camera rays, direct light and VPL gathering, tile by tile.
        Timer renderTimer;
        const CameraRays rays(scene.camera);
        const int width = scene.camera.width;
        const int spp = settings.spp;
        const int nLight = rs.HasEmitters() ? settings.lightSamples : 0;
        const EmitterPattern emitterPattern(rs, nLight);
        // A ball around every emitter triangle (the Direct lights of every pixel), for the tile
        // culling; radius -1 when there are none.
        Sphere emitterBall{Vec3f(0.0f), -1.0f};
        if (nLight > 0) {
            std::vector<Vec3f> corners;
            for (const EmitterTriangle& t : rs.Emitters()) {
                corners.insert(corners.end(), {t.p0, t.p0 + t.e1, t.p0 + t.e2});
            }
            emitterBall = BoxCentredBall(corners);
            // Samples are convex combinations of the vertices, up to rounding.
            emitterBall.radius =
                emitterBall.radius * (1.0f + 1e-4f) + 1e-4f * Length(emitterBall.centre);
        }
        const BlockShader shader{rs,
                                 visibility,
                                 rays,
                                 emitterPattern,
                                 vplArrays,
                                 settings.seed,
                                 width,
                                 spp,
                                 nLight,
                                 clamp,
                                 settings.lightSamples > 0 && !rs.Punctual().empty()};
        // Per block of kCullTile x kCullTile pixels: every camera ray first, then, when the
        // back-end culls per tile, the bound of the block's shading points for the VPLs, then
        // the shading (docs/rendering.md, "Tile culling"). Each pixel's value depends only on
        // its own samples: the culling drops only what cannot block.
        // Blocks outside `bounds` are traced (for their culling bound) but not shaded.
        RenderTileRegions(full, bounds, options.progress, [&](int x0, int y0, int x1, int y1) {
            ThreadState& ts = threadStates.local();
            if (!ts.tileTried) {
                ts.tileTried = true;
                if (options.tileCulling && (!vpls.empty() || nLight > 0)) {
                    ts.tile = visibility.NewTile();
                }
            }
            Timer shadeTimer;
            for (int by0 = y0; by0 < y1; by0 += kCullTile) {
                for (int bx0 = x0; bx0 < x1; bx0 += kCullTile) {
                    const int bx1 = std::min(bx0 + kCullTile, x1);
                    const int by1 = std::min(by0 + kCullTile, y1);
                    if (!bounds.Overlaps({bx0, bx1, by0, by1})) continue;
                    const Sphere shaded = shader.Trace(bx0, by0, bx1, by1, ts);
                    VisibilityTile* tile = nullptr;
                    if (ts.tile && shaded.radius >= 0) {
                        const Sphere bound{shaded.centre, shaded.radius * (1.0f + 1e-5f) + 1e-30f};
                        // The block's culling is visibility work: timed as such.
                        const uint64_t t0 = Ticks();
                        visibility.BeginTile(*ts.tile, bound, vplPoints, emitterBall);
                        ts.visibilityTicks += TicksSince(t0);
                        tile = ts.tile.get();
                    }
                    size_t k = 0;
                    for (int py = by0; py < by1; ++py) {
                        for (int px = bx0; px < bx1; ++px) {
                            if (!bounds.Contains(px, py)) {
                                k += size_t(spp);
                                continue;
                            }
                            Vec3d sum(0.0);
                            for (int s = 0; s < spp; ++s) {
                                const PrimaryHit& h = ts.hits[k++];
                                if (h.ok) sum += Vec3d(shader.Shade(h, ts, tile));
                            }
                            image.Set(px - bounds.x0, py - bounds.y0, Vec3f(sum / double(spp)));
                        }
                    }
                }
            }
            ts.shadeS += shadeTimer.Seconds();
        });
        timeRender = renderTimer.Seconds();
    });

    if (stats) {
        const double secondsPerTick = tickRate.SecondsPerTick();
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
            st.timeVisibilityS += double(ts.visibilityTicks) * secondsPerTick;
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
