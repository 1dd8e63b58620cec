// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// End-to-end tests of renders spread over processes: tiles (`sphocc render --pixel-bounds/--tile`
// and `sphocc assemble`) and animation frames (`sphocc render --frame/--frames`).
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <sphocc/image/image_io.h>

#include "../cli_runner.h"

namespace sphocc {
namespace {

namespace fs = std::filesystem;

constexpr double kTimeLimitS = 300;

using test::CliResult;

// A small render of a scene with sphere occluders, so the sphere back-end's per-block culling
// runs: 37 x 29 pixels, which no tile size divides. `extra` may replace any of these flags.
std::string Settings(const std::string& extra = "") {
    std::string s = "--photons 40 --light-samples 8 --visibility spheres";
    for (const char* flag : {"--width 37", "--height 29", "--seed 3", "--threads 2"}) {
        const std::string f(flag);
        if (extra.find(f.substr(0, f.find(' ') + 1)) == std::string::npos) s += " " + f;
    }
    return s + " " + extra;
}

class TilesCli : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::path(SPHOCC_BINARY_DIR) / "e2e-tiles" / info->name();
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }

    CliResult Sphocc(const std::string& args) {
        return test::RunInFolder(SPHOCC_EXE, args, dir_, kTimeLimitS);
    }

    std::string Scene(const char* name = "knot_in_box.json") const {
        return (fs::path(SPHOCC_SOURCE_DIR) / "data/scenes" / name).string();
    }
    std::string P(const std::string& name) const { return (dir_ / name).string(); }

    // Renders the whole image to `out` and returns its bytes.
    std::string RenderFull(const std::string& out, const std::string& extra = "") {
        CliResult r = Sphocc("render " + Scene() + " -o " + P(out) + " " + Settings(extra));
        EXPECT_EQ(r.code, 0) << r.err;
        return test::SlurpFile(dir_ / out);
    }

    // Renders the tile `spec` ("--tile 1/4" or "--pixel-bounds ...") to `out`.
    void RenderTile(const std::string& spec, const std::string& out,
                    const std::string& extra = "") {
        CliResult r =
            Sphocc("render " + Scene() + " -o " + P(out) + " " + Settings(spec + " " + extra));
        ASSERT_EQ(r.code, 0) << spec << ": " << r.err;
    }

    // Renders each pixel-bounds rectangle as a tile and assembles them; returns assemble's
    // result (the image is `out`).
    CliResult TilesAndAssemble(const std::vector<std::string>& bounds, const std::string& out) {
        std::string tiles;
        for (size_t i = 0; i < bounds.size(); ++i) {
            const std::string name = "tile" + std::to_string(i) + ".exr";
            RenderTile("--pixel-bounds " + bounds[i], name);
            tiles += " " + P(name);
        }
        return Sphocc("assemble" + tiles + " -o " + P(out));
    }

    fs::path dir_;
};

TEST_F(TilesCli, StripsAssembleBitIdenticalToWholeRender) {
    const std::string full = RenderFull("full.exr");
    std::string tiles;
    for (int k = 0; k < 4; ++k) {
        RenderTile("--tile " + std::to_string(k) + "/4", "strip" + std::to_string(k) + ".exr");
        tiles += " " + P("strip" + std::to_string(k) + ".exr");
    }
    CliResult r = Sphocc("assemble" + tiles + " -o " + P("assembled.exr"));
    ASSERT_EQ(r.code, 0) << r.err;
    // The same bytes: the same pixels, and the same header as a plain render.
    EXPECT_EQ(test::SlurpFile(dir_ / "assembled.exr"), full);
}

TEST_F(TilesCli, GridCuttingCullingBlocksAssemblesBitIdentical) {
    // 3 x 3 tiles whose edges cut the renderer's 8 x 8 culling blocks and 16 x 16 work tiles.
    const std::string full = RenderFull("full.exr");
    const int xs[] = {0, 5, 19, 37}, ys[] = {0, 11, 12, 29};
    std::vector<std::string> bounds;
    for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 3; ++i) {
            bounds.push_back(std::to_string(xs[i]) + "," + std::to_string(xs[i + 1]) + "," +
                             std::to_string(ys[j]) + "," + std::to_string(ys[j + 1]));
        }
    }
    CliResult r = TilesAndAssemble(bounds, "assembled.exr");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(test::SlurpFile(dir_ / "assembled.exr"), full);
}

