// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Point and spot lights: the direct light against the analytic irradiance, the spot's falloff,
// and the photons' power.
#include <cmath>
#include <gtest/gtest.h>
#include <vector>

#include <sphocc/math/rng.h>
#include <sphocc/render/exact_visibility.h>
#include <sphocc/render/photons.h>
#include <sphocc/render/punctual_light.h>
#include <sphocc/render/render.h>
#include <sphocc/render/render_scene.h>

#include "test_scenes.h"

namespace sphocc {
namespace {

using test::MakeObject;

PunctualLight Point(Vec3f position, Vec3f intensity) {
    PunctualLight l;
    l.name = "lamp";
    l.position = position;
    l.intensity = intensity;
    return l;
}

PunctualLight Spot(Vec3f position, Vec3f direction, float innerDeg, float outerDeg,
                   Vec3f intensity) {
    PunctualLight l = Point(position, intensity);
    l.kind = PunctualKind::Spot;
    l.direction = Normalize(direction);
    l.innerConeRad = innerDeg * kPi / 180;
    l.outerConeRad = outerDeg * kPi / 180;
    return l;
}

// A diffuse plane (albedo rho, y = 0, 40 units across) seen from above, lit by `lights` only.
Scene PlaneScene(float rho, std::vector<PunctualLight> lights) {
    Scene scene;
    TriangleMesh plane = Quad();
    Transform tp;
    tp.scale = Vec3f(40.0f);
    ApplyTransform(plane, tp);
    scene.objects.push_back(MakeObject("plane", plane, Vec3f(rho), Vec3f(0.0f)));
    scene.lights = std::move(lights);
    scene.camera.position = Vec3f(0.1f, 1.0f, 0.2f);
    scene.camera.lookAt = Vec3f(0.1f, 0.0f, 0.2f);
    scene.camera.up = Vec3f(0.0f, 0.0f, -1.0f);
    scene.camera.fovYDeg = 120.0f;
    scene.camera.width = scene.camera.height = 24;
    scene.render.photons = 0;
    scene.render.lightSamples = 1;
    return scene;
}

Image RenderExact(const Scene& scene) {
    auto rs = PrepareScene(scene);
    EXPECT_TRUE(rs.ok()) << (rs.ok() ? "" : rs.error().Message());
    auto vis = MakeExactVisibility(*rs);
    RenderOptions options;
    options.threads = 2;
    auto image = Render(scene, *rs, *vis, options);
    EXPECT_TRUE(image.ok()) << (image.ok() ? "" : image.error().Message());
    return std::move(image).value();
}

// Where the camera sample of pixel (x, y) hits the plane y = 0: the renderer's jitter, drawn
// from the camera stream of render.cpp (seed, pixel, sample 0).
Vec3d PlaneHit(const Scene& scene, int x, int y) {
    constexpr uint64_t kCameraStream = 0x63616d657261ull;  // render.cpp's "camera"
    const uint64_t pixel = uint64_t(y) * uint64_t(scene.camera.width) + uint64_t(x);
    Rng rng(HashCombine(scene.render.seed, pixel, uint64_t(0)), kCameraStream);
    const float jx = rng.Uniform(), jy = rng.Uniform();
    CameraRays rays(scene.camera);
    const Vec3d d(rays.Direction(x + jx, y + jy)), o(rays.Origin());
    return o + d * (-o.y / d.y);
}

// Radiance of the plane at p (normal +y) under a light: rho / pi x I falloff cos / r^2.
double Expected(const PunctualLight& l, double rho, const Vec3d& p, int channel) {
    const Vec3d d = Vec3d(l.position) - p;
    const double r2 = LengthSquared(d), r = std::sqrt(r2);
    const double cosTheta = d.y / r;
    const double falloff = PunctualFalloff(l, float(-Dot(Vec3d(l.direction), d) / r));
    return rho / kPiD * l.intensity[channel] * falloff * cosTheta / r2;
}

// The direct light of a point is deterministic: every pixel is the analytic radiance at its
// sample's hit point, to float rounding.
TEST(PunctualLight, PointOverPlaneMatchesAnalyticIrradiance) {
    const float rho = 0.6f;
    const PunctualLight lamp = Point(Vec3f(0.3f, 1.5f, -0.2f), Vec3f(2.0f, 1.0f, 0.5f));
    const Scene scene = PlaneScene(rho, {lamp});
    const Image image = RenderExact(scene);
    double worst = 0;
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const Vec3d p = PlaneHit(scene, x, y);
            for (int c = 0; c < 3; ++c) {
                const double expected = Expected(lamp, rho, p, c);
                worst = std::max(worst, std::abs(image.At(x, y)[c] - expected) / expected);
            }
        }
    }
    EXPECT_LT(worst, 2e-5);
}

