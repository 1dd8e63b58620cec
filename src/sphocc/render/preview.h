// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// A preview of a mesh and/or its sphere set as shaded geometry, like the paper's figures 7 and 8
// (`sphocc view`): a headlight and a key light on grey triangles or on spheres coloured one by one.
#pragma once

#include <span>

#include <sphocc/core/error.h>
#include <sphocc/image/image.h>
#include <sphocc/math/sphere.h>
#include <sphocc/mesh/triangle_mesh.h>

namespace sphocc {

// A panel's width and height in pixels, each in [kMinPreviewSide, kMaxPreviewSide].
inline constexpr int kMinPreviewSide = 16;
inline constexpr int kMaxPreviewSide = 8192;

struct PreviewOptions {
    int width = 800, height = 600;  // one panel
    bool sideBySide = false;        // the mesh on the left, the spheres on the right
    // The camera looks at the centre of the box around the mesh and the spheres from this
    // direction (azimuth about +y from +z, elevation above the xz plane), framing all of it.
    float azimuthDeg = 30.0f, elevationDeg = 25.0f;
};

// Whether the options can be rendered: panel sides in range, finite angles, |azimuth| <= 1e6
// degrees, elevation strictly between -90 and 90 (at the poles the view has no "up"). The error
// names the option's flag (`--width`, `--azimuth`, ...).
Status CheckPreviewOptions(const PreviewOptions& options);

// The mesh when `spheres` is empty, else the spheres (each a UV sphere, 2x2 supersampled on a
// white background); with sideBySide both panels, twice as wide. Any finite coordinates and radii
// work: the geometry is moved and scaled (in double precision) into the unit ball around the box
// of the mesh and the spheres before Embree sees it. Errors: CheckPreviewOptions, sideBySide
// without spheres, non-finite geometry, Embree failures.
Result<Image> RenderPreview(const TriangleMesh& mesh, std::span<const Sphere> spheres,
                            const PreviewOptions& options);

}  // namespace sphocc