TEST_F(TilesCli, UnevenTilesAssembleBitIdenticalAlsoWithoutCullingAndAsPng) {
    const std::string full = RenderFull("full.exr");
    const std::string fullPng = RenderFull("full.png");
    // An L of unequal rectangles, one a single pixel, listed out of order.
    const std::vector<std::string> bounds = {"30,37,0,29", "0,30,1,29", "1,30,0,1", "0,1,0,1"};
    CliResult r = TilesAndAssemble(bounds, "assembled.exr");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(test::SlurpFile(dir_ / "assembled.exr"), full);
    r = Sphocc("assemble " + P("tile0.exr") + " " + P("tile1.exr") + " " + P("tile2.exr") + " " +
               P("tile3.exr") + " -o " + P("assembled.png"));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(test::SlurpFile(dir_ / "assembled.png"), fullPng);
    // A tile rendered without the culling, on one thread, has the same pixels.
    RenderTile("--pixel-bounds 0,30,1,29", "plain.exr", "--no-tile-culling --threads 1");
    EXPECT_EQ(test::SlurpFile(dir_ / "plain.exr"), test::SlurpFile(dir_ / "tile1.exr"));
}

TEST_F(TilesCli, TileHeaderHoldsWindowsAndRenderIdentity) {
    RenderTile("--pixel-bounds 3,20,5,13", "tile.exr");
    ExrLayout layout;
    auto image = ReadExr(dir_ / "tile.exr", &layout);
    ASSERT_TRUE(image.ok()) << image.error().Message();
    EXPECT_EQ(layout.display, (PixelBounds{0, 37, 0, 29}));
    EXPECT_EQ(layout.data, (PixelBounds{3, 20, 5, 13}));
    EXPECT_EQ(image->width, 17);
    EXPECT_EQ(image->height, 8);
    EXPECT_EQ(layout.attributes.at("sphocc.seed"), "3");
    EXPECT_EQ(layout.attributes.at("sphocc.frame"), "0");
    EXPECT_EQ(layout.attributes.at("sphocc.scene_hash").size(), 16u);
    EXPECT_NE(layout.attributes.at("sphocc.settings").find("width=37 height=29"),
              std::string::npos);
    // ReadImage reads the data window, as any EXR reader does.
    auto plain = ReadImage(dir_ / "tile.exr");
    ASSERT_TRUE(plain.ok());
    EXPECT_EQ(plain->rgb, image->rgb);
}

TEST_F(TilesCli, TileSpecSplitsIntoBandsOfWholeWorkTiles) {
    // 40 rows are three 16-row units: tiles get units [0, 1) and [1, 3).
    for (int k = 0; k < 2; ++k) {
        const std::string name = "t" + std::to_string(k) + ".exr";
        RenderTile("--tile " + std::to_string(k) + "/2 --height 40", name);
        ExrLayout layout;
        ASSERT_TRUE(ReadExr(dir_ / name, &layout).ok());
        EXPECT_EQ(layout.data, k == 0 ? (PixelBounds{0, 37, 0, 16}) : (PixelBounds{0, 37, 16, 40}));
    }
    // More tiles than units: single rows.
    RenderTile("--tile 4/5", "t.exr");  // 29 rows: rows [23, 29)
    ExrLayout layout;
    ASSERT_TRUE(ReadExr(dir_ / "t.exr", &layout).ok());
    EXPECT_EQ(layout.data, (PixelBounds{0, 37, 23, 29}));
}

TEST_F(TilesCli, AssembleRefusesHolesOverlapsAndMixedRendersWithoutOutput) {
    RenderTile("--tile 0/2", "a.exr");
    RenderTile("--tile 1/2", "b.exr");
    RenderTile("--tile 1/2", "seed.exr", "--seed 4");
    RenderTile("--pixel-bounds 0,37,10,29", "overlap.exr");
    CliResult r = Sphocc("render " + Scene("rock_on_floor.json") + " -o " + P("scene.exr") + " " +
                         Settings("--tile 1/2"));
    ASSERT_EQ(r.code, 0) << r.err;
    r = Sphocc("render " + Scene() + " -o " + P("size.exr") + " " +
               Settings("--tile 1/2 --width 36"));
    ASSERT_EQ(r.code, 0) << r.err;
    RenderFull("full.exr");
    struct Case {
        std::string tiles, message;
    };
    const std::vector<Case> cases = {
        {"a.exr",
         "tiles are missing: 481 of the 37 x 29 pixels are in no tile, the first at (0, "
         "16)"},
        {"a.exr overlap.exr", "overlap.exr: pixels [0,37) x [10,29) overlap"},
        {"a.exr b.exr b.exr", "b.exr: listed twice"},
        {"a.exr seed.exr", "seed.exr: not from the same render as"},
        {"a.exr scene.exr", "scene.exr: not from the same render as"},
        {"a.exr size.exr", "size.exr: not from the same render as"},
        {"a.exr full.exr", "full.exr: not a sphocc tile"},
        {"a.exr nothere.exr", "nothere.exr: no such file"},
    };
    for (const Case& c : cases) {
        std::string args = "assemble";
        for (const std::string& t : test::SplitCommandLine(c.tiles)) args += " " + P(t);
        r = Sphocc(args + " -o " + P("out.exr"));
        EXPECT_EQ(r.code, 1) << c.tiles;
        EXPECT_NE(r.err.find(c.message), std::string::npos) << c.tiles << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(fs::exists(dir_ / "out.exr")) << c.tiles;
    }
    // What differs is named: the seed attribute.
    r = Sphocc("assemble " + P("a.exr") + " " + P("seed.exr") + " -o " + P("out.exr"));
    EXPECT_NE(r.err.find("sphocc.seed is '4' here, '3' there"), std::string::npos) << r.err;
}

