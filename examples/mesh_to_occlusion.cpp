// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The embedding API from mesh arrays to sphere sets to occlusion queries (docs/api.md): a
// program's own vertex and index arrays, viewed without a copy; sphere sets of three counts from
// one merge tree, their GSSA ratio and line Jaccard; a batch of occluder queries.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <math/vec.h>  // the program's own header of that name (examples/consumer_include)
#include <string>
#include <vector>

#include <sphocc/api/sphocc.h>
#include <sphocc/core/log.h>

namespace {

// The program's mesh: a closed UV sphere of radius 1 as interleaved records (position and a
// colour it keeps for itself) and 32-bit indices.
struct Vertex {
    consumer::Vec3 position;
    float rgb[3];
};

void MakeBall(std::vector<Vertex>* vertices, std::vector<uint32_t>* indices) {
    const uint32_t stacks = 16, slices = 32;
    const float pi = 3.14159265f;
    auto add = [&](float theta, float phi) {
        vertices->push_back(
            {{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)},
             {1, 1, 1}});
    };
    add(0, 0);  // vertex 0: the north pole; then rings 1 .. stacks - 1; last: the south pole
    for (uint32_t i = 1; i < stacks; ++i) {
        for (uint32_t j = 0; j < slices; ++j)
            add(pi * float(i) / stacks, 2 * pi * float(j) / slices);
    }
    add(pi, 0);
    const uint32_t south = uint32_t(vertices->size() - 1);
    auto ring = [&](uint32_t i, uint32_t j) { return 1 + (i - 1) * slices + j % slices; };
    for (uint32_t j = 0; j < slices; ++j) {
        indices->insert(indices->end(), {0, ring(1, j), ring(1, j + 1)});
        indices->insert(indices->end(), {south, ring(stacks - 1, j + 1), ring(stacks - 1, j)});
        for (uint32_t i = 1; i + 1 < stacks; ++i) {
            uint32_t a = ring(i, j), b = ring(i, j + 1), c = ring(i + 1, j), d = ring(i + 1, j + 1);
            indices->insert(indices->end(), {a, c, b, b, c, d});
        }
    }
}

int Fail(const sphocc::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.Message().c_str());
    return 1;
}

}  // namespace

int main() {
    namespace api = sphocc::api;
    // Library warnings (an open mesh, fewer spheres than asked for) into the program's own log.
    int warnings = 0;
    sphocc::SetLogSink([&](sphocc::LogLevel, const char* message) {
        ++warnings;
        std::printf("[sphocc] %s\n", message);
    });

    std::vector<Vertex> vertices;
    std::vector<uint32_t> indices;
    MakeBall(&vertices, &indices);
    api::MeshView mesh;
    mesh.vertices = {&vertices[0].position.x, vertices.size(), sizeof(Vertex)};  // strided
    mesh.triangles = {indices.data(), indices.size() / 3, 0};                    // packed

    // One merge tree; sets of 50, 10 and 1 spheres cut from it.
    auto sets = api::SphereSets::Generate(mesh, {.seed = 1, .threads = 0});
    if (!sets) return Fail(sets.error());
    for (size_t n : {50, 10, 1}) {
        std::vector<sphocc::Sphere> spheres = sets->Spheres(n);
        auto q =
            api::MeasureGssa(mesh, {&spheres[0].centre.x, spheres.size(), 0}, {.lines = 20000});
        if (!q) return Fail(q.error());
        std::printf("%2zu spheres: GSSA ratio %.3f, line Jaccard %.3f\n", spheres.size(), q->ratio,
                    q->jaccard);
        if (!(q->ratio > 0.7 && q->ratio < 1.3 && q->jaccard > 0.7)) return 1;
    }

    // Occluder queries: points on a ring around the ball, lights on the opposite side, results
    // one byte per (point, light).
    std::vector<sphocc::Sphere> spheres = sets->Spheres(10);
    auto occluders = api::Occluders::Create({&spheres[0].centre.x, spheres.size(), 0});
    if (!occluders) return Fail(occluders.error());
    std::vector<float> points, lights;
    for (int i = 0; i < 8; ++i) {
        float a = 6.2831853f * float(i) / 8;
        points.insert(points.end(), {3 * std::cos(a), 3 * std::sin(a), 0});
        lights.insert(lights.end(), {-3 * std::cos(a), -3 * std::sin(a), 0.0f});  // opposite
    }
    lights.insert(lights.end(), {0, 0, 5});  // above: seen from every point past the ball
    const size_t nPoints = points.size() / 3, nLights = lights.size() / 3;
    std::vector<uint8_t> blocked(nPoints * nLights);
    sphocc::Status st = occluders->Occluded({points.data(), nPoints, 0}, {},
                                            {lights.data(), nLights, 0}, blocked, {.threads = 2});
    if (!st) return Fail(st.error());
    int opposite = 0, above = 0;
    for (size_t p = 0; p < nPoints; ++p) {
        opposite += blocked[p * nLights + p];         // through the ball's centre
        above += blocked[p * nLights + nLights - 1];  // over the ball
    }
    std::printf("%zu points x %zu lights: %d of %zu opposite lights blocked, %d of %zu above\n",
                nPoints, nLights, opposite, nPoints, above, nPoints);

    // Errors come back the same way: a NaN point.
    points[0] = std::nanf("");
    st = occluders->Occluded({points.data(), nPoints, 0}, {}, {lights.data(), nLights, 0}, blocked);
    std::printf("a NaN point: %s\n", st ? "accepted" : st.error().Message().c_str());
    return (opposite == int(nPoints) && above == 0 && !st && warnings == 0) ? 0 : 1;
}
