// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// End-to-end robustness of the sphocc CLI: an interrupted render (SIGINT, SIGTERM, and a signal
// while the output is being written) leaves no file behind; outputs are byte-identical across
// runs and thread counts; a corrupt sphere-cache entry is rebuilt, not trusted; degenerate
// meshes (flat faces, a quad, one triangle, holes and flipped triangles, far-apart components)
// go through `sphocc spheres` and `sphocc render --visibility spheres` without a crash or hang.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <optional>
#include <signal.h>
#include <string>
#include <thread>
#include <vector>

#include <sphocc/image/image_io.h>
#include <sphocc/mesh/triangle_mesh.h>

#include "../../skip_or_fail.h"
#include "../cli_runner.h"

namespace sphocc::test {
namespace {
namespace fs = std::filesystem;

const fs::path kData = fs::path(SPHOCC_SOURCE_DIR) / "data";
const fs::path kWork = fs::path(SPHOCC_BINARY_DIR) / "test-work" / "robustness";
const std::string kExe = SPHOCC_EXE;

#define REQUIRE_COMMAND(cmd)                                                      \
    do {                                                                          \
        if (!HasCommand(kExe, cmd, kWork)) {                                      \
            SPHOCC_SKIP_OR_FAIL() << "sphocc " << cmd << " is not in this build"; \
        }                                                                         \
    } while (0)

// A fresh, empty folder for one test.
fs::path Fresh(const std::string& name) {
    fs::path d = kWork / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

void WriteText(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
}

// A scene of a floor, a light and `object` (a JSON object), camera looking at the origin.
std::string SceneWith(const std::string& object, int width, int height, int photons,
                      int lightSamples) {
    return R"({"camera": {"position": [0, 1.5, 4], "look_at": [0, 0.3, 0], "width": )" +
           std::to_string(width) + R"(, "height": )" + std::to_string(height) +
           R"(}, "objects": [
  {"name": "floor", "builtin": "quad", "transform": {"scale": [6, 1, 6]}},
  {"name": "light", "builtin": "quad", "transform": {"rotate_deg": [180, 0, 0],
   "translate": [0, 2.5, 0]}, "albedo": 0, "emission": [8, 8, 8], "occluder": "none"})" +
           (object.empty() ? "" : ",\n  " + object) + R"(],
 "render": {"photons": )" +
           std::to_string(photons) + R"(, "light_samples": )" + std::to_string(lightSamples) +
           R"(, "spp": 1, "seed": 5}})";
}

std::string KnotObject(const std::string& occluder) {
    return R"({"name": "knot", "builtin": "torus_knot", "transform": {"scale": 0.4,
   "translate": [0, 0.6, 0]}, "albedo": 0.7, "occluder": ")" +
           occluder + R"("})";
}

// Nothing lost --------------------------------------------------------------------------------

// A render long enough to be interrupted (tens of seconds of work; it is killed after ~1 s).
void InterruptRender(int sig) {
    REQUIRE_COMMAND("render");
    fs::path dir = Fresh(std::string("interrupt_") + strsignal(sig));
    fs::path out = dir / "out";
    fs::create_directories(out);
    WriteText(dir / "scene" / "long.json", SceneWith(KnotObject("exact"), 1024, 1024, 20000, 256));
    auto sent = std::chrono::steady_clock::time_point();
    CliRun r =
        RunCli(kExe,
               {"render", (dir / "scene" / "long.json").string(), "-o", (out / "img.exr").string(),
                "--stats", (out / "stats.json").string(), "--threads", "2"},
               dir / "logs", 60, [&](pid_t pid) {
                   std::this_thread::sleep_for(std::chrono::milliseconds(1200));
                   kill(pid, sig);
                   sent = std::chrono::steady_clock::now();
               });
    SCOPED_TRACE(Describe(r));
    ASSERT_FALSE(r.timedOut) << "did not stop after the signal";
    // Either the handler's re-raise (killed by the signal) or a non-zero exit.
    EXPECT_TRUE((r.signaled && r.signal == sig) || (!r.signaled && r.exitCode != 0));
    EXPECT_TRUE(FilesUnder(out).empty()) << "left behind: " << FilesUnder(out)[0];
}

