// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Random occluder workloads for the occlusion tests: spheres, shading points and lights.
#pragma once

#include <cmath>
#include <vector>

#include <sphocc/math/rng.h>
#include <sphocc/math/sampling.h>
#include <sphocc/math/sphere.h>
#include <sphocc/math/vec.h>

namespace sphocc::testing {

inline Vec3f RandomIn(Rng& rng, Vec3f lo, Vec3f hi) {
    return {lo.x + (hi.x - lo.x) * rng.Uniform(), lo.y + (hi.y - lo.y) * rng.Uniform(),
            lo.z + (hi.z - lo.z) * rng.Uniform()};
}

inline Vec3f RandomUnit(Rng& rng) {
    for (;;) {
        Vec3f p = RandomIn(rng, Vec3f(-1), Vec3f(1));
        float l2 = LengthSquared(p);
        if (l2 > 1e-4f && l2 <= 1) return p / std::sqrt(l2);
    }
}

// n spheres in the unit cube with radii in [rMin, rMax].
inline std::vector<Sphere> RandomSpheres(Rng& rng, size_t n, float rMin, float rMax) {
    std::vector<Sphere> s(n);
    for (auto& sp : s) {
        sp.centre = RandomIn(rng, Vec3f(0), Vec3f(1));
        sp.radius = rMin + (rMax - rMin) * rng.Uniform();
    }
    return s;
}

// A direction at angle `angle` from unit vector u.
inline Vec3f DirectionAtAngle(Vec3f u, float angle, Rng& rng) {
    Vec3f p = Normalize(Cross(u, RandomUnit(rng)));
    return u * std::cos(angle) + p * std::sin(angle);
}

}  // namespace sphocc::testing
