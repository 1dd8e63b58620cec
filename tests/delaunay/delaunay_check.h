// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Exact checks of a Delaunay tetrahedralisation and test point sets, shared by the Delaunay tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <map>
#include <set>
#include <vector>

#include <sphocc/delaunay/delaunay.h>
#include <sphocc/delaunay/predicates.h>
#include <sphocc/math/rng.h>

namespace sphocc::dtest {

using Tri = std::array<uint32_t, 3>;

inline Tri FaceOf(const std::array<uint32_t, 4>& t, int i) {
    Tri f;
    int k = 0;
    for (int j = 0; j < 4; ++j)
        if (j != i) f[k++] = t[j];
    std::sort(f.begin(), f.end());
    return f;
}

inline double Volume(const std::vector<Vec3d>& p, const std::array<uint32_t, 4>& t) {
    return Orient3DNaive(p[t[0]], p[t[1]], p[t[2]], p[t[3]]) / 6.0;
}

// Everything a Delaunay tetrahedralisation of `p` must satisfy, checked exactly; returns the
// number of hull faces. `bruteSphere` runs the O(tets * points) empty-sphere check.
inline size_t CheckTetrahedralization(const std::vector<Vec3d>& p, const Tetrahedralization& d,
                                      bool bruteSphere = true) {
    const size_t n = p.size();
    const size_t nt = d.tets.size();
    EXPECT_EQ(d.neighbours.size(), nt);
    EXPECT_EQ(d.representative.size(), n);

    // Representatives: identical coordinates, the smallest such index, a fixed point.
    std::map<std::array<double, 3>, uint32_t> first;
    for (size_t i = 0; i < n; ++i) first.emplace(std::array{p[i].x, p[i].y, p[i].z}, uint32_t(i));
    size_t nDup = 0;
    for (size_t i = 0; i < n; ++i) {
        const uint32_t r = d.representative[i];
        EXPECT_EQ(r, (first[{p[i].x, p[i].y, p[i].z}])) << "point " << i;
        if (r != i) ++nDup;
    }
    EXPECT_EQ(d.nDuplicates, nDup);
    const size_t nDistinct = n - nDup;

    // Orientation, and every distinct point used, and only representatives.
    std::vector<uint8_t> used(n, 0);
    for (size_t t = 0; t < nt; ++t) {
        const auto& v = d.tets[t];
        for (uint32_t x : v) {
            EXPECT_LT(x, n);
            if (x >= n) return 0;
            EXPECT_EQ(d.representative[x], x);
            used[x] = 1;
        }
        EXPECT_EQ(Orient3D(p[v[0]], p[v[1]], p[v[2]], p[v[3]]), 1) << "tet " << t;
    }
    size_t nUsed = 0;
    for (uint8_t u : used) nUsed += u;
    EXPECT_EQ(nUsed, nDistinct);

    // Neighbour symmetry and face sharing: each face in exactly two tets, or one and kNoTet.
    std::map<Tri, std::vector<std::pair<uint32_t, int>>> faces;
    for (size_t t = 0; t < nt; ++t)
        for (int i = 0; i < 4; ++i) faces[FaceOf(d.tets[t], i)].push_back({uint32_t(t), i});
    size_t nHull = 0;
    std::map<std::pair<uint32_t, uint32_t>, int> hullEdges;
    for (const auto& [f, owners] : faces) {
        EXPECT_LE(owners.size(), 2u);
        if (owners.size() == 1) {
            const auto [t, i] = owners[0];
            EXPECT_EQ(d.neighbours[t][i], kNoTet);
            ++nHull;
            hullEdges[{f[0], f[1]}]++;
            hullEdges[{f[0], f[2]}]++;
            hullEdges[{f[1], f[2]}]++;
            // Convexity, exactly: the hull face's plane has every point on the tet's side.
            const auto& v = d.tets[t];
            for (size_t q = 0; q < n; q += 1) {
                const Vec3d* w[4] = {&p[v[0]], &p[v[1]], &p[v[2]], &p[v[3]]};
                w[i] = &p[q];
                EXPECT_GE(Orient3D(*w[0], *w[1], *w[2], *w[3]), 0)
                    << "point " << q << " beyond hull face of tet " << t;
            }
        } else if (owners.size() == 2) {
            const auto [t, i] = owners[0];
            const auto [u, j] = owners[1];
            EXPECT_EQ(d.neighbours[t][i], u);
            EXPECT_EQ(d.neighbours[u][j], t);
        }
    }
    // The hull is a closed surface: each hull edge in exactly two hull faces.
    for (const auto& [e, count] : hullEdges) EXPECT_EQ(count, 2);

    // Euler characteristic of a triangulated 3-ball: V - E + F - T = 1.
    std::set<std::pair<uint32_t, uint32_t>> edges;
    for (const auto& v : d.tets)
        for (int a = 0; a < 4; ++a)
            for (int b = a + 1; b < 4; ++b)
                edges.insert({std::min(v[a], v[b]), std::max(v[a], v[b])});
    EXPECT_EQ(int64_t(nDistinct) - int64_t(edges.size()) + int64_t(faces.size()) - int64_t(nt), 1);

    // Empty circumspheres: no point strictly inside any tetrahedron's sphere (exact).
    if (bruteSphere) {
        for (size_t t = 0; t < nt; ++t) {
            const auto& v = d.tets[t];
            for (size_t q = 0; q < n; ++q) {
                if (d.representative[q] != q) continue;
                EXPECT_LE(InSphere(p[v[0]], p[v[1]], p[v[2]], p[v[3]], p[q]), 0)
                    << "point " << q << " inside the sphere of tet " << t;
            }
        }
    }
    return nHull;
}

inline double TotalVolume(const std::vector<Vec3d>& p, const Tetrahedralization& d) {
    double sum = 0.0;
    for (const auto& t : d.tets) sum += Volume(p, t);
    return sum;
}

inline std::vector<Vec3d> RandomPoints(size_t n, uint64_t seed) {
    Rng rng(seed);
    std::vector<Vec3d> p(n);
    for (auto& q : p) q = Vec3d(rng.UniformD(), rng.UniformD(), rng.UniformD());
    return p;
}

inline std::vector<Vec3d> Grid(int k) {
    std::vector<Vec3d> p;
    for (int x = 0; x < k; ++x)
        for (int y = 0; y < k; ++y)
            for (int z = 0; z < k; ++z) p.push_back(Vec3d(x, y, z));
    return p;
}

// All integer points with x^2 + y^2 + z^2 == r2: exactly cospherical.
inline std::vector<Vec3d> LatticeSphere(int r2) {
    std::vector<Vec3d> p;
    const int r = int(std::sqrt(double(r2))) + 1;
    for (int x = -r; x <= r; ++x)
        for (int y = -r; y <= r; ++y)
            for (int z = -r; z <= r; ++z)
                if (x * x + y * y + z * z == r2) p.push_back(Vec3d(x, y, z));
    return p;
}

// Sorted vertex sets of the tetrahedra, for comparing two runs.
inline std::set<std::array<uint32_t, 4>> TetSet(const Tetrahedralization& d) {
    std::set<std::array<uint32_t, 4>> s;
    for (auto t : d.tets) {
        std::sort(t.begin(), t.end());
        s.insert(t);
    }
    return s;
}

}  // namespace sphocc::dtest