TEST(NothingLost, SigintMidRenderLeavesNoFiles) { InterruptRender(SIGINT); }
TEST(NothingLost, SigtermMidRenderLeavesNoFiles) { InterruptRender(SIGTERM); }

// A signal while the temporary output is on disk: the handler must remove it. The render is
// quick and the image large, so the write takes a while; the test watches the folder and
// signals as soon as a temporary appears. A run that finishes before one is seen must have
// left exactly the complete image.
TEST(NothingLost, SignalDuringWriteRemovesTemporary) {
    REQUIRE_COMMAND("render");
    bool caught = false;
    for (int attempt = 0; attempt < 4 && !caught; ++attempt) {
        fs::path dir = Fresh("interrupt_write_" + std::to_string(attempt));
        fs::path out = dir / "out";
        fs::create_directories(out);
        WriteText(dir / "scene.json", SceneWith("", 2048, 2048, 0, 1));
        CliRun r = RunCli(kExe,
                          {"render", (dir / "scene.json").string(), "-o",
                           (out / "img.exr").string(), "--threads", "2"},
                          dir / "logs", 120, [&](pid_t pid) {
                              caught = SignalWhenTemporaryAppears(pid, out, SIGTERM);
                          });
        SCOPED_TRACE(Describe(r));
        ASSERT_FALSE(r.timedOut);
        auto files = FilesUnder(out);
        if (caught) {
            EXPECT_TRUE(r.signaled || r.exitCode != 0);
            // The rename may have won the race: then the complete image is there.
            for (const auto& f : files) {
                EXPECT_EQ(f, "img.exr") << "temporary left behind";
                auto img = ReadImage(out / f);
                EXPECT_TRUE(img) << img.error().Message();
            }
        } else {
            ASSERT_EQ(r.exitCode, 0);
            ASSERT_EQ(files, std::vector<std::string>{"img.exr"});
        }
    }
    if (!caught) SPHOCC_SKIP_OR_FAIL() << "the write was too fast to interrupt on this machine";
}

// A multi-count `spheres` run interrupted after its first count's file was written (the moment
// the second count's temporary appears) leaves every old file with its old bytes and no temporary:
// the outputs are renamed together only at the end. The earlier build had renamed the first file
// already, leaving a mix of old and new files. If the run finished first, every file is new.
TEST(NothingLost, InterruptedMultiCountSpheresKeepsEveryOldFile) {
    REQUIRE_COMMAND("spheres");
    bool caught = false;
    for (int attempt = 0; attempt < 4 && !caught; ++attempt) {
        fs::path dir = Fresh("interrupt_spheres_" + std::to_string(attempt));
        fs::path out = dir / "out";
        const std::vector<std::string> names = {"s.4.json", "s.8.json", "s.16.json", "st.json"};
        for (const std::string& n : names) WriteText(out / n, "old " + n);
        CliRun r = RunCli(kExe,
                          {"spheres", (kData / "meshes" / "rock.obj").string(), "-n", "4,8,16",
                           "--samples", "2000", "--lines", "200000", "-o",
                           (out / "s.json").string(), "--stats", (out / "st.json").string()},
                          dir / "logs", 120, [&](pid_t pid) {
                              caught = SignalWhenTemporaryAppears(pid, out, SIGTERM, "s.8.json");
                          });
        SCOPED_TRACE(Describe(r));
        ASSERT_FALSE(r.timedOut);
        std::vector<std::string> sorted = names;
        std::sort(sorted.begin(), sorted.end());
        std::vector<std::string> files = FilesUnder(out);
        std::sort(files.begin(), files.end());
        ASSERT_EQ(files, sorted) << "a temporary left behind, or a file missing";
        int old = 0;
        for (const std::string& n : names) old += SlurpFile(out / n) == "old " + n;
        if (r.signaled) {
            EXPECT_EQ(old, 4) << "an interrupted run replaced some of its outputs";
        } else {
            ASSERT_EQ(r.exitCode, 0);
            EXPECT_EQ(old, 0) << "a finished run left some outputs old";
        }
    }
    if (!caught) SPHOCC_SKIP_OR_FAIL() << "the run was too fast to interrupt on this machine";
}

