// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// 8-bit PNG decoding from memory (libpng's simplified API), shared by ReadImage and the texture
// decoder. Internal to the image module.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <sphocc/core/error.h>

namespace sphocc {

// Decodes `bytes` to 8-bit sRGB texels of `channels` (3: RGB, alpha composited on black; 4:
// RGBA, straight alpha), rows top first, into *pixels; `checkSize` sees the header's size
// before any pixel is decoded. Errors: "<name>: cannot read PNG: <libpng's reason>" or
// checkSize's.
Status DecodePng8(const std::string& bytes, const std::string& name, int channels,
                  const std::function<Status(uint32_t, uint32_t)>& checkSize, uint32_t* width,
                  uint32_t* height, std::vector<uint8_t>* pixels);

}  // namespace sphocc
