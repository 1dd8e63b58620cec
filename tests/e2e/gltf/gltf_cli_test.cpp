// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// End-to-end tests of `sphocc render SCENE.gltf` on the scenes of tests/scene/gltf: a red object
// renders red, an emitter lights the floor, and the glTF scenes give the images of their JSON
// equivalents (hierarchy transforms, camera), bit for bit, as does a scene file importing one.
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <string>
#include <utility>

#include <sphocc/image/image_io.h>

#include "../cli_runner.h"

namespace sphocc {
namespace {

namespace fs = std::filesystem;
using test::CliResult;

constexpr double kTimeLimitS = 300;
const fs::path kScenes = fs::path(SPHOCC_SOURCE_DIR) / "tests" / "scene" / "gltf";
// 96 wide: 64 high from the camera's aspect ratio 1.5.
constexpr const char* kSmall = " --width 96 --photons 100 --light-samples 16 --threads 2";

class GltfCli : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::path(SPHOCC_BINARY_DIR) / "e2e-gltf" / info->name();
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    CliResult Sphocc(const std::string& args) {
        return test::RunInFolder(SPHOCC_EXE, args, dir_, kTimeLimitS);
    }
    // Renders `scene` to dir_/out (EXR) and reads it back.
    Image Render(const fs::path& scene, const std::string& out, const std::string& extra = "") {
        CliResult r =
            Sphocc("render " + scene.string() + " -o " + (dir_ / out).string() + kSmall + extra);
        EXPECT_EQ(r.code, 0) << r.err;
        auto img = ReadImage(dir_ / out);
        EXPECT_TRUE(img) << (img ? "" : img.error().Message());
        return img ? *img : Image(1, 1);
    }
    fs::path dir_;
};

// The mean colour of pixels [x0, x1) x [y0, y1).
Vec3f Mean(const Image& img, int x0, int x1, int y0, int y1) {
    Vec3d sum(0.0);
    for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) sum = sum + Vec3d(img.At(x, y));
    }
    return Vec3f(sum / double((x1 - x0) * (y1 - y0)));
}

void ExpectSameImage(const Image& a, const Image& b) {
    ASSERT_EQ(a.width, b.width);
    ASSERT_EQ(a.height, b.height);
    size_t differ = 0;
    for (size_t i = 0; i < a.rgb.size(); ++i) differ += a.rgb[i] != b.rgb[i];
    EXPECT_EQ(differ, 0u) << "of " << a.rgb.size() << " values";
}

TEST_F(GltfCli, RedObjectRendersRedAndTheEmitterLightsTheFloor) {
    Image img = Render(kScenes / "boxes.gltf", "boxes.exr");
    ASSERT_EQ(img.width, 96);
    ASSERT_EQ(img.height, 64);  // from aspectRatio 1.5
    // The box's front face: x in [-0.5, 0.5], y in [0, 1] at z = 0.5, seen from (0, 1, 6).
    const Vec3f red = Mean(img, 42, 54, 36, 44);
    EXPECT_GT(red.x, 0.01f);
    EXPECT_GT(red.x, 4 * red.y);
    EXPECT_GT(red.x, 4 * red.z);
    // The floor near the camera, lit by the quad above: grey, not black.
    const Vec3f floor = Mean(img, 2, 20, 56, 63);
    EXPECT_GT(floor.y, 0.002f);
    EXPECT_NEAR(floor.x / floor.y, 1.0, 0.2);

    // Twice the emissive strength and the point and spot lights' intensity: twice the light on
    // the floor (light transport is linear).
    std::ifstream in(kScenes / "boxes.gltf");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (auto [from, to] : {std::pair{"\"emissiveStrength\": 8", "\"emissiveStrength\": 16"},
                            std::pair{"\"intensity\": 10", "\"intensity\": 20"},
                            std::pair{"\"intensity\": 12", "\"intensity\": 24"}}) {
        const std::string f = from, t = to;
        ASSERT_NE(text.find(f), std::string::npos) << f;
        text.replace(text.find(f), f.size(), t);
    }
    std::ofstream(dir_ / "brighter.gltf") << text;
    Image brighter = Render(dir_ / "brighter.gltf", "brighter.exr");
    const Vec3f floor2 = Mean(brighter, 2, 20, 56, 63);
    EXPECT_NEAR(floor2.y / floor.y, 2.0, 1e-4);
}

TEST_F(GltfCli, GltfCameraFramesTheImageOfItsJsonScene) {
    // boxes.json: the same objects, with the camera written out as position, look_at and fov.
    // Its point and spot lights too (KHR_lights_punctual and the scene file's "lights"), also
    // shadowed by sphere sets.
    ExpectSameImage(Render(kScenes / "boxes.gltf", "g.exr"),
                    Render(kScenes / "boxes.json", "j.exr", " --height 64"));
    const std::string spheres = " --visibility spheres --spheres 16";
    ExpectSameImage(Render(kScenes / "boxes.gltf", "gs.exr", spheres),
                    Render(kScenes / "boxes.json", "js.exr", " --height 64" + spheres));
}

TEST_F(GltfCli, MatrixAndTrsHierarchyGivesTheImageOfItsJsonScene) {
    ExpectSameImage(Render(kScenes / "hierarchy.gltf", "g.exr"),
                    Render(kScenes / "hierarchy.json", "j.exr", " --height 64"));
    // Also with sphere sets: the same occluders, made from the same meshes and moved alike.
    const std::string spheres = " --visibility spheres --spheres 16";
    ExpectSameImage(Render(kScenes / "hierarchy.gltf", "gs.exr", spheres),
                    Render(kScenes / "hierarchy.json", "js.exr", " --height 64" + spheres));
}

