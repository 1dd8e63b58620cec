// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Tests for preview.h: panel layout, background and object pixels, the option checks.
#include <gtest/gtest.h>
#include <vector>

#include <sphocc/render/preview.h>

namespace sphocc {
namespace {

const Vec3f kWhite(1.0f);

TEST(Preview, DrawsTheMeshOnWhite) {
    PreviewOptions o;
    o.width = 32;
    o.height = 24;
    auto img = RenderPreview(Cube(), {}, o);
    ASSERT_TRUE(img) << img.error().Message();
    EXPECT_EQ(img->width, 32);
    EXPECT_EQ(img->height, 24);
    EXPECT_EQ(img->At(0, 0), kWhite);  // the corners miss the framed cube
    const Vec3f centre = img->At(16, 12);
    EXPECT_LT(centre.x, 1.0f);
    EXPECT_GT(centre.x, 0.0f);
    // Grey material: the channels keep its proportions.
    EXPECT_GT(centre.x, centre.z);
}

TEST(Preview, SideBySideIsTwoPanelsFramedAlike) {
    PreviewOptions o;
    o.width = 20;
    o.height = 16;
    const std::vector<Sphere> spheres = {{Vec3f(0.0f), 0.5f}};
    auto alone = RenderPreview(Cube(), {}, o);
    auto balls = RenderPreview(Cube(), spheres, o);
    o.sideBySide = true;
    auto both = RenderPreview(Cube(), spheres, o);
    ASSERT_TRUE(alone && balls && both);
    ASSERT_EQ(both->width, 40);
    for (int y = 0; y < o.height; ++y) {
        for (int x = 0; x < o.width; ++x) {
            EXPECT_EQ(both->At(x, y), alone->At(x, y));
            EXPECT_EQ(both->At(o.width + x, y), balls->At(x, y));
        }
    }
    // The sphere is coloured, not the mesh's grey.
    EXPECT_NE(balls->At(10, 8), alone->At(10, 8));
}

TEST(Preview, RefusesBadOptions) {
    PreviewOptions o;
    o.width = kMinPreviewSide - 1;
    EXPECT_FALSE(RenderPreview(Cube(), {}, o));
    o.width = kMaxPreviewSide + 1;
    EXPECT_FALSE(RenderPreview(Cube(), {}, o));
    o.width = 16;
    o.height = 16;
    o.sideBySide = true;
    EXPECT_FALSE(RenderPreview(Cube(), {}, o));
}

}  // namespace
}  // namespace sphocc