// A corrupt cache entry (a truncated write by an older, killed run) is detected and rebuilt:
// the render succeeds, gives the same image as with a fresh cache, and the entry is whole again.
TEST(NothingLost, CorruptSphereCacheEntryIsRebuilt) {
    REQUIRE_COMMAND("render");
    fs::path dir = Fresh("stale_cache");
    WriteText(dir / "scene.json", SceneWith(KnotObject("spheres"), 48, 36, 50, 8));
    auto render = [&](const std::string& name) {
        return RunCli(kExe,
                      {"render", (dir / "scene.json").string(), "-o", (dir / name).string(),
                       "--visibility", "spheres", "--threads", "2"},
                      dir / ("logs_" + name), 120);
    };
    CliRun first = render("a.exr");
    if (first.exitCode == 2)
        SPHOCC_SKIP_OR_FAIL() << "render has no --visibility yet: " << first.err;
    ASSERT_EQ(first.exitCode, 0) << Describe(first);
    fs::path cache = dir / ".sphocc-cache";
    std::vector<fs::path> entries;
    if (fs::exists(cache)) {
        for (const auto& e : fs::directory_iterator(cache)) entries.push_back(e.path());
    }
    ASSERT_FALSE(entries.empty()) << "no cache entry in " << cache;
    std::vector<std::string> whole;
    for (const auto& e : entries) {
        whole.push_back(SlurpFile(e));
        WriteText(e, whole.back().substr(0, whole.back().size() / 2));
    }
    CliRun second = render("b.exr");
    ASSERT_EQ(second.exitCode, 0) << Describe(second);
    EXPECT_EQ(SlurpFile(dir / "a.exr"), SlurpFile(dir / "b.exr"));
    for (size_t i = 0; i < entries.size(); ++i) {
        EXPECT_EQ(SlurpFile(entries[i]), whole[i]) << entries[i] << " was not rebuilt";
    }
}

// Determinism ---------------------------------------------------------------------------------

// The "spheres" part of a sphere file (its stats may hold timings).
std::string SpheresPart(const fs::path& file) {
    std::string text = SlurpFile(file);
    size_t p = text.find("\"spheres\"");
    return p == std::string::npos ? std::string() : text.substr(p);
}

TEST(Determinism, SpheresIdenticalAcrossRunsAndThreads) {
    REQUIRE_COMMAND("spheres");
    fs::path dir = Fresh("determinism_spheres");
    const std::string mesh = (kData / "meshes" / "rock.obj").string();
    // `spheres` takes --threads only in builds that parallelise it; otherwise the runs differ
    // only by being separate processes.
    CliRun help = RunCli(kExe, {"spheres", "--help"}, dir / "logs_help", 20);
    const bool threaded = help.out.find("--threads") != std::string::npos;
    std::vector<std::string> parts;
    for (std::string threads : {"1", "2", "2"}) {
        std::string name = "s";  // appended piecewise: GCC 12 warns (-Wrestrict) on "s" + ...
        name += std::to_string(parts.size());
        name += ".json";
        fs::path out = dir / name;
        std::vector<std::string> args = {"spheres", mesh,     "-n", "40,10", "--samples",
                                         "3000",    "--seed", "9",  "-o",    out.string()};
        if (threaded) {
            args.push_back("--threads");
            args.push_back(threads);
        }
        CliRun r = RunCli(kExe, args, dir / "logs", 120);
        ASSERT_EQ(r.exitCode, 0) << Describe(r);
        // Several counts go to OUT.<count>.json each.
        std::string both;
        for (const char* count : {"40", "10"}) {
            fs::path file = out;
            file.replace_extension(std::string(count) + ".json");
            std::string part = SpheresPart(file);
            ASSERT_FALSE(part.empty()) << file << " has no spheres";
            both += part;
        }
        parts.push_back(both);
    }
    EXPECT_EQ(parts[0], parts[1]) << "first and second run (1 vs 2 threads when threaded)";
    EXPECT_EQ(parts[1], parts[2]) << "two runs";
}

