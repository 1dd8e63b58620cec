// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Built-in shapes: the paper's torus knot, the published Cornell box, quad, cube, UV sphere.
#include <cmath>

#include <sphocc/mesh/triangle_mesh.h>

namespace sphocc {
namespace {

void AddQuad(TriangleMesh& m, Vec3f a, Vec3f b, Vec3f c, Vec3f d) {
    // Corners in order; front side by the right-hand rule a -> b -> c.
    uint32_t base = static_cast<uint32_t>(m.positions.size());
    m.positions.insert(m.positions.end(), {a, b, c, d});
    m.triangles.push_back({base, base + 1, base + 2});
    m.triangles.push_back({base, base + 2, base + 3});
}

// A quad given by its corners, front facing `towards` (used to orient Cornell parts inward).
void AddQuadFacing(TriangleMesh& m, Vec3f a, Vec3f b, Vec3f c, Vec3f d, Vec3f towards) {
    Vec3f n = Cross(b - a, c - a);
    Vec3f centre = (a + b + c + d) * 0.25f;
    if (Dot(n, towards - centre) < 0) {
        AddQuad(m, a, d, c, b);
    } else {
        AddQuad(m, a, b, c, d);
    }
}

// A closed block from its four floor corners and height, sharing its 8 vertices, faces outward.
// The bottom is not in the published data (the blocks stand on the floor); it closes the blocks
// so that they are solids for sphere generation.
TriangleMesh Block(const Vec3f corners[4], float height) {
    TriangleMesh m;
    for (int i = 0; i < 4; ++i) m.positions.push_back(corners[i]);
    for (int i = 0; i < 4; ++i) m.positions.push_back({corners[i].x, height, corners[i].z});
    Vec3f centre(0.0f);
    for (const auto& p : m.positions) centre += p;
    centre = centre / 8.0f;
    auto quad = [&](uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
        Vec3f n = Cross(m.positions[b] - m.positions[a], m.positions[c] - m.positions[a]);
        Vec3f mid = (m.positions[a] + m.positions[b] + m.positions[c] + m.positions[d]) * 0.25f;
        if (Dot(n, mid - centre) < 0) std::swap(b, d);
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
    };
    quad(0, 1, 2, 3);
    quad(4, 5, 6, 7);
    for (uint32_t i = 0; i < 4; ++i) quad(i, (i + 1) % 4, 4 + (i + 1) % 4, 4 + i);
    return m;
}

}  // namespace

TriangleMesh TorusKnot(const TorusKnotParams& prm) {
    TriangleMesh m;
    m.name = "torus_knot";
    int ns = std::max(3, prm.segments), nt = std::max(3, prm.sides);
    auto curve = [&](double s) {
        double phi = 2.0 * kPiD * s;
        double rr = prm.majorRadius + prm.minorRadius * std::cos(prm.q * phi);
        return Vec3d(rr * std::cos(prm.p * phi), rr * std::sin(prm.p * phi),
                     prm.minorRadius * std::sin(prm.q * phi));
    };
    for (int i = 0; i < ns; ++i) {
        double s = double(i) / ns;
        double h = 1e-4;
        Vec3d c = curve(s);
        Vec3d tangent = Normalize(curve(s + h) - curve(s - h));
        // Frame: normal toward the curve's acceleration (Frenet), robust enough for torus knots.
        Vec3d acc = curve(s + h) + curve(s - h) - c * 2.0;
        Vec3d normal = Normalize(acc - tangent * Dot(acc, tangent));
        Vec3d binormal = Cross(tangent, normal);
        for (int j = 0; j < nt; ++j) {
            double a = 2.0 * kPiD * j / nt;
            Vec3d p = c + (normal * std::cos(a) + binormal * std::sin(a)) * double(prm.tubeRadius);
            m.positions.push_back(Vec3f(p));
        }
    }
    for (int i = 0; i < ns; ++i) {
        for (int j = 0; j < nt; ++j) {
            uint32_t a = i * nt + j, b = ((i + 1) % ns) * nt + j;
            uint32_t c = ((i + 1) % ns) * nt + (j + 1) % nt, d = i * nt + (j + 1) % nt;
            m.triangles.push_back({a, b, c});
            m.triangles.push_back({a, c, d});
        }
    }
    // Orient outward: the tube offset direction must agree with the normal.
    {
        const auto& t = m.triangles[0];
        Vec3f n = m.GeometricNormal(0);
        Vec3f centroid = (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0f;
        Vec3f axis = Vec3f(curve(0.5 / ns));
        if (Dot(n, centroid - axis) < 0) {
            for (auto& tri : m.triangles) std::swap(tri[1], tri[2]);
        }
    }
    return m;
}

CornellBox CornellBoxGeometry() {
    // The Cornell Program of Computer Graphics' published measurements (millimetres).
    CornellBox box;
    Vec3f inside(278.0f, 274.4f, 279.6f);
    AddQuadFacing(box.floor, {552.8f, 0, 0}, {0, 0, 0}, {0, 0, 559.2f}, {549.6f, 0, 559.2f},
                  inside);
    AddQuadFacing(box.ceiling, {556.0f, 548.8f, 0}, {556.0f, 548.8f, 559.2f}, {0, 548.8f, 559.2f},
                  {0, 548.8f, 0}, inside);
    AddQuadFacing(box.backWall, {549.6f, 0, 559.2f}, {0, 0, 559.2f}, {0, 548.8f, 559.2f},
                  {556.0f, 548.8f, 559.2f}, inside);
    AddQuadFacing(box.rightWall, {0, 0, 559.2f}, {0, 0, 0}, {0, 548.8f, 0}, {0, 548.8f, 559.2f},
                  inside);
    AddQuadFacing(box.leftWall, {552.8f, 0, 0}, {549.6f, 0, 559.2f}, {556.0f, 548.8f, 559.2f},
                  {556.0f, 548.8f, 0}, inside);
    // The light, slightly below the ceiling so it is not coplanar with it; front faces down.
    AddQuadFacing(box.light, {343.0f, 548.7f, 227.0f}, {343.0f, 548.7f, 332.0f},
                  {213.0f, 548.7f, 332.0f}, {213.0f, 548.7f, 227.0f}, {278.0f, 0.0f, 279.6f});
    const Vec3f shortCorners[4] = {
        {130.0f, 0, 65.0f}, {82.0f, 0, 225.0f}, {240.0f, 0, 272.0f}, {290.0f, 0, 114.0f}};
    box.shortBlock = Block(shortCorners, 165.0f);
    const Vec3f tallCorners[4] = {
        {423.0f, 0, 247.0f}, {265.0f, 0, 296.0f}, {314.0f, 0, 456.0f}, {472.0f, 0, 406.0f}};
    box.tallBlock = Block(tallCorners, 330.0f);
    box.floor.name = "floor";
    box.ceiling.name = "ceiling";
    box.backWall.name = "back_wall";
    box.leftWall.name = "left_wall";
    box.rightWall.name = "right_wall";
    box.shortBlock.name = "short_block";
    box.tallBlock.name = "tall_block";
    box.light.name = "light";
    return box;
}

TriangleMesh CornellBoxShell() {
    CornellBox b = CornellBoxGeometry();
    TriangleMesh m;
    m.name = "cornell_box";
    for (const TriangleMesh* part : {&b.floor, &b.ceiling, &b.backWall, &b.leftWall, &b.rightWall,
                                     &b.shortBlock, &b.tallBlock}) {
        m.Append(*part);
    }
    return m;
}

TriangleMesh Quad() {
    TriangleMesh m;
    m.name = "quad";
    AddQuad(m, {-0.5f, 0, -0.5f}, {-0.5f, 0, 0.5f}, {0.5f, 0, 0.5f}, {0.5f, 0, -0.5f});
    return m;
}

TriangleMesh Cube(int subdivisions) {
    TriangleMesh m;
    m.name = "cube";
    int n = std::max(1, subdivisions);
    // Each face: a grid on the plane axis = +-0.5, oriented outward.
    for (int axis = 0; axis < 3; ++axis) {
        for (int side = 0; side < 2; ++side) {
            float s = side ? 0.5f : -0.5f;
            int u = (axis + 1) % 3, v = (axis + 2) % 3;
            uint32_t base = static_cast<uint32_t>(m.positions.size());
            for (int i = 0; i <= n; ++i) {
                for (int j = 0; j <= n; ++j) {
                    Vec3f p;
                    p[axis] = s;
                    p[u] = -0.5f + float(i) / n;
                    p[v] = -0.5f + float(j) / n;
                    m.positions.push_back(p);
                }
            }
            for (int i = 0; i < n; ++i) {
                for (int j = 0; j < n; ++j) {
                    uint32_t a = base + i * (n + 1) + j, b = a + (n + 1), c = b + 1, d = a + 1;
                    // (u, v, axis) is right-handed: u x v = axis, so a->b->c faces +axis.
                    if (side) {
                        m.triangles.push_back({a, b, c});
                        m.triangles.push_back({a, c, d});
                    } else {
                        m.triangles.push_back({a, c, b});
                        m.triangles.push_back({a, d, c});
                    }
                }
            }
        }
    }
    return m;
}

TriangleMesh UvSphere(int stacks, int slices) {
    TriangleMesh m;
    m.name = "sphere";
    stacks = std::max(2, stacks);
    slices = std::max(3, slices);
    m.positions.push_back({0, 0, 1});  // north pole
    for (int i = 1; i < stacks; ++i) {
        double theta = kPiD * i / stacks;
        for (int j = 0; j < slices; ++j) {
            double phi = 2.0 * kPiD * j / slices;
            m.positions.push_back(Vec3f(Vec3d(std::sin(theta) * std::cos(phi),
                                              std::sin(theta) * std::sin(phi), std::cos(theta))));
        }
    }
    uint32_t south = static_cast<uint32_t>(m.positions.size());
    m.positions.push_back({0, 0, -1});
    auto ring = [&](int i, int j) { return uint32_t(1 + (i - 1) * slices + (j % slices)); };
    for (int j = 0; j < slices; ++j) m.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
    for (int i = 1; i < stacks - 1; ++i) {
        for (int j = 0; j < slices; ++j) {
            m.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
            m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
        }
    }
    for (int j = 0; j < slices; ++j) {
        m.triangles.push_back({south, ring(stacks - 1, j + 1), ring(stacks - 1, j)});
    }
    return m;
}

}  // namespace sphocc
