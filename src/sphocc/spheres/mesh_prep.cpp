// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Orientation, hole capping and the triangle BVH used by the sphere filters (paper 3.1 and
// docs/paper_map.md#sphere-filters).
#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <numeric>
#include <unordered_map>

#include <sphocc/spheres/mesh_prep.h>

namespace sphocc {
namespace {

struct EdgeUse {
    uint64_t key;  // (min vertex << 32) | max vertex
    uint32_t tri;
    bool forward;  // the triangle walks the edge from min to max
};

std::vector<EdgeUse> SortedEdges(const TriangleMesh& mesh) {
    std::vector<EdgeUse> edges;
    edges.reserve(mesh.triangles.size() * 3);
    for (uint32_t t = 0; t < mesh.triangles.size(); ++t) {
        const auto& tri = mesh.triangles[t];
        for (int k = 0; k < 3; ++k) {
            uint32_t u = tri[k], v = tri[(k + 1) % 3];
            uint32_t lo = std::min(u, v), hi = std::max(u, v);
            edges.push_back({(uint64_t(lo) << 32) | hi, t, u == lo});
        }
    }
    std::sort(edges.begin(), edges.end(), [](const EdgeUse& a, const EdgeUse& b) {
        return a.key < b.key || (a.key == b.key && a.tri < b.tri);
    });
    return edges;
}

Vec3d ToD(const Vec3f& v) { return Vec3d(v); }

// remap[v] = the first vertex (in sorted order) at v's exact position; *nWelded counts the others.
std::vector<uint32_t> WeldIdenticalPositions(const TriangleMesh& mesh, size_t* nWelded) {
    std::vector<uint32_t> order(mesh.positions.size());
    std::iota(order.begin(), order.end(), 0u);
    auto less = [&](uint32_t a, uint32_t b) {
        const Vec3f &p = mesh.positions[a], &q = mesh.positions[b];
        if (p.x != q.x) return p.x < q.x;
        if (p.y != q.y) return p.y < q.y;
        if (p.z != q.z) return p.z < q.z;
        return a < b;
    };
    std::sort(order.begin(), order.end(), less);
    std::vector<uint32_t> remap(mesh.positions.size());
    for (size_t i = 0; i < order.size(); ++i) {
        bool same = i > 0 && mesh.positions[order[i]] == mesh.positions[order[i - 1]];
        remap[order[i]] = same ? remap[order[i - 1]] : order[i];
        if (same) ++*nWelded;
    }
    return remap;
}

}  // namespace

MeshComponents FindComponents(const TriangleMesh& mesh) {
    size_t nWelded = 0;
    std::vector<uint32_t> remap = WeldIdenticalPositions(mesh, &nWelded);
    // Union-find over the welded vertices, joined along every triangle.
    std::vector<uint32_t> parent(mesh.positions.size());
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](uint32_t v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
    };
    for (const auto& t : mesh.triangles) {
        uint32_t a = find(remap[t[0]]);
        for (int k = 1; k < 3; ++k) {
            uint32_t b = find(remap[t[k]]);
            if (a != b) parent[std::max(a, b)] = std::min(a, b);
            a = std::min(a, b);
        }
    }
    MeshComponents c;
    c.ofTriangle.resize(mesh.triangles.size());
    std::unordered_map<uint32_t, uint32_t> number;  // root -> component, by first triangle
    for (size_t i = 0; i < mesh.triangles.size(); ++i) {
        const auto& t = mesh.triangles[i];
        auto [it, added] = number.emplace(find(remap[t[0]]), uint32_t(c.count));
        if (added) {
            ++c.count;
            c.triangles.push_back(0);
            c.bounds.emplace_back();
        }
        uint32_t id = it->second;
        c.ofTriangle[i] = id;
        c.triangles[id]++;
        for (uint32_t v : t) c.bounds[id].Extend(mesh.positions[v]);
    }
    return c;
}