void RenderDeterminism(const std::string& visibility) {
    REQUIRE_COMMAND("render");
    fs::path dir = Fresh("determinism_render_" + visibility);
    WriteText(dir / "scene.json",
              SceneWith(KnotObject(visibility == "exact" ? "exact" : "spheres"), 64, 48, 200, 16));
    std::vector<std::string> images;
    for (std::string threads : {"1", "2", "2"}) {
        fs::path out = dir / ("img" + std::to_string(images.size()) + ".exr");
        std::vector<std::string> args = {
            "render", (dir / "scene.json").string(), "-o", out.string(), "--threads", threads};
        if (visibility != "exact") {
            args.push_back("--visibility");
            args.push_back(visibility);
        }
        CliRun r = RunCli(kExe, args, dir / "logs", 120);
        if (r.exitCode == 2 && visibility != "exact") {
            SPHOCC_SKIP_OR_FAIL() << "render has no --visibility " << visibility << " yet";
        }
        ASSERT_EQ(r.exitCode, 0) << Describe(r);
        images.push_back(SlurpFile(out));
        ASSERT_FALSE(images.back().empty());
    }
    EXPECT_TRUE(images[0] == images[1]) << "1 vs 2 threads differ";
    EXPECT_TRUE(images[1] == images[2]) << "two runs differ";
}

TEST(Determinism, RenderExactIdenticalAcrossRunsAndThreads) { RenderDeterminism("exact"); }
TEST(Determinism, RenderSpheresIdenticalAcrossRunsAndThreads) { RenderDeterminism("spheres"); }

// Degenerate geometry end to end ---------------------------------------------------------------

struct Degenerate {
    std::string name;
    TriangleMesh mesh;
};

TriangleMesh OneTriangle() {
    TriangleMesh m;
    m.positions = {{-0.5f, 0, -0.5f}, {0.5f, 0, -0.5f}, {0, 0, 0.5f}};
    m.triangles = {{0, 2, 1}};
    return m;
}

// A sphere with a band of triangles removed (two holes' worth of boundary) and every seventh
// remaining triangle flipped.
TriangleMesh HolesAndFlips() {
    TriangleMesh m = UvSphere(12, 24);
    std::vector<std::array<uint32_t, 3>> kept;
    for (size_t i = 0; i < m.triangles.size(); ++i) {
        if (i % 53 == 0 || (i > 100 && i < 112)) continue;
        auto t = m.triangles[i];
        if (i % 7 == 0) std::swap(t[1], t[2]);
        kept.push_back(t);
    }
    m.triangles = kept;
    return m;
}

TriangleMesh FarApart() {
    TriangleMesh a = Cube(2), b = Cube(2);
    ApplyTransform(b, Transform{Vec3f(1.0f), Vec3f(0.0f), Vec3f(1000.0f, 0, 0)});
    a.Append(b);
    return a;
}

std::vector<Degenerate> DegenerateMeshes() {
    return {{"cube", Cube(4)},
            {"quad", Quad()},
            {"one_triangle", OneTriangle()},
            {"holes_and_flips", HolesAndFlips()},
            {"far_apart", FarApart()}};
}

