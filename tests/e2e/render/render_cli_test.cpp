// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// End-to-end tests of `sphocc render`, `sphocc compare` and `sphocc demo` at tiny sizes.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include <sphocc/image/image_io.h>

#include "../cli_runner.h"

namespace sphocc {
namespace {

namespace fs = std::filesystem;

using test::CliResult;

// A generous limit against hangs (sanitizer builds run several times slower).
constexpr double kTimeLimitS = 300;

std::string Quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

class RenderCli : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::path(SPHOCC_BINARY_DIR) / "e2e-render" / info->name();
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }

    // Runs sphocc with the words of `args` (single quotes as in Quote), with a time limit; sphere
    // sets of built-in scenes are cached in the test folder.
    CliResult Sphocc(const std::string& args) {
        return test::RunInFolder(SPHOCC_EXE, args, dir_, kTimeLimitS);
    }

    std::string ScenePath(const char* name) {
        return Quote((fs::path(SPHOCC_SOURCE_DIR) / "data/scenes" / name).string());
    }
    std::string P(const char* name) { return Quote((dir_ / name).string()); }

    fs::path dir_;
};

constexpr const char* kSmall = "--width 24 --height 20 --photons 40 --light-samples 8";

TEST_F(RenderCli, RenderWritesImageAndStats) {
    CliResult r =
        Sphocc(std::string("render ") + ScenePath("cornell_box.json") + " -o " + P("a.exr") + " " +
               kSmall + " --seed 3 --threads 2 --stats " + P("a.json"));
    ASSERT_EQ(r.code, 0) << r.err;
    auto image = ReadImage(dir_ / "a.exr");
    ASSERT_TRUE(image.ok()) << image.error().Message();
    EXPECT_EQ(image->width, 24);
    EXPECT_EQ(image->height, 20);
    double sum = 0;
    for (float v : image->rgb) sum += v;
    EXPECT_GT(sum, 0.0);

    auto stats = nlohmann::json::parse(test::SlurpFile(dir_ / "a.json"));
    EXPECT_EQ(stats["format"], "sphocc-render-stats");
    EXPECT_EQ(stats["width"], 24);
    EXPECT_EQ(stats["height"], 20);
    EXPECT_EQ(stats["photons"], 40);
    EXPECT_EQ(stats["light_samples"], 8);
    EXPECT_EQ(stats["spp"], 1);
    EXPECT_EQ(stats["threads"], 2);
    EXPECT_EQ(stats["seed"], 3);
    EXPECT_GT(stats["vpls"].get<int>(), 40);
    EXPECT_GT(stats["visibility_queries"].get<double>(), 0);
    EXPECT_EQ(stats["visibility_queries"].get<double>(),
              stats["direct_queries"].get<double>() + stats["indirect_queries"].get<double>());
    EXPECT_GT(stats["blocked_fraction"].get<double>(), 0);
    EXPECT_LT(stats["blocked_fraction"].get<double>(), 1);
    for (const char* key : {"time_total_s", "time_vpl_s", "time_render_s", "time_visibility_s"}) {
        EXPECT_TRUE(stats.contains(key)) << key;
    }
    EXPECT_EQ(stats["visibility"]["mode"], "exact");

    // The same render as PNG, from one thread: compare says the two are equal (bit-identical
    // radiance; the PNG is 8-bit so compare the EXRs) and writes the difference image.
    r = Sphocc(std::string("render ") + ScenePath("cornell_box.json") + " -o " + P("b.exr") + " " +
               kSmall + " --seed 3 --threads 1");
    ASSERT_EQ(r.code, 0) << r.err;
    r = Sphocc("compare " + P("a.exr") + " " + P("b.exr") + " --json --diff " + P("d.png"));
    ASSERT_EQ(r.code, 0) << r.err;
    auto m = nlohmann::json::parse(r.out);
    EXPECT_EQ(m["rmse"].get<double>(), 0.0);
    EXPECT_EQ(m["relmse"].get<double>(), 0.0);
    EXPECT_DOUBLE_EQ(m["ssim"].get<double>(), 1.0);
    EXPECT_TRUE(fs::exists(dir_ / "d.png"));

    // Another seed differs, and the text output names the metrics.
    r = Sphocc(std::string("render ") + ScenePath("cornell_box.json") + " -o " + P("c.png") + " " +
               kSmall + " --seed 4 --exposure 1");
    ASSERT_EQ(r.code, 0) << r.err;
    r = Sphocc(std::string("render ") + ScenePath("cornell_box.json") + " -o " + P("c.exr") + " " +
               kSmall + " --seed 4");
    ASSERT_EQ(r.code, 0) << r.err;
    r = Sphocc("compare " + P("c.exr") + " " + P("a.exr"));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("relMSE"), std::string::npos);
    EXPECT_NE(r.out.find("SSIM"), std::string::npos);
    EXPECT_EQ(r.out.find("RMSE    0\n"), std::string::npos);
}

