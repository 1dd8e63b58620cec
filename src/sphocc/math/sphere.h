// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// A sphere (centre, radius): what the generator produces and the occluder test consumes.
#pragma once

#include <sphocc/math/vec.h>

namespace sphocc {

struct Sphere {
    Vec3f centre;
    float radius = 0;
};

}  // namespace sphocc
