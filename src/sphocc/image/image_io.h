// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Reading and writing images: OpenEXR (linear float RGB) and PNG (8-bit sRGB), sRGB tone mapping.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include <sphocc/core/error.h>
#include <sphocc/image/image.h>
#include <sphocc/image/pixel_bounds.h>

namespace sphocc {

// Limits enforced by every reader and writer (docs/robustness.md#limits): at most kMaxImageSide
// pixels on a side and kMaxImagePixels in all, checked before any pixel memory is allocated.
inline constexpr int kMaxImageSide = 16384;
inline constexpr long long kMaxImagePixels = 1ll << 26;  // 64 Mpixel, 768 MiB of float RGB

// Checks width and height against the limits; `where` names the file or field for the error.
Status CheckImageSize(long long width, long long height, const std::string& where);

enum class ImageFormat { Exr, Png };

// The format an output path asks for, from its extension (.exr or .png, any case).
Result<ImageFormat> FormatFromExtension(const std::filesystem::path& file);

// sRGB transfer function (IEC 61966-2-1), on [0, 1]; LinearToSrgb clamps its input to [0, 1].
float LinearToSrgb(float linear);
float SrgbToLinear(float encoded);

struct PngWriteOptions {
    // Exposure in stops: pixels are multiplied by 2^exposure before encoding.
    float exposure = 0.0f;
    // false: the pixel values are already display values in [0, 1] (difference images).
    bool encodeSrgb = true;
};

// 32-bit float R, G, B channels, ZIP compression; values written exactly. Atomic.
Status WriteExr(const std::filesystem::path& file, const Image& image);

// What an EXR holds besides its pixels: the display window (the whole image) and the data window
// (the pixels stored), as half-open PixelBounds (the file stores them inclusive), and its string
// attributes by name.
struct ExrLayout {
    PixelBounds display, data;
    std::map<std::string, std::string> attributes;
};
// WriteExr of a part of an image: `image` holds the pixels of layout.data (its size), which must
// lie inside layout.display; layout.attributes are written as string attributes. Atomic.
Status WriteExr(const std::filesystem::path& file, const Image& image, const ExrLayout& layout);
// ReadImage of an EXR, with its layout: the image holds the data window's pixels. Errors name
// the file (also when it is not an EXR).
Result<Image> ReadExr(const std::filesystem::path& file, ExrLayout* layout);
// 8-bit RGB; non-finite or negative values become 0, values above 1 clip. Atomic.
Status WritePng(const std::filesystem::path& file, const Image& image,
                const PngWriteOptions& options = {});
// By extension; `exposure` applies to PNG only.
Status WriteImage(const std::filesystem::path& file, const Image& image, float exposure = 0.0f);

// Reads an EXR (R, G, B channels of any pixel type, or Y as grey; missing channels are 0) or a PNG
// (any colour type and bit depth, decoded from sRGB to linear, alpha ignored). The format is
// chosen by the file's magic number, not its name. Errors name the file.
Result<Image> ReadImage(const std::filesystem::path& file);

}  // namespace sphocc
