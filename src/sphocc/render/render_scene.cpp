// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// RenderScene construction (Embree scene, materials, emitter distribution), camera rays and
// emitter sampling.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>

#include <sphocc/core/log.h>
#include <sphocc/render/punctual_light.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/simd/dispatch.h>

namespace sphocc {

namespace {

std::string ObjectWhere(const Scene& scene, size_t i) {
    std::string where = scene.file.empty() ? std::string("scene") : scene.file.string();
    where += ": objects[" + std::to_string(i) + "]";
    if (!scene.objects[i].name.empty()) where += " (\"" + scene.objects[i].name + "\")";
    return where;
}

bool InUnitRange(const Vec3f& v) {
    return IsFinite(v) && v.x >= 0 && v.y >= 0 && v.z >= 0 && v.x <= 1 && v.y <= 1 && v.z <= 1;
}

}  // namespace

namespace {

// The boxes of what the image depends on (docs/rendering.md, "The VPL clamp"), from the camera
// rays through the centres of a grid of at most kViewGrid x kViewGrid cells over the image, the
// emitters and the punctual lights. view: the objects those rays hit (whole), the emitters and the
// lights, or the whole scene's box when that is empty; it bounds the offsets (MaxOffset) and the
// clamp's scale. An object far outside the view does not widen it (one object 1e7 units away once
// made the offset and the clamp distance 1e7 times larger: shadow rays left every surface far up
// and the clamp removed all indirect light). lit: the points those rays hit, the emitters and the
// lights (empty when there are none); the clamp's scale follows it, so that a seen object far
// larger than what the camera frames (a 10 km ground plane under a rock) does not set the clamp.
struct ViewBoxes {
    Bounds3f view, lit;
};

ViewBoxes ViewBounds(const RenderScene& rs, const Scene& scene) {
    constexpr int kViewGrid = 128;
    const Camera& c = scene.camera;
    const int nx = std::min(c.width, kViewGrid), ny = std::min(c.height, kViewGrid);
    std::vector<bool> seen(scene.objects.size(), false);
    ViewBoxes b;
    CameraRays rays(c);
    for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
            SurfaceHit hit;
            const float x = (float(i) + 0.5f) * float(c.width) / float(nx);
            const float y = (float(j) + 0.5f) * float(c.height) / float(ny);
            if (rs.Trace(rays.Origin(), rays.Direction(x, y), &hit)) {
                seen[hit.object] = true;
                b.lit.Extend(hit.p);
            }
        }
    }
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        if (scene.objects[i].IsEmitter()) b.lit.Extend(scene.objects[i].mesh.Bounds());
        if (seen[i] || scene.objects[i].IsEmitter()) b.view.Extend(scene.objects[i].mesh.Bounds());
    }
    for (const PunctualLight& l : scene.lights) {
        b.view.Extend(l.position);
        b.lit.Extend(l.position);
    }
    if (b.view.Empty()) b.view = rs.Bounds();
    return b;
}

