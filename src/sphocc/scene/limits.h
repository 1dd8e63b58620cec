// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The limits of a scene (docs/scene-format.md, docs/robustness.md), shared by the scene parser and
// the command line's range checks so that a value refused in a file is refused as a flag.
#pragma once

#include <cstddef>

// The camera's image: at most kMaxImageSide pixels a side and kMaxImagePixels in all, the limits
// of every image read or written (CheckImageSize), so that any render can be written.
#include <sphocc/image/image_io.h>

namespace sphocc {

inline constexpr size_t kMaxSceneFileBytes = size_t(16) << 20;
inline constexpr int kMaxSceneJsonDepth = 32;
inline constexpr int kMaxSceneObjects = 10000;
// Punctual lights ("lights"): each is one connection per shading point.
inline constexpr int kMaxSceneLights = 10000;
inline constexpr int kMaxPhotons = 10'000'000;
inline constexpr int kMaxLightSamples = 65536;
inline constexpr int kMaxSpp = 65536;
inline constexpr int kMaxBouncesLimit = 64;
inline constexpr int kMaxSpheresPerObject = 1'000'000;
// Frame numbers of an animation ("frames", keys, --frame): 0 .. kMaxFrame.
inline constexpr int kMaxFrame = 999999;
// Built-in shapes may produce at most this many triangles each (counted from their params
// before they are built).
inline constexpr long long kMaxBuiltinTriangles = 10'000'000;
// All the objects of a scene together: built-in shapes by their count, mesh files by theirs
// (LoadMesh's limit, which counts instances), each refused before its triangles are built. One
// mesh file may give at most kMaxMeshTriangles (mesh/triangle_mesh.h), the same figure.
inline constexpr long long kMaxSceneTriangles = 50'000'000;

}  // namespace sphocc
