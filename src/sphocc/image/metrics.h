// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Image comparison: RMSE, relMSE, SSIM and the inverted difference image
// (docs/rendering.md#image-comparison-rmse-relmse-ssim).
#pragma once

#include <sphocc/core/error.h>
#include <sphocc/image/image.h>

namespace sphocc {

// relMSE's denominator guard: (a - b)^2 / (b^2 + kRelMseEpsilon).
inline constexpr double kRelMseEpsilon = 1e-2;

struct ImageMetrics {
    double rmse = 0;    // sqrt(mean over pixels and channels of (a - b)^2), linear values
    double relMse = 0;  // mean over pixels and channels of (a - b)^2 / (b^2 + eps), b = reference
    double ssim = 1;    // mean SSIM of the luminance of the sRGB-encoded images (1 = identical)
    double maxAbs = 0;  // largest |a - b| over pixels and channels, linear values
    double meanA = 0, meanB = 0;  // mean over pixels and channels
};

// Compares `test` against `reference`. Both must have the same size (the error names them by
// `testName` and `referenceName`) and finite values.
Result<ImageMetrics> CompareImages(const Image& test, const Image& reference,
                                   const std::string& testName = "A",
                                   const std::string& referenceName = "B");

// Mean SSIM (Wang et al. 2004) of two single-channel images in [0, 1] of size w x h: Gaussian
// 11 x 11 window with sigma 1.5 (renormalised where it overhangs the border), K1 = 0.01,
// K2 = 0.03, dynamic range 1.
double Ssim(const float* a, const float* b, int width, int height);

// The display luminance SSIM is computed on: Rec. 709 weights of the sRGB-encoded, clamped values.
std::vector<float> DisplayLuminance(const Image& image);

// The paper's figure 11 style difference image, as display values in [0, 1] (write it with
// PngWriteOptions::encodeSrgb = false): grey 1 - min(1, scale * max_c |sRGB(a_c) - sRGB(b_c)|),
// so white means no difference. Sizes must match (CHECKed).
Image DifferenceImage(const Image& a, const Image& b, float scale = 4.0f);

}  // namespace sphocc
