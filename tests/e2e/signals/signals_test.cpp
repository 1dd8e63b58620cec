// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Every terminating signal a process may catch leaves no temporaries and no partial output, and
// a file-size limit (ulimit -f, SIGXFSZ) is an ordinary write error (docs/robustness.md, "Nothing
// lost").
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <string>
#include <thread>

#include "../cli_runner.h"

namespace sphocc::test {
namespace {

namespace fs = std::filesystem;
const fs::path kData = fs::path(SPHOCC_SOURCE_DIR) / "data";
const fs::path kWork = fs::path(SPHOCC_BINARY_DIR) / "test-work" / "signals";
const std::string kExe = SPHOCC_EXE;

fs::path Fresh(const std::string& name) {
    fs::path d = kWork / name;
    fs::remove_all(d);
    fs::create_directories(d / "out");
    return d;
}

// A quick render of a large image, so that the EXR's temporary is on disk for a while.
const char* kBigScene = R"({"camera": {"position": [0, 1.5, 4], "look_at": [0, 0.3, 0],
  "width": 2048, "height": 2048},
 "objects": [
  {"name": "floor", "builtin": "quad", "transform": {"scale": [6, 1, 6]}},
  {"name": "light", "builtin": "quad", "transform": {"rotate_deg": [180, 0, 0],
   "translate": [0, 2.5, 0]}, "albedo": 0, "emission": [8, 8, 8], "occluder": "none"}],
 "render": {"photons": 0, "light_samples": 1, "spp": 1, "seed": 5}})";

class Signals : public ::testing::TestWithParam<int> {};

// The signal arrives while the output's temporary is on disk (the test watches the folder): the
// process must remove it and die by that signal. Only the finished image may remain (the rename
// can win the race). Without the handler for this signal the temporary stays behind.
TEST_P(Signals, DuringWriteRemoveTheTemporary) {
    const int sig = GetParam();
    bool caught = false;
    for (int attempt = 0; attempt < 6 && !caught; ++attempt) {
        fs::path dir = Fresh(std::string("signal_") + sigabbrev_np(sig));
        std::ofstream(dir / "big.json") << kBigScene;
        CliRun r = RunCli(kExe,
                          {"render", (dir / "big.json").string(), "-o",
                           (dir / "out/img.exr").string(), "--threads", "2"},
                          dir / "logs", 120, [&](pid_t pid) {
                              caught = SignalWhenTemporaryAppears(pid, dir / "out", sig);
                          });
        SCOPED_TRACE(Describe(r));
        ASSERT_FALSE(r.timedOut) << "did not stop after SIG" << sigabbrev_np(sig);
        for (const auto& f : FilesUnder(dir / "out")) {
            EXPECT_EQ(f.find(".tmp"), std::string::npos) << "left behind: " << f;
        }
        if (caught) {
            EXPECT_TRUE(r.signaled || r.exitCode == 0) << "neither killed nor finished";
            if (r.signaled) {
                EXPECT_EQ(r.signal, sig);
            }
        }
    }
    EXPECT_TRUE(caught) << "the temporary was never seen in 6 attempts";
}

INSTANTIATE_TEST_SUITE_P(EveryCatchableTerminatingSignal, Signals,
                         ::testing::Values(SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGALRM, SIGUSR1,
                                           SIGUSR2, SIGPIPE, SIGXCPU, SIGVTALRM, SIGPROF),
                         [](const ::testing::TestParamInfo<int>& p) {
                             return std::string(sigabbrev_np(p.param));
                         });

// Under a 4 KiB file-size limit a 1000-sphere file cannot be written: the command reports it
// (EFBIG) and exits 1, instead of dying by SIGXFSZ with a temporary left behind.
TEST(FileSizeLimit, IsAWriteErrorNotAKill) {
    fs::path dir = Fresh("file_size_limit");
    const std::string cmd = "ulimit -f 8; exec '" + kExe + "' spheres '" +
                            (kData / "meshes/rock.obj").string() + "' -n 1000 --lines 2000 -o '" +
                            (dir / "out/s.json").string() + "'";
    CliRun r = RunCli("/bin/sh", {"-c", cmd}, dir / "logs", 300);
    SCOPED_TRACE(Describe(r));
    ASSERT_FALSE(r.timedOut);
    EXPECT_FALSE(r.signaled) << "killed by signal " << r.signal;
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("s.json"), std::string::npos);
    EXPECT_NE(r.err.find("File too large"), std::string::npos);
    EXPECT_TRUE(IsOneErrorLine(r.err)) << r.err;
    const auto left = FilesUnder(dir / "out");
    EXPECT_TRUE(left.empty()) << "left behind: " << left[0];
}

}  // namespace
}  // namespace sphocc::test
