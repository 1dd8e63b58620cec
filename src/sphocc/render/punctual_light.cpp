// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Punctual lights: falloff, flux, photon directions and direct-light connections.
#include <algorithm>
#include <cmath>

#include <sphocc/math/sampling.h>
#include <sphocc/render/punctual_light.h>

namespace sphocc {

namespace {

// The spot's cone in cosines: falloff f(c) = clamp((c - a) s, 0, 1)^2, reaching 1 at b.
struct Cone {
    double a = 0, s = 1, b = 1;
};

Cone SpotCone(const PunctualLight& light) {
    Cone c;
    c.a = std::cos(double(light.outerConeRad));
    c.s = 1.0 / std::max(0.001, std::cos(double(light.innerConeRad)) - c.a);
    c.b = std::min(1.0, c.a + 1.0 / c.s);
    return c;
}

// The integral of the falloff over cos(theta) in [-1, 1]: the ramp's s^2 (b - a)^3 / 3, then 1
// from b to 1.
double RampMass(const Cone& c) { return c.s * c.s * std::pow(c.b - c.a, 3) / 3.0; }

}  // namespace

float PunctualFalloff(const PunctualLight& light, float cosTheta) {
    if (light.kind == PunctualKind::Point) return 1.0f;
    // As glTF writes it: scale and offset from the cone's cosines, in float.
    const float cosOuter = std::cos(light.outerConeRad);
    const float scale = 1.0f / std::max(0.001f, std::cos(light.innerConeRad) - cosOuter);
    const float offset = -cosOuter * scale;
    const float f = std::clamp(cosTheta * scale + offset, 0.0f, 1.0f);
    return f * f;
}

Vec3d PunctualFlux(const PunctualLight& light) {
    double solid = 4.0 * kPiD;
    if (light.kind == PunctualKind::Spot) {
        const Cone c = SpotCone(light);
        solid = 2.0 * kPiD * (RampMass(c) + (1.0 - c.b));
    }
    return Vec3d(light.intensity) * solid;
}

Vec3f SamplePunctualDirection(const PunctualLight& light, float u1, float u2) {
    if (light.kind == PunctualKind::Point) return Vec3f(SampleUniformSphere(u1, u2));
    // cos(theta) by the falloff's density: the ramp's cubic CDF, then uniform in [b, 1].
    const Cone c = SpotCone(light);
    const double ramp = RampMass(c), t = double(u1) * (ramp + (1.0 - c.b));
    double cosTheta = t < ramp ? c.a + std::cbrt(3.0 * t / (c.s * c.s)) : c.b + (t - ramp);
    cosTheta = std::clamp(cosTheta, c.a, 1.0);
    const double sinTheta = std::sqrt(std::max(0.0, 1.0 - cosTheta * cosTheta));
    const double phi = 2.0 * kPiD * double(u2);
    const Vec3f local(float(sinTheta * std::cos(phi)), float(sinTheta * std::sin(phi)),
                      float(cosTheta));
    return Normalize(Frame::FromZ(light.direction).ToWorld(local));
}

Status CheckPunctualLight(const PunctualLight& light, const std::string& where) {
    if (!IsFinite(light.position)) return MakeError(where, "position must be finite");
    const Vec3f& i = light.intensity;
    if (!IsFinite(i) || i.x < 0 || i.y < 0 || i.z < 0) {
        return MakeError(where, "intensity must be three finite numbers >= 0");
    }
    if (light.kind == PunctualKind::Spot) {
        if (!IsFinite(light.direction) || std::abs(Length(light.direction) - 1.0f) > 1e-4f) {
            return MakeError(where, "direction must be a unit vector");
        }
        const float halfPi = float(kPiD / 2);
        if (!(light.innerConeRad >= 0 && light.innerConeRad < light.outerConeRad &&
              light.outerConeRad <= halfPi)) {
            return MakeError(where, "cone angles must satisfy 0 <= inner < outer <= 90 degrees");
        }
    }
    return {};
}

size_t PunctualConnections(std::span<const PunctualLight> lights, const Vec3f& x, const Vec3f& n,
                           Vec3f* points, float* cx, float* cy, float* cz) {
    size_t m = 0;
    for (const PunctualLight& light : lights) {
        const Vec3f d = light.position - x;
        const float d2 = LengthSquared(d);
        if (!(d2 > 0)) continue;
        const float len = std::sqrt(d2);
        const float cosX = Dot(n, d) / len;
        if (!(cosX > 0)) continue;
        const float falloff = PunctualFalloff(light, -Dot(light.direction, d) / len);
        if (!(falloff > 0)) continue;
        const Vec3f c = light.intensity * (falloff * cosX / d2);
        points[m] = light.position;
        cx[m] = c.x, cy[m] = c.y, cz[m] = c.z;
        ++m;
    }
    return m;
}

}  // namespace sphocc
