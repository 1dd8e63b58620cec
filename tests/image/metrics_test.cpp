// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Tests for metrics.h on cases with known answers.
#include <cmath>
#include <gtest/gtest.h>

#include <sphocc/image/image_io.h>
#include <sphocc/image/metrics.h>
#include <sphocc/math/rng.h>

namespace sphocc {
namespace {

Image Constant(int w, int h, float v) {
    Image image(w, h);
    for (float& x : image.rgb) x = v;
    return image;
}

Image Noise(int w, int h, uint64_t seed) {
    Image image(w, h);
    Rng rng(seed);
    for (float& x : image.rgb) x = rng.Uniform();
    return image;
}

TEST(CompareImages, IdenticalImagesHaveZeroErrorAndUnitSsim) {
    Image a = Noise(32, 20, 1);
    auto m = CompareImages(a, a);
    ASSERT_TRUE(m);
    EXPECT_EQ(m->rmse, 0.0);
    EXPECT_EQ(m->relMse, 0.0);
    EXPECT_EQ(m->maxAbs, 0.0);
    EXPECT_NEAR(m->ssim, 1.0, 1e-12);
}

TEST(CompareImages, ConstantOffsetGivesKnownErrors) {
    Image b = Noise(16, 16, 2);
    Image a = b;
    for (float& x : a.rgb) x += 0.25f;
    auto m = CompareImages(a, b);
    ASSERT_TRUE(m);
    EXPECT_NEAR(m->rmse, 0.25, 1e-6);
    EXPECT_NEAR(m->maxAbs, 0.25, 1e-6);
    EXPECT_NEAR(m->meanA - m->meanB, 0.25, 1e-6);
    // relMSE of a constant reference is closed-form.
    Image c = Constant(8, 8, 0.5f), d = Constant(8, 8, 0.7f);
    auto r = CompareImages(d, c);
    ASSERT_TRUE(r);
    EXPECT_NEAR(r->relMse, 0.04 / (0.25 + kRelMseEpsilon), 1e-6);
    EXPECT_NEAR(r->rmse, 0.2, 1e-6);
}

TEST(CompareImages, RelMseUsesTheSecondImageAsReference) {
    Image a = Constant(4, 4, 1.0f), b = Constant(4, 4, 0.0f);
    auto ab = CompareImages(a, b), ba = CompareImages(b, a);
    ASSERT_TRUE(ab && ba);
    EXPECT_NEAR(ab->relMse, 1.0 / kRelMseEpsilon, 1e-6);
    EXPECT_NEAR(ba->relMse, 1.0 / (1.0 + kRelMseEpsilon), 1e-6);
    EXPECT_DOUBLE_EQ(ab->rmse, ba->rmse);
}

TEST(CompareImages, SizeMismatchIsAnErrorNamingBothImages) {
    auto m = CompareImages(Constant(4, 4, 0), Constant(4, 5, 0), "a.exr", "b.png");
    ASSERT_FALSE(m);
    EXPECT_NE(m.error().Message().find("a.exr"), std::string::npos);
    EXPECT_NE(m.error().Message().find("b.png"), std::string::npos);
    EXPECT_NE(m.error().Message().find("4 x 5"), std::string::npos);
}

TEST(CompareImages, NonFinitePixelsAreAnError) {
    Image a = Constant(4, 4, 0.5f);
    Image b = a;
    b.rgb[5] = std::nanf("");
    auto m = CompareImages(a, b, "a", "b.exr");
    ASSERT_FALSE(m);
    EXPECT_NE(m.error().Message().find("b.exr"), std::string::npos);
}

TEST(Ssim, ConstantImagesGiveTheLuminanceTerm) {
    // No variance: SSIM reduces to (2ab + C1) / (a^2 + b^2 + C1).
    std::vector<float> a(20 * 15, 0.3f), b(20 * 15, 0.6f);
    const double c1 = 1e-4;
    EXPECT_NEAR(Ssim(a.data(), b.data(), 20, 15), (2 * 0.18 + c1) / (0.09 + 0.36 + c1), 1e-6);
}

TEST(Ssim, IsSymmetricAndDropsWithNoise) {
    Image clean = Constant(48, 48, 0.4f);
    for (int y = 0; y < 48; ++y) {
        for (int x = 0; x < 48; ++x) clean.Set(x, y, Vec3f(x < 24 ? 0.1f : 0.6f));
    }
    Image light = clean, heavy = clean;
    Rng rng(9);
    for (size_t i = 0; i < clean.rgb.size(); i += 3) {
        float n = rng.Uniform() - 0.5f;
        for (int c = 0; c < 3; ++c) {
            light.rgb[i + c] = std::max(0.0f, clean.rgb[i + c] + 0.02f * n);
            heavy.rgb[i + c] = std::max(0.0f, clean.rgb[i + c] + 0.3f * n);
        }
    }
    auto ml = CompareImages(light, clean), mh = CompareImages(heavy, clean);
    auto mhr = CompareImages(clean, heavy);
    ASSERT_TRUE(ml && mh && mhr);
    EXPECT_GT(ml->ssim, 0.9);
    EXPECT_LT(mh->ssim, ml->ssim - 0.2);
    EXPECT_NEAR(mh->ssim, mhr->ssim, 1e-12);
    EXPECT_LT(mh->ssim, 1.0);
}

TEST(Ssim, InvertedStructureIsNegativelyCorrelated) {
    const int w = 32, h = 32;
    std::vector<float> a(w * h), b(w * h);
    for (int i = 0; i < w * h; ++i) {
        a[i] = ((i / w + i % w) % 2) ? 0.8f : 0.2f;  // checkerboard
        b[i] = 1.0f - a[i];
    }
    EXPECT_LT(Ssim(a.data(), b.data(), w, h), 0.0);
}

TEST(Ssim, WorksOnImagesSmallerThanTheWindow) {
    Image a = Noise(3, 2, 4);
    auto m = CompareImages(a, a);
    ASSERT_TRUE(m);
    EXPECT_NEAR(m->ssim, 1.0, 1e-12);
}

TEST(DifferenceImage, WhiteWhereEqualAndScaledWhereNot) {
    Image a = Constant(4, 2, 0.5f), b = a;
    // A pixel whose display value differs by 0.1: 1 - 4 * 0.1 = 0.6.
    float target = SrgbToLinear(LinearToSrgb(0.5f) + 0.1f);
    b.Set(1, 1, Vec3f(0.5f, target, 0.5f));
    b.Set(3, 0, Vec3f(0.0f, 0.5f, 1.0f));
    Image d = DifferenceImage(a, b, 4.0f);
    EXPECT_EQ(d.At(0, 0), Vec3f(1.0f));
    EXPECT_NEAR(d.At(1, 1).x, 0.6f, 1e-5f);
    EXPECT_EQ(d.At(1, 1).x, d.At(1, 1).z);
    EXPECT_EQ(d.At(3, 0), Vec3f(0.0f));  // clipped to black
    Image d1 = DifferenceImage(a, b, 1.0f);
    EXPECT_NEAR(d1.At(1, 1).y, 0.9f, 1e-5f);
}

}  // namespace
}  // namespace sphocc