TEST(PunctualLight, SpotFalloffInsideBetweenAndOutsideTheCones) {
    const PunctualLight spot = Spot(Vec3f(0.0f), Vec3f(0, -1, 0), 20, 40, Vec3f(1.0f));
    auto at = [&](double deg) { return PunctualFalloff(spot, float(std::cos(deg * kPiD / 180))); };
    EXPECT_EQ(at(0), 1.0f);
    EXPECT_EQ(at(19.9), 1.0f);
    const double c40 = std::cos(40 * kPiD / 180), c20 = std::cos(20 * kPiD / 180);
    for (double deg : {22.0, 30.0, 38.0}) {
        const double t = (std::cos(deg * kPiD / 180) - c40) / (c20 - c40);
        EXPECT_NEAR(at(deg), t * t, 1e-5) << deg;
    }
    EXPECT_EQ(at(40.5), 0.0f);
    EXPECT_EQ(at(90), 0.0f);
    EXPECT_EQ(at(150), 0.0f);
    // A point light has no falloff.
    EXPECT_EQ(PunctualFalloff(Point(Vec3f(0.0f), Vec3f(1.0f)), -1.0f), 1.0f);
}

// A spot straight above the plane: the rendered image is the analytic radiance with the falloff,
// full inside the inner cone, graded between, black outside the outer one.
TEST(PunctualLight, SpotOverPlaneFollowsItsCones) {
    const float rho = 0.5f;
    const PunctualLight spot = Spot(Vec3f(0.1f, 0.8f, 0.2f), Vec3f(0, -1, 0), 25, 45, Vec3f(3.0f));
    const Scene scene = PlaneScene(rho, {spot});
    const Image image = RenderExact(scene);
    int inside = 0, between = 0, outside = 0;
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const Vec3d p = PlaneHit(scene, x, y);
            const Vec3d d = p - Vec3d(spot.position);
            const double deg = std::acos(-d.y / Length(d)) * 180 / kPiD;
            const double expected = Expected(spot, rho, p, 0);
            const float got = image.At(x, y).x;
            if (deg < 24.9) {
                ++inside;
                EXPECT_NEAR(got, rho / kPiD * 3 * (-d.y / Length(d)) / LengthSquared(d),
                            2e-5 * expected);
            } else if (deg > 45.1) {
                ++outside;
                EXPECT_EQ(got, 0.0f);
            } else {
                ++between;
                EXPECT_NEAR(got, expected, 2e-5 * rho / kPiD * 3 / LengthSquared(d) + 1e-7);
            }
        }
    }
    EXPECT_GT(inside, 10);
    EXPECT_GT(between, 10);
    EXPECT_GT(outside, 10);
}