// The largest magnitude of a triangle's vertex coordinates.
float TriangleMagnitude(const TriangleMesh& mesh, size_t t) {
    float m = 0;
    for (uint32_t v : mesh.triangles[t]) {
        const Vec3f& p = mesh.positions[v];
        m = std::max({m, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    }
    return m;
}

}  // namespace

Result<std::shared_ptr<const RenderScene>> PrepareScene(const Scene& scene, BuildQuality quality) {
    // Validate what the renderer relies on.
    if (scene.objects.empty()) {
        return MakeError(scene.file.empty() ? "scene" : scene.file.string(),
                         "the scene has no objects");
    }
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const SceneObject& o = scene.objects[i];
        if (o.mesh.triangles.empty())
            return MakeError(ObjectWhere(scene, i), "mesh has no triangles");
        if (!InUnitRange(o.albedo)) {
            return MakeError(ObjectWhere(scene, i), "albedo must be three numbers in [0, 1]");
        }
        if (o.surfaceAlbedo) {
            SPHOCC_TRY_STATUS(
                o.surfaceAlbedo->Check(o.mesh.triangles.size(), ObjectWhere(scene, i)));
        }
        if (!IsFinite(o.emission) || o.emission.x < 0 || o.emission.y < 0 || o.emission.z < 0) {
            return MakeError(ObjectWhere(scene, i), "emission must be three finite numbers >= 0");
        }
        if (o.triangleEmission) {
            const std::vector<Vec3f>& e = *o.triangleEmission;
            if (e.size() != o.mesh.triangles.size()) {
                return MakeError(ObjectWhere(scene, i),
                                 "the per-triangle emission does not match the mesh's triangles");
            }
            for (const Vec3f& c : e) {
                if (!IsFinite(c) || c.x < 0 || c.y < 0 || c.z < 0) {
                    return MakeError(ObjectWhere(scene, i),
                                     "a triangle's emission is not three finite numbers >= 0");
                }
            }
        }
        for (const Vec3f& p : o.mesh.positions) {
            if (!IsFinite(p))
                return MakeError(ObjectWhere(scene, i), "mesh has a non-finite vertex");
        }
    }
    for (size_t i = 0; i < scene.lights.size(); ++i) {
        std::string where = scene.file.empty() ? std::string("scene") : scene.file.string();
        where += ": lights[" + std::to_string(i) + "]";
        if (!scene.lights[i].name.empty()) where += " (\"" + scene.lights[i].name + "\")";
        SPHOCC_TRY_STATUS(CheckPunctualLight(scene.lights[i], where));
    }

    // Embree scene, geomId = object index.
    std::vector<const TriangleMesh*> meshPtrs;
    meshPtrs.reserve(scene.objects.size());
    for (const SceneObject& o : scene.objects) meshPtrs.push_back(&o.mesh);
    SPHOCC_TRY(ExactScene exact, ExactScene::Build(meshPtrs, quality));

    std::shared_ptr<RenderScene> rs(new RenderScene(std::move(exact)));
    rs->meshes_.reserve(scene.objects.size());
    for (const SceneObject& o : scene.objects) {
        rs->meshes_.push_back(o.mesh);
        rs->materials_.push_back({o.albedo, o.emission, o.IsEmitter()});
        rs->surfaces_.push_back(o.surfaceAlbedo);
        rs->triangleEmission_.push_back(o.IsEmitter() ? o.triangleEmission : nullptr);
        rs->bounds_.Extend(o.mesh.Bounds());
    }
    const ViewBoxes boxes = ViewBounds(*rs, scene);
    rs->viewScale_ = std::max(Length(boxes.view.Diagonal()), 1e-20f);
    rs->offset_ = RenderScene::kOffsetRelative * rs->viewScale_;
    rs->scale_ = rs->viewScale_;
    if (!boxes.lit.Empty()) {
        rs->scale_ = std::max(
            std::min(rs->scale_, RenderScene::kLitScaleFactor * Length(boxes.lit.Diagonal())),
            1e-20f);
    }
    // Per-triangle offsets, object by object (RenderScene::OffsetAt).
    for (const SceneObject& o : scene.objects) {
        rs->triangleBase_.push_back(rs->triangleOffset_.size());
        float largest = 0;
        for (size_t t = 0; t < o.mesh.triangles.size(); ++t) {
            const float eps = std::min(
                RenderScene::kOffsetPerMagnitude * TriangleMagnitude(o.mesh, t), rs->offset_);
            rs->triangleOffset_.push_back(eps);
            largest = std::max(largest, eps);
        }
        rs->objectOffset_.push_back(largest);
    }

    // Emitter triangles, weighted by area x radiance (mean of RGB); with per-triangle emission,
    // those that emit nothing are left out.
    std::vector<double> weights;
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const SceneObject& o = scene.objects[i];
        if (!o.IsEmitter()) continue;
        for (size_t t = 0; t < o.mesh.triangles.size(); ++t) {
            const Vec3f radiance = o.triangleEmission ? (*o.triangleEmission)[t] : o.emission;
            if (o.triangleEmission && !(EmitterWeight(radiance) > 0)) continue;
            const auto& tri = o.mesh.triangles[t];
            Vec3f p0 = o.mesh.positions[tri[0]];
            Vec3f e1 = o.mesh.positions[tri[1]] - p0;
            Vec3f e2 = o.mesh.positions[tri[2]] - p0;
            Vec3f ng = Cross(e1, e2);
            float len = Length(ng);
            if (!(len > 0)) continue;
            EmitterTriangle et{uint32_t(i), uint32_t(t), p0,
                               e1,          e2,          ng / len,
                               0.5f * len,  radiance,    rs->OffsetAt(uint32_t(i), uint32_t(t))};
            rs->emitters_.push_back(et);
            weights.push_back(double(et.area) * EmitterWeight(radiance));
            rs->emittedPower_ += Vec3d(radiance) * (double(et.area) * kPiD);
        }
    }
    rs->emitterDist_ = Distribution1D(weights);
    rs->weightTotal_ = rs->emitterDist_.Total();
    // Punctual lights that emit (a black one would only cost connections).
    for (const PunctualLight& l : scene.lights) {
        if (!(EmitterWeight(l.intensity) > 0)) continue;
        rs->punctual_.push_back(l);
        rs->emittedPower_ += PunctualFlux(l);
    }
    if (!rs->HasLights())
        LogWarning("%s: the scene has no emitters; the image will be black",
                   scene.file.empty() ? "scene" : scene.file.c_str());
    return std::shared_ptr<const RenderScene>(std::move(rs));
}

