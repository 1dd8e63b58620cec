// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Occluder query throughput: Linear vs Tree over 10..5000 spheres against Embree shadow rays on
// the same scene (paper section 4.1, figure 9), the bare kernel's sphere tests per second, and
// 1 vs 2 threads. A validating speed run: Tree must give Linear's answers on every query.
//
// Scene: the built-in torus knot (or --mesh FILE, scaled to the knot's size) standing on a floor
// under a large square area light. Sphere sets: N spheres at stratified surface samples, pushed
// inside by their radius (at most the knot's tube radius), radius sqrt(area / (4 pi N)) so the
// spheres' total area matches the mesh's at every N. Workloads:
//   area: shading points on the floor, --lights samples each on the area light (stratified, each
//         vector of 16 a 4 x 4 block of strata);
//   vpl:  shading points on the floor and on the object, 256 VPLs on both (sorted along a Morton
//         curve), only the pairs that face each other.
// Times are thread CPU seconds (the machine is shared); queries/s are per core, from the fastest
// pass over the shading points (passes repeat for --seconds), which filters out the passes that
// other processes slowed down.
#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <pthread.h>
#include <string>
#include <thread>
#include <time.h>
#include <vector>

#include <sphocc/core/file.h>
#include <sphocc/exact/exact_scene.h>
#include <sphocc/math/rng.h>
#include <sphocc/math/sphere.h>
#include <sphocc/mesh/surface_sampling.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/occlusion/kernels.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/occlusion/occluder_set.h>
#include <sphocc/simd/simd.h>

