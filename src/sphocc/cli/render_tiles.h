// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Tiles of a render spread over processes (docs/distributed.md): the --pixel-bounds and --tile
// specs, and the EXR attributes that say which render a tile belongs to.
#pragma once

#include <map>
#include <string>

#include <sphocc/cli/render_job.h>
#include <sphocc/core/error.h>
#include <sphocc/image/pixel_bounds.h>
#include <sphocc/scene/scene.h>

namespace sphocc::cli {

// The EXR string attributes of a tile. kAttrSceneHash, kAttrFrame, kAttrSeed and kAttrSettings
// identify the render (assemble requires them equal); kAttrScene is the scene file, for messages.
inline constexpr const char* kAttrSceneHash = "sphocc.scene_hash";
inline constexpr const char* kAttrFrame = "sphocc.frame";
inline constexpr const char* kAttrSeed = "sphocc.seed";
inline constexpr const char* kAttrSettings = "sphocc.settings";
inline constexpr const char* kAttrScene = "sphocc.scene";
inline constexpr const char* kIdentityAttrs[] = {kAttrSceneHash, kAttrFrame, kAttrSeed,
                                                 kAttrSettings};

// "X0,X1,Y0,Y1" (pbrt-v4's --pixelbounds: pixels [X0, X1) x [Y0, Y1) of the width x height
// image), non-empty and inside the image. Errors name --pixel-bounds.
Result<PixelBounds> ParsePixelBounds(const std::string& text, int width, int height);

// "K/N": tile K of N (0 <= K < N <= height), a band of whole rows. Rows are split in units of
// kTileRows rows (the renderer's work tiles, so no tile traces rows another renders) when the
// image has at least N such units, else in single rows; tile K gets units
// [floor(K * U / N), floor((K + 1) * U / N)) of the U units. Errors name --tile.
inline constexpr int kTileRows = 16;
Result<PixelBounds> ParseTileSpec(const std::string& text, int width, int height);

// A hash of the bytes of every file the scene was read from (SceneInputFiles), in order, as 16
// hex digits: the same scene read from another folder has the same hash.
Result<std::string> SceneHash(const Scene& scene);

// The attributes of a tile of `scene` (command-line overrides applied) rendered with `job`:
// what decides its pixels, not what only changes the speed (threads, tile culling).
std::map<std::string, std::string> RenderIdentity(const Scene& scene, const RenderJob& job,
                                                  const std::string& sceneHash, int frame);

}  // namespace sphocc::cli
