// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The sphere-set commands through the real executable: outputs, exit codes, messages.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>

#include <sphocc/core/file.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/spheres/sphere_file.h>

#include "../cli_runner.h"

namespace sphocc {
namespace {

namespace fs = std::filesystem;

struct Outcome {
    int code = -1;
    std::string err, out;
};

class SpheresCli : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("sphocc_e2e_spheres_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        knot_ = (dir_ / "knot.off").string();
        ASSERT_TRUE(SaveOff(TorusKnot(), knot_).ok());
    }
    void TearDown() override { fs::remove_all(dir_); }

    // Runs sphocc with the blank-separated words of `args`, with a time limit; its stdout and
    // stderr go to files in a sub-folder (not counted by CountFiles).
    Outcome Sphocc(const std::string& args) {
        const test::CliRun run =
            test::RunCli(SPHOCC_EXE, test::SplitCommandLine(args), dir_ / "log", 300);
        Outcome r;
        r.code = run.timedOut || run.signaled ? -1 : run.exitCode;
        r.out = run.out;
        r.err = run.timedOut || run.signaled ? test::Describe(run) : run.err;
        return r;
    }
    std::string P(const std::string& name) const { return (dir_ / name).string(); }
    // Files in the folder other than the inputs (leftover temporaries show up here).
    size_t CountFiles() const {
        size_t n = 0;
        for (const auto& e : fs::directory_iterator(dir_)) n += e.is_regular_file();
        return n;
    }