// The path tracer (references for the VPL renderer): the same light transport without the VPL
// clamp, so the mean radiance agrees within the noise of a small image; it is exact-only.
TEST_F(RenderCli, ALowJaccardSetWarnsWithTheObjectsNameWhenMade) {
    // 2 spheres on a torus knot: far below a line Jaccard of 0.8. The render that makes the set
    // warns once, naming the scene object and a count that reaches 0.9; a render that reads the
    // calibrated set back from the cache does not measure it again. 100 spheres: no warning.
    auto scene = [&](int spheres) {
        std::ofstream(dir_ / "lowj.json") << R"({"format": "sphocc-scene", "version": 1,
 "camera": {"position": [0, 1.5, 4], "look_at": [0, 0.3, 0], "fov_y_deg": 45,
            "width": 16, "height": 16},
 "render": {"photons": 20, "light_samples": 2},
 "objects": [
  {"name": "floor", "builtin": "quad", "transform": {"scale": [6, 1, 6]}, "occluder": "none"},
  {"name": "lamp", "builtin": "quad", "transform": {"rotate_deg": [180, 0, 0],
   "translate": [0, 3, 0]}, "emission": [5, 5, 5], "occluder": "none"},
  {"name": "knotty", "builtin": "torus_knot", "transform": {"translate": [0, 0.6, 0],
   "scale": [0.4, 0.4, 0.4]}, "occluder": "spheres", "spheres": )"
                                          << spheres << "}]}";
    };
    scene(2);
    CliResult first =
        Sphocc("render " + P("lowj.json") + " -o " + P("a.exr") + " --visibility spheres");
    ASSERT_EQ(first.code, 0) << first.err;
    const std::string head = "lowj.json: object \"knotty\": 2 spheres give a line Jaccard of 0.";
    const size_t at = first.err.find(head);
    ASSERT_NE(at, std::string::npos) << first.err;
    const std::string line = first.err.substr(at, first.err.find('\n', at) - at);
    EXPECT_NE(line.find("spheres reach 0.9"), std::string::npos) << line;
    CliResult again =
        Sphocc("render " + P("lowj.json") + " -o " + P("b.exr") + " --visibility spheres");
    ASSERT_EQ(again.code, 0) << again.err;
    EXPECT_EQ(again.err.find("line Jaccard"), std::string::npos) << again.err;
    scene(100);
    CliResult good =
        Sphocc("render " + P("lowj.json") + " -o " + P("c.exr") + " --visibility spheres");
    ASSERT_EQ(good.code, 0) << good.err;
    EXPECT_EQ(good.err.find("line Jaccard"), std::string::npos) << good.err;
}

TEST_F(RenderCli, PathIntegratorRendersAReference) {
    const std::string scene = ScenePath("cornell_box.json");
    CliResult r =
        Sphocc("render " + scene + " -o " + P("pt.exr") +
               " --width 32 --height 32 --spp 64 --integrator path --stats " + P("pt.json"));
    ASSERT_EQ(r.code, 0) << r.err;
    r = Sphocc("render " + scene + " -o " + P("vpl.exr") +
               " --width 32 --height 32 --photons 2000 --light-samples 64");
    ASSERT_EQ(r.code, 0) << r.err;
    auto pt = ReadImage(dir_ / "pt.exr");
    auto vpl = ReadImage(dir_ / "vpl.exr");
    ASSERT_TRUE(pt.ok() && vpl.ok());
    double a = 0, b = 0;
    for (float v : pt->rgb) a += v;
    for (float v : vpl->rgb) b += v;
    ASSERT_GT(b, 0.0);
    EXPECT_NEAR(a / b, 1.0, 0.15);
    auto stats = nlohmann::json::parse(test::SlurpFile(dir_ / "pt.json"));
    EXPECT_EQ(stats["integrator"], "path");
    EXPECT_EQ(stats["spp"], 64);
    // Exact visibility only, and only the two integrators.
    r = Sphocc("render " + scene + " -o " + P("x.exr") + " --integrator path --visibility spheres");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("--integrator path"), std::string::npos) << r.err;
    r = Sphocc("render " + scene + " -o " + P("x.exr") + " --integrator bidir");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "x.exr"));
}

