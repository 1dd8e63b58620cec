// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Scene: plain data the renderer consumes (camera, objects in world space, render settings).
// src/sphocc/scene/scene_json.h fills it from the JSON scene description (docs/scene-format.md).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <sphocc/core/file.h>
#include <sphocc/math/sphere.h>
#include <sphocc/math/vec.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/scene/surface_albedo.h>

namespace sphocc {

// Pinhole camera. Image x runs along forward x up, image y along -up; pixel (0,0) is top-left;
// fovYDeg is the full vertical field of view.
struct Camera {
    Vec3f position{0.0f, 0.0f, 0.0f};
    Vec3f lookAt{0.0f, 0.0f, -1.0f};
    Vec3f up{0.0f, 1.0f, 0.0f};
    float fovYDeg = 39.3f;
    int width = 256;
    int height = 256;
};

// The image size for a width and a height either of which may be absent (0): both given, as
// given; one given, the other follows the camera's aspect ratio (its width / height, rounded,
// at least 1 and at most maxSide); none, the camera's own (docs/cli.md, `--width`).
inline void SetImageSize(Camera& camera, int width, int height, int maxSide) {
    if ((width > 0) != (height > 0)) {
        const double aspect = double(camera.width) / double(camera.height);
        const double side = width > 0 ? double(width) / aspect : double(height) * aspect;
        const int other = int(std::clamp(std::lround(side), 1L, long(maxSide)));
        (width > 0 ? camera.height : camera.width) = other;
    }
    if (width > 0) camera.width = width;
    if (height > 0) camera.height = height;
}

// How an object blocks light in the sphere and hybrid visibility modes (docs/visibility.md).
enum class OccluderMode { Exact, Spheres, None };

// An object's "matrix" transform (docs/scene-format.md): world = M [x, y, z, 1]^T with the rows
// of M's upper 3 x 4 part in row order (the last row is 0 0 0 1). The reader accepts only affine,
// finite matrices with a positive determinant (no mirroring).
struct AffineMatrix {
    std::array<double, 12> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    Vec3f Apply(const Vec3f& p) const {
        const double x = p.x, y = p.y, z = p.z;
        return Vec3f(float(m[0] * x + m[1] * y + m[2] * z + m[3]),
                     float(m[4] * x + m[5] * y + m[6] * z + m[7]),
                     float(m[8] * x + m[9] * y + m[10] * z + m[11]));
    }
    // The length of the linear part's column c (how much it stretches mesh axis c).
    double ColumnLength(int c) const {
        return std::sqrt(m[c] * m[c] + m[4 + c] * m[4 + c] + m[8 + c] * m[8 + c]);
    }
};

// Relative tolerance of UniformScale: factors within it of each other count as one.
inline constexpr double kUniformScaleTolerance = 1e-5;

// A key of a rigid animation (docs/scene-format.md, "Animation"): the object's transform at a
// frame.
struct Keyframe {
    int frame = 0;
    Transform transform;
};

struct SceneObject {
    std::string name;
    TriangleMesh mesh;                   // world space (transform applied)
    Transform transform;                 // as given: it moves sphere sets in mesh coordinates
    std::optional<AffineMatrix> matrix;  // "matrix" (then `transform` is the identity)
    // Keys in increasing frame order (empty: not animated; never with `matrix`). SceneAtFrame
    // (animation.h) moves `mesh` from objectMesh and sets `transform`.
    std::vector<Keyframe> animation;
    // The mesh in its own coordinates (the file's or shape's vertices before `transform` or
    // `matrix`), from which sphere sets are generated and then moved (docs/visibility.md). The
    // scene reader sets it for every object with a transform, a matrix or an animation, shared
    // by the objects of one source with the same vertices (instances) and by the scenes
    // SceneAtFrame makes; null when `mesh` is all there is (no transform, or a scene built by
    // hand): then sets are generated from `mesh` as it stands.
    std::shared_ptr<const TriangleMesh> objectMesh;
    std::string source;  // "builtin:torus_knot" or the mesh path, for cache keys
    Vec3f albedo{0.8f};  // two-sided Lambertian reflectance, each in [0, 1]
    // An albedo that varies over the surface (per-face materials, a texture, vertex colours),
    // per triangle of `mesh`, instead of `albedo`; null: `albedo` everywhere.
    std::shared_ptr<const SurfaceAlbedo> surfaceAlbedo;
    Vec3f emission{0.0f};  // radiance emitted from the front side; 0 = not a light
    // Per triangle of `mesh`, the radiance it emits from its front side, each at most
    // `emission` (a glTF emissive texture averaged over each triangle, docs/gltf.md); null:
    // `emission` everywhere. Only an emitter has one.
    std::shared_ptr<const std::vector<Vec3f>> triangleEmission;
    OccluderMode occluder = OccluderMode::Exact;
    std::optional<int> nSpheres;        // "spheres": N
    std::filesystem::path spheresFile;  // "spheres_file", resolved against the scene's folder
    bool IsEmitter() const { return emission.x > 0 || emission.y > 0 || emission.z > 0; }
    // The map from objectMesh's coordinates to `mesh`'s as the rows of a 3 x 4 matrix
    // (AffineMatrix's layout): `matrix`, else `transform`'s.
    std::array<double, 12> ObjectToWorld() const {
        return matrix ? matrix->m : transform.RowMajor();
    }
    // The factor by which the object's transform scales every length when it scales all
    // directions alike (rotations, translations and one scale factor, within
    // kUniformScaleTolerance: the largest factor is returned); nothing for a non-uniform scale or
    // a shear. A sphere in mesh coordinates stays a sphere in world space only in the first case.
    std::optional<double> UniformScale() const {
        if (matrix) {
            const AffineMatrix& a = *matrix;
            const double l[3] = {a.ColumnLength(0), a.ColumnLength(1), a.ColumnLength(2)};
            const double hi = std::max({l[0], l[1], l[2]}), lo = std::min({l[0], l[1], l[2]});
            if (!(lo > 0) || hi - lo > kUniformScaleTolerance * hi) return std::nullopt;
            for (int c = 0; c < 3; ++c) {  // the columns must also be orthogonal
                const int d = (c + 1) % 3;
                const double dot =
                    a.m[c] * a.m[d] + a.m[4 + c] * a.m[4 + d] + a.m[8 + c] * a.m[8 + d];
                if (std::abs(dot) > kUniformScaleTolerance * hi * hi) return std::nullopt;
            }
            return hi;
        }
        const double s[3] = {std::abs(transform.scale.x), std::abs(transform.scale.y),
                             std::abs(transform.scale.z)};
        const double hi = std::max({s[0], s[1], s[2]}), lo = std::min({s[0], s[1], s[2]});
        if (!(lo > 0) || hi - lo > kUniformScaleTolerance * hi) return std::nullopt;
        return hi;
    }
};

struct RenderSettings {
    int photons = 500;       // photon paths shot from the lights; 0 = direct light only
    int lightSamples = 100;  // point samples on the emitters per camera sample
    int spp = 1;             // jittered camera rays per pixel
    uint64_t seed = 1;
    // Clamp of the VPL geometry term cos*cos/d^2, in 1/(scene unit)^2; <= 0 means "derive from the
    // scene": 1 / (0.05 * bounding diagonal)^2 ... see docs/rendering.md.
    float clamp = 0.0f;
    int maxBounces = 8;  // photon path length cap (Russian roulette decides before)
};

// A punctual light (docs/scene-format.md, "lights"; glTF's KHR_lights_punctual): a point that
// radiates intensity(w) = intensity x falloff(w) towards direction w (W / sr in scene units, RGB;
// glTF's candela read as the same number). A point light radiates alike in every direction; a
// spot light towards `direction` (unit), at full intensity within innerConeRad of it, nothing
// beyond outerConeRad, and glTF's smooth falloff between (render/punctual_light.h).
enum class PunctualKind { Point, Spot };
struct PunctualLight {
    std::string name;
    PunctualKind kind = PunctualKind::Point;
    Vec3f position{0.0f};
    Vec3f direction{0.0f, 0.0f, -1.0f};
    Vec3f intensity{0.0f};
    float innerConeRad = 0.0f;            // 0 <= inner < outer
    float outerConeRad = 0.78539816339f;  // <= pi / 2; glTF's default pi / 4
};

// The frames of an animation, start..end inclusive ("frames" in the scene file).
struct FrameRange {
    int start = 0, end = 0;
};

struct Scene {
    Camera camera;
    std::optional<FrameRange> frames;
    std::vector<SceneObject> objects;
    std::vector<PunctualLight> lights;  // "lights" (version 4), glTF's punctual lights
    RenderSettings render;
    std::filesystem::path file;  // the scene file, when loaded from one (empty for built-ins)
    // The other files the scene was read from, beside `file` and the objects' meshes and sphere
    // files: an OBJ's MTL file and textures, a glTF's external buffers and images, an imported
    // glTF (SceneInputFiles lists them all).
    std::vector<RolePath> inputs;
};

}  // namespace sphocc