TriangleMesh OrientOutward(const TriangleMesh& input, OrientationReport* report) {
    OrientationReport rep;
    TriangleMesh mesh = input;
    // Weld identical positions (STL-like input repeats them per triangle).
    {
        std::vector<uint32_t> remap = WeldIdenticalPositions(mesh, &rep.nWelded);
        for (auto& t : mesh.triangles) {
            for (auto& v : t) v = remap[v];
        }
    }

    // Triangle adjacency across manifold edges: neighbour and whether the two windings agree.
    std::vector<EdgeUse> edges = SortedEdges(mesh);
    size_t nTri = mesh.triangles.size();
    struct Link {
        uint32_t other;
        bool sameDirection;  // both walk the edge the same way: windings disagree
    };
    std::vector<std::array<Link, 3>> links(nTri);
    std::vector<uint8_t> nLinks(nTri, 0);
    for (size_t i = 0; i < edges.size();) {
        size_t j = i;
        while (j < edges.size() && edges[j].key == edges[i].key) ++j;
        size_t uses = j - i;
        if (uses == 1) rep.nBoundaryEdges++;
        if (uses > 2) rep.nNonManifoldEdges++;
        if (uses == 2 && edges[i].tri != edges[i + 1].tri) {
            bool same = edges[i].forward == edges[i + 1].forward;
            uint32_t a = edges[i].tri, b = edges[i + 1].tri;
            if (nLinks[a] < 3) links[a][nLinks[a]++] = {b, same};
            if (nLinks[b] < 3) links[b][nLinks[b]++] = {a, same};
        }
        i = j;
    }

    // Propagate a consistent winding breadth-first; then fix each component's sign by volume.
    std::vector<int8_t> flip(nTri, -1);
    std::vector<uint32_t> component;
    std::deque<uint32_t> queue;
    for (uint32_t seed = 0; seed < nTri; ++seed) {
        if (flip[seed] >= 0) continue;
        rep.nComponents++;
        component.clear();
        flip[seed] = 0;
        queue.push_back(seed);
        while (!queue.empty()) {
            uint32_t t = queue.front();
            queue.pop_front();
            component.push_back(t);
            for (int k = 0; k < nLinks[t]; ++k) {
                const Link& l = links[t][k];
                int8_t want = int8_t(flip[t] ^ (l.sameDirection ? 1 : 0));
                if (flip[l.other] < 0) {
                    flip[l.other] = want;
                    queue.push_back(l.other);
                } else if (flip[l.other] != want && l.other > t) {
                    rep.nConflicts++;
                }
            }
        }
        // Signed volume about the component's vertex mean (better conditioned than the origin).
        Vec3d mean(0.0);
        for (uint32_t t : component) mean += ToD(mesh.positions[mesh.triangles[t][0]]);
        mean /= double(component.size());
        double volume = 0;
        for (uint32_t t : component) {
            const auto& tri = mesh.triangles[t];
            Vec3d a = ToD(mesh.positions[tri[0]]) - mean, b = ToD(mesh.positions[tri[1]]) - mean,
                  c = ToD(mesh.positions[tri[2]]) - mean;
            double v = Dot(a, Cross(b, c));
            volume += flip[t] ? -v : v;
        }
        if (volume < 0) {
            for (uint32_t t : component) flip[t] ^= 1;
        }
    }
    for (size_t t = 0; t < nTri; ++t) {
        if (flip[t]) {
            std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
            rep.nFlipped++;
        }
    }
    if (report) *report = rep;
    return mesh;
}

TriangleMesh CapHoles(const TriangleMesh& oriented, size_t* nHoles) {
    TriangleMesh out = oriented;
    std::vector<EdgeUse> edges = SortedEdges(oriented);
    // Boundary edges as the triangles walk them (u -> v); caps walk them v -> u.
    std::unordered_multimap<uint32_t, uint32_t> next;  // u -> v
    for (size_t i = 0; i < edges.size();) {
        size_t j = i;
        while (j < edges.size() && edges[j].key == edges[i].key) ++j;
        if (j - i == 1) {
            uint32_t lo = uint32_t(edges[i].key >> 32), hi = uint32_t(edges[i].key);
            if (edges[i].forward)
                next.emplace(lo, hi);
            else
                next.emplace(hi, lo);
        }
        i = j;
    }
    size_t holes = 0;
    std::vector<uint32_t> loop;
    while (!next.empty()) {
        // Trace one loop; a non-manifold vertex may be left with an open chain, which is capped
        // all the same.
        auto it = next.begin();
        uint32_t start = it->first, v = it->second;
        next.erase(it);
        loop.assign({start});
        while (v != start) {
            loop.push_back(v);
            auto n = next.find(v);
            if (n == next.end()) break;
            uint32_t w = n->second;
            next.erase(n);
            v = w;
        }
        if (loop.size() < 3) continue;
        Vec3d centre(0.0);
        for (uint32_t p : loop) centre += ToD(oriented.positions[p]);
        centre /= double(loop.size());
        uint32_t c = uint32_t(out.positions.size());
        out.positions.push_back(Vec3f(centre));
        for (size_t k = 0; k < loop.size(); ++k) {
            uint32_t a = loop[k], b = loop[(k + 1) % loop.size()];
            out.triangles.push_back({b, a, c});
        }
        holes++;
    }
    if (nHoles) *nHoles = holes;
    return out;
}

