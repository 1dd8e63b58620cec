// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// PixelBounds: a rectangle of pixels of an image, half-open like pbrt-v4's --pixelbounds.
#pragma once

#include <algorithm>

namespace sphocc {

// Pixels [x0, x1) x [y0, y1) of an image whose pixel (0,0) is top-left. Empty when x1 <= x0 or
// y1 <= y0. OpenEXR stores windows inclusive: its dataWindow is (x0, y0) - (x1 - 1, y1 - 1).
struct PixelBounds {
    int x0 = 0, x1 = 0, y0 = 0, y1 = 0;

    static PixelBounds Full(int width, int height) { return {0, width, 0, height}; }
    int Width() const { return x1 - x0; }
    int Height() const { return y1 - y0; }
    bool Empty() const { return x1 <= x0 || y1 <= y0; }
    bool Contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
    // Whether every pixel of `inner` is in this rectangle (an empty one always is).
    bool Contains(const PixelBounds& inner) const {
        return inner.Empty() ||
               (inner.x0 >= x0 && inner.x1 <= x1 && inner.y0 >= y0 && inner.y1 <= y1);
    }
    bool Overlaps(const PixelBounds& o) const {
        return std::max(x0, o.x0) < std::min(x1, o.x1) && std::max(y0, o.y0) < std::min(y1, o.y1);
    }
    bool operator==(const PixelBounds&) const = default;
};

}  // namespace sphocc