TEST_F(TilesCli, BadTileSpecsAreUsageErrors) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"--tile 3/3", "--tile 3/3: K must be less than N"},
        {"--tile 2", "--tile 2: expected K/N"},
        {"--tile -1/3", "--tile -1/3: expected K/N"},
        {"--tile 0/30", "--tile 0/30: N is more than the image's 29 rows"},
        {"--pixel-bounds 0,38,0,3", "the range must lie inside the 37 x 29 image"},
        {"--pixel-bounds 5,5,0,3", "--pixel-bounds 5,5,0,3: the range is empty"},
        {"--pixel-bounds 1,2,3", "--pixel-bounds 1,2,3: expected X0,X1,Y0,Y1"},
        {"--pixel-bounds 1,2,x,4", "expected X0,X1,Y0,Y1"},
        {"--pixel-bounds 0,1,0,1 --tile 0/2", "--pixel-bounds excludes --tile"},
    };
    for (const auto& [spec, message] : cases) {
        CliResult r = Sphocc("render " + Scene() + " -o " + P("t.exr") + " " + Settings(spec));
        EXPECT_EQ(r.code, 2) << spec;
        EXPECT_NE(r.err.find(message), std::string::npos) << spec << ": " << r.err;
        EXPECT_FALSE(fs::exists(dir_ / "t.exr")) << spec;
    }
    CliResult r = Sphocc("render " + Scene() + " -o " + P("t.png") + " " + Settings("--tile 0/2"));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("is written as .exr only"), std::string::npos) << r.err;
}

TEST_F(TilesCli, AssembleMergesStatsBySumming) {
    std::string tiles, stats;
    std::vector<nlohmann::json> parts;
    for (int k = 0; k < 3; ++k) {
        const std::string t = "t" + std::to_string(k);
        RenderTile("--tile " + std::to_string(k) + "/3", t + ".exr", "--stats " + P(t + ".json"));
        tiles += " " + P(t + ".exr");
        stats += (k ? "," : "") + P(t + ".json");
        parts.push_back(nlohmann::json::parse(test::SlurpFile(dir_ / (t + ".json"))));
    }
    CliResult r = Sphocc("assemble" + tiles + " -o " + P("out.exr") + " --tile-stats " + stats +
                         " --stats " + P("out.json"));
    ASSERT_EQ(r.code, 0) << r.err;
    auto merged = nlohmann::json::parse(test::SlurpFile(dir_ / "out.json"));
    EXPECT_EQ(merged["tiles"], 3);
    EXPECT_EQ(merged["seed"], 3);
    EXPECT_FALSE(merged.contains("pixel_bounds"));
    uint64_t queries = 0, sphereQueries = 0;
    double render = 0;
    for (const auto& p : parts) {
        queries += p["visibility_queries"].get<uint64_t>();
        sphereQueries += p["visibility"]["sphere_queries"].get<uint64_t>();
        render += p["time_render_s"].get<double>();
    }
    EXPECT_EQ(merged["visibility_queries"].get<uint64_t>(), queries);
    EXPECT_EQ(merged["visibility"]["sphere_queries"].get<uint64_t>(), sphereQueries);
    EXPECT_DOUBLE_EQ(merged["time_render_s"].get<double>(), render);
    // Stats of another render are refused, and nothing is written.
    RenderTile("--tile 0/3", "s.exr", "--seed 9 --stats " + P("s.json"));
    r = Sphocc("assemble" + tiles + " -o " + P("out2.exr") + " --tile-stats " + P("t0.json") + "," +
               P("s.json") + " --stats " + P("out2.json"));
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("s.json: seed: 9 differs from 3"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out2.exr"));
    EXPECT_FALSE(fs::exists(dir_ / "out2.json"));
}

// Frames: the knot of knot_in_box.json moving between two keys.
using FramesCli = TilesCli;

const char* kAnimated = R"({"format": "sphocc-scene", "version": 3,
  "camera": {"position": [278, 273, -800], "look_at": [278, 273, 0], "up": [0, 1, 0],
             "fov_y_deg": 39.3, "width": 40, "height": 30},
  "frames": {"start": 0, "end": 9},
  "objects": [
    {"name": "box", "builtin": "cornell_box", "params": {"blocks": false}, "occluder": "none"},
    {"name": "knot", "builtin": "torus_knot", "albedo": 0.75, "occluder": "spheres", "spheres": 60,
     "transform": {"scale": 95},
     "animation": [{"frame": 0, "translate": [278, 230, 280], "rotate_deg": [-30, 20, 0]},
                   {"frame": 4, "translate": [318, 230, 280], "rotate_deg": [-30, 60, 0]}]}],
  "render": {"photons": 40, "light_samples": 8, "seed": 2}})";

