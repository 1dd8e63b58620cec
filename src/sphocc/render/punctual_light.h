// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Punctual lights (point and spot) in the renderer: the spot's angular falloff, the flux a light
// emits, photon directions distributed like its intensity, and the direct-light connections of a
// shading point (docs/rendering.md, "Punctual lights").
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include <sphocc/core/error.h>
#include <sphocc/math/vec.h>
#include <sphocc/scene/scene.h>

namespace sphocc {

// glTF's smooth spot falloff (KHR_lights_punctual) for cosTheta, the cosine of the angle between
// the spot's direction and the way from the light to the receiver: with
// s = 1 / max(0.001, cos(inner) - cos(outer)), f = clamp((cosTheta - cos(outer)) s, 0, 1)^2.
// 1 for a point light.
float PunctualFalloff(const PunctualLight& light, float cosTheta);

// The flux the light emits: intensity x the integral of the falloff over the sphere of
// directions (4 pi for a point light; for a spot 2 pi (1 - b + s^2 (b - a)^3 / 3) with
// a = cos(outer), b = min(1, a + 1 / s)), per channel.
Vec3d PunctualFlux(const PunctualLight& light);

// A unit direction from the light with density proportional to its falloff (uniform over the
// sphere for a point light), from u1, u2 in [0, 1): a photon leaving in it carries
// PunctualFlux / (number of photons) whatever the direction.
Vec3f SamplePunctualDirection(const PunctualLight& light, float u1, float u2);

// Checks what the renderer relies on: finite position, intensity finite and >= 0, for a spot a
// unit direction and 0 <= inner < outer <= pi / 2. Errors name `where`.
Status CheckPunctualLight(const PunctualLight& light, const std::string& where);

// The direct-light connections of shading point x (unit normal n facing the shaded side) to the
// lights: each light with d = position - x, |d|^2 > 0, cos_x = n.d / |d| > 0 and a non-zero
// falloff puts its position into points[m] and intensity x falloff x cos_x / |d|^2 into
// cx[m], cy[m], cz[m]. Returns m, the number kept (at most lights.size()).
size_t PunctualConnections(std::span<const PunctualLight> lights, const Vec3f& x, const Vec3f& n,
                           Vec3f* points, float* cx, float* cy, float* cz);

}  // namespace sphocc
