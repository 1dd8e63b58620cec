// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// TriangleMesh geometry helpers, validation and transforms.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <sphocc/mesh/triangle_mesh.h>

namespace sphocc {

Bounds3f TriangleMesh::Bounds() const {
    Bounds3f b;
    for (const auto& p : positions) b.Extend(p);
    return b;
}

Vec3f TriangleMesh::GeometricNormal(size_t i) const {
    const auto& t = triangles[i];
    const Vec3f& a = positions[t[0]];
    return Cross(positions[t[1]] - a, positions[t[2]] - a);
}

double TriangleMesh::TriangleArea(size_t i) const {
    const auto& t = triangles[i];
    Vec3d a(positions[t[0]]), b(positions[t[1]]), c(positions[t[2]]);
    return 0.5 * Length(Cross(b - a, c - a));
}

double TriangleMesh::Area() const {
    double sum = 0;
    for (size_t i = 0; i < triangles.size(); ++i) sum += TriangleArea(i);
    return sum;
}

void TriangleMesh::Append(const TriangleMesh& other) {
    uint32_t base = static_cast<uint32_t>(positions.size());
    positions.insert(positions.end(), other.positions.begin(), other.positions.end());
    for (const auto& t : other.triangles)
        triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

Status ValidateMesh(TriangleMesh& mesh, const std::string& where, size_t* nDropped,
                    std::vector<uint32_t>* keptIndices) {
    // Coordinates: reject non-finite and absurd magnitudes (squares must stay finite in float).
    constexpr float kMaxCoord = float(kMaxMeshCoordinate);
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        const Vec3f& p = mesh.positions[i];
        if (!IsFinite(p)) {
            return MakeError(where, "vertex " + std::to_string(i) + " has a non-finite coordinate");
        }
        if (std::fabs(p.x) > kMaxCoord || std::fabs(p.y) > kMaxCoord ||
            std::fabs(p.z) > kMaxCoord) {
            return MakeError(where, "vertex " + std::to_string(i) +
                                        " has a coordinate beyond +-1e12, the supported range");
        }
    }
    if (mesh.triangles.size() > kMaxMeshTriangles) {
        return MakeError(where, std::to_string(mesh.triangles.size()) +
                                    " triangles exceed the limit of " +
                                    std::to_string(kMaxMeshTriangles));
    }
    size_t n = mesh.positions.size();
    size_t kept = 0;
    if (keptIndices) keptIndices->clear();
    for (size_t i = 0; i < mesh.triangles.size(); ++i) {
        const auto& t = mesh.triangles[i];
        if (t[0] >= n || t[1] >= n || t[2] >= n) {
            return MakeError(where, "triangle " + std::to_string(i) +
                                        " has a vertex index out of range (" + std::to_string(n) +
                                        " vertices)");
        }
        // Zero area exactly, whatever the mesh's size: the edge vectors' cross product in double
        // (products of floats are exact there; in float its square underflowed for triangles
        // smaller than about 1e-10).
        const Vec3d a(mesh.positions[t[0]]);
        const Vec3d cross = Cross(Vec3d(mesh.positions[t[1]]) - a, Vec3d(mesh.positions[t[2]]) - a);
        bool degenerate = t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ||
                          (cross.x == 0.0 && cross.y == 0.0 && cross.z == 0.0);
        if (degenerate) continue;
        if (keptIndices) keptIndices->push_back(uint32_t(i));
        mesh.triangles[kept++] = t;
    }
    size_t dropped = mesh.triangles.size() - kept;
    mesh.triangles.resize(kept);
    if (nDropped) *nDropped = dropped;
    if (mesh.triangles.empty()) {
        return MakeError(
            where, dropped ? "mesh has no triangles with non-zero area" : "mesh has no triangles");
    }
    Bounds3<double> box;
    for (const auto& t : mesh.triangles) {
        for (uint32_t v : t) box.Extend(Vec3d(mesh.positions[v]));
    }
    if (const double size = Length(box.Diagonal()); size < kMinMeshSize) {
        char buf[160];
        std::snprintf(buf, sizeof(buf),
                      "mesh is %.3g across (its bounding box's diagonal), below %.0e, the smallest "
                      "supported size",
                      size, kMinMeshSize);
        return MakeError(where, buf);
    }
    return {};
}

namespace {

// Rotates about x, then y, then z (right-handed, counter-clockwise looking down the axis).
Vec3d RotateXyz(Vec3d q, const Vec3f& deg) {
    const double d2r = kPiD / 180.0;
    const double ax = deg.x * d2r, ay = deg.y * d2r, az = deg.z * d2r;
    q = {q.x, std::cos(ax) * q.y - std::sin(ax) * q.z, std::sin(ax) * q.y + std::cos(ax) * q.z};
    q = {std::cos(ay) * q.x + std::sin(ay) * q.z, q.y, -std::sin(ay) * q.x + std::cos(ay) * q.z};
    q = {std::cos(az) * q.x - std::sin(az) * q.y, std::sin(az) * q.x + std::cos(az) * q.y, q.z};
    return q;
}

}  // namespace

Vec3f Transform::Apply(const Vec3f& p) const {
    return Vec3f(RotateXyz(Vec3d(p * scale), rotateDeg)) + translate;
}

std::array<double, 12> Transform::RowMajor() const {
    std::array<double, 12> m{};
    for (int c = 0; c < 3; ++c) {
        Vec3d axis(0.0);
        axis[c] = double(scale[c]);
        const Vec3d col = RotateXyz(axis, rotateDeg);
        for (int r = 0; r < 3; ++r) m[size_t(4 * r + c)] = col[r];
    }
    for (int r = 0; r < 3; ++r) m[size_t(4 * r + 3)] = double(translate[r]);
    return m;
}

bool IsPlanarMesh(const TriangleMesh& mesh) {
    Vec3d normal(0.0), origin(0.0), lo(mesh.positions[0]), hi(mesh.positions[0]);
    for (const auto& t : mesh.triangles) {
        const Vec3d a(mesh.positions[t[0]]), b(mesh.positions[t[1]]), c(mesh.positions[t[2]]);
        const Vec3d n = Cross(b - a, c - a);
        if (Length(n) > Length(normal)) {
            normal = n;
            origin = a;
        }
    }
    for (const Vec3f& p : mesh.positions) {
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], double(p[k]));
            hi[k] = std::max(hi[k], double(p[k]));
        }
    }
    const Vec3d unit = Normalize(normal);
    const double tolerance = 1e-6 * Length(hi - lo);
    return std::all_of(mesh.positions.begin(), mesh.positions.end(), [&](const Vec3f& p) {
        return std::abs(Dot(Vec3d(p) - origin, unit)) <= tolerance;
    });
}

double SignedVolume(const TriangleMesh& mesh) {
    double v = 0;
    for (const auto& t : mesh.triangles) {
        const Vec3d a(mesh.positions[t[0]]), b(mesh.positions[t[1]]), c(mesh.positions[t[2]]);
        v += Dot(a, Cross(b, c)) / 6.0;
    }
    return v;
}

void ApplyTransform(TriangleMesh& mesh, const Transform& t) {
    for (auto& p : mesh.positions) p = t.Apply(p);
    // A mirroring scale flips every triangle; keep the front side where it was.
    if (t.scale.x * t.scale.y * t.scale.z < 0) {
        for (auto& tri : mesh.triangles) std::swap(tri[1], tri[2]);
    }
}

}  // namespace sphocc
