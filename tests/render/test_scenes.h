// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Small analytic scenes shared by the renderer tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <gtest/gtest.h>
#include <string>
#include <utility>

#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/render/exact_visibility.h>
#include <sphocc/render/render.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/scene/gltf_scene.h>
#include <sphocc/scene/scene.h>

namespace sphocc::test {

// RFC 4648 base64 with padding, for data: URIs in glTF files written by tests.
inline std::string Base64(const std::string& in) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < in.size(); i += 3) {
        uint32_t v = uint32_t(uint8_t(in[i])) << 16;
        if (i + 1 < in.size()) v |= uint32_t(uint8_t(in[i + 1])) << 8;
        if (i + 2 < in.size()) v |= uint32_t(uint8_t(in[i + 2]));
        out += k[v >> 18 & 63];
        out += k[v >> 12 & 63];
        out += i + 1 < in.size() ? k[v >> 6 & 63] : '=';
        out += i + 2 < in.size() ? k[v & 63] : '=';
    }
    return out;
}

// A glTF scene file rendered with exact visibility at size x size (200 photons, 64 light
// samples, 4 spp, 2 threads), its VPL count in *vpls; a failure is reported and gives 1 x 1.
inline Image RenderGltfFile(const std::filesystem::path& file, int size = 64,
                            size_t* vpls = nullptr) {
    Result<Scene> scene = LoadGltfScene(file);
    EXPECT_TRUE(scene) << scene.error().Message();
    if (!scene) return Image(1, 1);
    scene->camera.width = scene->camera.height = size;
    scene->render.photons = 200;
    scene->render.lightSamples = 64;
    scene->render.spp = 4;
    auto rs = PrepareScene(*scene);
    EXPECT_TRUE(rs) << rs.error().Message();
    if (!rs) return Image(1, 1);
    auto vis = MakeExactVisibility(*rs);
    RenderOptions options;
    options.threads = 2;
    RenderStats stats;
    auto image = Render(*scene, *rs, *vis, options, &stats);
    EXPECT_TRUE(image) << image.error().Message();
    if (!image) return Image(1, 1);
    if (vpls) *vpls = stats.vpls;
    return std::move(image).value();
}

inline SceneObject MakeObject(const char* name, TriangleMesh mesh, Vec3f albedo, Vec3f emission) {
    SceneObject o;
    o.name = name;
    o.mesh = std::move(mesh);
    o.albedo = albedo;
    o.emission = emission;
    return o;
}

inline TriangleMesh Flipped(TriangleMesh mesh) {
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
    return mesh;
}

// A closed cube [-1, 1]^3 whose every face emits radiance le inwards and reflects with albedo;
// the camera sits at the centre looking along +z.
inline Scene FurnaceBox(Vec3f albedo, float le, int size = 16) {
    TriangleMesh box = Cube(2);
    Transform t;
    t.scale = Vec3f(2.0f);
    ApplyTransform(box, t);
    Scene scene;
    scene.objects.push_back(MakeObject("box", Flipped(std::move(box)), albedo, Vec3f(le)));
    scene.camera.position = Vec3f(0.0f);
    scene.camera.lookAt = Vec3f(0.0f, 0.0f, 1.0f);
    scene.camera.fovYDeg = 60.0f;
    scene.camera.width = scene.camera.height = size;
    return scene;
}

// Form factor from a point to a parallel rectangle with one corner straight above it, extending
// a and b (signed, in units of the height) along the two axes. Odd in a and in b.
inline double CornerFormFactor(double a, double b) {
    double sa = std::sqrt(1 + a * a), sb = std::sqrt(1 + b * b);
    return (a / sa * std::atan(b / sa) + b / sb * std::atan(a / sb)) / (2 * 3.14159265358979323846);
}

// Form factor from the point (px, 0, pz) (normal +y) to the rectangle [x0,x1] x [z0,z1] at
// height h facing down.
inline double RectFormFactor(double px, double pz, double x0, double x1, double z0, double z1,
                             double h) {
    auto f = [&](double x, double z) { return CornerFormFactor((x - px) / h, (z - pz) / h); };
    return f(x1, z1) - f(x0, z1) - f(x1, z0) + f(x0, z0);
}

}  // namespace sphocc::test