class DegenerateGeometry : public testing::TestWithParam<std::string> {
  protected:
    TriangleMesh Mesh() const {
        for (auto& d : DegenerateMeshes()) {
            if (d.name == GetParam()) return d.mesh;
        }
        return {};
    }
};

// Either a clean success or a clean, one-line refusal.
void ExpectCleanOutcome(const CliRun& r) {
    ASSERT_FALSE(r.timedOut) << "hung";
    ASSERT_FALSE(r.signaled) << "crashed";
    if (r.exitCode != 0) {
        EXPECT_EQ(r.exitCode, 1);
        EXPECT_TRUE(IsOneErrorLine(r.err)) << r.err;
    }
}

TEST_P(DegenerateGeometry, Spheres) {
    REQUIRE_COMMAND("spheres");
    fs::path dir = Fresh("degenerate_spheres_" + GetParam());
    TriangleMesh mesh = Mesh();
    ASSERT_TRUE(SaveOff(mesh, dir / "mesh.off"));
    fs::path out = dir / "out";
    fs::create_directories(out);
    CliRun r = RunCli(kExe,
                      {"spheres", (dir / "mesh.off").string(), "-n", "16", "--samples", "2000",
                       "-o", (out / "s.json").string()},
                      dir / "logs", 60);
    SCOPED_TRACE(Describe(r));
    ExpectCleanOutcome(r);
    // Two cubes 1000 apart: almost no calibration line meets them, which once scaled every
    // radius to 0; they must get spheres (uncalibrated, with a warning).
    if (GetParam() == "far_apart") {
        EXPECT_EQ(r.exitCode, 0);
    }
    if (r.exitCode != 0) {
        EXPECT_TRUE(FilesUnder(out).empty());
        return;
    }
    // Sane: 1..16 finite spheres of positive radius near the mesh.
    auto doc = nlohmann::json::parse(SlurpFile(out / "s.json"), nullptr, false);
    ASSERT_FALSE(doc.is_discarded());
    const auto& spheres = doc["spheres"];
    ASSERT_TRUE(spheres.is_array());
    EXPECT_GE(spheres.size(), 1u);
    EXPECT_LE(spheres.size(), 16u);
    Bounds3f b = mesh.Bounds();
    float diag = Length(b.upper - b.lower);
    for (const auto& s : spheres) {
        Vec3f c(s[0].get<float>(), s[1].get<float>(), s[2].get<float>());
        float rad = s[3].get<float>();
        ASSERT_TRUE(IsFinite(c) && std::isfinite(rad));
        EXPECT_GT(rad, 0);
        EXPECT_LE(rad, diag);
        for (int k = 0; k < 3; ++k) {
            EXPECT_GE(c[k], b.lower[k] - diag);
            EXPECT_LE(c[k], b.upper[k] + diag);
        }
    }
}

TEST_P(DegenerateGeometry, RenderWithSphereVisibility) {
    REQUIRE_COMMAND("render");
    fs::path dir = Fresh("degenerate_render_" + GetParam());
    TriangleMesh mesh = Mesh();
    ASSERT_TRUE(SaveOff(mesh, dir / "mesh.off"));
    // Scaled to sit above the floor; far_apart is mostly out of view, which is fine.
    WriteText(dir / "scene.json",
              SceneWith(R"({"name": "m", "mesh": "mesh.off", "transform": {"scale": 0.6,
   "translate": [0, 0.6, 0]}, "occluder": "spheres", "spheres": 16})",
                        40, 30, 100, 8));
    fs::path out = dir / "out";
    fs::create_directories(out);
    CliRun r = RunCli(kExe,
                      {"render", (dir / "scene.json").string(), "-o", (out / "img.exr").string(),
                       "--visibility", "spheres", "--threads", "2"},
                      dir / "logs", 120);
    SCOPED_TRACE(Describe(r));
    if (r.exitCode == 2) SPHOCC_SKIP_OR_FAIL() << "render has no --visibility yet";
    ExpectCleanOutcome(r);
    if (r.exitCode != 0) {
        EXPECT_TRUE(FilesUnder(out).empty());
        return;
    }
    auto img = ReadImage(out / "img.exr");
    ASSERT_TRUE(img) << img.error().Message();
    EXPECT_EQ(img->width, 40);
    EXPECT_EQ(img->height, 30);
    double sum = 0;
    for (float v : img->rgb) {
        ASSERT_TRUE(std::isfinite(v) && v >= 0) << v;
        sum += v;
    }
    EXPECT_GT(sum, 0) << "black image: the floor under the light should be lit";
}