EmitterSample RenderScene::SampleEmitter(double u, float u2) const {
    double remapped = 0;
    size_t i = emitterDist_.Sample(u, &remapped);
    const EmitterTriangle& et = emitters_[i];
    Vec2f b = SampleUniformTriangle(float(remapped), u2);
    // p = b0 p0 + b1 p1 + b2 p2 with p1 = p0 + e1, p2 = p0 + e2, lifted by the offset.
    float b2 = 1.0f - b.x - b.y;
    EmitterSample s;
    s.p = et.LiftedP0() + et.e1 * b.y + et.e2 * b2;
    s.n = et.normal;
    // pdf(area) = weight(radiance) / weightTotal: the triangle's area cancels.
    s.radianceOverPdf = et.radiance * float(weightTotal_ / EmitterWeight(et.radiance));
    return s;
}

bool RenderScene::Trace(const Vec3f& org, const Vec3f& dir, SurfaceHit* hit) const {
    RayHit h = exact_.Intersect(org, dir, 0.0f, std::numeric_limits<float>::infinity());
    if (!h.Hit()) return false;
    const TriangleMesh& mesh = meshes_[h.geomId];
    const auto& tri = mesh.triangles[h.primId];
    // Rebuild the point from barycentrics: more accurate than org + t dir far from the origin.
    const Vec3f& p0 = mesh.positions[tri[0]];
    const Vec3f& p1 = mesh.positions[tri[1]];
    const Vec3f& p2 = mesh.positions[tri[2]];
    hit->p = p0 * (1.0f - h.u - h.v) + p1 * h.u + p2 * h.v;
    Vec3f ng = Cross(p1 - p0, p2 - p0);
    float len = Length(ng);
    hit->ng = len > 0 ? ng / len : Normalize(-dir);
    hit->object = h.geomId;
    hit->prim = h.primId;
    hit->u = h.u;
    hit->v = h.v;
    return true;
}

std::vector<uint32_t> RenderScene::PixelObjects(const Camera& camera, bool interiorOnly) const {
    CameraRays rays(camera);
    std::vector<uint32_t> ids(size_t(camera.width) * camera.height, kNoObject);
    for (int y = 0; y < camera.height; ++y) {
        for (int x = 0; x < camera.width; ++x) {
            SurfaceHit centre;
            if (!Trace(rays.Origin(), rays.Direction(x + 0.5f, y + 0.5f), &centre)) continue;
            uint32_t id = centre.object;
            if (interiorOnly) {
                for (int c = 0; c < 4 && id != kNoObject; ++c) {
                    SurfaceHit corner;
                    const bool same =
                        Trace(rays.Origin(),
                              rays.Direction(float(x + (c & 1)), float(y + (c >> 1))), &corner) &&
                        corner.object == id && std::abs(Dot(corner.ng, centre.ng)) >= kInteriorCos;
                    if (!same) id = kNoObject;
                }
            }
            ids[size_t(y) * camera.width + x] = id;
        }
    }
    return ids;
}

CameraRays::CameraRays(const Camera& camera)
    : origin_(camera.position), width_(camera.width), height_(camera.height) {
    forward_ = Normalize(camera.lookAt - camera.position);
    right_ = Normalize(Cross(forward_, camera.up));
    up_ = Cross(right_, forward_);
    tanHalfY_ = std::tan(0.5f * camera.fovYDeg * kPi / 180.0f);
    aspect_ = float(camera.width) / float(camera.height);
}

Vec3f CameraRays::Direction(float x, float y) const {
    float sx = (2.0f * x / float(width_) - 1.0f) * tanHalfY_ * aspect_;
    float sy = (1.0f - 2.0f * y / float(height_)) * tanHalfY_;
    return forward_ + right_ * sx + up_ * sy;
}

