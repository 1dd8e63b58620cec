// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// RenderScene: the Embree scene, per-object materials and the emitter distribution shared by the
// VPL renderer, the reference path tracer and the exact visibility back-end.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include <sphocc/core/cache_line.h>
#include <sphocc/core/error.h>
#include <sphocc/exact/exact_scene.h>
#include <sphocc/math/rng.h>
#include <sphocc/math/sampling.h>
#include <sphocc/math/vec.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/render/visibility.h>
#include <sphocc/scene/scene.h>

namespace sphocc {

// One emitting triangle: world-space corner and edges, unit front normal (v1-v0)x(v2-v0), area,
// the radiance it emits from its front side (constant over it) and its self-intersection offset
// (RenderScene::OffsetAt).
struct EmitterTriangle {
    uint32_t object = 0;
    uint32_t triangle = 0;
    Vec3f p0, e1, e2;
    Vec3f normal;
    float area = 0;
    Vec3f radiance;
    float offset = 0;
    // The corner the samples are built from: p0 lifted off the triangle by `offset` along the
    // front normal, so that every sample lies that far in front of it (docs/rendering.md,
    // "Self-intersection offsets").
    Vec3f LiftedP0() const { return p0 + normal * offset; }
};

// A point sampled on the emitters: position (lifted off the emitter by its triangle's offset
// along the front normal), unit front normal, and radiance / pdf(area), the per-sample weight of
// the area estimator (pdf is per unit area over all emitters).
struct EmitterSample {
    Vec3f p;
    Vec3f n;
    Vec3f radianceOverPdf;
};

// A surface hit with everything shading needs: position rebuilt from barycentrics, unit geometric
// normal (front orientation, not yet flipped towards anyone) and the object hit.
struct SurfaceHit {
    Vec3f p;
    Vec3f ng;
    uint32_t object = 0;
    uint32_t prim = 0;   // the triangle of the object's mesh, with the barycentrics of its
    float u = 0, v = 0;  // vertices 1 and 2
};

// The emitter weight of a radiance: the mean of its RGB components (docs/rendering.md).
inline float EmitterWeight(const Vec3f& radiance) {
    return (radiance.x + radiance.y + radiance.z) / 3.0f;
}

class RenderScene;

// Scene geometry prepared for rendering: an Embree scene of every object (geomId = object index)
// used for camera rays and photon tracing whatever the visibility mode (and for the shadow rays
// of exact visibility), plus light sampling data (emitter triangles and the punctual lights).
// `quality`: the BVH's. High for exact shadow rays; a back-end that casts none through this
// scene (sphere visibility) builds Low, about 4 times cheaper to build and within 0-20% of
// High's speed for the camera and photon rays (docs/rendering.md, "Preparation").
Result<std::shared_ptr<const RenderScene>> PrepareScene(const Scene& scene,
                                                        BuildQuality quality = BuildQuality::High);

class RenderScene {
  public:
    struct Material {
        Vec3f albedo;
        Vec3f emission;
        bool emitter = false;
    };

    const ExactScene& Exact() const { return exact_; }
    size_t NumObjects() const { return materials_.size(); }
    const Material& MaterialOf(uint32_t object) const { return materials_[object]; }
    // The albedo at a hit (docs/rendering.md, "Albedo"): the object's constant albedo, or its
    // SurfaceAlbedo at the hit's triangle and barycentrics.
    Vec3f AlbedoAt(const SurfaceHit& hit) const {
        const SurfaceAlbedo* s = surfaces_[hit.object].get();
        return s ? s->At(hit.prim, hit.u, hit.v) : materials_[hit.object].albedo;
    }
    // The radiance an emitter's hit triangle emits from its front side: the object's emission,
    // or its triangle's (SceneObject::triangleEmission).
    Vec3f EmissionAt(const SurfaceHit& hit) const {
        const std::vector<Vec3f>* e = triangleEmission_[hit.object].get();
        return e ? (*e)[hit.prim] : materials_[hit.object].emission;
    }
    std::span<const EmitterTriangle> Emitters() const { return emitters_; }
    // Emitting triangles (area lights); HasLights: those or punctual lights.
    bool HasEmitters() const { return !emitters_.empty(); }
    // The scene's point and spot lights (render/punctual_light.h), those that emit.
    std::span<const PunctualLight> Punctual() const { return punctual_; }
    bool HasLights() const { return HasEmitters() || !punctual_.empty(); }
    // Sum over emitter triangles of area x EmitterWeight(radiance).
    double EmitterWeightTotal() const { return weightTotal_; }
    // Total power emitted: the sum of area x pi x radiance (Lambertian emitters, one side) and
    // the punctual lights' PunctualFlux.
    Vec3d EmittedPower() const { return emittedPower_; }
    Bounds3f Bounds() const { return bounds_; }
    // The length that sets the default VPL clamp (docs/rendering.md, "The VPL clamp"): the
    // diagonal of the box around the objects the camera sees and the emitters (the whole scene's
    // when that is empty), but at most kLitScaleFactor x the diagonal of the lit region's box.
    float Scale() const { return scale_; }
    // The diagonal of the box around the objects the camera sees and the emitters (the whole
    // scene's when that is empty): the bound of every offset (MaxOffset).
    float ViewScale() const { return viewScale_; }
    static constexpr float kLitScaleFactor = 2.0f;

