// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// `sphocc view`: a picture of a mesh and/or its sphere set, like the paper's figures 7 and 8.
#include <algorithm>
#include <cmath>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <vector>

#include <sphocc/cli/command.h>
#include <sphocc/core/log.h>
#include <sphocc/exact/exact_scene.h>
#include <sphocc/image/image_io.h>
#include <sphocc/math/rng.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/spheres/sphere_file.h>

namespace sphocc::cli {
namespace {

struct ViewOptions {
    std::string mesh;
    std::string spheres;
    std::string out;
    int width = 800, height = 600;
    bool sideBySide = false;
    float azimuth = 30.0f, elevation = 25.0f;
};

// Spheres as geometry: one UV sphere per entry, kTris triangles each, so that primId / kTris
// names the sphere.
constexpr int kStacks = 16, kSlices = 32;

TriangleMesh Tessellate(const std::vector<Sphere>& spheres) {
    TriangleMesh unit = UvSphere(kStacks, kSlices);
    TriangleMesh out;
    out.positions.reserve(unit.positions.size() * spheres.size());
    out.triangles.reserve(unit.triangles.size() * spheres.size());
    for (const Sphere& s : spheres) {
        uint32_t base = uint32_t(out.positions.size());
        for (const Vec3f& p : unit.positions) out.positions.push_back(s.centre + p * s.radius);
        for (const auto& t : unit.triangles) {
            out.triangles.push_back({base + t[0], base + t[1], base + t[2]});
        }
    }
    return out;
}

struct Camera {
    Vec3f eye, forward, right, up;
    float tanHalf = 0;
};

Camera LookAt(const Bounds3f& box, float azimuthDeg, float elevationDeg, float aspect) {
    Vec3f centre = box.Centre();
    float radius = 0.5f * Length(box.Diagonal());
    float az = azimuthDeg * kPi / 180.0f, el = elevationDeg * kPi / 180.0f;
    Vec3f dir(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
    Camera c;
    float fov = 30.0f * kPi / 180.0f;
    c.tanHalf = std::tan(0.5f * fov);
    float fit = std::min(c.tanHalf, c.tanHalf * aspect);
    float distance = radius / std::sin(std::atan(fit)) * 1.05f;
    c.eye = centre + dir * distance;
    c.forward = Normalize(centre - c.eye);
    c.right = Normalize(Cross(c.forward, Vec3f(0, 1, 0)));
    c.up = Cross(c.right, c.forward);
    return c;
}

Vec3f SphereColour(uint32_t i) {
    Rng rng(HashCombine(0x5eedull, i));
    float h = rng.Uniform();
    // Muted hues around a warm orange, as in the paper's figures.
    Vec3f a(0.85f, 0.45f, 0.20f), b(0.30f, 0.55f, 0.85f);
    float t = 0.5f + 0.5f * std::sin(6.2831853f * h);
    return a * (1 - t) + b * t;
}

// trisPerSphere > 0: the scene is Tessellate()'s output, coloured per sphere.
void RenderPanel(const ExactScene& scene, const Camera& cam, uint32_t trisPerSphere, Image& img,
                 int x0, int w, int h) {
    const Vec3f key = Normalize(Vec3f(0.4f, 0.8f, 0.5f));
    float aspect = float(w) / float(h);
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y < rows.end(); ++y) {
            for (int x = 0; x < w; ++x) {
                Vec3f c(0.0f);
                // 2x2 supersampling.
                for (int s = 0; s < 4; ++s) {
                    float px = (x + 0.25f + 0.5f * (s & 1)) / w * 2 - 1;
                    float py = 1 - (y + 0.25f + 0.5f * (s >> 1)) / h * 2;
                    Vec3f dir = Normalize(cam.forward + cam.right * (px * cam.tanHalf * aspect) +
                                          cam.up * (py * cam.tanHalf));
                    RayHit hit = scene.Intersect(cam.eye, dir, 0.0f, 1e30f);
                    if (!hit.Hit()) {
                        c += Vec3f(1.0f);
                        continue;
                    }
                    Vec3f n = Normalize(hit.ng);
                    if (Dot(n, dir) > 0) n = -n;
                    Vec3f albedo = trisPerSphere > 0 ? SphereColour(hit.primId / trisPerSphere)
                                                     : Vec3f(0.75f, 0.75f, 0.72f);
                    float diffuse = std::max(0.0f, Dot(n, key));
                    float head = std::max(0.0f, -Dot(n, dir));
                    c += albedo * (0.15f + 0.6f * diffuse + 0.25f * head);
                }
                img.Set(x0 + x, y, c * 0.25f);
            }
        }
    });
}