INSTANTIATE_TEST_SUITE_P(Meshes, DegenerateGeometry,
                         testing::Values("cube", "quad", "one_triangle", "holes_and_flips",
                                         "far_apart"));

// Coordinates (docs/robustness.md, Coordinates) ---------------------------------------------

// relMSE of `a` against `b`: the mean over the pixel values of (a - b)^2 / (b^2 + 0.01).
double RelMse(const Image& a, const Image& b) {
    double e = 0;
    for (size_t i = 0; i < b.rgb.size(); ++i) {
        const double d = double(a.rgb[i]) - double(b.rgb[i]);
        e += d * d / (double(b.rgb[i]) * b.rgb[i] + 0.01);
    }
    return e / double(b.rgb.size());
}

// `sphocc render dir/scene.json -o dir/img.exr`, read back; nullopt (and a test failure) when the
// render or the read fails.
std::optional<Image> RenderToImage(const fs::path& dir, const std::string& options = "") {
    const fs::path out = dir / "img.exr";
    CliResult r = RunInFolder(
        kExe, "render " + (dir / "scene.json").string() + " -o " + out.string() + options, dir,
        120);
    EXPECT_EQ(r.code, 0) << r.err;
    if (r.code != 0) return std::nullopt;
    auto img = ReadImage(out);
    EXPECT_TRUE(img) << img.error().Message();
    if (!img) return std::nullopt;
    return std::move(*img);
}

// A cube of 4 x 4 squares a face, of side `side` centred at (0, centreY, 0), as an OFF file.
fs::path CubeFile(const fs::path& dir, const std::string& name, double side, double centreY = 0) {
    TriangleMesh cube = Cube(4);
    for (Vec3f& p : cube.positions) {
        p = Vec3f(Vec3d(p) * side + Vec3d(0, centreY, 0));
    }
    const fs::path file = dir / name;
    EXPECT_TRUE(SaveOff(cube, file));
    return file;
}

// The P(line hits mesh) figure of `sphocc gssa`, or -1.
double HitProbability(const std::string& out) {
    const std::string key = "P(line hits mesh)";
    const size_t at = out.find(key);
    return at == std::string::npos ? -1 : std::atof(out.c_str() + at + key.size());
}

