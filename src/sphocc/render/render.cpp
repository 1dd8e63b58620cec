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
#include <sphocc/render/render.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/render/tiles.h>
#include <sphocc/simd/simd.h>

namespace sphocc {

namespace {

constexpr uint64_t kCameraStream = 0x63616d657261ull;  // "camera"

// Side of the pixel blocks whose shading points share one tile-culling bound (docs/rendering.md,
// "Tile culling"; 8 culled better than 16 on the demo: docs/occlusion.md).
constexpr int kCullTile = 8;

// A camera sample's primary hit, traced before the block is shaded.
struct PrimaryHit {
    SurfaceHit hit;
    Vec3f dir;
    Rng rng;  // the sample's camera stream past the jitter, for its shading
    bool ok = false;
};

// Per-thread scratch buffers and counters.
struct ThreadState {
    LightArrays emitterSamples;
    // The kept connections: light points (for Visibility) and the contributions in
    // structure-of-arrays form, zero-padded to a multiple of kNativeWidth.
    CacheLineVector<Vec3f> points;
    CacheLineVector<float> cx, cy, cz;
    CacheLineVector<uint8_t> blocked;
    size_t count = 0;  // connections in points and cx, cy, cz
    // Tile culling: the back-end's context (null: none), the block's primary hits, and the
    // VPLs kept by Gather as bits (bit i % 32 of word i / 32).
    std::unique_ptr<VisibilityTile> tile;
    bool tileTried = false;
    CacheLineVector<PrimaryHit> hits;
    CacheLineVector<Vec3f> shadedPoints;  // the block's hits that get shaded
    CacheLineVector<uint32_t> selected;
    uint64_t directQueries = 0, indirectQueries = 0, blockedQueries = 0;
    uint64_t visibilityTicks = 0;  // Ticks() inside Visibility calls
    double shadeS = 0;
};

// Makes room for n connections plus a vector of padding (never shrinks).
void Reserve(ThreadState& ts, size_t n) {
    const size_t room = n + 2 * kNativeWidth;
    if (ts.cx.size() < room) {
        ts.points.resize(room);
        ts.cx.resize(room);
        ts.cy.resize(room);
        ts.cz.resize(room);
        ts.blocked.resize(room);
    }
    ts.count = 0;
}

// Sums the contributions of the unblocked connections (the first ts.count of ts.points and
// ts.cx, cy, cz) and counts the queries. The sum runs in kNativeWidth lane-wise partial sums
// (connection i into lane i mod W, in order; a blocked connection adds +0, which leaves a sum
// that starts at +0 as it is), then the W lane sums added in lane order: the same for any thread
// count, but not across SIMD widths (docs/rendering.md).
Vec3f Connect(const Visibility& visibility, const ShadingPoint& sp, LightKind kind, ThreadState& ts,
              VisibilityTile* tile = nullptr) {
    constexpr int W = kNativeWidth;
    using vf = vfloat<W>;
    const size_t n = ts.count;
    if (n == 0) return Vec3f(0.0f);
    std::fill_n(ts.blocked.begin(), n, uint8_t(0));
    const uint64_t t0 = Ticks();
    if (tile) {
        visibility.OccludedInTile(*tile, sp, std::span<const Vec3f>(ts.points.data(), n),
                                  ts.selected, kind, std::span<uint8_t>(ts.blocked.data(), n));
    } else {
        visibility.Occluded(sp, std::span<const Vec3f>(ts.points.data(), n), kind,
                            std::span<uint8_t>(ts.blocked.data(), n));
    }
    ts.visibilityTicks += TicksSince(t0);
    (kind == LightKind::Direct ? ts.directQueries : ts.indirectQueries) += n;
    const vf zero(0.0f);
    vf sx = zero, sy = zero, sz = zero;
    uint64_t nBlocked = 0;
    for (size_t i = 0; i < n; i += W) {
        // Lanes past n hold zero contributions (Gather pads them); their blocked bytes are stale.
        const uint32_t bits =
            NonZeroBytes<W>(&ts.blocked[i]) & LowLanes<W>(int(std::min<size_t>(W, n - i)));
        nBlocked += uint64_t(std::popcount(bits));
        const vbool<W> b = vbool<W>::FromBits(bits);
        sx = sx + Select(b, zero, vf::LoadU(&ts.cx[i]));
        sy = sy + Select(b, zero, vf::LoadU(&ts.cy[i]));
        sz = sz + Select(b, zero, vf::LoadU(&ts.cz[i]));
    }
    ts.blockedQueries += nBlocked;
    alignas(64) float lx[W], ly[W], lz[W];
    sx.Store(lx);
    sy.Store(ly);
    sz.Store(lz);
    Vec3f sum(0.0f);
    for (int j = 0; j < W; ++j) sum += Vec3f(lx[j], ly[j], lz[j]);
    return sum;
}

// The connections of shading point x (normal n) to the lights into ts (points, cx, cy, cz),
// kNativeWidth lights at a time: d = y - x, kept when |d|^2 > 0, cos_x = n.d / |d| > 0 and
// cos_y = -n_y.d / |d| > 0, contribution weight * min(cos_x cos_y / |d|^2, clamp) * scale (VPLs:
// power, the clamp, 1 / pi; emitter samples: radiance / pdf, no clamp (+inf), 1). The fused
// multiply-adds are spelled out so the result is the same at every SIMD width and compiler.
// With `select`, also ts.selected: bit i % 32 of word i / 32 set for each light i kept.
void Gather(const LightArrays& lights, Vec3f x, Vec3f n, float clamp, float scale, ThreadState& ts,
            bool select = false) {
    constexpr int W = kNativeWidth;
    using vf = vfloat<W>;
    Reserve(ts, lights.n);
    float* cx = ts.cx.data();
    float* cy = ts.cy.data();
    float* cz = ts.cz.data();
    Vec3f* points = ts.points.data();
    const vf hx(x.x), hy(x.y), hz(x.z), sx(n.x), sy(n.y), sz(n.z);
    const vf zero(0.0f), one(1.0f), clampV(clamp), scaleV(scale);
    // The light arrays as local pointers: loaded once, not after every store.
    const float *lpx = lights.px.data(), *lpy = lights.py.data(), *lpz = lights.pz.data();
    const float *lnx = lights.nx.data(), *lny = lights.ny.data(), *lnz = lights.nz.data();
    const float *lwx = lights.wx.data(), *lwy = lights.wy.data(), *lwz = lights.wz.data();
    const size_t nLights = lights.n;
    uint32_t* selected = nullptr;
    if (select) {
        ts.selected.assign((nLights + 31) / 32, 0u);
        selected = ts.selected.data();
    }
    size_t m = 0;
    for (size_t i = 0; i < nLights; i += W) {
        const vf px = vf::LoadU(lpx + i), py = vf::LoadU(lpy + i), pz = vf::LoadU(lpz + i);
        vf dx = px - hx, dy = py - hy, dz = pz - hz;
        vf d2 = Fma(dz, dz, Fma(dx, dx, dy * dy));
        // cos_x / |d| = n.d / |d|^2 and cos_y / |d| = -n_y.d / |d|^2: one division, no square
        // root, and each factor stays in range whatever the scene's scale.
        vf inv2 = one / d2;
        vf dotX = Fma(sz, dz, Fma(sx, dx, sy * dy));
        vf dotY = Fma(vf::LoadU(lnz + i), dz, Fma(vf::LoadU(lny + i), dy, vf::LoadU(lnx + i) * dx));
        vbool<W> keep = (d2 > zero) & ~(dotX <= zero) & ~(dotY >= zero);
        uint32_t bits = keep.Bits() & LowLanes<W>(int(std::min<size_t>(W, nLights - i)));
        if (selected) selected[i / 32] |= bits << (i % 32);
        if (!bits) continue;
        vf g = (dotX * inv2) * ((zero - dotY) * inv2);  // cos_x cos_y / |d|^2
        g = Select(clampV < g, clampV, g) * scaleV;
        CompressStore(cx + m, vf::LoadU(lwx + i) * g, bits);
        CompressStore(cy + m, vf::LoadU(lwy + i) * g, bits);
        CompressStore(cz + m, vf::LoadU(lwz + i) * g, bits);
        CompressStore3(reinterpret_cast<float*>(points + m), px, py, pz, bits);
        m += size_t(std::popcount(bits));
    }
    // Zero contributions in the padding lanes of the last vector Connect reads.
    zero.StoreU(cx + m);
    zero.StoreU(cy + m);
    zero.StoreU(cz + m);
    ts.count = m;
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

    bool Shaded(const SurfaceHit& hit) const { return MaxComponent(rs.AlbedoAt(hit)) > 0; }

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
                    if (h.ok && Shaded(h.hit)) ts.shadedPoints.push_back(h.hit.p);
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
        if (m.emitter && Dot(hit.ng, h.dir) < 0) L += m.emission;
        const Vec3f albedo = rs.AlbedoAt(hit);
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
        const BlockShader shader{rs,        visibility,    rays,  emitterPattern,
                                 vplArrays, settings.seed, width, spp,
                                 nLight,    clamp};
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