// The same scene without animation, the knot at `transform`.
std::string Still(const std::string& transform) {
    std::string s = kAnimated;
    const size_t a = s.find("\"transform\""), b = s.find("]}]}]", a) + 4;
    s.replace(a, b - a, "\"transform\": " + transform);
    s.replace(s.find("  \"frames\": {\"start\": 0, \"end\": 9},\n"), 35, "");
    return s;
}

void Write(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

TEST_F(FramesCli, FrameIsBitIdenticalToTheStaticSceneAtItsTransform) {
    Write(dir_ / "anim.json", kAnimated);
    // Frame 1 is a quarter of the way: translate x 288, rotate y 30. Frame 7 holds the last key.
    Write(dir_ / "still1.json",
          Still(R"({"scale": 95, "translate": [288, 230, 280], "rotate_deg": [-30, 30, 0]}})"));
    Write(dir_ / "still7.json",
          Still(R"({"scale": 95, "translate": [318, 230, 280], "rotate_deg": [-30, 60, 0]}})"));
    for (const char* visibility : {"exact", "spheres"}) {
        const std::string v = std::string(" --threads 2 --visibility ") + visibility;
        ASSERT_EQ(Sphocc("render " + P("anim.json") + " --frame 1 -o " + P("f1.exr") + v).code, 0);
        CliResult r = Sphocc("render " + P("still1.json") + " -o " + P("s1.exr") + v);
        ASSERT_EQ(r.code, 0) << r.err;
        EXPECT_EQ(test::SlurpFile(dir_ / "f1.exr"), test::SlurpFile(dir_ / "s1.exr")) << visibility;
        ASSERT_EQ(Sphocc("render " + P("anim.json") + " --frame 7 -o " + P("f7.exr") + v).code, 0);
        ASSERT_EQ(Sphocc("render " + P("still7.json") + " -o " + P("s7.exr") + v).code, 0);
        EXPECT_EQ(test::SlurpFile(dir_ / "f7.exr"), test::SlurpFile(dir_ / "s7.exr")) << visibility;
        EXPECT_NE(test::SlurpFile(dir_ / "f1.exr"), test::SlurpFile(dir_ / "f7.exr"));
    }
}

TEST_F(FramesCli, FrameListRendersOneFilePerFrame) {
    Write(dir_ / "anim.json", kAnimated);
    CliResult r = Sphocc("render " + P("anim.json") + " --frames 0-1,3 -o " + P("out_####.exr") +
                         " --stats " + P("st_##.json") + " --threads 2");
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* name : {"out_0000.exr", "out_0001.exr", "out_0003.exr", "st_00.json",
                             "st_01.json", "st_03.json"}) {
        EXPECT_TRUE(fs::exists(dir_ / name)) << name;
    }
    EXPECT_FALSE(fs::exists(dir_ / "out_0002.exr"));
    auto stats = nlohmann::json::parse(test::SlurpFile(dir_ / "st_03.json"));
    EXPECT_EQ(stats["frame"], 3);
    EXPECT_TRUE(stats.contains("time_move_s"));
    EXPECT_TRUE(stats.contains("time_prepare_s"));  // the Embree scene, built again per frame
    ASSERT_EQ(
        Sphocc("render " + P("anim.json") + " --frame 3 -o " + P("f3.exr") + " --threads 1").code,
        0);
    EXPECT_EQ(test::SlurpFile(dir_ / "f3.exr"), test::SlurpFile(dir_ / "out_0003.exr"));
    // A tile of a frame says which frame it is; tiles of different frames do not assemble.
    r = Sphocc("render " + P("anim.json") + " --tile 0/2 --frame 3 -o " + P("t0.exr"));
    ASSERT_EQ(r.code, 0) << r.err;
    r = Sphocc("render " + P("anim.json") + " --tile 1/2 --frame 2 -o " + P("t1.exr"));
    ASSERT_EQ(r.code, 0) << r.err;
    ExrLayout layout;
    ASSERT_TRUE(ReadExr(dir_ / "t1.exr", &layout).ok());
    EXPECT_EQ(layout.attributes.at("sphocc.frame"), "2");
    r = Sphocc("assemble " + P("t0.exr") + " " + P("t1.exr") + " -o " + P("t.exr"));
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("sphocc.frame is '2' here, '3' there"), std::string::npos) << r.err;
}

