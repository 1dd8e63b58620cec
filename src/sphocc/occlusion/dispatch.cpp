// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The public entry points of OccluderQuery and TileCull that run SIMD kernels: each calls the
// kernels of the instruction set that ActiveIsa() chose (isa.h). The kernels are the member
// templates of occluder_query.cpp, linear_search.cpp, tree_search.cpp and tile_cull.cpp at
// width N, compiled once per instruction set (N = 16: AVX-512, 8: AVX2, 1: the baseline); this
// file sees only their declarations.
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/occlusion/tile_cull.h>
#include <sphocc/simd/dispatch.h>

namespace sphocc {

void OccluderQuery::Reset(const OccluderSet& set, Vec3f x, Vec3f n, const QueryOptions& options) {
    AtActiveWidth([&](auto w) { Reset<decltype(w)::value>(set, x, n, options); });
}

void OccluderQuery::Occluded(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const {
    AtActiveWidth([&](auto w) { Occluded<decltype(w)::value>(lights, blocked); });
}

void OccluderQuery::OccludedTile(const TileCull& tile, std::span<const uint32_t> kept,
                                 std::span<uint32_t> blocked) {
    AtActiveWidth([&](auto w) { OccludedTile<decltype(w)::value>(tile, kept, blocked); });
}

void OccluderQuery::OccludedAmong(std::span<const uint32_t> spheres, std::span<const Vec3f> lights,
                                  std::span<uint8_t> blocked) const {
    AtActiveWidth([&](auto w) { OccludedAmong<decltype(w)::value>(spheres, lights, blocked); });
}

size_t OccluderQuery::CountNearLights(std::span<const Vec3f> lights, Vec3f org, float limit2) {
    return AtActiveWidth(
        [&](auto w) { return CountNearLights<decltype(w)::value>(lights, org, limit2); });
}

float OccluderQuery::Transmittance(Vec3f y) const {
    return AtActiveWidth([&](auto w) { return Transmittance<decltype(w)::value>(y); });
}

void TileCull::Reset(const OccluderSet& set, Vec3f b, float rho, std::span<const Vec3f> lights) {
    AtActiveWidth([&](auto w) { Reset<decltype(w)::value>(set, b, rho, lights); });
}

size_t TileCull::Scatter(std::span<const uint32_t> kept, std::span<const uint32_t> blocked,
                         Vec3f org, float minD2, std::span<uint8_t> out) const {
    return AtActiveWidth(
        [&](auto w) { return Scatter<decltype(w)::value>(kept, blocked, org, minD2, out); });
}

}  // namespace sphocc