// --soft was removed (docs/visibility.md, "Soft occlusion"): refused by name, with the reason, a
// usage exit code and no image; --help no longer lists it.
TEST_F(RenderCli, RemovedSoftFlagIsRefusedByName) {
    const std::string scene = ScenePath("cornell_box.json");
    CliResult r = Sphocc("render " + scene + " -o " + P("s.exr") + " --visibility spheres --soft");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("--soft: soft occlusion was removed"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "s.exr"));
    r = Sphocc("render --help");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.out.find("--soft"), std::string::npos) << r.out;
}

// --small-mesh N: the rock on the floor (80 triangles) blocks light as a small mesh at N = 128,
// through spheres at the default 64 and at 0, and the stats say which; out of range is refused
// (exit 2, the flag named, no image).
TEST_F(RenderCli, SmallMeshFlagPicksTheTriangleTest) {
    // A copy of the scene and its mesh (the sphere cache goes beside the scene file).
    fs::create_directories(dir_ / "scenes");
    fs::create_directories(dir_ / "meshes");
    fs::copy_file(fs::path(SPHOCC_SOURCE_DIR) / "data/scenes/rock_on_floor.json",
                  dir_ / "scenes/rock_on_floor.json");
    fs::copy_file(fs::path(SPHOCC_SOURCE_DIR) / "data/meshes/rock.obj", dir_ / "meshes/rock.obj");
    const std::string scene = P("scenes/rock_on_floor.json");
    for (int n : {128, 64, 0}) {
        std::string name = "m";  // (one string built by appends: GCC 12 misreads "m" + ...)
        name += std::to_string(n);
        name += ".json";
        CliResult r = Sphocc("render " + scene + " -o " + P("m.exr") + " " + kSmall +
                             " --visibility spheres --small-mesh " + std::to_string(n) +
                             " --stats " + P(name.c_str()));
        ASSERT_EQ(r.code, 0) << r.err;
        auto j = nlohmann::json::parse(test::SlurpFile(dir_ / name))["visibility"];
        EXPECT_EQ(j["small_mesh_triangles"], n);
        if (n == 128) {
            EXPECT_EQ(j["small_mesh_objects"], nlohmann::json::array({"rock"}));
            EXPECT_EQ(j["spheres_per_object"]["rock"], 0);
            EXPECT_GT(j["small_mesh_segments"].get<double>(), 0);
        } else {
            EXPECT_TRUE(j["small_mesh_objects"].empty());
            EXPECT_GT(j["spheres_per_object"]["rock"].get<int>(), 0);
            // The floor, an "exact" quad, is a small mesh too unless N = 0.
            if (n == 0) {
                EXPECT_EQ(j["small_mesh_segments"], 0);
            }
        }
    }
    for (const char* bad : {"-1", "4097", "many"}) {
        CliResult r = Sphocc("render " + scene + " -o " + P("bad.exr") + " --small-mesh " + bad);
        EXPECT_EQ(r.code, 2) << bad;
        EXPECT_NE(r.err.find("--small-mesh"), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(dir_ / "bad.exr"));
    }
}

TEST_F(RenderCli, FlagsOverrideTheScene) {
    CliResult r = Sphocc(
        std::string("render ") + ScenePath("knot_in_box.json") + " -o " + P("k.exr") +
        " --width 16 --height 12 --photons 0 --light-samples 4 --spp 2 --stats " + P("k.json"));
    ASSERT_EQ(r.code, 0) << r.err;
    auto stats = nlohmann::json::parse(test::SlurpFile(dir_ / "k.json"));
    EXPECT_EQ(stats["width"], 16);
    EXPECT_EQ(stats["height"], 12);
    EXPECT_EQ(stats["vpls"], 0);
    EXPECT_EQ(stats["indirect_queries"], 0);
    EXPECT_EQ(stats["spp"], 2);
}

