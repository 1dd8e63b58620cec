// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Minimal use of the installed library: mesh -> sphere set -> occluder queries, each answer
// compared with the exact (Embree) answer for the same segment.
#include <cstdio>
#include <random>
#include <vector>

#include <sphocc/exact/exact_scene.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/occlusion/occluder_set.h>
#include <sphocc/spheres/generate.h>

int main() {
    using namespace sphocc;
    // The mesh: the built-in torus knot (2880 triangles), and its exact scene for reference.
    TriangleMesh knot = TorusKnot();
    const TriangleMesh* meshes[] = {&knot};
    auto exact = ExactScene::Build(meshes);
    if (!exact.ok()) {
        std::fprintf(stderr, "error: %s\n", exact.error().Message().c_str());
        return 1;
    }
    // The spheres (paper section 3): generate the merge tree once, cut 100 spheres from it.
    auto generated = GenerateSpheres(knot, SphereGenParams{});
    if (!generated.ok()) {
        std::fprintf(stderr, "error: %s\n", generated.error().Message().c_str());
        return 1;
    }
    std::vector<Sphere> spheres = generated->Spheres(100);
    auto occluders = OccluderSet::Create(spheres);
    if (!occluders.ok()) {
        std::fprintf(stderr, "error: %s\n", occluders.error().Message().c_str());
        return 1;
    }
    // The occluder test (paper section 2): one query per shading point x, then any number of
    // lights y. A zero normal turns the tangent-plane rejection off (x lies on no surface here).
    auto blocked = [&](Vec3f x, Vec3f y) {
        return OccluderQuery(*occluders, x, Vec3f{0.0f, 0.0f, 0.0f}).Occluded(y);
    };
    auto blockedExactly = [&](Vec3f x, Vec3f y) { return exact->Occluded(x, y - x, 0.0f, 1.0f); };
    // Through the tube at the curve's start point: blocked; far above the knot: free.
    Vec3f through[2] = {{1.5f, 0.0f, 2.0f}, {1.5f, 0.0f, -2.0f}};
    Vec3f above[2] = {{0.0f, 0.0f, 3.0f}, {1.0f, 0.0f, 3.0f}};
    bool ok = blocked(through[0], through[1]) && !blocked(above[0], above[1]) &&
              blockedExactly(through[0], through[1]) && !blockedExactly(above[0], above[1]);
    // Random segments across the knot's box: how often the spheres give the exact answer.
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> coord(-2.0f, 2.0f);
    auto point = [&] { return Vec3f{coord(rng), coord(rng), coord(rng)}; };
    int n = 2000, agree = 0, hits = 0;
    for (int i = 0; i < n; ++i) {
        Vec3f x = point(), y = point();
        bool exactAnswer = blockedExactly(x, y);
        agree += blocked(x, y) == exactAnswer;
        hits += exactAnswer;
    }
    std::printf(
        "%zu triangles -> %zu spheres; %d random segments, %d blocked by the mesh, "
        "%d answers the same (%.1f%%)\n",
        knot.NumTriangles(), spheres.size(), n, hits, agree, 100.0 * agree / n);
    return (ok && agree >= 0.9 * n) ? 0 : 1;
}