// Triangle BVH ---------------------------------------------------------------------------------

namespace {

constexpr uint32_t kLeafSize = 4;

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3d ClosestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
    Vec3d ab = b - a, ac = c - a, ap = p - a;
    double d1 = Dot(ab, ap), d2 = Dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return a;
    Vec3d bp = p - b;
    double d3 = Dot(ab, bp), d4 = Dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return b;
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
    Vec3d cp = p - c;
    double d5 = Dot(ab, cp), d6 = Dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return c;
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

double BoxDistanceSquared(const Bounds3f& box, const Vec3d& p) {
    double dx = std::max({double(box.lower.x) - p.x, 0.0, p.x - double(box.upper.x)});
    double dy = std::max({double(box.lower.y) - p.y, 0.0, p.y - double(box.upper.y)});
    double dz = std::max({double(box.lower.z) - p.z, 0.0, p.z - double(box.upper.z)});
    return dx * dx + dy * dy + dz * dz;
}

// Signed solid angle of triangle abc seen from the origin (Van Oosterom & Strackee 1983).
double SolidAngle(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
    double la = Length(a), lb = Length(b), lc = Length(c);
    double num = Dot(a, Cross(b, c));
    double den = la * lb * lc + Dot(a, b) * lc + Dot(a, c) * lb + Dot(b, c) * la;
    return 2.0 * std::atan2(num, den);
}

// A ray in single precision for the box tests: origin and inverse direction (finite: a zero
// component's inverse is large, so that a box face through the origin gives 0, not 0 x inf).
struct BoxRay {
    float ox, oy, oz, ix, iy, iz;
    BoxRay(const Vec3d& o, const Vec3d& dir)
        : ox(float(o.x)),
          oy(float(o.y)),
          oz(float(o.z)),
          ix(Inverse(dir.x)),
          iy(Inverse(dir.y)),
          iz(Inverse(dir.z)) {}
    static float Inverse(double d) { return float(1.0 / (d != 0 ? d : 1e-30)); }
};

// Entry distance of the ray into the box, or infinity when it misses the box or enters it beyond
// tMax (the slab test). Single precision, widened by a few ulps so that no box the ray meets in
// exact arithmetic is missed.
inline float RayBoxEntry(const Bounds3f& box, const BoxRay& r, float tMax) {
    float x0 = (box.lower.x - r.ox) * r.ix, x1 = (box.upper.x - r.ox) * r.ix;
    float y0 = (box.lower.y - r.oy) * r.iy, y1 = (box.upper.y - r.oy) * r.iy;
    float z0 = (box.lower.z - r.oz) * r.iz, z1 = (box.upper.z - r.oz) * r.iz;
    float t0 = std::max(std::max(std::min(x0, x1), std::min(y0, y1)), std::min(z0, z1));
    float t1 = std::min(std::min(std::max(x0, x1), std::max(y0, y1)), std::max(z0, z1));
    t0 = std::max(t0 * (1.0f - 4e-7f), 0.0f);
    t1 = std::min(t1 * (1.0f + 4e-7f), tMax);
    return t0 <= t1 ? t0 : std::numeric_limits<float>::infinity();
}

// Distance along the ray to triangle abc (Moller-Trumbore, both sides), or infinity.
double RayTriangle(const Vec3d& o, const Vec3d& dir, const Vec3d& a, const Vec3d& b,
                   const Vec3d& c) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    Vec3d e1 = b - a, e2 = c - a, p = Cross(dir, e2);
    double det = Dot(e1, p);
    if (det == 0) return kInf;
    double inv = 1.0 / det;
    Vec3d s = o - a;
    double u = Dot(s, p) * inv;
    if (u < 0 || u > 1) return kInf;
    Vec3d q = Cross(s, e1);
    double v = Dot(dir, q) * inv;
    if (v < 0 || u + v > 1) return kInf;
    double t = Dot(e2, q) * inv;
    return t > 0 ? t : kInf;
}

}  // namespace