// A scene file that imports boxes.gltf with overrides and defaults (docs/scene-format.md,
// "Imports") gives the image of the same scene written out, bit for bit: the same objects,
// vertices, materials, lights and camera (scene_import_test), in exact visibility and with the
// sphere sets whose occluders and counts come from the overrides and defaults.
TEST_F(GltfCli, ImportWithOverridesRendersTheSceneWrittenOut) {
    const std::string size = " --height 64";
    ExpectSameImage(Render(kScenes / "import_boxes.json", "i.exr", size),
                    Render(kScenes / "import_boxes_written.json", "w.exr", size));
    const std::string spheres = size + " --visibility spheres";
    const Image file = Render(kScenes / "import_boxes.json", "is.exr", spheres);
    ExpectSameImage(file, Render(kScenes / "import_boxes_written.json", "ws.exr", spheres));
    // --spheres N overrides the counts of the file's defaults and overrides, as for any scene.
    const Image flag = Render(kScenes / "import_boxes.json", "if.exr", spheres + " --spheres 3");
    ExpectSameImage(
        flag, Render(kScenes / "import_boxes_written.json", "wf.exr", spheres + " --spheres 3"));
    EXPECT_NE(flag.rgb, file.rgb);

    // A bad override: one line naming the scene file and the field, exit 1, no output.
    const fs::path scene = dir_ / "bad.json";
    std::ofstream(scene) << R"({"version": 5, "objects": [{"import": ")" +
                                (kScenes / "boxes.gltf").string() +
                                R"(", "overrides": {"red_bx": {"spheres": 3}}}]})";
    CliResult r = Sphocc("render " + scene.string() + " -o " + (dir_ / "x.png").string());
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find(scene.string() + ": objects[0].overrides.red_bx: no object of that name"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "x.png"));
}

// With one of --width and --height the other follows the scene camera's aspect ratio, for every
// scene (docs/cli.md): a glTF file, a JSON scene with its own camera, one whose camera comes from
// an import. So a lone --width gives boxes.json the image of boxes.gltf.
TEST_F(GltfCli, OneSideGivenFollowsTheCamerasAspectRatioInEveryScene) {
    ExpectSameImage(Render(kScenes / "boxes.gltf", "g.exr"),
                    Render(kScenes / "boxes.json", "j.exr"));  // 96 x 64, both 512 x 341
    const Image imported = Render(kScenes / "import_boxes.json", "i.exr");
    EXPECT_EQ(imported.width, 96);
    EXPECT_EQ(imported.height, 64);
    // --height alone, and a JSON camera of 320 x 240; both sides still set both.
    const fs::path rock = fs::path(SPHOCC_SOURCE_DIR) / "data" / "scenes" / "rock_on_floor.json";
    auto size = [&](const fs::path& scene, const std::string& flags) {
        const fs::path out = dir_ / "size.exr";
        CliResult r = Sphocc("render " + scene.string() + " -o " + out.string() +
                             " --photons 0 --light-samples 1 --threads 2" + flags);
        EXPECT_EQ(r.code, 0) << r.err;
        auto img = ReadImage(out);
        return img ? std::pair{img->width, img->height} : std::pair{0, 0};
    };
    EXPECT_EQ(size(kScenes / "import_boxes.json", " --height 32"), std::pair(48, 32));
    EXPECT_EQ(size(rock, " --width 40"), std::pair(40, 30));
    EXPECT_EQ(size(rock, " --height 15"), std::pair(20, 15));
    EXPECT_EQ(size(rock, " --width 40 --height 10"), std::pair(40, 10));
}

TEST_F(GltfCli, CameraPicksTheNamedCameraAndRefusesAnUnknownOne) {
    Image main = Render(kScenes / "boxes.gltf", "main.exr", " --camera main");
    Image top = Render(kScenes / "boxes.gltf", "top.exr", " --camera top");
    EXPECT_EQ(top.width, 96);
    EXPECT_EQ(top.height, 96);  // the top camera has no aspect ratio: square
    // From above the box hides the floor's centre: dark there, lit around it.
    EXPECT_LT(Mean(top, 44, 52, 44, 52).y, 0.5f * Mean(top, 10, 20, 44, 52).y);
    EXPECT_NE(main.height, top.height);

    CliResult r = Sphocc("render " + (kScenes / "boxes.gltf").string() + " -o " +
                         (dir_ / "x.png").string() + " --camera side");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("--camera \"side\": no such camera (cameras: main, top)"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "x.png"));
}

TEST_F(GltfCli, SphereVisibilityTilesStatsAndFrames) {
    // Every non-emissive glTF object is a sphere occluder: --visibility spheres just works.
    CliResult r =
        Sphocc("render " + (kScenes / "boxes.gltf").string() + " -o " + (dir_ / "s.exr").string() +
               kSmall + " --visibility spheres --spheres 16 --stats " + (dir_ / "s.json").string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err.find("light ignored"), std::string::npos) << r.err;  // point and spot: read
    EXPECT_TRUE(fs::exists(dir_ / "s.json"));
    r = Sphocc("render " + (kScenes / "boxes.gltf").string() + " -o " + (dir_ / "t.exr").string() +
               kSmall + " --tile 1/2");
    EXPECT_EQ(r.code, 0) << r.err;
    // A glTF scene is frame 0 only (its animations are not read).
    r = Sphocc("render " + (kScenes / "boxes.gltf").string() + " -o " + (dir_ / "f.exr").string() +
               kSmall + " --frame 3");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("frames 0-0"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace sphocc
