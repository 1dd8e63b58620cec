// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
#include <algorithm>
#include <cmath>
#include <numeric>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <sphocc/visibility/supporting_planes.h>

namespace sphocc {

namespace {

// A median-split tree over the mesh's vertices: leaves of at most kLeaf vertices, each node with
// its box, so that a plane test skips the subtrees whose box lies behind the plane.
class VertexTree {
  public:
    explicit VertexTree(std::span<const Vec3f> points) : points_(points.begin(), points.end()) {
        std::vector<uint32_t> order(points.size());
        std::iota(order.begin(), order.end(), 0u);
        nodes_.reserve(2 * points.size() / kLeaf + 2);
        BuildNode(order, 0, uint32_t(order.size()));
        // The points in leaf order, so that a leaf's points are contiguous.
        std::vector<Vec3f> sorted(order.size());
        for (size_t i = 0; i < order.size(); ++i) sorted[i] = points[order[i]];
        points_ = std::move(sorted);
    }

    // Whether some point p has Dot(n, p) > limit.
    bool AnyAbove(const Vec3f& n, float limit) const {
        uint32_t stack[64];
        int top = 0;
        stack[top++] = 0;
        const Vec3f an(std::abs(n.x), std::abs(n.y), std::abs(n.z));
        while (top > 0) {
            const Node& node = nodes_[stack[--top]];
            if (Support(node, n, an) <= limit) continue;
            if (node.left == kNone) {
                for (uint32_t i = node.first; i < node.first + node.count; ++i) {
                    if (Dot(n, points_[i]) > limit) return true;
                }
                continue;
            }
            // The child reaching farther in front first: a point above the plane, if any, is
            // found sooner.
            const float sl = Support(nodes_[node.left], n, an);
            const float sr = Support(nodes_[node.right], n, an);
            if (top + 2 > 64) return true;  // cannot happen for a median split; conservative
            if (sl > sr) {
                stack[top++] = node.right;
                stack[top++] = node.left;
            } else {
                stack[top++] = node.left;
                stack[top++] = node.right;
            }
        }
        return false;
    }

  private:
    static constexpr uint32_t kLeaf = 16;
    static constexpr uint32_t kNone = 0xffffffffu;
    struct Node {
        Vec3f centre, half;
        uint32_t first = 0, count = 0;
        uint32_t left = kNone, right = kNone;
    };
    // The largest Dot(n, p) over the node's box, rounded up by a relative 1e-6 (so that a box
    // whose points lie exactly at the limit is still entered).
    static float Support(const Node& node, const Vec3f& n, const Vec3f& an) {
        const float s = Dot(n, node.centre) + Dot(an, node.half);
        return s + 1e-6f * (std::abs(Dot(an, node.centre)) + Dot(an, node.half));
    }

    uint32_t BuildNode(std::vector<uint32_t>& order, uint32_t first, uint32_t count) {
        Bounds3f box;
        for (uint32_t i = first; i < first + count; ++i) box.Extend(points_[order[i]]);
        const uint32_t id = uint32_t(nodes_.size());
        nodes_.push_back({box.Centre(), box.Diagonal() * 0.5f, first, count});
        if (count <= kLeaf) return id;
        const Vec3f ext = box.Diagonal();
        const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
        const uint32_t mid = first + count / 2;
        std::nth_element(order.begin() + first, order.begin() + mid, order.begin() + first + count,
                         [&](uint32_t a, uint32_t b) {
                             const float pa = points_[a][axis], pb = points_[b][axis];
                             return pa < pb || (pa == pb && a < b);
                         });
        const uint32_t left = BuildNode(order, first, mid - first);
        const uint32_t right = BuildNode(order, mid, first + count - mid);
        nodes_[id].left = left;
        nodes_[id].right = right;
        return id;
    }