    // Self-intersection offsets, in scene units (docs/rendering.md, "Self-intersection
    // offsets"): a point on triangle `prim` of `object` is lifted off its surface by
    // kOffsetPerMagnitude x the largest coordinate magnitude of the triangle's vertices (a bound
    // of the float rounding in the point and in a ray's intersection with that triangle), never
    // more than MaxOffset(). prim = ShadingPoint::kNoPrim (a point of unknown triangle): the
    // object's largest (ObjectOffset); an object out of range: MaxOffset().
    float OffsetAt(uint32_t object, uint32_t prim) const {
        if (object >= objectOffset_.size()) return offset_;
        if (prim == ShadingPoint::kNoPrim) return objectOffset_[object];
        return triangleOffset_[triangleBase_[object] + prim];
    }
    float OffsetAt(const ShadingPoint& x) const { return OffsetAt(x.object, x.prim); }
    // The largest offset of the object's points.
    float ObjectOffset(uint32_t object) const {
        return object < objectOffset_.size() ? objectOffset_[object] : offset_;
    }
    // The bound of every offset: kOffsetRelative x ViewScale().
    float MaxOffset() const { return offset_; }
    static constexpr float kOffsetPerMagnitude = 1e-6f;
    static constexpr float kOffsetRelative = 1e-4f;

    // A point on the emitters chosen by area x radiance: u picks the triangle through the CDF
    // (its remapped value and u2 pick the point inside it). u, u2 in [0, 1).
    EmitterSample SampleEmitter(double u, float u2) const;

    // Closest hit along org + t dir, t in (0, inf); false on a miss.
    bool Trace(const Vec3f& org, const Vec3f& dir, SurfaceHit* hit) const;

    // The object seen through each pixel of the camera's image, used to compare images region by
    // region: kNoObject where the ray through the centre misses or, with interiorOnly, where the
    // rays through the pixel's four corners do not all see that object on a face of the same
    // orientation (|cos| >= kInteriorCos between their geometric normals). Such mixed pixels (an
    // object's silhouette, or the edge between a block's top and front) average very different
    // radiances, and a render with few jittered rays per pixel matches a converged one there only
    // in expectation; region means over them would measure sampling noise, not the light transport.
    static constexpr uint32_t kNoObject = 0xffffffffu;
    static constexpr float kInteriorCos = 0.9f;
    std::vector<uint32_t> PixelObjects(const Camera& camera, bool interiorOnly = true) const;

  private:
    friend Result<std::shared_ptr<const RenderScene>> PrepareScene(const Scene& scene,
                                                                   BuildQuality quality);
    explicit RenderScene(ExactScene exact) : exact_(std::move(exact)) {}

    ExactScene exact_;
    std::vector<TriangleMesh> meshes_;
    std::vector<Material> materials_;
    std::vector<std::shared_ptr<const SurfaceAlbedo>> surfaces_;  // per object, null: constant
    std::vector<std::shared_ptr<const std::vector<Vec3f>>> triangleEmission_;  // null: constant
    std::vector<EmitterTriangle> emitters_;
    std::vector<PunctualLight> punctual_;
    Distribution1D emitterDist_;
    double weightTotal_ = 0;
    Vec3d emittedPower_;
    Bounds3f bounds_;
    float scale_ = 1, viewScale_ = 1, offset_ = 1e-4f;
    std::vector<float> triangleOffset_;  // per triangle of every object, object by object
    std::vector<size_t> triangleBase_;   // per object: its first triangle's index there
    std::vector<float> objectOffset_;    // per object: its triangles' largest
};

// A pinhole camera ray generator (image x along forward x up, image y along -up, pixel (0,0)
// top-left, fovYDeg the full vertical field of view).
class CameraRays {
  public:
    explicit CameraRays(const Camera& camera);
    // Direction (not normalised) through image position (x, y) in pixels, (0, 0) the top-left
    // corner of pixel (0, 0).
    Vec3f Direction(float x, float y) const;
    Vec3f Origin() const { return origin_; }