// Both ends of the supported range give the unit cube's sphere set quality: a side of 1e-10
// (a bounding-box diagonal of 1.7e-10, over the smallest supported 1e-10) and one of 1.9e12
// (coordinates up to 9.5e11, within +-1e12). Before, a cube of side 1e15 met no random line (hit
// probability 0) and one of side 1e-5 lost triangles to the importer's absolute vertex welding
// ("dropped 11 zero-area triangles"). One beyond each end is refused naming the problem.
TEST(CoordinateRange, SpheresAndHitProbabilitiesAtBothEnds) {
    REQUIRE_COMMAND("spheres");
    REQUIRE_COMMAND("gssa");
    const fs::path dir = Fresh("coordinate_range");
    double unit = -1;
    for (double side : {1.0, 1e-10, 1.9e12}) {
        SCOPED_TRACE("side " + std::to_string(side));
        const fs::path mesh = CubeFile(dir, "cube.off", side);
        const fs::path spheres = dir / "s.json";
        CliResult s =
            RunInFolder(kExe, "spheres " + mesh.string() + " -n 8 -o " + spheres.string(), dir, 60);
        ASSERT_EQ(s.code, 0) << s.err;
        EXPECT_EQ(s.err.find("warning"), std::string::npos) << s.err;
        CliResult g = RunInFolder(
            kExe, "gssa " + mesh.string() + " " + spheres.string() + " --lines 20000", dir, 60);
        ASSERT_EQ(g.code, 0) << g.err;
        const double p = HitProbability(g.out);
        if (side == 1.0) unit = p;
        EXPECT_GT(p, 0.55) << g.out;
        EXPECT_NEAR(p, unit, 0.02) << g.out;
    }
    for (auto [side, why] : {std::pair<double, const char*>{2.2e12, "beyond +-1e12"},
                             {5e-11, "below 1e-10, the smallest supported size"}}) {
        const fs::path mesh = CubeFile(dir, "beyond.off", side);
        CliResult s = RunInFolder(
            kExe, "spheres " + mesh.string() + " -n 8 -o " + (dir / "b.json").string(), dir, 60);
        EXPECT_EQ(s.code, 1) << s.err;
        EXPECT_TRUE(IsOneErrorLine(s.err)) << s.err;
        EXPECT_NE(s.err.find("beyond.off"), std::string::npos) << s.err;
        EXPECT_NE(s.err.find(why), std::string::npos) << s.err;
        EXPECT_FALSE(fs::exists(dir / "b.json"));
    }
}

// A render is the same at every scale of the scene within the supported range: a grey cube lit
// by an emitting cube above it, seen from the same direction, with sides 1e-9, 1 and 2e8 (the
// camera at up to 8e8, within the scene's +-1e9). Radiance does not depend on the scale.
TEST(CoordinateRange, RenderIsTheSameAtEveryScale) {
    REQUIRE_COMMAND("render");
    const fs::path dir = Fresh("coordinate_range_render");
    std::vector<Image> images;
    for (double s : {1.0, 1e-9, 2e8}) {
        SCOPED_TRACE("side " + std::to_string(s));
        CubeFile(dir, "lit.off", s);
        CubeFile(dir, "lamp.off", 0.5 * s, 1.5 * s);
        auto num = [&](double v) {
            char b[32];
            std::snprintf(b, sizeof(b), "%.9g", v * s);
            return std::string(b);
        };
        WriteText(dir / "scene.json", R"({"camera": {"position": [)" + num(1.2) + ", " + num(1.5) +
                                          ", " + num(4) +
                                          R"(], "look_at": [0, 0, 0], "width": 48, "height": 36},
 "objects": [{"name": "lit", "mesh": "lit.off", "albedo": 0.6},
             {"name": "lamp", "mesh": "lamp.off", "albedo": 0, "emission": 4}],
 "render": {"photons": 400, "light_samples": 16, "spp": 2, "seed": 9}})");
        std::optional<Image> img = RenderToImage(dir);
        ASSERT_TRUE(img);
        double sum = 0;
        for (float v : img->rgb) {
            ASSERT_TRUE(std::isfinite(v) && v >= 0);
            sum += v;
        }
        EXPECT_GT(sum, 0);
        images.push_back(std::move(*img));
    }
    for (size_t k = 1; k < images.size(); ++k) {
        EXPECT_LT(RelMse(images[k], images[0]), 1e-3) << "scale " << k;
    }
}