int Run(const ViewOptions& o) {
    if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192) {
        return UsageError("--width and --height must be in [16, 8192]");
    }
    if (o.sideBySide && o.spheres.empty()) {
        return UsageError("--side-by-side needs a SPHERES file");
    }
    auto fmt = FormatFromExtension(o.out);
    if (!fmt) return UsageError(fmt.error().Message());
    auto mesh = LoadMesh(o.mesh);
    if (!mesh) return Fail(mesh.error());
    std::vector<Sphere> spheres;
    if (!o.spheres.empty()) {
        auto f = ReadSphereFile(o.spheres);
        if (!f) return Fail(f.error());
        spheres = std::move(f->spheres);
    }
    // One camera for both panels, framing the mesh and the spheres together.
    Bounds3f box = mesh->Bounds();
    for (const Sphere& s : spheres) {
        box.Extend(s.centre - Vec3f(s.radius));
        box.Extend(s.centre + Vec3f(s.radius));
    }
    Camera cam = LookAt(box, o.azimuth, o.elevation, float(o.width) / float(o.height));
    int panels = o.sideBySide ? 2 : 1;
    Image img(o.width * panels, o.height);
    int x0 = 0;
    if (spheres.empty() || o.sideBySide) {
        const TriangleMesh* meshes[] = {&mesh.value()};
        auto scene = ExactScene::Build(meshes, BuildQuality::Medium);
        if (!scene) return Fail(scene.error());
        RenderPanel(*scene, cam, 0, img, x0, o.width, o.height);
        x0 += o.width;
    }
    if (!spheres.empty()) {
        TriangleMesh geometry = Tessellate(spheres);
        const TriangleMesh* meshes[] = {&geometry};
        auto scene = ExactScene::Build(meshes, BuildQuality::Medium);
        if (!scene) return Fail(scene.error());
        uint32_t per = uint32_t(UvSphere(kStacks, kSlices).triangles.size());
        RenderPanel(*scene, cam, per, img, x0, o.width, o.height);
    }
    if (Status st = WriteImage(o.out, img); !st) return Fail(st.error());
    LogInfo("wrote %s (%d x %d)", o.out.c_str(), img.width, img.height);
    return kExitOk;
}

const CommandRegistrar registrar(
    32, "view", "Render a mesh and/or its sphere set to an image (like the paper's figures 7, 8)",
    [](CLI::App& sub) {
        auto o = std::make_shared<ViewOptions>();
        sub.add_option("MESH", o->mesh, "Triangle mesh (frames the view)")->required();
        sub.add_option("SPHERES", o->spheres, "Sphere file; without it the mesh is drawn");
        sub.add_option("-o,--output", o->out, "Output image (.png or .exr)")->required();
        sub.add_option("--width", o->width, "Width of one panel in pixels")->capture_default_str();
        sub.add_option("--height", o->height, "Height in pixels")->capture_default_str();
        sub.add_flag("--side-by-side", o->sideBySide,
                     "Mesh on the left, spheres on the right (output twice as wide)");
        sub.add_option("--azimuth", o->azimuth, "Camera azimuth about +y, degrees")
            ->capture_default_str();
        sub.add_option("--elevation", o->elevation, "Camera elevation, degrees")
            ->capture_default_str();
        return [o]() { return Run(*o); };
    });

}  // namespace
}  // namespace sphocc::cli
