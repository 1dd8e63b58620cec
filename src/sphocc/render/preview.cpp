// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The preview renderer behind preview.h: Embree closest hits, a fixed two-term shading.
#include <algorithm>
#include <cmath>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <vector>

#include <sphocc/exact/exact_scene.h>
#include <sphocc/math/rng.h>
#include <sphocc/render/preview.h>

namespace sphocc {
namespace {

// Spheres as geometry: one UV sphere per entry, kTris triangles each, so that primId / kTris
// names the sphere.
constexpr int kStacks = 16, kSlices = 32;
static_assert(kPreviewTrianglesPerSphere == 2 * kSlices * (kStacks - 1), "UvSphere's count");

TriangleMesh Tessellate(std::span<const Sphere> spheres) {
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

struct ViewCamera {
    Vec3f eye, forward, right, up;
    float tanHalf = 0;
};

ViewCamera LookAt(const Bounds3f& box, float azimuthDeg, float elevationDeg, float aspect) {
    Vec3f centre = box.Centre();
    float radius = 0.5f * Length(box.Diagonal());
    float az = azimuthDeg * kPi / 180.0f, el = elevationDeg * kPi / 180.0f;
    Vec3f dir(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
    ViewCamera c;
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
void RenderPanel(const ExactScene& scene, const ViewCamera& cam, uint32_t trisPerSphere, Image& img,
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

// The mesh and the spheres moved and scaled into the unit ball around their common box, in
// double precision: what Embree and the camera see stays well inside float range whatever the
// input's magnitude (a centre at 1e19, a radius at 1e38).
struct Normalized {
    TriangleMesh mesh;
    std::vector<Sphere> spheres;
};

Result<Normalized> Normalize(const TriangleMesh& mesh, std::span<const Sphere> spheres) {
    Bounds3<double> box;
    auto extend = [&](const Vec3f& p, double r) {
        Vec3<double> c(p.x, p.y, p.z);
        box.Extend(c - Vec3<double>(r));
        box.Extend(c + Vec3<double>(r));
    };
    for (const Vec3f& p : mesh.positions) extend(p, 0.0);
    for (const Sphere& s : spheres) extend(s.centre, s.radius);
    if (box.Empty()) return MakeError("preview", "nothing to draw: no vertices and no spheres");
    const Vec3<double> d = box.Diagonal();
    if (!(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z))) {
        return MakeError("preview", "the mesh or the sphere set has a non-finite coordinate");
    }
    const Vec3<double> centre = box.Centre();
    const double radius = 0.5 * std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    const double scale = radius > 0 ? 1.0 / radius : 1.0;
    auto move = [&](const Vec3f& p) {
        return Vec3f(float((p.x - centre.x) * scale), float((p.y - centre.y) * scale),
                     float((p.z - centre.z) * scale));
    };
    Normalized n;
    n.mesh.triangles = mesh.triangles;
    n.mesh.positions.reserve(mesh.positions.size());
    for (const Vec3f& p : mesh.positions) n.mesh.positions.push_back(move(p));
    n.spheres.reserve(spheres.size());
    for (const Sphere& s : spheres) n.spheres.push_back({move(s.centre), float(s.radius * scale)});
    return n;
}

}  // namespace

Status CheckPreviewOptions(const PreviewOptions& o) {
    for (auto [side, flag] : {std::pair{o.width, "--width"}, std::pair{o.height, "--height"}}) {
        if (side < kMinPreviewSide || side > kMaxPreviewSide) {
            return MakeError(flag, "expected " + std::to_string(kMinPreviewSide) + " to " +
                                       std::to_string(kMaxPreviewSide) + ", got " +
                                       std::to_string(side));
        }
    }
    if (!(std::isfinite(o.azimuthDeg) && std::abs(o.azimuthDeg) <= 1e6f)) {
        return MakeError("--azimuth", "expected a finite number of degrees, at most 1e6 in size");
    }
    if (!(std::isfinite(o.elevationDeg) && std::abs(o.elevationDeg) < 90.0f)) {
        return MakeError("--elevation", "expected degrees strictly between -90 and 90");
    }
    return {};
}

Status CheckPreviewSpheres(size_t nSpheres, const std::string& where) {
    const unsigned long long triangles = nSpheres * (unsigned long long)kPreviewTrianglesPerSphere;
    if (triangles <= kMaxPreviewSphereTriangles) return {};
    return MakeError(
        where, GroupedCount(nSpheres) + " spheres would be drawn as " + GroupedCount(triangles) +
                   " triangles, over the limit of " + GroupedCount(kMaxPreviewSphereTriangles) +
                   " (" + GroupedCount(kMaxPreviewSphereTriangles / kPreviewTrianglesPerSphere) +
                   " spheres)");
}

Result<Image> RenderPreview(const TriangleMesh& mesh, std::span<const Sphere> spheres,
                            const PreviewOptions& o) {
    SPHOCC_TRY_STATUS(CheckPreviewOptions(o));
    SPHOCC_TRY_STATUS(CheckPreviewSpheres(spheres.size(), "preview"));
    if (o.sideBySide && spheres.empty()) {
        return MakeError("preview", "side by side needs spheres");
    }
    SPHOCC_TRY(Normalized unit, Normalize(mesh, spheres));
    // One camera for both panels, framing the mesh and the spheres together.
    Bounds3f box = unit.mesh.Bounds();
    for (const Sphere& s : unit.spheres) {
        box.Extend(s.centre - Vec3f(s.radius));
        box.Extend(s.centre + Vec3f(s.radius));
    }
    ViewCamera cam = LookAt(box, o.azimuthDeg, o.elevationDeg, float(o.width) / float(o.height));
    int panels = o.sideBySide ? 2 : 1;
    Image img(o.width * panels, o.height);
    int x0 = 0;
    if (spheres.empty() || o.sideBySide) {
        const TriangleMesh* meshes[] = {&unit.mesh};
        SPHOCC_TRY(ExactScene scene, ExactScene::Build(meshes, BuildQuality::Medium));
        RenderPanel(scene, cam, 0, img, x0, o.width, o.height);
        x0 += o.width;
    }
    if (!spheres.empty()) {
        TriangleMesh geometry = Tessellate(unit.spheres);
        const TriangleMesh* meshes[] = {&geometry};
        SPHOCC_TRY(ExactScene scene, ExactScene::Build(meshes, BuildQuality::Medium));
        RenderPanel(scene, cam, uint32_t(kPreviewTrianglesPerSphere), img, x0, o.width, o.height);
    }
    return img;
}

}  // namespace sphocc
