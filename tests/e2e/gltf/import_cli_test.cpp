// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// End-to-end tests of glTF imports in scene files (docs/scene-format.md, "Imports"): a scene that
// imports boxes.gltf with overrides and defaults renders, bit for bit, the image of the same scene
// written out (tests/scene/gltf/import_boxes*.json), and --spheres still wins over the file.
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <string>

#include <sphocc/image/image_io.h>

#include "../cli_runner.h"

namespace sphocc {
namespace {

namespace fs = std::filesystem;
using test::CliResult;

constexpr double kTimeLimitS = 300;
const fs::path kScenes = fs::path(SPHOCC_SOURCE_DIR) / "tests" / "scene" / "gltf";
constexpr const char* kSmall =
    " --width 96 --height 64 --photons 100 --light-samples 16 --threads 2";

class ImportCli : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::path(SPHOCC_BINARY_DIR) / "e2e-import" / info->name();
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    CliResult Sphocc(const std::string& args) {
        return test::RunInFolder(SPHOCC_EXE, args, dir_, kTimeLimitS);
    }
    // Renders `scene` to dir_/out (EXR) and reads it back.
    Image Render(const std::string& scene, const std::string& out, const std::string& extra = "") {
        CliResult r = Sphocc("render " + (kScenes / scene).string() + " -o " +
                             (dir_ / out).string() + kSmall + extra);
        EXPECT_EQ(r.code, 0) << r.err;
        auto img = ReadImage(dir_ / out);
        EXPECT_TRUE(img) << (img ? "" : img.error().Message());
        return img ? *img : Image(1, 1);
    }
    fs::path dir_;
};

// The number of values in which two images differ (0: the same bits).
size_t Differ(const Image& a, const Image& b) {
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    if (a.rgb.size() != b.rgb.size()) return a.rgb.size() + b.rgb.size();
    size_t n = 0;
    for (size_t i = 0; i < a.rgb.size(); ++i) n += a.rgb[i] != b.rgb[i];
    return n;
}

TEST_F(ImportCli, ImportWithOverridesRendersTheSceneWrittenOut) {
    // The same objects, vertices, materials, lights and camera, bit for bit (scene_import_test),
    // so the same image bit for bit: in exact visibility, and with the sphere sets whose
    // occluders and counts come from the overrides and defaults.
    EXPECT_EQ(
        Differ(Render("import_boxes.json", "i.exr"), Render("import_boxes_written.json", "w.exr")),
        0u);
    const std::string spheres = " --visibility spheres";
    const Image file = Render("import_boxes.json", "is.exr", spheres);
    EXPECT_EQ(Differ(file, Render("import_boxes_written.json", "ws.exr", spheres)), 0u);
    // --spheres N overrides the counts of the file's defaults and overrides, as for any scene.
    const Image flag = Render("import_boxes.json", "if.exr", spheres + " --spheres 3");
    EXPECT_EQ(Differ(flag, Render("import_boxes_written.json", "wf.exr", spheres + " --spheres 3")),
              0u);
    EXPECT_GT(Differ(flag, file), 0u);
}

TEST_F(ImportCli, BadImportIsOneLineAndWritesNothing) {
    const fs::path scene = dir_ / "bad.json";
    {
        std::ofstream(scene) << R"({"version": 5, "objects": [{"import": ")" +
                                    (kScenes / "boxes.gltf").string() +
                                    R"(", "overrides": {"red_bx": {"spheres": 3}}}]})";
    }
    CliResult r = Sphocc("render " + scene.string() + " -o " + (dir_ / "x.png").string());
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find(scene.string() + ": objects[0].overrides.red_bx: no object of that name"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "x.png"));
}

}  // namespace
}  // namespace sphocc
