// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Textures: sRGB decoding, the wrap modes outside [0, 1], bilinear filtering at texel centres and
// between them, and PNG / JPEG decoding (files written by libpng and libjpeg) with its errors.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <gtest/gtest.h>
#include <jpeglib.h>
#include <unistd.h>

#include <sphocc/core/file.h>
#include <sphocc/image/image_io.h>
#include <sphocc/image/texture.h>

namespace sphocc {
namespace {
namespace fs = std::filesystem;

// A 2 x 2 texture whose texels hold sRGB bytes (R = 0, 85, 170, 255 in row order; G and B 0).
Texture Grey2x2() { return Texture(2, 2, {0, 0, 0, 85, 0, 0, 170, 0, 0, 255, 0, 0}); }

float Lin(int byte) { return SrgbToLinear(float(byte) / 255.0f); }

TEST(Texture, TexelsDecodeFromSrgb) {
    // IEC 61966-2-1: 0.5 (byte 128 = 0.50196) is about 0.2158 linear; the linear segment below
    // 0.04045 (byte 10 = 0.0392) is e / 12.92.
    Texture t(2, 1, {128, 10, 255, 0, 0, 0});
    EXPECT_NEAR(t.Texel(0, 0).x, 0.21586f, 1e-4f);
    EXPECT_NEAR(t.Texel(0, 0).y, 10.0f / 255.0f / 12.92f, 1e-6f);
    EXPECT_EQ(t.Texel(0, 0).z, 1.0f);
    EXPECT_EQ(t.Texel(1, 0), Vec3f(0.0f));
}

TEST(Texture, BilinearIsExactAtTexelCentresAndLinearBetween) {
    Texture t = Grey2x2();
    t.wrapS = t.wrapT = TextureWrap::ClampToEdge;
    // Centres: (x + 0.5) / 2.
    EXPECT_NEAR(t.Sample(0.25f, 0.25f).x, Lin(0), 1e-6f);
    EXPECT_NEAR(t.Sample(0.75f, 0.25f).x, Lin(85), 1e-6f);
    EXPECT_NEAR(t.Sample(0.25f, 0.75f).x, Lin(170), 1e-6f);
    EXPECT_NEAR(t.Sample(0.75f, 0.75f).x, Lin(255), 1e-6f);
    // Half-way between the centres of the top row, and in the middle of all four: the mean of the
    // decoded (linear) values, not the decoded mean of the bytes.
    EXPECT_NEAR(t.Sample(0.5f, 0.25f).x, (Lin(0) + Lin(85)) / 2, 1e-6f);
    EXPECT_NEAR(t.Sample(0.5f, 0.5f).x, (Lin(0) + Lin(85) + Lin(170) + Lin(255)) / 4, 1e-6f);
    // A quarter of the way: weights 3/4 and 1/4.
    EXPECT_NEAR(t.Sample(0.375f, 0.25f).x, 0.75f * Lin(0) + 0.25f * Lin(85), 1e-6f);
}

// The mean over a triangle of texture coordinates: exact for a constant texture, and for one
// that is linear over the triangle (the centroids of equal sub-triangles average a linear
// function exactly); with REPEAT a black-and-white 2 x 1 texture is a triangle wave in s, whose
// means over the two halves of the unit square (split along its diagonal) are 5/8 and 3/8.
TEST(Texture, MeanOverATriangle) {
    Texture grey(1, 1, {128, 128, 128});
    EXPECT_EQ(grey.MeanOverTriangle({Vec2f(0, 0), Vec2f(3, 0), Vec2f(0, 7)}), grey.Texel(0, 0));
    Texture wave(2, 1, {255, 255, 255, 0, 0, 0});
    wave.wrapS = TextureWrap::ClampToEdge;
    // s in [0.25, 0.75]: the texture is 1.5 - 2 s there, at the centroid s = 13 / 30: 19 / 30.
    EXPECT_NEAR(wave.MeanOverTriangle({Vec2f(0.25f, 0), Vec2f(0.75f, 0), Vec2f(0.3f, 1)}).x,
                19 / 30.0f, 1e-5f);
    wave.wrapS = TextureWrap::Repeat;
    EXPECT_NEAR(wave.MeanOverTriangle({Vec2f(0, 0), Vec2f(0, 1), Vec2f(1, 1)}).x, 0.625f, 0.005f);
    EXPECT_NEAR(wave.MeanOverTriangle({Vec2f(0, 0), Vec2f(1, 1), Vec2f(1, 0)}).x, 0.375f, 0.005f);
}

TEST(Texture, WrapModesOutsideTheUnitSquare) {
    Texture t = Grey2x2();
    // REPEAT: s = 1.25 is s = 0.25; s = -0.25 is s = 0.75; between the last and the first texel
    // (s = 1.0 and 0.0) it blends texels 1 and 0.
    t.wrapS = t.wrapT = TextureWrap::Repeat;
    EXPECT_NEAR(t.Sample(1.25f, 0.25f).x, Lin(0), 1e-6f);
    EXPECT_NEAR(t.Sample(-0.25f, 0.25f).x, Lin(85), 1e-6f);
    EXPECT_NEAR(t.Sample(3.75f, -1.25f).x, Lin(255), 1e-6f);
    EXPECT_NEAR(t.Sample(1.0f, 0.25f).x, (Lin(0) + Lin(85)) / 2, 1e-6f);
    EXPECT_NEAR(t.Sample(0.0f, 0.25f).x, (Lin(0) + Lin(85)) / 2, 1e-6f);
    // CLAMP_TO_EDGE: beyond the edge texel's centre the edge texel.
    t.wrapS = TextureWrap::ClampToEdge;
    EXPECT_NEAR(t.Sample(1.25f, 0.25f).x, Lin(85), 1e-6f);
    EXPECT_NEAR(t.Sample(-7.0f, 0.25f).x, Lin(0), 1e-6f);
    EXPECT_NEAR(t.Sample(1e30f, 0.25f).x, Lin(85), 1e-6f);
    // MIRRORED_REPEAT: [1, 2] is [0, 1] mirrored, so s = 1.25 is s = 0.75 and s = -0.25 is 0.25.
    t.wrapS = TextureWrap::MirroredRepeat;
    EXPECT_NEAR(t.Sample(1.25f, 0.25f).x, Lin(85), 1e-6f);
    EXPECT_NEAR(t.Sample(-0.25f, 0.25f).x, Lin(0), 1e-6f);
    EXPECT_NEAR(t.Sample(2.25f, 0.25f).x, Lin(0), 1e-6f);
    EXPECT_NEAR(t.Sample(1.0f, 0.25f).x, Lin(85), 1e-6f);  // the mirror's edge: one texel twice
    // Per axis: t wraps by its own mode.
    t.wrapS = TextureWrap::ClampToEdge;
    t.wrapT = TextureWrap::Repeat;
    EXPECT_NEAR(t.Sample(2.0f, 1.75f).x, Lin(255), 1e-6f);
    // Huge coordinates stay finite and in range.
    t.wrapS = t.wrapT = TextureWrap::Repeat;
    const Vec3f far = t.Sample(3e9f, -1e20f);
    EXPECT_TRUE(far.x >= 0 && far.x <= 1);
}

std::string Bytes(const fs::path& file) {
    Result<std::string> b = ReadFile(file);
    EXPECT_TRUE(b) << file;
    return b ? *b : std::string();
}

// An 8 x 8 JPEG of one colour, written by libjpeg at quality 100.
std::string Jpeg(int w, int h, const uint8_t rgb[3]) {
    jpeg_compress_struct c;
    jpeg_error_mgr err;
    c.err = jpeg_std_error(&err);
    jpeg_create_compress(&c);
    unsigned char* out = nullptr;
    unsigned long size = 0;
    jpeg_mem_dest(&c, &out, &size);
    c.image_width = JDIMENSION(w);
    c.image_height = JDIMENSION(h);
    c.input_components = 3;
    c.in_color_space = JCS_RGB;
    jpeg_set_defaults(&c);
    jpeg_set_quality(&c, 100, TRUE);
    jpeg_start_compress(&c, TRUE);
    std::vector<uint8_t> row(size_t(w) * 3);
    for (int x = 0; x < w; ++x) std::copy(rgb, rgb + 3, &row[size_t(x) * 3]);
    while (c.next_scanline < c.image_height) {
        JSAMPROW r = row.data();
        jpeg_write_scanlines(&c, &r, 1);
    }
    jpeg_finish_compress(&c);
    std::string bytes(reinterpret_cast<char*>(out), size);
    jpeg_destroy_compress(&c);
    std::free(out);
    return bytes;
}

TEST(Texture, DecodesPngAndJpeg) {
    const fs::path dir = fs::temp_directory_path() / ("sphocc-texture-" + std::to_string(getpid()));
    fs::create_directories(dir);
    // PNG through the image writer with display values: bytes round(v * 255).
    Image img(3, 2);
    for (int y = 0; y < 2; ++y) {
        for (int x = 0; x < 3; ++x) img.Set(x, y, Vec3f(float(x) / 2, float(y), 0.2f));
    }
    PngWriteOptions raw;
    raw.encodeSrgb = false;
    ASSERT_TRUE(WritePng(dir / "t.png", img, raw));
    auto png = DecodeTexture(Bytes(dir / "t.png"), "t.png");
    ASSERT_TRUE(png) << png.error().Message();
    EXPECT_EQ((*png)->Width(), 3);
    EXPECT_EQ((*png)->Height(), 2);
    // Row 0 is the image's top row.
    EXPECT_NEAR((*png)->Texel(1, 0).x, Lin(128), 1e-6f);
    EXPECT_EQ((*png)->Texel(2, 1).y, 1.0f);
    EXPECT_NEAR((*png)->Texel(0, 0).z, Lin(51), 1e-6f);

    const uint8_t colour[3] = {200, 100, 50};
    auto jpg = DecodeTexture(Jpeg(8, 8, colour), "t.jpg");
    ASSERT_TRUE(jpg) << jpg.error().Message();
    EXPECT_EQ((*jpg)->Width(), 8);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR((*jpg)->Texel(3, 5)[k], Lin(colour[k]), 0.01f);

    // Errors: one line naming what was read.
    for (const auto& [bytes, why] : std::vector<std::pair<std::string, std::string>>{
             {"", "empty"},
             {"GIF89a......", "not a PNG or JPEG"},
             {Bytes(dir / "t.png").substr(0, 40), "cannot read PNG"},
             {Jpeg(8, 8, colour).substr(0, 100), "cannot read JPEG"}}) {
        auto bad = DecodeTexture(bytes, "where.img");
        ASSERT_FALSE(bad) << why;
        EXPECT_NE(bad.error().Message().find("where.img: " + why), std::string::npos)
            << bad.error().Message();
        EXPECT_EQ(bad.error().Message().find('\n'), std::string::npos);
    }
    // Over the size limit, refused from the header.
    auto huge = DecodeTexture(Jpeg(kMaxTextureSide + 1, 1, colour), "huge.jpg");
    ASSERT_FALSE(huge);
    EXPECT_NE(huge.error().Message().find("8193 x 1 texels, over the limit of 8192"),
              std::string::npos)
        << huge.error().Message();
    fs::remove_all(dir);
}

}  // namespace
}  // namespace sphocc
