// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Tests for image_io.h: EXR and PNG round trips, tone mapping, bad files, atomic writes.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <string>
#include <unistd.h>

#include <sphocc/core/file.h>
#include <sphocc/image/image_io.h>
#include <sphocc/math/rng.h>

namespace sphocc {
namespace {
namespace fs = std::filesystem;

class TempDir {
  public:
    TempDir() {
        path_ = fs::temp_directory_path() /
                ("sphocc-image-io-test-" + std::to_string(getpid()) + "-" +
                 ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~TempDir() { fs::remove_all(path_); }
    fs::path operator/(const std::string& name) const { return path_ / name; }
    size_t Count() const {
        size_t n = 0;
        for (auto& e : fs::directory_iterator(path_)) n += e.is_regular_file();
        return n;
    }

  private:
    fs::path path_;
};

Image RandomImage(int w, int h, float lo, float hi, uint64_t seed) {
    Image image(w, h);
    Rng rng(seed);
    for (float& v : image.rgb) v = lo + (hi - lo) * rng.Uniform();
    return image;
}

void WriteBytes(const fs::path& file, const std::string& bytes) {
    std::ofstream out(file, std::ios::binary);
    out << bytes;
}

TEST(Srgb, TransferFunctionRoundTripsAndIsMonotonic) {
    float prev = -1.0f;
    for (int i = 0; i <= 1000; ++i) {
        float x = i / 1000.0f;
        float e = LinearToSrgb(x);
        EXPECT_NEAR(SrgbToLinear(e), x, 2e-6f);
        EXPECT_GE(e, prev);
        prev = e;
    }
    EXPECT_FLOAT_EQ(LinearToSrgb(0.0f), 0.0f);
    EXPECT_FLOAT_EQ(LinearToSrgb(1.0f), 1.0f);
    EXPECT_NEAR(LinearToSrgb(0.18f), 0.4614f, 1e-3f);  // middle grey
    EXPECT_FLOAT_EQ(LinearToSrgb(-1.0f), 0.0f);
    EXPECT_FLOAT_EQ(LinearToSrgb(std::nanf("")), 0.0f);
    EXPECT_FLOAT_EQ(LinearToSrgb(5.0f), 1.0f);
}

TEST(Exr, RoundTripIsExact) {
    TempDir dir;
    Image image = RandomImage(37, 23, -2.0f, 1000.0f, 7);
    image.Set(0, 0, Vec3f(1e-30f, 3e30f, 0.0f));
    ASSERT_TRUE(WriteExr(dir / "a.exr", image));
    auto back = ReadImage(dir / "a.exr");
    ASSERT_TRUE(back) << back.error().Message();
    EXPECT_EQ(back->width, 37);
    EXPECT_EQ(back->height, 23);
    EXPECT_EQ(back->rgb, image.rgb);
    EXPECT_EQ(dir.Count(), 1u);  // no temporary left
}

TEST(Exr, PixelOrderIsTopLeftRowMajor) {
    TempDir dir;
    Image image(3, 2);
    image.Set(2, 0, Vec3f(1, 2, 3));
    image.Set(0, 1, Vec3f(4, 5, 6));
    ASSERT_TRUE(WriteImage(dir / "o.EXR", image));
    auto back = ReadImage(dir / "o.EXR");
    ASSERT_TRUE(back);
    EXPECT_EQ(back->At(2, 0), Vec3f(1, 2, 3));
    EXPECT_EQ(back->At(0, 1), Vec3f(4, 5, 6));
    EXPECT_EQ(back->At(0, 0), Vec3f(0, 0, 0));
}

TEST(Png, RoundTripWithinQuantisation) {
    TempDir dir;
    Image image = RandomImage(40, 30, 0.0f, 1.0f, 3);
    ASSERT_TRUE(WritePng(dir / "a.png", image));
    auto back = ReadImage(dir / "a.png");
    ASSERT_TRUE(back) << back.error().Message();
    ASSERT_EQ(back->rgb.size(), image.rgb.size());
    for (size_t i = 0; i < image.rgb.size(); ++i) {
        // Half an 8-bit step in the encoded domain.
        EXPECT_NEAR(LinearToSrgb(back->rgb[i]), LinearToSrgb(image.rgb[i]), 0.5f / 255 + 1e-5f);
    }
}

TEST(Png, ExposureScalesByPowersOfTwo) {
    TempDir dir;
    Image image(4, 4);
    for (float& v : image.rgb) v = 0.125f;
    PngWriteOptions options;
    options.exposure = 2.0f;
    ASSERT_TRUE(WritePng(dir / "e.png", image, options));
    auto back = ReadImage(dir / "e.png");
    ASSERT_TRUE(back);
    EXPECT_NEAR(back->rgb[0], 0.5f, 0.005f);
    ASSERT_TRUE(WriteImage(dir / "f.png", image, -1.0f));
    auto dark = ReadImage(dir / "f.png");
    ASSERT_TRUE(dark);
    EXPECT_NEAR(dark->rgb[0], 0.0625f, 0.001f);
}

TEST(Png, NonFiniteAndOutOfRangeValuesAreClamped) {
    TempDir dir;
    Image image(3, 1);
    image.Set(0, 0, Vec3f(std::nanf(""), -1.0f, 10.0f));
    image.Set(1, 0, Vec3f(INFINITY, -INFINITY, 0.5f));
    ASSERT_TRUE(WritePng(dir / "c.png", image));
    auto back = ReadImage(dir / "c.png");
    ASSERT_TRUE(back);
    EXPECT_EQ(back->At(0, 0), Vec3f(0, 0, 1));
    EXPECT_EQ(back->At(1, 0).x, 1.0f);
    EXPECT_EQ(back->At(1, 0).y, 0.0f);
}

TEST(Png, DisplayValuesAreWrittenUnencoded) {
    TempDir dir;
    Image image(1, 1);
    image.Set(0, 0, Vec3f(0.5f));
    PngWriteOptions options;
    options.encodeSrgb = false;
    ASSERT_TRUE(WritePng(dir / "d.png", image, options));
    auto back = ReadImage(dir / "d.png");
    ASSERT_TRUE(back);
    EXPECT_NEAR(LinearToSrgb(back->rgb[0]), 128.0f / 255.0f, 1e-4f);
}

TEST(ImageRead, FormatComesFromMagicNotName) {
    TempDir dir;
    Image image = RandomImage(5, 5, 0.0f, 3.0f, 1);
    ASSERT_TRUE(WriteExr(dir / "x.exr", image));
    fs::rename(dir / "x.exr", dir / "x.png");
    auto back = ReadImage(dir / "x.png");
    ASSERT_TRUE(back);
    EXPECT_EQ(back->rgb, image.rgb);
}

// Each bad file must give an error that names the file and says what is wrong.
TEST(ImageRead, BadFilesGiveErrorsNamingTheFile) {
    TempDir dir;
    Image image = RandomImage(16, 16, 0.0f, 1.0f, 2);
    ASSERT_TRUE(WriteExr(dir / "good.exr", image));
    ASSERT_TRUE(WritePng(dir / "good.png", image));
    std::string exr = ReadFile(dir / "good.exr").value();
    std::string png = ReadFile(dir / "good.png").value();
    WriteBytes(dir / "empty.png", "");
    WriteBytes(dir / "garbage.png", "this is not an image at all, just some text\n");
    WriteBytes(dir / "trunc.png", png.substr(0, png.size() / 2));
    WriteBytes(dir / "header.png", png.substr(0, 8));
    WriteBytes(dir / "trunc.exr", exr.substr(0, exr.size() / 2));
    WriteBytes(dir / "magic.exr", exr.substr(0, 4));
    std::string flipped = exr;
    for (size_t i = 40; i < flipped.size(); i += 7) flipped[i] = char(flipped[i] ^ 0x5a);
    WriteBytes(dir / "flipped.exr", flipped);
    fs::create_directories(dir / "adir.png");
    struct Case {
        std::string file, expect;
    };
    const Case cases[] = {
        {"missing.png", "no such file"},
        {"adir.png", "directory"},
        {"empty.png", "empty"},
        {"garbage.png", "not an EXR or PNG"},
        {"trunc.png", "cannot read PNG"},
        {"header.png", "cannot read PNG"},
        {"trunc.exr", "EXR"},
        {"magic.exr", "EXR"},
        {"flipped.exr", "EXR"},
    };
    for (const Case& c : cases) {
        auto r = ReadImage(dir / c.file);
        ASSERT_FALSE(r) << c.file;
        EXPECT_NE(r.error().Message().find(c.file), std::string::npos) << r.error().Message();
        EXPECT_NE(r.error().Message().find(c.expect), std::string::npos) << r.error().Message();
        EXPECT_EQ(r.error().Message().find('\n'), std::string::npos) << r.error().Message();
    }
}

TEST(ImageWrite, FailuresLeaveNoFileBehind) {
    TempDir dir;
    Image image = RandomImage(8, 8, 0.0f, 1.0f, 5);
    auto noDir = WriteImage(dir / "nodir" / "a.png", image);
    ASSERT_FALSE(noDir);
    EXPECT_NE(noDir.error().Message().find("nodir"), std::string::npos);
    auto badExt = WriteImage(dir / "a.jpg", image);
    ASSERT_FALSE(badExt);
    EXPECT_NE(badExt.error().Message().find(".exr or .png"), std::string::npos);
    auto empty = WriteImage(dir / "a.exr", Image());
    ASSERT_FALSE(empty);
    PngWriteOptions options;
    options.exposure = std::nanf("");
    EXPECT_FALSE(WritePng(dir / "a.png", image, options));
    EXPECT_EQ(dir.Count(), 0u);
}

TEST(ImageWrite, ReplacesAnExistingFileAtomically) {
    TempDir dir;
    ASSERT_TRUE(WriteImage(dir / "a.exr", RandomImage(4, 4, 0, 1, 1)));
    Image second = RandomImage(6, 2, 0, 1, 2);
    ASSERT_TRUE(WriteImage(dir / "a.exr", second));
    auto back = ReadImage(dir / "a.exr");
    ASSERT_TRUE(back);
    EXPECT_EQ(back->rgb, second.rgb);
    EXPECT_EQ(dir.Count(), 1u);
}

TEST(ImageSize, LimitsAreEnforced) {
    EXPECT_TRUE(CheckImageSize(1, 1, "x"));
    EXPECT_TRUE(CheckImageSize(kMaxImageSide, 1, "x"));
    EXPECT_FALSE(CheckImageSize(0, 5, "x"));
    EXPECT_FALSE(CheckImageSize(5, -1, "x"));
    EXPECT_FALSE(CheckImageSize(kMaxImageSide + 1, 1, "x"));
    auto big = CheckImageSize(kMaxImageSide, kMaxImageSide, "f.json: camera");
    ASSERT_FALSE(big);
    EXPECT_NE(big.error().Message().find("limit"), std::string::npos);
}

}  // namespace
}  // namespace sphocc