// One object far outside the view does not change the image (docs/rendering.md, "Offsets and
// the clamp"): the offsets and the VPL clamp follow the objects the camera sees and the emitters,
// not the whole scene's box. Before, a cube 1e7 units away made both 1e7 times larger and the
// image lost its indirect light and contact shadows (relMSE 0.076 against the scene without it).
TEST(CoordinateRange, FarObjectDoesNotChangeTheImage) {
    REQUIRE_COMMAND("render");
    const fs::path dir = Fresh("far_object");
    std::vector<Image> images;
    for (const std::string& far : {std::string(), std::string(R"({"name": "far", "builtin": "cube",
   "transform": {"translate": [10000000, 0, 0]}})")}) {
        std::string scene = SceneWith(KnotObject("exact"), 48, 36, 1000, 32);
        if (!far.empty()) scene.replace(scene.rfind("]"), 1, ", " + far + "]");
        WriteText(dir / "scene.json", scene);
        std::optional<Image> img = RenderToImage(dir);
        ASSERT_TRUE(img);
        images.push_back(std::move(*img));
    }
    EXPECT_LT(RelMse(images[1], images[0]), 1e-4);
}

// A ground plane far larger than what the camera frames does not change the image
// (docs/rendering.md, "Self-intersection offsets" and "The VPL clamp"): a 1 m rock (a sphere
// resting on the plane) under an area light, on a 10 km plane and on a 20 m one. The offsets
// follow each point's own coordinates and the clamp the lit region, so both renders agree (relMSE
// 8e-6, 8e-6 and 2e-6 in the three cases below: the photons that land beyond 10 m, and the
// rounding of the hit points on the larger triangles). With one offset and one clamp for the whole view, the 10 km plane set them from its
// 14 km diagonal: shadow rays left the plane 1.4 m up, above the rock, and its shadow vanished
// (relMSE 0.084 with exact and 0.085 with sphere visibility). The horizon case sees the big plane
// to the horizon: the lit region then reaches far (the clamp rule does not cover it; the scene
// sets its clamp), and the offsets alone keep the image (relMSE 0.051 before).
TEST(CoordinateRange, HugeGroundPlaneKeepsTheContactShadow) {
    REQUIRE_COMMAND("render");
    struct Case {
        std::string name, camera, lookAt, occluder, clamp, options;
    };
    const Case cases[] = {
        {"exact", "[0, 2.5, 2.5]", "[0, 0.3, 0]", "exact", "", ""},
        {"spheres", "[0, 2.5, 2.5]", "[0, 0.3, 0]", "spheres", "", " --visibility spheres"},
        {"horizon", "[0, 1.2, 4]", "[0, 0.4, 0]", "exact", R"(, "clamp": 4)", ""},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        std::vector<Image> images;
        const fs::path dir = Fresh("huge_plane_" + c.name);  // one sphere cache for both
        for (const char* side : {"10000", "20"}) {
            WriteText(dir / "scene.json", R"({"camera": {"position": )" + c.camera +
                                              R"(, "look_at": )" + c.lookAt +
                                              R"(, "width": 64, "height": 48},
 "objects": [{"name": "ground", "builtin": "quad", "transform": {"scale": [)" +
                                              side + ", 1, " + side + R"(]}, "albedo": 0.6},
  {"name": "rock", "builtin": "sphere", "params": {"stacks": 16, "slices": 32},
   "transform": {"scale": 0.5, "translate": [0, 0.5, 0]}, "albedo": [0.7, 0.6, 0.5],
   "occluder": ")" + c.occluder + R"(", "spheres": 24},
  {"name": "light", "builtin": "quad", "transform": {"scale": [0.8, 1, 0.8],
   "rotate_deg": [180, 0, 0], "translate": [0.6, 2.5, 0.4]}, "albedo": 0,
   "emission": [10, 10, 10], "occluder": "none"}],
 "render": {"photons": 2000, "light_samples": 32, "spp": 2, "seed": 5)" +
                                              c.clamp + "}}");
            std::optional<Image> img = RenderToImage(dir, c.options);
            ASSERT_TRUE(img);
            images.push_back(std::move(*img));
        }
        EXPECT_LT(RelMse(images[0], images[1]), 1e-4);
    }
}

}  // namespace
}  // namespace sphocc::test