TEST_F(FramesCli, FramesCutEachSphereSetOnceAndMoveIt) {
    Write(dir_ / "anim.json", kAnimated);
    const std::string v = " --threads 2 --visibility spheres";
    CliResult r = Sphocc("render " + P("anim.json") + " --frames 0-2 -o " + P("out_####.exr") +
                         " --stats " + P("st_#.json") + v);
    ASSERT_EQ(r.code, 0) << r.err;
    for (int f = 0; f <= 2; ++f) {
        auto stats = nlohmann::json::parse(
            test::SlurpFile(dir_ / ("st_" + std::to_string(f) + ".json")))["visibility"];
        // Frame 0 cuts the knot's set from its tree (in mesh coordinates); later frames only move
        // it: no tree read, no cut, no radius factor.
        EXPECT_EQ(stats["sphere_cache_hits"].get<int>() + stats["sphere_cache_misses"].get<int>(),
                  f == 0 ? 1 : 0)
            << f;
        EXPECT_EQ(stats["radius_factor_cache_hits"].get<int>() +
                      stats["radius_factor_cache_misses"].get<int>(),
                  f == 0 ? 1 : 0)
            << f;
        EXPECT_EQ(stats["sphere_set_memory_hits"], f == 0 ? 0 : 1) << f;
        EXPECT_GE(stats["time_move_spheres_s"].get<double>(), 0.0);
        EXPECT_EQ(stats["spheres_per_object"]["knot"], 60);
    }
    // The last frame of the list is the frame rendered alone (its set cut afresh, from the cache).
    r = Sphocc("render " + P("anim.json") + " --frame 2 -o " + P("f2.exr") + " --stats " +
               P("f2.json") + v);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(test::SlurpFile(dir_ / "f2.exr"), test::SlurpFile(dir_ / "out_0002.exr"));
    auto alone = nlohmann::json::parse(test::SlurpFile(dir_ / "f2.json"))["visibility"];
    EXPECT_EQ(alone["sphere_cache_hits"], 1);
    EXPECT_EQ(alone["sphere_set_memory_hits"], 0);
}

TEST_F(FramesCli, BadFrameSpecsAreUsageErrorsWithoutOutput) {
    Write(dir_ / "anim.json", kAnimated);
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"--frame 10 -o x.exr", "--frame 10: frame 10 is outside the scene's frames 0-9"},
        {"--frames 2-12 -o x_#.exr", "--frames 2-12: frame 10 is outside the scene's frames 0-9"},
        {"--frames 3-1 -o x_#.exr", "--frames 3-1: the range 3-1 runs backwards"},
        {"--frames 1,2,1 -o x_#.exr", "--frames 1,2,1: frame 1 is listed twice"},
        {"--frames 1,,2 -o x_#.exr", "--frames 1,,2: expected frames A-B or C"},
        {"--frames a -o x_#.exr", "--frames a: expected frames A-B or C"},
        {"--frames 1-2 -o x.exr", "-o x.exr: --frames needs a file name with ####"},
        {"--frames 1-2 -o x_#.exr --stats s.json", "--stats s.json: --frames needs a file name"},
        {"--frame 1 --frames 1 -o x_#.exr", "--frame excludes --frames"},
    };
    for (const auto& [args, message] : cases) {
        CliResult r = Sphocc("render " + P("anim.json") + " " + args);
        EXPECT_EQ(r.code, 2) << args;
        EXPECT_NE(r.err.find(message), std::string::npos) << args << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    for (const auto& entry : fs::directory_iterator(dir_)) {
        EXPECT_NE(entry.path().extension(), ".exr") << entry.path();
    }
}

}  // namespace
}  // namespace sphocc