TEST(PunctualLight, FluxOfPointAndSpot) {
    const Vec3d point = PunctualFlux(Point(Vec3f(0.0f), Vec3f(1.0f, 2.0f, 3.0f)));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(point[c], 4 * kPiD * (c + 1), 1e-9);
    // Spot: 2 pi (1 - cos inner) inside, plus the ramp's (cos inner - cos outer) / 3.
    const Vec3d spot = PunctualFlux(Spot(Vec3f(0.0f), Vec3f(0, 0, -1), 20, 40, Vec3f(1.0f)));
    const double ci = std::cos(20 * kPiD / 180), co = std::cos(40 * kPiD / 180);
    EXPECT_NEAR(spot.x, 2 * kPiD * ((1 - ci) + (ci - co) / 3), 1e-6);
}

// A closed box of albedo a around a point light: every photon's first hit is a VPL, and their
// powers add up to the light's 4 pi I times a, per channel; with an emitting box as well, to the
// sum of both lights' power times a.
TEST(PunctualLight, PhotonPowerIsConserved) {
    const Vec3f albedo(0.8f, 0.5f, 0.2f), intensity(1.0f, 2.0f, 3.0f);
    for (float le : {0.0f, 0.5f}) {
        Scene scene = test::FurnaceBox(albedo, le);
        scene.lights.push_back(Point(Vec3f(0.2f, -0.3f, 0.1f), intensity));
        auto rs = PrepareScene(scene);
        ASSERT_TRUE(rs.ok()) << rs.error().Message();
        const Vec3d power = (*rs)->EmittedPower();
        EXPECT_NEAR(power.y, 4 * kPiD * 2 + le * 24 * kPiD, 1e-3);
        const int nPhotons = 20000;
        const std::vector<Vpl> vpls = TracePhotons(**rs, nPhotons, 1, 5);
        EXPECT_EQ(vpls.size(), size_t(nPhotons));
        Vec3d sum(0.0);
        for (const Vpl& v : vpls) sum += Vec3d(v.power);
        for (int c = 0; c < 3; ++c) {
            // Each photon carries the total weight's share; the split between the lights by
            // flux is stratified over the photons, so it is exact to 1 / nPhotons.
            EXPECT_NEAR(sum[c] / (power[c] * albedo[c]), 1.0, le == 0 ? 1e-4 : 1e-3)
                << "channel " << c << " le " << le;
        }
    }
}

// Photons from a spot leave within its outer cone, distributed like its falloff: the share that
// leaves within the inner cone is that of the flux.
TEST(PunctualLight, SpotPhotonsFollowTheFalloff) {
    const PunctualLight spot = Spot(Vec3f(0.0f), Vec3f(1, 2, -1), 20, 40, Vec3f(1.0f));
    const double ci = std::cos(20 * kPiD / 180), co = std::cos(40 * kPiD / 180);
    const double innerShare = (1 - ci) / ((1 - ci) + (ci - co) / 3);
    Rng rng(3);
    const int n = 200000;
    int inner = 0;
    for (int i = 0; i < n; ++i) {
        const Vec3f w = SamplePunctualDirection(spot, rng.Uniform(), rng.Uniform());
        EXPECT_NEAR(Length(w), 1.0f, 1e-5f);
        const float c = Dot(w, spot.direction);
        ASSERT_GE(c, float(co) - 1e-6f);
        inner += c >= ci;
    }
    EXPECT_NEAR(double(inner) / n, innerShare, 0.005);
}

TEST(PunctualLight, BadLightIsAnError) {
    Scene scene =
        PlaneScene(0.5f, {Spot(Vec3f(0.0f, 1.0f, 0.0f), Vec3f(0, -1, 0), 40, 20, Vec3f(1.0f))});
    auto rs = PrepareScene(scene);
    ASSERT_FALSE(rs.ok());
    EXPECT_NE(rs.error().Message().find("lights[0]"), std::string::npos) << rs.error().Message();
    scene.lights[0] = Point(Vec3f(0.0f, 1.0f, 0.0f), Vec3f(-1.0f));
    EXPECT_FALSE(PrepareScene(scene).ok());
}

}  // namespace
}  // namespace sphocc
