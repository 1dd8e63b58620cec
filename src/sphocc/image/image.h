// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Image: a linear float RGB raster, row-major, pixel (0,0) top-left.
#pragma once

#include <cstddef>
#include <vector>

#include <sphocc/math/vec.h>

namespace sphocc {

struct Image {
    int width = 0;
    int height = 0;
    std::vector<float> rgb;  // 3 * width * height floats, linear radiance

    Image() = default;
    Image(int w, int h) : width(w), height(h), rgb(size_t(3) * w * h, 0.0f) {}
    Vec3f At(int x, int y) const {
        size_t i = 3 * (size_t(y) * width + x);
        return {rgb[i], rgb[i + 1], rgb[i + 2]};
    }
    void Set(int x, int y, const Vec3f& c) {
        size_t i = 3 * (size_t(y) * width + x);
        rgb[i] = c.x;
        rgb[i + 1] = c.y;
        rgb[i + 2] = c.z;
    }
};

}  // namespace sphocc