TriangleBvh::TriangleBvh(const TriangleMesh& mesh) {
    size_t n = mesh.triangles.size();
    tris_.resize(n);
    ids_.resize(n);
    std::iota(ids_.begin(), ids_.end(), 0u);
    std::vector<Vec3f> centroids(n);
    for (size_t i = 0; i < n; ++i) {
        const auto& t = mesh.triangles[i];
        tris_[i] = {mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]};
        centroids[i] = (tris_[i][0] + tris_[i][1] + tris_[i][2]) * (1.0f / 3.0f);
    }
    nodes_.reserve(2 * n / kLeafSize + 8);
    if (n > 0) Build(0, uint32_t(n), centroids);
}

uint32_t TriangleBvh::Build(uint32_t begin, uint32_t end, std::vector<Vec3f>& centroids) {
    uint32_t index = uint32_t(nodes_.size());
    nodes_.push_back({});
    Bounds3f box, cbox;
    Vec3d weighted(0.0), vectorArea(0.0);
    double area = 0;
    for (uint32_t i = begin; i < end; ++i) {
        for (const Vec3f& v : tris_[i]) box.Extend(v);
        cbox.Extend(centroids[i]);
        Vec3d a = ToD(tris_[i][0]), b = ToD(tris_[i][1]), c = ToD(tris_[i][2]);
        Vec3d na = Cross(b - a, c - a) * 0.5;
        double ai = Length(na);
        vectorArea += na;
        weighted += (a + b + c) * (ai / 3.0);
        area += ai;
    }
    Vec3d centre = area > 0 ? weighted / area : ToD(box.Centre());
    double radius = 0;
    for (uint32_t i = begin; i < end; ++i) {
        for (const Vec3f& v : tris_[i]) radius = std::max(radius, Distance(ToD(v), centre));
    }
    {
        Node& node = nodes_[index];
        node.box = box;
        node.centre = centre;
        node.vectorArea = vectorArea;
        node.radius = radius;
    }
    if (end - begin <= kLeafSize) {
        nodes_[index].first = begin;
        nodes_[index].count = end - begin;
        return index;
    }
    Vec3f ext = cbox.Diagonal();
    int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    uint32_t mid = (begin + end) / 2;
    // Sort the triangle range and its centroids together by the split axis (median split).
    std::vector<uint32_t> perm(end - begin);
    std::iota(perm.begin(), perm.end(), begin);
    std::nth_element(perm.begin(), perm.begin() + (mid - begin), perm.end(),
                     [&](uint32_t a, uint32_t b) {
                         float ca = centroids[a][axis], cb = centroids[b][axis];
                         return ca < cb || (ca == cb && a < b);
                     });
    std::vector<std::array<Vec3f, 3>> tmpT(end - begin);
    std::vector<Vec3f> tmpC(end - begin);
    std::vector<uint32_t> tmpI(end - begin);
    for (size_t k = 0; k < perm.size(); ++k) {
        tmpT[k] = tris_[perm[k]];
        tmpC[k] = centroids[perm[k]];
        tmpI[k] = ids_[perm[k]];
    }
    std::copy(tmpT.begin(), tmpT.end(), tris_.begin() + begin);
    std::copy(tmpC.begin(), tmpC.end(), centroids.begin() + begin);
    std::copy(tmpI.begin(), tmpI.end(), ids_.begin() + begin);
    Build(begin, mid, centroids);
    uint32_t right = Build(mid, end, centroids);
    nodes_[index].right = right;
    return index;
}

