// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Scene: plain data the renderer consumes (camera, objects in world space, render settings).
// src/sphocc/scene/scene_json.h fills it from the JSON scene description (docs/scene-format.md).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <sphocc/math/sphere.h>
#include <sphocc/math/vec.h>
#include <sphocc/mesh/triangle_mesh.h>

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

// How an object blocks light in the sphere and hybrid visibility modes (docs/visibility.md).
enum class OccluderMode { Exact, Spheres, None };

// A key of a rigid animation (docs/scene-format.md, "Animation"): the object's transform at a
// frame.
struct Keyframe {
    int frame = 0;
    Transform transform;
};

struct SceneObject {
    std::string name;
    TriangleMesh mesh;    // world space (transform applied)
    Transform transform;  // as given, for sphere files in mesh coordinates
    // Keys in increasing frame order (empty: not animated). An animated object keeps its mesh
    // in object coordinates too; SceneAtFrame (animation.h) moves `mesh` and sets `transform`.
    std::vector<Keyframe> animation;
    TriangleMesh objectMesh;
    std::string source;    // "builtin:torus_knot" or the mesh path, for cache keys
    Vec3f albedo{0.8f};    // two-sided Lambertian reflectance, each in [0, 1]
    Vec3f emission{0.0f};  // radiance emitted from the front side; 0 = not a light
    OccluderMode occluder = OccluderMode::Exact;
    std::optional<int> nSpheres;        // "spheres": N
    std::filesystem::path spheresFile;  // "spheres_file", resolved against the scene's folder
    bool IsEmitter() const { return emission.x > 0 || emission.y > 0 || emission.z > 0; }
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

// The frames of an animation, start..end inclusive ("frames" in the scene file).
struct FrameRange {
    int start = 0, end = 0;
};

struct Scene {
    Camera camera;
    std::optional<FrameRange> frames;
    std::vector<SceneObject> objects;
    RenderSettings render;
    std::filesystem::path file;  // the scene file, when loaded from one (empty for built-ins)
};

}  // namespace sphocc