TEST_F(RenderCli, BadUsageAndBadInput) {
    // Bad usage: exit 2.
    EXPECT_EQ(Sphocc("render").code, 2);
    EXPECT_EQ(Sphocc(std::string("render ") + ScenePath("cornell_box.json") + " -o " + P("x.exr") +
                     " --width 20000")
                  .code,
              2);
    EXPECT_EQ(
        Sphocc(std::string("render ") + ScenePath("cornell_box.json") + " -o " + P("x.tiff")).code,
        2);
    EXPECT_EQ(Sphocc(std::string("render ") + ScenePath("cornell_box.json") + " -o " + P("x.exr") +
                     " --visibility maybe")
                  .code,
              2);
    EXPECT_EQ(Sphocc(std::string("render ") + ScenePath("cornell_box.json") + " -o " + P("x.exr") +
                     " --clamp -1")
                  .code,
              2);
    // Bad input: exit 1, one line naming the file, no output file.
    CliResult r = Sphocc("render " + P("missing.json") + " -o " + P("x.exr"));
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("missing.json"), std::string::npos) << r.err;
    std::ofstream(dir_ / "bad.json")
        << R"({"camera": {"position": [0, 0, 0], "look_at": [0, 0, 1], "width": -4}})";
    r = Sphocc("render " + P("bad.json") + " -o " + P("x.exr"));
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("width"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    r = Sphocc(std::string("render ") + ScenePath("cornell_box.json") + " -o " +
               Quote((dir_ / "no/such/dir/x.exr").string()) + " " + kSmall);
    EXPECT_EQ(r.code, 1);
    EXPECT_FALSE(fs::exists(dir_ / "x.exr"));
    // Sizes differ: compare refuses with a clear error.
    ASSERT_EQ(Sphocc(std::string("render ") + ScenePath("cornell_box.json") + " -o " + P("s1.exr") +
                     " --width 8 --height 8 --photons 0 --light-samples 2")
                  .code,
              0);
    ASSERT_EQ(Sphocc(std::string("render ") + ScenePath("cornell_box.json") + " -o " + P("s2.exr") +
                     " --width 9 --height 8 --photons 0 --light-samples 2")
                  .code,
              0);
    r = Sphocc("compare " + P("s1.exr") + " " + P("s2.exr"));
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("size"), std::string::npos) << r.err;
    // Nothing but the inputs and the logs is left behind (no temporaries).
    for (const auto& e : fs::directory_iterator(dir_)) {
        std::string name = e.path().filename().string();
        EXPECT_TRUE(name == "bad.json" || name == "s1.exr" || name == "s2.exr" ||
                    name == "stdout.txt" || name == "stderr.txt" || name == "cache")
            << name;
    }
}

TEST_F(RenderCli, DemoWritesItsFiles) {
    CliResult r = Sphocc("demo --out " + P("demo") +
                         " --width 20 --height 20 --photons 30 --light-samples 4 --spheres 20");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("demo"), std::string::npos);
    for (const char* f : {"exact.png", "exact.exr", "exact-stats.json", "summary.json"}) {
        EXPECT_TRUE(fs::exists(dir_ / "demo" / f)) << f;
    }
    auto summary = nlohmann::json::parse(test::SlurpFile(dir_ / "demo" / "summary.json"));
    EXPECT_EQ(summary["width"], 20);
    ASSERT_TRUE(summary.contains("spheres")) << r.err;
    EXPECT_TRUE(fs::exists(dir_ / "demo" / "difference.png"));
    EXPECT_GT(summary["spheres"]["ssim"].get<double>(), 0.0);
    auto stats = nlohmann::json::parse(test::SlurpFile(dir_ / "demo" / "spheres-stats.json"));
    EXPECT_EQ(stats["visibility"]["mode"], "spheres");
    EXPECT_EQ(stats["visibility"]["spheres_override"], 20);
    EXPECT_TRUE(stats["visibility"]["spheres_per_object"].contains("knot"));
    EXPECT_GT(stats["visibility"]["sphere_queries"].get<double>(), 0);
    EXPECT_EQ(nlohmann::json::parse(
                  test::SlurpFile(dir_ / "demo" / "exact-stats.json"))["visibility"]["mode"],
              "exact");
}

}  // namespace
}  // namespace sphocc