double TriangleBvh::Nearest(const Vec3d& p, double bound, bool firstBelow,
                            uint32_t* nearest) const {
    double best = bound;
    if (nodes_.empty()) return best;
    uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Node& node = nodes_[stack[--top]];
        if (BoxDistanceSquared(node.box, p) >= best) continue;
        if (node.count > 0) {
            for (uint32_t i = node.first; i < node.first + node.count; ++i) {
                Vec3d q =
                    ClosestPointOnTriangle(p, ToD(tris_[i][0]), ToD(tris_[i][1]), ToD(tris_[i][2]));
                double d2 = LengthSquared(q - p);
                if (d2 < best) {
                    best = d2;
                    if (nearest) *nearest = ids_[i];
                }
                if (firstBelow && best < bound) return best;
            }
            continue;
        }
        uint32_t left = uint32_t(&node - nodes_.data()) + 1, right = node.right;
        double dl = BoxDistanceSquared(nodes_[left].box, p);
        double dr = BoxDistanceSquared(nodes_[right].box, p);
        // Nearer child on top of the stack.
        if (dl < dr) std::swap(left, right);
        if (top + 2 <= 128) {
            stack[top++] = left;
            stack[top++] = right;
        }
    }
    return best;
}

double TriangleBvh::SquaredDistance(const Vec3d& p) const {
    return Nearest(p, std::numeric_limits<double>::infinity(), false);
}

uint32_t TriangleBvh::NearestTriangle(const Vec3d& p) const {
    uint32_t nearest = 0;
    Nearest(p, std::numeric_limits<double>::infinity(), false, &nearest);
    return nearest;
}

bool TriangleBvh::AnyCloserThan(const Vec3d& p, double r2) const {
    return Nearest(p, r2, true) < r2;
}

double TriangleBvh::WindingNumber(const Vec3d& p, double beta) const {
    if (nodes_.empty()) return 0.0;
    double omega = 0;
    uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        uint32_t index = stack[--top];
        const Node& node = nodes_[index];
        Vec3d r = node.centre - p;
        double dist2 = LengthSquared(r);
        if (dist2 > beta * beta * node.radius * node.radius) {
            // Far field: the cluster seen from p as a dipole of its vector area.
            omega += Dot(r, node.vectorArea) / (dist2 * std::sqrt(dist2));
            continue;
        }
        if (node.count > 0) {
            for (uint32_t i = node.first; i < node.first + node.count; ++i) {
                omega +=
                    SolidAngle(ToD(tris_[i][0]) - p, ToD(tris_[i][1]) - p, ToD(tris_[i][2]) - p);
            }
            continue;
        }
        if (top + 2 <= 128) {
            stack[top++] = node.right;
            stack[top++] = index + 1;
        }
    }
    return omega / (4.0 * kPiD);
}

double TriangleBvh::RayDistance(const Vec3d& o, const Vec3d& dir, uint32_t skip) const {
    double best = std::numeric_limits<double>::infinity();
    if (nodes_.empty()) return best;
    const BoxRay ray(o, dir);
    // Nodes waiting with the distance at which the ray enters their box: a node is opened only
    // while that is below the nearest hit so far, and neither box is tested twice.
    struct Pending {
        uint32_t node;
        float entry;
    };
    Pending stack[128];
    int top = 0;
    if (float t = RayBoxEntry(nodes_[0].box, ray, float(best)); t < best) stack[top++] = {0, t};
    while (top > 0) {
        const Pending p = stack[--top];
        if (p.entry >= best) continue;
        const Node& node = nodes_[p.node];
        if (node.count > 0) {
            for (uint32_t i = node.first; i < node.first + node.count; ++i) {
                if (ids_[i] == skip) continue;
                best = std::min(best, RayTriangle(o, dir, ToD(tris_[i][0]), ToD(tris_[i][1]),
                                                  ToD(tris_[i][2])));
            }
            continue;
        }
        const uint32_t left = p.node + 1;
        Pending near{left, RayBoxEntry(nodes_[left].box, ray, float(best))};
        Pending far{node.right, RayBoxEntry(nodes_[node.right].box, ray, float(best))};
        if (far.entry < near.entry) std::swap(near, far);
        // The nearer child on top of the stack.
        if (far.entry < best && top < 128) stack[top++] = far;
        if (near.entry < best && top < 128) stack[top++] = near;
    }
    return best;
}

}  // namespace sphocc