namespace sphocc {
namespace {

double ThreadSeconds() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
double WallSeconds() {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

struct Options {
    std::vector<size_t> counts = {10, 25, 50, 100, 250, 500, 1000, 2000, 5000};
    int lights = 128;
    int points = 1024;
    double minSeconds = 0.3;
    std::string json, mesh;
    bool threads = true, kernel = true;
    std::vector<std::string> workloads = {"area", "vpl"};
};

struct Workload {
    std::string name;
    std::vector<Vec3f> x, n;
    std::vector<uint32_t> object;            // 0 = the object, 1 = the floor
    std::vector<std::vector<Vec3f>> lights;  // per shading point
    size_t Queries() const {
        size_t q = 0;
        for (const auto& l : lights) q += l.size();
        return q;
    }
};

constexpr float kTubeRadius = 0.18f;
constexpr float kOffset = 1e-4f;

TriangleMesh MakeObject(const Options& o) {
    TriangleMesh mesh;
    if (!o.mesh.empty()) {
        auto loaded = LoadMesh(o.mesh);
        if (!loaded) {
            std::fprintf(stderr, "occlusion_bench: %s\n", loaded.error().Message().c_str());
            std::exit(1);
        }
        mesh = std::move(loaded.value());
        Bounds3f b = mesh.Bounds();
        float scale = 3.4f / MaxComponent(b.Diagonal());
        Transform t;
        t.scale = Vec3f(scale);
        Vec3f c = b.Centre();
        t.translate = {-c.x * scale, -c.y * scale, -b.lower.z * scale + 0.05f};
        ApplyTransform(mesh, t);
    } else {
        mesh = TorusKnot();
        Transform t;
        t.translate = {0, 0, -mesh.Bounds().lower.z + 0.05f};
        ApplyTransform(mesh, t);
    }
    return mesh;
}

std::vector<Sphere> MakeSpheres(const TriangleMesh& mesh, size_t n, bool knot) {
    std::vector<SurfaceSample> samples = SampleSurface(mesh, n, 1000 + n);
    float r = float(std::sqrt(mesh.Area() / (4.0 * kPiD * double(n))));
    std::vector<Sphere> spheres;
    for (const SurfaceSample& s : samples) {
        float inset = knot ? std::min(r, kTubeRadius) : r;
        spheres.push_back({s.position - s.normal * inset, r});
    }
    return spheres;
}

uint32_t Part1By2(uint32_t v) {
    v &= 0x3ff;
    v = (v | (v << 16)) & 0x030000ff;
    v = (v | (v << 8)) & 0x0300f00f;
    v = (v | (v << 4)) & 0x030c30c3;
    v = (v | (v << 2)) & 0x09249249;
    return v;
}

Workload AreaWorkload(const Options& o) {
    Workload w;
    w.name = "area";
    Rng rng(1);
    int side = int(std::sqrt(double(o.points)));
    const int sx = 16, sy = std::max(1, o.lights / 16);  // strata of the light
    for (int i = 0; i < side * side; ++i) {
        float px = -3.0f + 6.0f * (float(i % side) + rng.Uniform()) / float(side);
        float py = -3.0f + 6.0f * (float(i / side) + rng.Uniform()) / float(side);
        w.x.push_back({px, py, kOffset});
        w.n.push_back({0, 0, 1});
        w.object.push_back(1);
        std::vector<Vec3f> lights;
        // Vector v of 16 lights = the 4 x 4 block v of the 16 x sy strata.
        for (int v = 0; v < sx * sy / 16; ++v) {
            int bx = v % 4, by = v / 4;
            for (int c = 0; c < 16; ++c) {
                int gx = bx * 4 + c % 4, gy = by * 4 + c / 4;
                float lx = -2.0f + 4.0f * (float(gx) + rng.Uniform()) / float(sx);
                float ly = -2.0f + 4.0f * (float(gy) + rng.Uniform()) / float(sy);
                lights.push_back({lx, ly, 3.0f});
            }
        }
        w.lights.push_back(std::move(lights));
    }
    return w;
}

Workload VplWorkload(const Options& o, const TriangleMesh& object) {
    Workload w;
    w.name = "vpl";
    Rng rng(2);
    // VPLs: half on the object, half on the floor under it, Morton-sorted.
    std::vector<SurfaceSample> onObject = SampleSurface(object, 128, 7);
    struct Vpl {
        Vec3f p, n;
        uint32_t key;
    };
    std::vector<Vpl> vpls;
    auto key = [](Vec3f p) {
        auto q = [](float v) { return uint32_t(std::clamp((v + 4.0f) / 8.0f, 0.0f, 1.0f) * 1023); };
        return Part1By2(q(p.x)) | (Part1By2(q(p.y)) << 1) | (Part1By2(q(p.z)) << 2);
    };
    for (const auto& s : onObject) {
        Vec3f p = s.position + s.normal * kOffset;
        vpls.push_back({p, s.normal, key(p)});
    }
    for (int i = 0; i < 128; ++i) {
        Vec3f p(-3.0f + 6.0f * rng.Uniform(), -3.0f + 6.0f * rng.Uniform(), kOffset);
        vpls.push_back({p, {0, 0, 1}, key(p)});
    }
    std::sort(vpls.begin(), vpls.end(), [](const Vpl& a, const Vpl& b) { return a.key < b.key; });
    std::vector<SurfaceSample> points = SampleSurface(object, size_t(o.points / 2), 8);
    for (int i = 0; i < o.points; ++i) {
        Vec3f x, n;
        if (i % 2 == 0 && size_t(i / 2) < points.size()) {
            x = points[i / 2].position + points[i / 2].normal * kOffset;
            n = points[i / 2].normal;
            w.object.push_back(0);
        } else {
            x = {-3.0f + 6.0f * rng.Uniform(), -3.0f + 6.0f * rng.Uniform(), kOffset};
            n = {0, 0, 1};
            w.object.push_back(1);
        }
        w.x.push_back(x);
        w.n.push_back(n);
        std::vector<Vec3f> lights;
        for (const Vpl& v : vpls) {
            Vec3f d = v.p - x;
            if (Dot(d, n) > 0 && Dot(d, v.n) < 0) lights.push_back(v.p);
        }
        w.lights.push_back(std::move(lights));
    }
    return w;
}

struct Row {
    std::string workload, method;
    size_t spheres = 0;
    double mqps = 0, testsPerQuery = 0, blocked = 0, agreement = -1;
    size_t mismatches = 0;
};

// Runs the sphere queries until minSeconds of thread CPU time; answers of the first pass go to
// *answers (or are compared with them when compare is set).
Row RunSpheres(const Workload& w, const OccluderSet& set, OccluderSearch search, double minSeconds,
               std::vector<uint8_t>* answers, bool compare) {
    Row row;
    row.workload = w.name;
    row.method = search == OccluderSearch::Linear ? "linear"
                 : search == OccluderSearch::Tree ? "tree"
                                                  : "auto";
    row.spheres = set.Size();
    OccluderQuery q;
    std::vector<uint8_t> blocked(1024);
    size_t queries = 0, nBlocked = 0, mismatches = 0;
    uint64_t tests = 0;
    double t0 = ThreadSeconds(), elapsed = 0, best = 1e30;
    for (int pass = 0; pass == 0 || elapsed < minSeconds; ++pass) {
        size_t at = 0;
        double passStart = ThreadSeconds();
        for (size_t p = 0; p < w.x.size(); ++p) {
            QueryOptions o;
            o.search = search;
            o.selfShadow = SelfShadow::DoubleRadius;
            o.object = w.object[p];
            q.Reset(set, w.x[p], w.n[p], o);
            const auto& lights = w.lights[p];
            if (blocked.size() < lights.size()) blocked.resize(lights.size());
            uint64_t before = q.Tests();
            q.Occluded(lights, blocked);
            tests += q.Tests() - before;
            if (pass == 0) {
                for (size_t i = 0; i < lights.size(); ++i) {
                    nBlocked += blocked[i];
                    if (compare) {
                        mismatches += (*answers)[at + i] != blocked[i];
                    } else {
                        answers->push_back(blocked[i]);
                    }
                }
                at += lights.size();
            }
            queries += lights.size();
        }
        double now = ThreadSeconds();
        best = std::min(best, now - passStart);
        elapsed = now - t0;
    }
    size_t first = w.Queries();
    row.mqps = double(first) / best * 1e-6;
    row.testsPerQuery = double(tests) / double(queries);
    row.blocked = double(nBlocked) / double(first);
    row.mismatches = mismatches;
    return row;
}

Row RunEmbree(const Workload& w, const ExactScene& scene, bool batch, double minSeconds,
              std::vector<uint8_t>* answers) {
    Row row;
    row.workload = w.name;
    row.method = batch ? "embree16" : "embree1";
    std::vector<Vec3f> dirs;
    std::vector<float> tfar;
    std::vector<uint8_t> blocked;
    size_t nBlocked = 0;
    double t0 = ThreadSeconds(), elapsed = 0, best = 1e30;
    for (int pass = 0; pass == 0 || elapsed < minSeconds; ++pass) {
        double passStart = ThreadSeconds();
        for (size_t p = 0; p < w.x.size(); ++p) {
            const auto& lights = w.lights[p];
            Vec3f x = w.x[p];
            if (batch) {
                dirs.resize(lights.size());
                tfar.assign(lights.size(), 1.0f - 1e-4f);
                blocked.resize(lights.size());
                for (size_t i = 0; i < lights.size(); ++i) dirs[i] = lights[i] - x;
                scene.OccludedBatch(x, dirs, tfar, 1e-4f, blocked);
            } else {
                blocked.resize(lights.size());
                for (size_t i = 0; i < lights.size(); ++i) {
                    blocked[i] = scene.Occluded(x, lights[i] - x, 1e-4f, 1.0f - 1e-4f) ? 1 : 0;
                }
            }
            if (pass == 0) {
                for (uint8_t b : blocked) {
                    nBlocked += b;
                    if (answers) answers->push_back(b);
                }
            }
        }
        double now = ThreadSeconds();
        best = std::min(best, now - passStart);
        elapsed = now - t0;
    }
    row.mqps = double(w.Queries()) / best * 1e-6;
    row.blocked = double(nBlocked) / double(w.Queries());
    return row;
}

// The bare kernel: 16 lights per vector against one sphere at a time, no early exit (nothing is
// blocked), terms precomputed. Returns sphere-light tests per second.
template <int N>
double KernelTestsPerSecond(size_t nSpheres, size_t nLights, bool any) {
    Rng rng(5);
    AlignedVector<float> s(5 * nSpheres + 64), l(4 * nLights + 64);
    for (size_t i = 0; i < nSpheres; ++i) {
        Vec3f u = Normalize(Vec3f(rng.Uniform() - 0.5f, rng.Uniform() - 0.5f, 1.0f));
        s[i] = u.x, s[nSpheres + i] = u.y, s[2 * nSpheres + i] = u.z;
        s[3 * nSpheres + i] = 1e-12f;  // a cone no light falls in
        s[4 * nSpheres + i] = 0.5f;
    }
    for (size_t i = 0; i < nLights; ++i) {
        Vec3f v = Normalize(Vec3f(rng.Uniform() - 0.5f, rng.Uniform() - 0.5f, -1.0f));
        l[i] = v.x, l[nLights + i] = v.y, l[2 * nLights + i] = v.z, l[3 * nLights + i] = 2.0f;
    }
    SphereTermsSoA st{&s[0], &s[nSpheres], &s[2 * nSpheres], &s[3 * nSpheres], &s[4 * nSpheres]};
    LightTermsSoA lt{&l[0], &l[nLights], &l[2 * nLights], &l[3 * nLights]};
    std::vector<uint8_t> blocked(nLights);
    size_t reps = 0, sink = 0;
    double t0 = ThreadSeconds(), elapsed = 0;
    while (elapsed < 0.3) {
        for (int r = 0; r < 64; ++r) {
            if (any) {
                for (size_t i = 0; i < nLights; ++i) {
                    sink += AnyKernel<N>({l[i], l[nLights + i], l[2 * nLights + i], 2.0f}, st,
                                         nSpheres);
                }
            } else {
                BatchKernel<N>(lt, nLights, st, nSpheres, blocked.data());
                sink += blocked[r % nLights];
            }
        }
        reps += 64;
        elapsed = ThreadSeconds() - t0;
    }
    if (sink == size_t(-1)) std::printf("!");
    return double(reps) * double(nSpheres) * double(nLights) / elapsed;
}

std::string CpuName() {
    auto text = ReadFile("/proc/cpuinfo", 1 << 22);
    if (!text) return "unknown";
    size_t at = text->find("model name");
    if (at == std::string::npos) return "unknown";
    size_t colon = text->find(':', at), end = text->find('\n', at);
    return text->substr(colon + 2, end - colon - 2);
}

// Queries per second with `threads` threads over the points (interleaved), wall clock.
double ThreadedMqps(const Workload& w, const OccluderSet& set, int threads) {
    size_t total = 0;
    double t0 = WallSeconds();
    int reps = 3;
    std::vector<std::thread> pool;
    std::vector<size_t> counts(threads, 0);
    for (int t = 0; t < threads; ++t) {
        pool.emplace_back([&, t] {
            OccluderQuery q;
            std::vector<uint8_t> blocked(1024);
            for (int r = 0; r < reps; ++r) {
                for (size_t p = t; p < w.x.size(); p += threads) {
                    QueryOptions o;
                    o.selfShadow = SelfShadow::DoubleRadius;
                    o.object = w.object[p];
                    q.Reset(set, w.x[p], w.n[p], o);
                    if (blocked.size() < w.lights[p].size()) blocked.resize(w.lights[p].size());
                    q.Occluded(w.lights[p], blocked);
                    counts[t] += w.lights[p].size();
                }
            }
        });
    }
    for (auto& th : pool) th.join();
    for (size_t c : counts) total += c;
    return double(total) / (WallSeconds() - t0) * 1e-6;
}

int Main(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "occlusion_bench: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--json") {
            o.json = next();
        } else if (a == "--mesh") {
            o.mesh = next();
        } else if (a == "--counts") {
            o.counts.clear();
            std::string list = next();
            for (size_t at = 0; at < list.size();) {
                size_t comma = list.find(',', at);
                o.counts.push_back(std::stoul(list.substr(at, comma - at)));
                at = comma == std::string::npos ? list.size() : comma + 1;
            }
        } else if (a == "--lights") {
            o.lights = std::max(16, std::stoi(next()) / 16 * 16);
        } else if (a == "--points") {
            o.points = std::max(16, std::stoi(next()));
        } else if (a == "--seconds") {
            o.minSeconds = std::stod(next());
        } else if (a == "--workload") {
            o.workloads = {next()};
        } else if (a == "--no-threads") {
            o.threads = false;
        } else if (a == "--no-kernel") {
            o.kernel = false;
        } else {
            std::fprintf(stderr,
                         "usage: occlusion_bench [--counts 10,100,...] [--lights N] [--points N] "
                         "[--seconds S] [--workload area|vpl] [--mesh FILE] [--no-threads] "
                         "[--no-kernel] [--json FILE]\n");
            return 2;
        }
    }

