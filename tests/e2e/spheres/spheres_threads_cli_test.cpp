// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// `sphocc spheres --threads`: the sphere files of a parallel Delaunay, byte for byte those of one
// thread (slow: the merge of about 140 000 initial spheres, twice).
#include <filesystem>
#include <gtest/gtest.h>
#include <string>
#include <unistd.h>

#include <sphocc/mesh/triangle_mesh.h>

#include "../cli_runner.h"

namespace sphocc {
namespace {

namespace fs = std::filesystem;

// From about 40 000 samples on, the Delaunay of the samples inserts its last BRIO round in
// parallel passes with --threads 2; its output, hence every sphere file, is the one thread's.
TEST(SpheresThreadsCli, SameFilesForEveryThreadCount) {
    const fs::path dir =
        fs::temp_directory_path() / ("sphocc_e2e_spheres_threads_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string knot = (dir / "knot.off").string();
    ASSERT_TRUE(SaveOff(TorusKnot(), knot).ok());
    for (const std::string threads : {"1", "2"}) {
        const test::CliRun run = test::RunCli(
            SPHOCC_EXE,
            {"spheres", knot, "-n", "100,25", "-o", (dir / ("t" + threads + ".json")).string(),
             "--samples", "41000", "--lines", "2000", "--threads", threads},
            dir / "log", 600);
        ASSERT_TRUE(!run.timedOut && !run.signaled && run.exitCode == 0) << test::Describe(run);
    }
    for (const std::string n : {"100", "25"}) {
        const std::string one = test::SlurpFile(dir / ("t1." + n + ".json"));
        EXPECT_GT(one.size(), 1000u) << n << " spheres";
        EXPECT_EQ(one, test::SlurpFile(dir / ("t2." + n + ".json"))) << n << " spheres";
    }
    fs::remove_all(dir);
}

}  // namespace
}  // namespace sphocc