    fs::path dir_;
    std::string knot_;
};

TEST_F(SpheresCli, SeveralCountsFromOneTreeWithStats) {
    Outcome r = Sphocc("spheres " + knot_ + " -n 50,10 -o " + P("out.json") + " --samples 2000 " +
                       "--lines 50000 --stats " + P("stats.json"));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_FALSE(fs::exists(P("out.json")));
    for (int n : {50, 10}) {
        auto f = ReadSphereFile(P("out." + std::to_string(n) + ".json"));
        ASSERT_TRUE(f.ok()) << f.error().Message();
        EXPECT_EQ(f->spheres.size(), size_t(n));
        EXPECT_EQ(f->parameters["distance"], "d2");
        EXPECT_EQ(f->parameters["count"], n);
        double ratio = f->stats["gssa_ratio"];
        EXPECT_GT(ratio, 0.9);
        EXPECT_LT(ratio, 1.1);
    }
    auto stats = nlohmann::json::parse(ReadFile(P("stats.json")).value());
    ASSERT_EQ(stats["counts"].size(), 2u);
    EXPECT_EQ(stats["counts"][0]["spheres"], 50);
    EXPECT_GT(stats["counts"][0]["jaccard"].get<double>(), 0.8);
    EXPECT_GT(stats["initial_spheres"].get<int>(), 100);
    EXPECT_GT(stats["time_s"]["total"].get<double>(), 0.0);
    EXPECT_EQ(CountFiles(), 4u);  // knot.off, two sphere files, stats: no temporaries left

    // The gssa command measures the same set on its own lines.
    Outcome g = Sphocc("gssa " + knot_ + " " + P("out.50.json") + " --lines 50000 --json");
    ASSERT_EQ(g.code, 0) << g.err;
    auto j = nlohmann::json::parse(g.out);
    EXPECT_NEAR(j["ratio"].get<double>(), 1.0, 0.1);
    EXPECT_GT(j["jaccard"].get<double>(), 0.8);
    EXPECT_EQ(j["spheres"], 50);
    Outcome plain = Sphocc("gssa " + knot_ + " --lines 1000");
    ASSERT_EQ(plain.code, 0) << plain.err;
    EXPECT_NE(plain.out.find("P(line hits mesh)"), std::string::npos);

    // The viewer: mesh and spheres side by side, twice the panel width.
    Outcome v = Sphocc("view " + knot_ + " " + P("out.10.json") + " -o " + P("v.png") +
                       " --width 64 --height 48 --side-by-side");
    ASSERT_EQ(v.code, 0) << v.err;
    std::string png = ReadFile(P("v.png")).value();
    ASSERT_GT(png.size(), 24u);
    auto be32 = [&](size_t at) {
        return (uint32_t(uint8_t(png[at])) << 24) | (uint32_t(uint8_t(png[at + 1])) << 16) |
               (uint32_t(uint8_t(png[at + 2])) << 8) | uint32_t(uint8_t(png[at + 3]));
    };
    EXPECT_EQ(be32(16), 128u);
    EXPECT_EQ(be32(20), 48u);
}

TEST_F(SpheresCli, OneCountWritesTheNamedFileAndTooManyWarns) {
    Outcome r = Sphocc("spheres " + knot_ + " -n 100000 -o " + P("all.json") +
                       " --samples 300 --lines 1000 --distance d1 --area min --seed 3");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
    auto f = ReadSphereFile(P("all.json"));
    ASSERT_TRUE(f.ok()) << f.error().Message();
    EXPECT_LT(f->spheres.size(), 100000u);
    EXPECT_EQ(f->parameters["area"], "min");
    EXPECT_EQ(f->parameters["distance"], "d1");
    EXPECT_EQ(f->parameters["adaptive_sampling"], true);
    EXPECT_EQ(f->stats["initial_spheres"], f->spheres.size());
}

TEST_F(SpheresCli, LowJaccardWarnsWithTheObjectAndACountThatReachesPointNine) {
    // 4 balls on a thin knotted tube: far below 0.8. 100 are well above it: no warning.
    Outcome r = Sphocc("spheres " + knot_ + " -n 4,100 -o " + P("low.json") +
                       " --samples 2000 --lines 20000 --stats " + P("low-stats.json"));
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string head = "warning: knot: 4 spheres give a line Jaccard of 0.";  // the object
    const size_t at = r.err.find(head);
    ASSERT_NE(at, std::string::npos) << r.err;
    const std::string line = r.err.substr(at, r.err.find('\n', at) - at);
    EXPECT_NE(line.find("(below 0.8); about "), std::string::npos) << line;
    EXPECT_NE(line.find(" spheres reach 0.9"), std::string::npos) << line;
    EXPECT_EQ(r.err.find("100 spheres give"), std::string::npos) << r.err;
    // The count named reaches 0.9 (on lines of its own; 0.88 allows for their noise).
    auto stats = nlohmann::json::parse(ReadFile(P("low-stats.json")).value());
    const size_t suggested = stats["counts"][0]["count_for_jaccard_0.9"].get<size_t>();
    EXPECT_GT(suggested, 4u);
    EXPECT_NE(line.find("about " + std::to_string(suggested) + " spheres"), std::string::npos);
    EXPECT_FALSE(stats["counts"][1].contains("count_for_jaccard_0.9"));
    Outcome check = Sphocc("spheres " + knot_ + " -n " + std::to_string(suggested) + " -o " +
                           P("check.json") + " --samples 2000 --lines 20000");
    ASSERT_EQ(check.code, 0) << check.err;
    EXPECT_EQ(check.err.find("warning"), std::string::npos) << check.err;
    auto f = ReadSphereFile(P("check.json"));
    ASSERT_TRUE(f.ok()) << f.error().Message();
    EXPECT_GE(f->stats["jaccard"].get<double>(), 0.88);
}

TEST_F(SpheresCli, AComponentLeftWithoutSpheresIsWarnedAboutByName) {
    // A unit sphere and a detached one of radius 0.25: one sphere leaves the small part
    // uncovered while the whole set's Jaccard stays above 0.8 (no low-Jaccard warning); 64
    // cover it.
    TriangleMesh mesh = UvSphere(16, 32), part = UvSphere(16, 32);
    ApplyTransform(part, Transform{{0.25f, 0.25f, 0.25f}, {0, 0, 0}, {3.0f, 0, 0}});
    mesh.Append(part);
    const std::string two = P("two.off");
    ASSERT_TRUE(SaveOff(mesh, two).ok());
    Outcome r = Sphocc("spheres " + two + " -n 1,64 -o " + P("two.json") +
                       " --samples 3000 --lines 40000 --stats " + P("two-stats.json"));
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string head = "warning: two: component 1 of 2 (960 triangles, box (2.75, -0.25, ";
    const size_t at = r.err.find(head);
    ASSERT_NE(at, std::string::npos) << r.err;
    const std::string line = r.err.substr(at, r.err.find('\n', at) - at);
    EXPECT_NE(line.find("is left uncovered: "), std::string::npos) << line;
    EXPECT_NE(line.find("lines meeting it miss every sphere"), std::string::npos) << line;
    EXPECT_EQ(r.err.find("component", at + head.size()), std::string::npos) << r.err;  // once
    EXPECT_EQ(r.err.find("line Jaccard of"), std::string::npos) << r.err;
    auto stats = nlohmann::json::parse(ReadFile(P("two-stats.json")).value());
    const auto& c1 = stats["counts"][0]["components"];
    ASSERT_EQ(c1.size(), 2u);
    EXPECT_TRUE(c1[1]["missed"].get<bool>());
    EXPECT_GT(c1[1]["miss_rate"].get<double>(), 0.7);
    EXPECT_EQ(c1[1]["spheres"], 0);
    const auto& c64 = stats["counts"][1]["components"];
    EXPECT_FALSE(c64[1]["missed"].get<bool>());
    EXPECT_LT(c64[1]["miss_rate"].get<double>(), 0.2);

    // gssa reports the same per component, text and JSON, and warns for the one-sphere set.
    Outcome g = Sphocc("gssa " + two + " " + P("two.1.json") + " --lines 40000");
    ASSERT_EQ(g.code, 0) << g.err;
    EXPECT_NE(g.err.find(head), std::string::npos) << g.err;
    EXPECT_NE(g.out.find("components            2 "), std::string::npos) << g.out;
    EXPECT_NE(g.out.find("(missed)"), std::string::npos) << g.out;
    Outcome j = Sphocc("gssa " + two + " " + P("two.64.json") + " --lines 40000 --json");
    ASSERT_EQ(j.code, 0) << j.err;
    EXPECT_EQ(j.err.find("warning"), std::string::npos) << j.err;
    auto gj = nlohmann::json::parse(j.out);
    ASSERT_EQ(gj["components"].size(), 2u);
    EXPECT_EQ(gj["components"][1]["triangles"], 960);
    EXPECT_LT(gj["components"][1]["miss_rate"].get<double>(), 0.2);
    // One component: its figures are the whole mesh's, and the text shows no component table.
    Outcome k = Sphocc("spheres " + knot_ + " -n 20 -o " + P("k.json") + " --samples 1000");
    ASSERT_EQ(k.code, 0) << k.err;
    Outcome kj = Sphocc("gssa " + knot_ + " " + P("k.json") + " --lines 20000 --json");
    ASSERT_EQ(kj.code, 0) << kj.err;
    auto kjj = nlohmann::json::parse(kj.out);
    ASSERT_EQ(kjj["components"].size(), 1u);
    EXPECT_EQ(kjj["components"][0]["jaccard"], kjj["jaccard"]);
    EXPECT_EQ(kjj["components"][0]["miss_rate"], kjj["miss_rate"]);
    Outcome kt = Sphocc("gssa " + knot_ + " " + P("k.json") + " --lines 20000");
    EXPECT_EQ(kt.out.find("components"), std::string::npos) << kt.out;
}

TEST_F(SpheresCli, BadUsageExitsTwoBadInputExitsOne) {
    const std::string out = " -o " + P("x.json");
    for (const std::string& args :
         {"spheres " + knot_ + " -n 0" + out, "spheres " + knot_ + " -n 10,,5" + out,
          "spheres " + knot_ + " -n ten" + out, "spheres " + knot_ + " -n 10 --distance d3" + out,
          "spheres " + knot_ + " -n 10 --area best" + out, "spheres " + knot_ + " -n 10",
          "spheres " + knot_ + " -n 10 --samples -5" + out,
          "spheres " + knot_ + " -n 10 --threads -1" + out, "gssa " + knot_ + " --lines 0",
          "view " + knot_ + " -o " + P("v.png") + " --side-by-side",
          "view " + knot_ + " -o " + P("v.png") + " --width 0"}) {
        Outcome r = Sphocc(args);
        EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
        EXPECT_NE(r.err.find("error"), std::string::npos) << args;
    }
    Outcome missing = Sphocc("spheres " + P("nope.off") + " -n 10" + out);
    EXPECT_EQ(missing.code, 1);
    EXPECT_NE(missing.err.find("nope.off"), std::string::npos) << missing.err;
    // A flat mesh: every sample coplanar.
    ASSERT_TRUE(SaveOff(Quad(), P("quad.off")).ok());
    Outcome flat = Sphocc("spheres " + P("quad.off") + " -n 10" + out + " --samples 500");
    EXPECT_EQ(flat.code, 1);
    EXPECT_NE(flat.err.find("quad"), std::string::npos) << flat.err;
    EXPECT_EQ(std::count(flat.err.begin(), flat.err.end(), '\n') >= 1, true);
    // A bad sphere file for gssa and view names the file and field.
    ASSERT_TRUE(
        WriteFileAtomic(P("bad.json"),
                        R"({"format": "sphocc-spheres", "version": 1, "spheres": [[0,0,0,-1]]})")
            .ok());
    Outcome g = Sphocc("gssa " + knot_ + " " + P("bad.json"));
    EXPECT_EQ(g.code, 1);
    EXPECT_NE(g.err.find("bad.json"), std::string::npos);
    EXPECT_NE(g.err.find("radius"), std::string::npos) << g.err;
    EXPECT_FALSE(fs::exists(P("x.json")));
    EXPECT_FALSE(fs::exists(P("v.png")));
}

TEST_F(SpheresCli, OutputFormatsByExtensionAndViewWithoutAMesh) {
    // Several counts in every format: .sph reads back as the same set as .json, bit for bit;
    // the meshes load as icospheres (320 triangles a sphere).
    for (const char* ext : {"json", "sph", "obj", "ply", "glb"}) {
        SCOPED_TRACE(ext);
        Outcome r = Sphocc("spheres " + knot_ + " -n 20,5 --samples 1000 --lines 2000 -o " +
                           P(std::string("set.") + ext));
        ASSERT_EQ(r.code, 0) << r.err;
        EXPECT_TRUE(fs::exists(P(std::string("set.20.") + ext)));
        EXPECT_TRUE(fs::exists(P(std::string("set.5.") + ext)));
    }
    auto json = ReadSphereFile(P("set.20.json"));
    auto sph = ReadSphereFile(P("set.20.sph"));
    ASSERT_TRUE(json.ok()) << json.error().Message();
    ASSERT_TRUE(sph.ok()) << sph.error().Message();
    ASSERT_EQ(sph->spheres.size(), json->spheres.size());
    for (size_t i = 0; i < json->spheres.size(); ++i) {
        EXPECT_EQ(sph->spheres[i].centre, json->spheres[i].centre);
        EXPECT_EQ(sph->spheres[i].radius, json->spheres[i].radius);
    }
    for (const char* ext : {"obj", "ply", "glb"}) {
        auto m = LoadMesh(P(std::string("set.5.") + ext));
        ASSERT_TRUE(m.ok()) << m.error().Message();
        EXPECT_EQ(m->triangles.size(), 5u * kIcosphereTriangles) << ext;
    }
    // The viewer draws a set alone (JSON or .sph), framed on the spheres.
    for (const char* in : {"set.5.json", "set.5.sph"}) {
        Outcome v = Sphocc(std::string("view ") + P(in) + " -o " + P("alone.png") +
                           " --width 40 --height 30");
        ASSERT_EQ(v.code, 0) << v.err;
        auto img = ReadFile(P("alone.png"));
        ASSERT_TRUE(img.ok());
        EXPECT_GT(img->size(), 24u);
        fs::remove(P("alone.png"));
    }
    // A set alone cannot go side by side; no positional at all is a usage error.
    EXPECT_EQ(Sphocc("view " + P("set.5.sph") + " -o " + P("x.png") + " --side-by-side").code, 2);
    EXPECT_EQ(Sphocc("view -o " + P("x.png")).code, 2);
    // A bad .sph names the file and the line, exit 1, nothing written.
    ASSERT_TRUE(WriteFileAtomic(P("bad.sph"), "2 2\n0 0 0 1\n0 0 0 1\n0 0 1\n").ok());
    Outcome bad = Sphocc("view " + P("bad.sph") + " -o " + P("x.png"));
    EXPECT_EQ(bad.code, 1);
    EXPECT_NE(bad.err.find("bad.sph:4: expected 4, 5, 9 or 10 numbers"), std::string::npos)
        << bad.err;
    EXPECT_FALSE(fs::exists(P("x.png")));
}

TEST_F(SpheresCli, RenderRefusesASpheresFileUnderNonUniformScale) {
    ASSERT_TRUE(WriteFileAtomic(P("ball.json"),
                                R"({"format": "sphocc-spheres", "version": 1,
                                    "spheres": [[0, 0, 0, 1]]})")
                    .ok());
    const std::string scene = R"({"format": "sphocc-scene", "version": 2,
      "camera": {"position": [0, 2, 6], "look_at": [0, 1, 0], "width": 16, "height": 16},
      "objects": [
        {"name": "floor", "builtin": "quad", "transform": {"scale": 8}},
        {"name": "ball", "builtin": "sphere", "params": {"stacks": 8, "slices": 16},
         "occluder": "spheres", "spheres_file": "ball.json", TRANSFORM},
        {"name": "lamp", "builtin": "quad", "emission": 5,
         "transform": {"rotate_deg": [180, 0, 0], "translate": [0, 4, 0]}}],
      "render": {"photons": 20, "light_samples": 4}})";
    auto write = [&](const std::string& name, const std::string& transform) {
        std::string text = scene;
        text.replace(text.find("TRANSFORM"), 9, transform);
        ASSERT_TRUE(WriteFileAtomic(P(name), text).ok());
    };
    write("stretched.json", R"("transform": {"scale": [1, 2, 1], "translate": [0, 1, 0]})");
    write("sheared.json",
          R"("matrix": [[1, 0.5, 0, 0], [0, 1, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]])");
    write("turned.json", R"("matrix": [[0, -1, 0, 0], [1, 0, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]])");
    for (const char* name : {"stretched.json", "sheared.json"}) {
        Outcome r = Sphocc(std::string("render ") + P(name) + " -o " + P("img.png") +
                           " --visibility hybrid --threads 1");
        EXPECT_EQ(r.code, 1) << r.err;
        EXPECT_NE(r.err.find(std::string(name) + ": object \"ball\": spheres_file "),
                  std::string::npos)
            << r.err;
        EXPECT_NE(r.err.find("cannot follow"), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(fs::exists(P("img.png")));
    }
    // The exact mode does not use the set; a rotation keeps the spheres spheres.
    Outcome exact =
        Sphocc("render " + P("stretched.json") + " -o " + P("img.png") + " --threads 1");
    EXPECT_EQ(exact.code, 0) << exact.err;
    Outcome turned = Sphocc("render " + P("turned.json") + " -o " + P("img2.png") +
                            " --visibility hybrid --threads 1");
    EXPECT_EQ(turned.code, 0) << turned.err;
}

}  // namespace
}  // namespace sphocc