    std::printf("# occlusion_bench: compiler %s, CPU %s, SIMD width %d, %u hardware threads\n",
                __VERSION__, CpuName().c_str(), kNativeWidth, std::thread::hardware_concurrency());
    std::printf("# object %s, %d shading points, %d area-light samples per point, %.2f s per row\n",
                o.mesh.empty() ? "torus knot (2880 triangles)" : o.mesh.c_str(), o.points, o.lights,
                o.minSeconds);
    std::string json = "{\n  \"simd_width\": " + std::to_string(kNativeWidth) + ",\n";

    // Kernel throughput.
    if (o.kernel) {
        std::printf(
            "\n## kernel (no culling, nothing blocked): sphere tests per second per core\n");
        std::printf("| spheres | lights | layout | G tests/s | GFLOP/s (10 per test) | of 228 |\n");
        std::printf("|---|---|---|---|---|---|\n");
        json += "  \"kernel\": [";
        bool firstK = true;
        for (size_t ns : {size_t(100), size_t(1000)}) {
            for (bool any : {false, true}) {
                double tps = KernelTestsPerSecond<kNativeWidth>(ns, 1024, any);
                const char* layout = any ? "1 light x W spheres" : "W lights x 1 sphere";
                std::printf("| %zu | 1024 | %s | %.2f | %.0f | %.0f%% |\n", ns, layout, tps * 1e-9,
                            tps * 1e-8, tps * 1e-8 / 228 * 100);
                char buf[256];
                std::snprintf(
                    buf, sizeof buf,
                    "%s\n    {\"spheres\": %zu, \"layout\": \"%s\", \"gtests_per_s\": %.3f}",
                    firstK ? "" : ",", ns, any ? "any" : "batch", tps * 1e-9);
                json += buf;
                firstK = false;
            }
        }
        json += "\n  ],\n";
    }