void SampleEmittersStratified(const RenderScene& rs, int n, Rng& rng,
                              CacheLineVector<EmitterSample>& out,
                              CacheLineVector<uint32_t>& perm) {
    out.clear();
    if (n <= 0 || !rs.HasEmitters()) return;
    perm.resize(size_t(n));
    for (int i = 0; i < n; ++i) perm[i] = uint32_t(i);
    for (int i = n - 1; i > 0; --i) std::swap(perm[i], perm[rng.UniformInt(uint32_t(i + 1))]);
    double invN = 1.0 / n;
    for (int i = 0; i < n; ++i) {
        double u = (i + rng.UniformD()) * invN;
        float u2 = float((perm[i] + rng.UniformD()) * invN);
        out.push_back(
            rs.SampleEmitter(std::min(u, 0x1.fffffffffffffp-1), std::min(u2, 0x1.fffffep-1f)));
    }
}

void LightArrays::Resize(size_t count) {
    n = count;
    const size_t room = (count + kMaxWidth - 1) / kMaxWidth * kMaxWidth + kMaxWidth;
    for (auto* a : {&px, &py, &pz, &nx, &ny, &nz, &wx, &wy, &wz, &remapped}) {
        if (a->size() != room) a->resize(room);
    }
    if (triangle.size() != room) triangle.resize(room);
    ClearPadding();
}

void LightArrays::ClearPadding() {
    for (auto* a : {&px, &py, &pz, &nx, &ny, &nz, &wx, &wy, &wz})
        std::fill(a->begin() + ptrdiff_t(n), a->end(), 0.0f);
}

int LatticeGenerator(int n) {
    if (n <= 2) return 1;
    const int centre = int(std::lround(n / 1.6180339887498949));
    int best = 1;
    int64_t bestD2 = -1;
    for (int g = std::max(1, centre - 16); g <= std::min(n - 1, centre + 16); ++g) {
        if (std::gcd(g, n) != 1) continue;
        // Squared minimum distance, in units of 1/n, over the lattice points i = 1..n-1.
        int64_t d2 = std::numeric_limits<int64_t>::max();
        for (int64_t i = 1; i < n; ++i) {
            const int64_t a = std::min<int64_t>(i, n - i);
            const int64_t bRaw = (i * g) % n, b = std::min<int64_t>(bRaw, n - bRaw);
            d2 = std::min(d2, a * a + b * b);
        }
        if (d2 > bestD2) bestD2 = d2, best = g;
    }
    return best;
}

EmitterPattern::EmitterPattern(const RenderScene& rs, int n) : rs_(&rs), n_(std::max(0, n)) {
    if (n_ == 0 || !rs.HasEmitters()) {
        n_ = 0;
        return;
    }
    g_ = LatticeGenerator(n_);
    vBase_.resize(size_t(n_) + kMaxWidth);  // slack: vector loads past the end, any width
    const float invNf = 1.0f / float(n_);
    for (int i = 0; i < n_; ++i) vBase_[size_t(i)] = (float((int64_t(i) * g_) % n_) + 0.5f) * invNf;
    // The CDF of Distribution1D over the same weights (PrepareScene), with the remapping factor.
    const auto emitters = rs.Emitters();
    cdf_.assign(emitters.size() + 1, 0.0);
    for (size_t t = 0; t < emitters.size(); ++t) {
        const EmitterTriangle& et = emitters[t];
        cdf_[t + 1] = cdf_[t] + std::max(0.0, double(et.area) * EmitterWeight(et.radiance));
        weight_.push_back(et.radiance *
                          float(rs.EmitterWeightTotal() / EmitterWeight(et.radiance)));
    }
    for (size_t t = 0; t < emitters.size(); ++t) {
        const double w = cdf_[t + 1] - cdf_[t];
        invWidth_.push_back(w > 0 ? 1.0 / w : 0.0);
    }
}

void EmitterPattern::Points(double s, float t, std::vector<std::pair<double, float>>& uv) const {
    uv.resize(size_t(n_));
    const double invN = 1.0 / n_;
    const float* vBase = vBase_.data();
    for (int i = 0; i < n_; ++i) {
        double u = (i + 0.5) * invN + s;
        if (u >= 1.0) u -= 1.0;
        float v = vBase[i] + t;
        if (v >= 1.0f) v -= 1.0f;
        uv[size_t(i)] = {std::min(u, 0x1.fffffffffffffp-1), std::min(v, 0x1.fffffep-1f)};
    }
}

void EmitterPattern::Sample(Rng& rng, LightArrays& out) const {
    // The loops are render_kernels.cpp's, at the active instruction set's width.
    AtActiveWidth([&](auto w) { SampleAt<decltype(w)::value>(rng, out); });
}

}  // namespace sphocc
