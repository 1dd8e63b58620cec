// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// A consumer's own math/vec.h: its name is that of sphocc's <sphocc/math/vec.h>, and building
// mesh_to_occlusion.cpp with this folder on the include path shows that the two cannot collide.
#pragma once

namespace consumer {
struct Vec3 {
    float x, y, z;
};
}  // namespace consumer
