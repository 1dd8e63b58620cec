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
    EXPECT_EQ(f->stats["initial_spheres"], f->spheres.size());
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

}  // namespace
}  // namespace sphocc
