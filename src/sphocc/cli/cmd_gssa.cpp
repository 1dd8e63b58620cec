// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// `sphocc gssa`: how often isotropic random lines hit a mesh and a sphere set (paper 3.3.5).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>

#include <sphocc/cli/command.h>
#include <sphocc/cli/component_quality.h>
#include <sphocc/core/log.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/spheres/gssa.h>
#include <sphocc/spheres/sphere_file.h>

namespace sphocc::cli {
namespace {

struct GssaOptions {
    std::string mesh;
    std::string spheres;
    long long lines = 1000000;
    uint64_t seed = 1;
    bool json = false;
};

// The components taking the most line hits (every missed one among them), largest first.
void PrintComponents(const std::vector<ComponentQuality>& components) {
    constexpr size_t kShown = 20;
    std::vector<size_t> order(components.size());
    std::iota(order.begin(), order.end(), size_t(0));
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        return components[a].nLines > components[b].nLines;
    });
    size_t shown = 0;
    double largestLeft = 0;  // the share of the first component left out
    std::printf(
        "components            %zu (line share, miss rate, line Jaccard, spheres near it)\n",
        components.size());
    for (size_t c : order) {
        const ComponentQuality& q = components[c];
        if (shown >= kShown && !ComponentMissed(q)) {
            largestLeft = std::max(largestLeft, q.share);
            continue;
        }
        std::printf("  component %-9zu %.4f  %.4f  %.4f  %zu spheres, %zu triangles%s\n", c,
                    q.share, q.missRate, q.jaccard, q.nSpheres, q.triangles,
                    ComponentMissed(q) ? "  (missed)" : "");
        ++shown;
    }
    if (shown < components.size()) {
        std::printf("  (%zu more, each at most %.4f of the line hits)\n", components.size() - shown,
                    largestLeft);
    }
}

int Run(const GssaOptions& o) {
    if (o.lines < 1 || o.lines > 100'000'000) {
        return UsageError("--lines: expected 1 to 100000000, got " + std::to_string(o.lines));
    }
    auto mesh = LoadMesh(o.mesh);
    if (!mesh) return Fail(mesh.error());
    SphereFile set;
    if (!o.spheres.empty()) {
        auto f = ReadSphereFile(o.spheres);
        if (!f) return Fail(f.error());
        set = std::move(*f);
    }
    if (mesh->name.empty()) mesh->name = std::filesystem::path(o.mesh).filename().string();
    auto meter = GssaMeter::Build(*mesh, size_t(o.lines), o.seed, !o.spheres.empty());
    if (!meter) return Fail(meter.error());
    std::vector<ComponentQuality> components;
    nlohmann::json j = {{"mesh", o.mesh},
                        {"lines", o.lines},
                        {"seed", o.seed},
                        {"p_mesh", meter->MeshProbability()}};
    if (!o.spheres.empty()) {
        GssaResult r = meter->Measure(set.spheres);
        j["spheres_file"] = o.spheres;
        j["spheres"] = set.spheres.size();
        j["p_spheres"] = r.pSpheres;
        j["ratio"] = r.ratio;
        j["jaccard"] = r.jaccard;
        // Coverage gaps: the lines that hit the mesh and miss every sphere.
        j["miss_rate"] = r.nMesh > 0 ? double(r.nMesh - r.nBoth) / double(r.nMesh) : 0.0;
        j["lines_both"] = r.nBoth;
        components = meter->MeasureComponents(set.spheres);
        j["components"] = ComponentsJson(components);
    }
    WarnMissedComponents(mesh->name, components);
    if (o.json) {
        std::printf("%s\n", j.dump(2).c_str());
        return kExitOk;
    }
    std::printf("lines                 %lld (seed %llu)\n", o.lines, (unsigned long long)o.seed);
    std::printf("P(line hits mesh)     %.6f\n", j["p_mesh"].get<double>());
    if (!o.spheres.empty()) {
        std::printf("P(line hits spheres)  %.6f  (%zu spheres)\n", j["p_spheres"].get<double>(),
                    set.spheres.size());
        std::printf("GSSA ratio            %.4f\n", j["ratio"].get<double>());
        std::printf("line Jaccard          %.4f\n", j["jaccard"].get<double>());
        std::printf("miss rate             %.4f  (mesh lines missing every sphere)\n",
                    j["miss_rate"].get<double>());
        if (components.size() > 1) PrintComponents(components);
    }
    return kExitOk;
}

const CommandRegistrar registrar(
    31, "gssa", "Random-line hit probabilities of a mesh and a sphere set (GSSA ratio, Jaccard)",
    [](CLI::App& sub) {
        auto o = std::make_shared<GssaOptions>();
        sub.add_option("MESH", o->mesh, "Triangle mesh")->required();
        sub.add_option("SPHERES", o->spheres, "Sphere file (docs/sphere-format.md)");
        sub.add_option("--lines", o->lines, "Number of isotropic random lines")
            ->capture_default_str();
        sub.add_option("--seed", o->seed, "Seed of the lines")->capture_default_str();
        sub.add_flag("--json", o->json, "Print the results as JSON");
        return [o]() { return Run(*o); };
    });

}  // namespace
}  // namespace sphocc::cli
