// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Minimal use of the installed library: a built-in mesh and an exact visibility query.
#include <cstdio>

#include <sphocc/exact/exact_scene.h>
#include <sphocc/mesh/triangle_mesh.h>

int main() {
    using namespace sphocc;
    TriangleMesh knot = TorusKnot();
    const TriangleMesh* meshes[] = {&knot};
    auto scene = ExactScene::Build(meshes);
    if (!scene.ok()) {
        std::fprintf(stderr, "error: %s\n", scene.error().Message().c_str());
        return 1;
    }
    // A segment through the knot's tube at the curve's start point is blocked; one far above is
    // not.
    bool through = scene->Occluded({1.5f, 0.0f, 2.0f}, {0.0f, 0.0f, -4.0f}, 0.0f, 1.0f);
    bool above = scene->Occluded({0.0f, 0.0f, 3.0f}, {1.0f, 0.0f, 0.0f}, 0.0f, 1.0f);
    std::printf("triangles %zu, through the tube blocked %d, above blocked %d\n",
                knot.NumTriangles(), through, above);
    return (through && !above) ? 0 : 1;
}