  private:
    Vec3f origin_, forward_, right_, up_;
    float tanHalfY_ = 0, aspect_ = 1;
    int width_ = 1, height_ = 1;
};

// Fills `out` with n stratified emitter samples: the CDF coordinate is stratified in n strata and
// the in-triangle coordinate takes the strata in a random permutation (Latin hypercube).
void SampleEmittersStratified(const RenderScene& rs, int n, Rng& rng,
                              CacheLineVector<EmitterSample>& out,
                              CacheLineVector<uint32_t>& permScratch);

// Light points in structure-of-arrays form, padded with zeros to a multiple of the widest SIMD
// width (plus one vector of slack): position, unit normal of the surface they lie on, and the
// weight each connection is scaled by (a VPL's power, an emitter sample's radiance / pdf). n is the
// number of real points; remapped and triangle are EmitterPattern's scratch.
struct LightArrays {
    size_t n = 0;
    CacheLineVector<float> px, py, pz, nx, ny, nz, wx, wy, wz;
    CacheLineVector<float> remapped;
    CacheLineVector<uint32_t> triangle;
    // Sizes every array for count points and zeroes the padding lanes.
    void Resize(size_t count);
    // Zeroes the padding lanes (after vector stores that ran past n).
    void ClearPadding();
    void Set(size_t i, const Vec3f& pos, const Vec3f& normal, const Vec3f& weight) {
        px[i] = pos.x, py[i] = pos.y, pz[i] = pos.z;
        nx[i] = normal.x, ny[i] = normal.y, nz[i] = normal.z;
        wx[i] = weight.x, wy[i] = weight.y, wz[i] = weight.z;
    }
    Vec3f Position(size_t i) const { return Vec3f(px[i], py[i], pz[i]); }
};

// Stratified emitter samples from a precomputed pattern (the direct light of the VPL renderer).
// The pattern is the n-point rank-1 lattice u_i = (i + 1/2) / n, v_i = (g i mod n + 1/2) / n, its
// generator g coprime with n and chosen near n / golden ratio for the largest distance between
// lattice points (LatticeGenerator): a Latin hypercube whose points also spread evenly over the
// square. Per camera sample, Sample() draws a shift (s, t) from the caller's stream and uses
// (u_i + s mod 1, v_i + t mod 1) (Cranley-Patterson rotation, a randomly shifted lattice rule):
// still one point per stratum in each coordinate, and each point uniform on the square, so the
// estimator stays unbiased. u picks the emitter triangle through the area x radiance CDF (walked
// in order, the shifted u_i increase but for one wrap) and, remapped, the point in it with v, as
// RenderScene::SampleEmitter.
class EmitterPattern {
  public:
    EmitterPattern(const RenderScene& rs, int n);
    int Count() const { return n_; }
    // out = the n samples for this camera sample (2 numbers drawn from rng). Weights are
    // radiance / pdf(area).
    void Sample(Rng& rng, LightArrays& out) const;
    // The pattern's (u, v) for shift (s, t), as Sample() uses them (tests).
    void Points(double s, float t, std::vector<std::pair<double, float>>& uv) const;
    int Generator() const { return g_; }

  private:
    // Sample() at SIMD width W (render_kernels.cpp, compiled once per instruction set).
    template <int W>
    void SampleAt(Rng& rng, LightArrays& out) const;

    const RenderScene* rs_;
    int n_ = 0, g_ = 1;
    std::vector<float> vBase_;      // (g i mod n + 1/2) / n
    std::vector<double> cdf_;       // size T + 1, as the emitter distribution
    std::vector<double> invWidth_;  // 1 / (cdf[t + 1] - cdf[t]), 0 for empty bins
    std::vector<Vec3f> weight_;     // radiance / pdf(area) of each triangle
};

// The generator of EmitterPattern's n-point lattice: among the g coprime with n within 16 of
// n / golden ratio, the one whose lattice has the largest minimum (toroidal) distance between
// points, the smallest such g on ties. 1 for n <= 2.
int LatticeGenerator(int n);

}  // namespace sphocc
