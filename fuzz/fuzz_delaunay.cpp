// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// libFuzzer target: Delaunay3D on arbitrary point sets (paper section 3). The first byte picks
// how the rest becomes points: raw doubles (any bit pattern, so NaN, infinities, denormals and
// huge values), or small integers on a 16^3 grid (duplicates, coplanar and cospherical sets,
// the degenerate cases). A result must be a valid tetrahedralisation: indices in range,
// positively oriented, neighbours symmetric, and the empty-circumsphere property for every
// tetrahedron against every input point (checked exactly when the set is small).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <sphocc/delaunay/delaunay.h>
#include <sphocc/delaunay/predicates.h>

namespace {
constexpr size_t kMaxPoints = 4096;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    const int mode = data[0] % 3;
    ++data;
    --size;
    std::vector<sphocc::Vec3d> points;
    if (mode == 0) {
        for (size_t i = 0; i + 24 <= size && points.size() < kMaxPoints; i += 24) {
            double v[3];
            std::memcpy(v, data + i, 24);
            points.push_back({v[0], v[1], v[2]});
        }
    } else if (mode == 1) {
        for (size_t i = 0; i + 3 <= size && points.size() < kMaxPoints; i += 3) {
            points.push_back(
                {double(data[i] % 16), double(data[i + 1] % 16), double(data[i + 2] % 16)});
        }
    } else {
        // Floats scaled into a small box: near-degenerate but not on a grid.
        for (size_t i = 0; i + 12 <= size && points.size() < kMaxPoints; i += 12) {
            float v[3];
            std::memcpy(v, data + i, 12);
            for (float& x : v) {
                if (std::isfinite(x)) x = std::fmod(x, 100.0f);
            }
            points.push_back({v[0], v[1], v[2]});
        }
    }
    auto result = sphocc::Delaunay3D(points);
    if (!result) {
        if (result.error().Message().find('\n') != std::string::npos) std::abort();
        return 0;
    }
    const auto& t = *result;
    const size_t n = points.size();
    if (t.tets.empty() || t.neighbours.size() != t.tets.size()) std::abort();
    if (t.representative.size() != n) std::abort();
    for (size_t k = 0; k < t.tets.size(); ++k) {
        const auto& tet = t.tets[k];
        for (uint32_t i : tet) {
            if (i >= n) std::abort();
        }
        if (sphocc::Orient3D(points[tet[0]], points[tet[1]], points[tet[2]], points[tet[3]]) <= 0) {
            std::abort();
        }
        for (int f = 0; f < 4; ++f) {
            uint32_t nb = t.neighbours[k][f];
            if (nb == sphocc::kNoTet) continue;
            if (nb >= t.tets.size()) std::abort();
            bool back = false;
            for (int g = 0; g < 4; ++g) back |= t.neighbours[nb][g] == k;
            if (!back) std::abort();
        }
    }
    if (n <= 64) {
        for (const auto& tet : t.tets) {
            for (size_t i = 0; i < n; ++i) {
                if (t.representative[i] != i) continue;
                if (sphocc::InSphere(points[tet[0]], points[tet[1]], points[tet[2]], points[tet[3]],
                                     points[i]) > 0) {
                    std::abort();
                }
            }
        }
    }
    return 0;
}
