// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// EXR tiles: display and data windows and string attributes round trip; bad layouts are refused.
#include <filesystem>
#include <gtest/gtest.h>

#include <sphocc/image/image_io.h>

namespace sphocc {
namespace {

namespace fs = std::filesystem;

fs::path TestDir(const char* name) {
    fs::path dir = fs::path(SPHOCC_BINARY_DIR) / "exr-layout" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

TEST(ExrLayout, WindowsAndAttributesRoundTrip) {
    const fs::path dir = TestDir("RoundTrip");
    Image tile(3, 2);
    for (size_t i = 0; i < tile.rgb.size(); ++i) tile.rgb[i] = 0.25f * float(i);
    ExrLayout layout;
    layout.display = PixelBounds::Full(10, 8);
    layout.data = {4, 7, 5, 7};  // pixels [4, 7) x [5, 7): inclusive (4, 5) - (6, 6) in the file
    layout.attributes = {{"sphocc.seed", "3"}, {"sphocc.settings", "width=10 height=8"}};
    ASSERT_TRUE(WriteExr(dir / "t.exr", tile, layout).ok());
    ExrLayout read;
    auto image = ReadExr(dir / "t.exr", &read);
    ASSERT_TRUE(image.ok()) << image.error().Message();
    EXPECT_EQ(read.display, layout.display);
    EXPECT_EQ(read.data, layout.data);
    EXPECT_EQ(read.attributes, layout.attributes);
    EXPECT_EQ(image->rgb, tile.rgb);
    // A plain EXR: both windows the whole image, no string attributes.
    ASSERT_TRUE(WriteExr(dir / "plain.exr", tile).ok());
    ASSERT_TRUE(ReadExr(dir / "plain.exr", &read).ok());
    EXPECT_EQ(read.display, PixelBounds::Full(3, 2));
    EXPECT_EQ(read.data, PixelBounds::Full(3, 2));
    EXPECT_TRUE(read.attributes.empty());
}

TEST(ExrLayout, BadLayoutsAreRefusedWithoutAFile) {
    const fs::path dir = TestDir("Bad");
    Image tile(3, 2);
    ExrLayout layout;
    layout.display = PixelBounds::Full(10, 8);
    for (PixelBounds data : {PixelBounds{4, 7, 5, 8}, PixelBounds{9, 12, 0, 2},
                             PixelBounds{0, 2, 0, 2}, PixelBounds{}}) {
        layout.data = data;  // outside the display window, or not the image's size
        Status st = WriteExr(dir / "t.exr", tile, layout);
        EXPECT_FALSE(st.ok());
        EXPECT_FALSE(fs::exists(dir / "t.exr"));
    }
    EXPECT_FALSE(ReadExr(dir / "missing.exr", nullptr).ok());
}

}  // namespace
}  // namespace sphocc
