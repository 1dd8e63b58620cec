// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// A preview of a mesh and/or its sphere set as shaded geometry, like the paper's figures 7 and 8
// (`sphocc view`): a headlight and a key light on grey triangles or on spheres coloured one by one.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include <sphocc/core/error.h>
#include <sphocc/image/image.h>
#include <sphocc/math/sphere.h>
#include <sphocc/mesh/triangle_mesh.h>

namespace sphocc {

// A panel's width and height in pixels, each in [kMinPreviewSide, kMaxPreviewSide].
inline constexpr int kMinPreviewSide = 16;
inline constexpr int kMaxPreviewSide = 8192;

// Each sphere is drawn as kPreviewTrianglesPerSphere triangles (a UV sphere of 16 stacks and 32
// slices), and a preview draws at most kMaxPreviewSphereTriangles of them: 10,416 spheres (about
// 200 KB each with the ray-tracing structure, 2 GB in all).
inline constexpr size_t kPreviewTrianglesPerSphere = 960;
inline constexpr size_t kMaxPreviewSphereTriangles = 10'000'000;

// Refuses a sphere set too large to draw, before anything is built: "s.json: 20,000 spheres
// would be drawn as 19,200,000 triangles, over the limit of 10,000,000 (10,416 spheres)".
Status CheckPreviewSpheres(size_t nSpheres, const std::string& where);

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
// without spheres, CheckPreviewSpheres, non-finite geometry, Embree failures.
Result<Image> RenderPreview(const TriangleMesh& mesh, std::span<const Sphere> spheres,
                            const PreviewOptions& options);

}  // namespace sphocc