    TriangleMesh object = MakeObject(o);
    std::vector<const TriangleMesh*> meshes = {&object};
    auto scene = ExactScene::Build(meshes, BuildQuality::High);
    if (!scene) {
        std::fprintf(stderr, "occlusion_bench: %s\n", scene.error().Message().c_str());
        return 1;
    }
    std::vector<Row> rows;
    bool ok = true;
    for (const std::string& wname : o.workloads) {
        Workload w = wname == "vpl" ? VplWorkload(o, object) : AreaWorkload(o);
        std::printf("\n## workload %s: %zu queries per pass\n", w.name.c_str(), w.Queries());
        std::vector<uint8_t> exact;
        Row e1 = RunEmbree(w, *scene, false, o.minSeconds, &exact);
        Row e16 = RunEmbree(w, *scene, true, o.minSeconds, nullptr);
        std::printf(
            "Embree rtcOccluded1 %.2f M rays/s, rtcOccluded16 (OccludedBatch) %.2f M "
            "rays/s, blocked %.3f\n",
            e1.mqps, e16.mqps, e1.blocked);
        rows.push_back(e1);
        rows.push_back(e16);
        std::printf(
            "| spheres | linear Mq/s | tree Mq/s | auto Mq/s | tree/linear | auto/embree1 | tests "
            "per query (linear, tree) | blocked | agrees with exact |\n");
        std::printf("|---|---|---|---|---|---|---|---|---|\n");
        for (size_t ns : o.counts) {
            auto set = OccluderSet::Create(MakeSpheres(object, ns, o.mesh.empty()));
            if (!set) {
                std::fprintf(stderr, "occlusion_bench: %s\n", set.error().Message().c_str());
                return 1;
            }
            std::vector<uint8_t> answers;
            Row lin = RunSpheres(w, *set, OccluderSearch::Linear, o.minSeconds, &answers, false);
            Row tree = RunSpheres(w, *set, OccluderSearch::Tree, o.minSeconds, &answers, true);
            Row autoRow = RunSpheres(w, *set, OccluderSearch::Auto, o.minSeconds, &answers, true);
            size_t agree = 0;
            for (size_t i = 0; i < answers.size(); ++i) agree += answers[i] == exact[i];
            lin.agreement = tree.agreement = autoRow.agreement =
                double(agree) / double(answers.size());
            if (tree.mismatches != 0 || autoRow.mismatches != 0) ok = false;
            std::printf(
                "| %zu | %.1f | %.1f | %.1f | %.2f | %.1fx | %.1f, %.1f | %.3f | %.3f |%s\n", ns,
                lin.mqps, tree.mqps, autoRow.mqps, tree.mqps / lin.mqps, autoRow.mqps / e1.mqps,
                lin.testsPerQuery, tree.testsPerQuery, lin.blocked, lin.agreement,
                tree.mismatches || autoRow.mismatches ? " DIFFERS FROM LINEAR" : "");
            std::fflush(stdout);
            rows.push_back(lin);
            rows.push_back(tree);
            rows.push_back(autoRow);
        }
        if (o.threads && w.name == "area") {
            std::printf("\nthreads (wall clock, Auto search): ");
            for (size_t ns : {size_t(100), size_t(1000)}) {
                auto set = OccluderSet::Create(MakeSpheres(object, ns, o.mesh.empty()));
                double m1 = ThreadedMqps(w, *set, 1), m2 = ThreadedMqps(w, *set, 2);
                std::printf("%zu spheres: 1 thread %.1f, 2 threads %.1f Mq/s (%.2fx); ", ns, m1, m2,
                            m2 / m1);
                char buf[200];
                std::snprintf(buf, sizeof buf,
                              "  \"threads_%zu\": {\"one\": %.3f, \"two\": %.3f},\n", ns, m1, m2);
                json += buf;
            }
            std::printf("\n");
        }
    }
    json += "  \"rows\": [";
    for (size_t i = 0; i < rows.size(); ++i) {
        const Row& r = rows[i];
        char buf[400];
        std::snprintf(buf, sizeof buf,
                      "%s\n    {\"workload\": \"%s\", \"method\": \"%s\", \"spheres\": %zu, "
                      "\"mqps\": %.3f, \"tests_per_query\": %.2f, \"blocked\": %.4f, "
                      "\"agreement\": %.4f, \"mismatches\": %zu}",
                      i ? "," : "", r.workload.c_str(), r.method.c_str(), r.spheres, r.mqps,
                      r.testsPerQuery, r.blocked, r.agreement, r.mismatches);
        json += buf;
    }
    json += "\n  ]\n}\n";
    if (!o.json.empty()) {
        Status st = WriteFileAtomic(o.json, json);
        if (!st) {
            std::fprintf(stderr, "occlusion_bench: %s\n", st.error().Message().c_str());
            return 1;
        }
    }
    if (!ok) {
        std::fprintf(stderr, "occlusion_bench: Tree answers differ from Linear\n");
        return 1;
    }
    return 0;
}

}  // namespace
}  // namespace sphocc

int main(int argc, char** argv) { return sphocc::Main(argc, argv); }