    std::vector<Vec3f> points_;
    std::vector<Node> nodes_;
};

// How far a vertex may stand in front of its plane and still count as on it: 1e-6 of the
// mesh's extent plus its largest coordinate.
float Tolerance(const TriangleMesh& mesh) {
    const Bounds3f box = mesh.Bounds();
    float maxAbs = 0;
    for (int a = 0; a < 3; ++a) {
        maxAbs = std::max({maxAbs, std::abs(box.lower[a]), std::abs(box.upper[a])});
    }
    return 1e-6f * (Length(box.Diagonal()) + maxAbs);
}

}  // namespace

SupportingPlanes SupportingPlanes::Build(const TriangleMesh& mesh) {
    SupportingPlanes sp;
    sp.planes_.resize(mesh.triangles.size());
    if (mesh.positions.empty() || mesh.triangles.empty()) return sp;
    const float tol = Tolerance(mesh);
    sp.margin_ = 3.0f * tol;
    // The extreme vertices in 26 directions (the faces, edges and corners of a cube): most
    // planes that do not support the mesh have one of them in front, found without the tree.
    std::vector<Vec3f> extremes;
    for (int k = 0; k < 27; ++k) {
        const Vec3f dir(float(k % 3) - 1.0f, float(k / 3 % 3) - 1.0f, float(k / 9) - 1.0f);
        if (k == 13) continue;  // (0, 0, 0)
        size_t best = 0;
        for (size_t v = 1; v < mesh.positions.size(); ++v) {
            if (Dot(dir, mesh.positions[v]) > Dot(dir, mesh.positions[best])) best = v;
        }
        extremes.push_back(mesh.positions[best]);
    }
    // Pass 1: each triangle's plane against the extreme vertices; pass 2: the planes that
    // passed, against every vertex through the tree (built only when some plane passed).
    std::vector<uint8_t> candidate(mesh.triangles.size(), 0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.triangles.size(), 256),
                      [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t t = r.begin(); t < r.end(); ++t) {
                              const Vec3f g = mesh.GeometricNormal(t);
                              const float len = Length(g);
                              if (!(len > 0) || !std::isfinite(len)) continue;
                              const Vec3f n = g / len;
                              const auto& tri = mesh.triangles[t];
                              float d = Dot(n, mesh.positions[tri[0]]);
                              d = std::max(d, Dot(n, mesh.positions[tri[1]]));
                              d = std::max(d, Dot(n, mesh.positions[tri[2]]));
                              sp.planes_[t] = {n, d};
                              candidate[t] =
                                  std::none_of(extremes.begin(), extremes.end(),
                                               [&](const Vec3f& e) { return Dot(n, e) > d + tol; });
                          }
                      });
    if (std::find(candidate.begin(), candidate.end(), uint8_t(1)) != candidate.end()) {
        const VertexTree tree(mesh.positions);
        tbb::parallel_for(
            tbb::blocked_range<size_t>(0, mesh.triangles.size(), 256),
            [&](const tbb::blocked_range<size_t>& r) {
                for (size_t t = r.begin(); t < r.end(); ++t) {
                    if (candidate[t] && tree.AnyAbove(sp.planes_[t].n, sp.planes_[t].d + tol)) {
                        candidate[t] = 0;
                    }
                }
            });
    }
    for (size_t t = 0; t < candidate.size(); ++t) {
        if (!candidate[t]) sp.planes_[t] = Plane{};
    }
    for (const Plane& p : sp.planes_) sp.supporting_ += p.n != Vec3f(0.0f);
    return sp;
}

SupportingPlanes SupportingPlanes::Moved(const SupportingPlanes& base,
                                         const std::array<double, 12>& m, double scale,
                                         const TriangleMesh& moved) {
    SupportingPlanes sp;
    sp.planes_.resize(base.planes_.size());
    sp.supporting_ = base.supporting_;
    const double s = scale > 0 ? scale : 1.0;
    sp.margin_ = float(s * double(base.margin_)) +
                 (moved.positions.empty() ? 0.0f : 3.0f * Tolerance(moved));
    const Vec3d t(m[3], m[7], m[11]);
    for (size_t i = 0; i < base.planes_.size(); ++i) {
        const Plane& p = base.planes_[i];
        if (p.n == Vec3f(0.0f)) continue;
        const Vec3d n(p.n);
        // Q n = (s Q) n / s; normalised again against the matrix's rounding.
        Vec3d q(m[0] * n.x + m[1] * n.y + m[2] * n.z, m[4] * n.x + m[5] * n.y + m[6] * n.z,
                m[8] * n.x + m[9] * n.y + m[10] * n.z);
        q = q / Length(q);
        sp.planes_[i] = {Vec3f(q), float(s * double(p.d) + Dot(q, t))};
    }
    return sp;
}

size_t SupportingPlanes::Clear(uint32_t prim, const Vec3f& org, std::span<const Vec3f> lights,
                               std::span<uint8_t> clear, uint8_t mark) const {
    if (prim >= planes_.size()) return 0;
    const Plane& p = planes_[prim];
    if (p.n == Vec3f(0.0f)) return 0;
    const float limit = p.d + margin_;
    if (!(Dot(p.n, org) > limit)) return 0;
    size_t marked = 0;
    for (size_t j = 0; j < lights.size(); ++j) {
        // Within the dot product's rounding (1e-6 of the light's coordinates) of the margin is
        // not in front. NaN: not in front.
        const Vec3f& y = lights[j];
        const float round = 1e-6f * (std::abs(y.x) + std::abs(y.y) + std::abs(y.z));
        const bool front = Dot(p.n, y) > limit + round;
        if (clear[j] == 0 && front) {
            clear[j] = mark;
            ++marked;
        }
    }
    return marked;
}

}  // namespace sphocc
