// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Image metrics behind metrics.h.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <sphocc/image/image_io.h>
#include <sphocc/image/metrics.h>

namespace sphocc {
namespace {

constexpr int kSsimRadius = 5;  // 11 x 11 window
constexpr double kSsimSigma = 1.5;

// Separable Gaussian blur with the window renormalised at the borders, so the local statistics
// are weighted means over the pixels that exist.
std::vector<double> Blur(const std::vector<double>& in, int w, int h,
                         const std::vector<double>& kernel) {
    std::vector<double> tmp(in.size()), out(in.size());
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            double sum = 0, wsum = 0;
            for (int k = -kSsimRadius; k <= kSsimRadius; ++k) {
                int xx = x + k;
                if (xx < 0 || xx >= w) continue;
                sum += kernel[k + kSsimRadius] * in[size_t(y) * w + xx];
                wsum += kernel[k + kSsimRadius];
            }
            tmp[size_t(y) * w + x] = sum / wsum;
        }
    }
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            double sum = 0, wsum = 0;
            for (int k = -kSsimRadius; k <= kSsimRadius; ++k) {
                int yy = y + k;
                if (yy < 0 || yy >= h) continue;
                sum += kernel[k + kSsimRadius] * tmp[size_t(yy) * w + x];
                wsum += kernel[k + kSsimRadius];
            }
            out[size_t(y) * w + x] = sum / wsum;
        }
    }
    return out;
}

bool AllFinite(const Image& image) {
    for (float v : image.rgb) {
        if (!std::isfinite(v)) return false;
    }
    return true;
}

}  // namespace

double Ssim(const float* a, const float* b, int w, int h) {
    const size_t n = size_t(w) * size_t(h);
    if (n == 0) return 1.0;
    std::vector<double> kernel(2 * kSsimRadius + 1);
    for (int k = -kSsimRadius; k <= kSsimRadius; ++k) {
        kernel[k + kSsimRadius] = std::exp(-0.5 * k * k / (kSsimSigma * kSsimSigma));
    }
    std::vector<double> va(n), vb(n), aa(n), bb(n), ab(n);
    for (size_t i = 0; i < n; ++i) {
        va[i] = a[i];
        vb[i] = b[i];
        aa[i] = va[i] * va[i];
        bb[i] = vb[i] * vb[i];
        ab[i] = va[i] * vb[i];
    }
    const auto muA = Blur(va, w, h, kernel), muB = Blur(vb, w, h, kernel);
    const auto sAA = Blur(aa, w, h, kernel), sBB = Blur(bb, w, h, kernel);
    const auto sAB = Blur(ab, w, h, kernel);
    const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
    double sum = 0;
    for (size_t i = 0; i < n; ++i) {
        double varA = std::max(0.0, sAA[i] - muA[i] * muA[i]);
        double varB = std::max(0.0, sBB[i] - muB[i] * muB[i]);
        double cov = sAB[i] - muA[i] * muB[i];
        sum += ((2 * muA[i] * muB[i] + c1) * (2 * cov + c2)) /
               ((muA[i] * muA[i] + muB[i] * muB[i] + c1) * (varA + varB + c2));
    }
    return sum / double(n);
}

std::vector<float> DisplayLuminance(const Image& image) {
    std::vector<float> y(size_t(image.width) * size_t(image.height));
    for (size_t i = 0; i < y.size(); ++i) {
        y[i] = 0.2126f * LinearToSrgb(image.rgb[3 * i]) +
               0.7152f * LinearToSrgb(image.rgb[3 * i + 1]) +
               0.0722f * LinearToSrgb(image.rgb[3 * i + 2]);
    }
    return y;
}

Result<ImageMetrics> CompareImages(const Image& test, const Image& reference,
                                   const std::string& testName, const std::string& referenceName) {
    if (test.width != reference.width || test.height != reference.height) {
        return MakeError(testName, "image size " + std::to_string(test.width) + " x " +
                                       std::to_string(test.height) + " differs from " +
                                       referenceName + "'s " + std::to_string(reference.width) +
                                       " x " + std::to_string(reference.height));
    }
    if (!AllFinite(test)) return MakeError(testName, "image has NaN or infinite pixel values");
    if (!AllFinite(reference)) {
        return MakeError(referenceName, "image has NaN or infinite pixel values");
    }
    ImageMetrics m;
    const size_t n = test.rgb.size();
    if (n == 0) return m;
    double se = 0, rel = 0, sumA = 0, sumB = 0;
    for (size_t i = 0; i < n; ++i) {
        double a = test.rgb[i], b = reference.rgb[i], d = a - b;
        se += d * d;
        rel += d * d / (b * b + kRelMseEpsilon);
        m.maxAbs = std::max(m.maxAbs, std::fabs(d));
        sumA += a;
        sumB += b;
    }
    m.rmse = std::sqrt(se / double(n));
    m.relMse = rel / double(n);
    m.meanA = sumA / double(n);
    m.meanB = sumB / double(n);
    const auto ya = DisplayLuminance(test), yb = DisplayLuminance(reference);
    m.ssim = Ssim(ya.data(), yb.data(), test.width, test.height);
    return m;
}

Image DifferenceImage(const Image& a, const Image& b, float scale) {
    CHECK(a.width == b.width && a.height == b.height);
    Image out(a.width, a.height);
    for (size_t p = 0; p < size_t(a.width) * size_t(a.height); ++p) {
        float d = 0.0f;
        for (int c = 0; c < 3; ++c) {
            d = std::max(
                d, std::fabs(LinearToSrgb(a.rgb[3 * p + c]) - LinearToSrgb(b.rgb[3 * p + c])));
        }
        float v = 1.0f - std::min(1.0f, scale * d);
        out.rgb[3 * p] = out.rgb[3 * p + 1] = out.rgb[3 * p + 2] = v;
    }
    return out;
}

}  // namespace sphocc
