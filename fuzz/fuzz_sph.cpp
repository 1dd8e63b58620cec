// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// libFuzzer target: spheretree's .sph reader. An error is one line naming the file; a tree that
// parses has the declared levels, only finite spheres of positive radius and a sphere on its
// deepest level, and that level written back with FormatSph reads back bit for bit.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include <sphocc/spheres/sphere_file.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string_view text(reinterpret_cast<const char*>(data), size);
    auto tree = sphocc::ParseSph(text, "fuzz.sph");
    if (!tree) {
        const std::string m = tree.error().Message();
        if (m.find('\n') != std::string::npos || m.rfind("fuzz.sph", 0) != 0) std::abort();
        return 0;
    }
    if (tree->levels < 1 || tree->levelSpheres.size() != size_t(tree->levels)) std::abort();
    for (const auto& level : tree->levelSpheres) {
        for (const auto& s : level) {
            if (!sphocc::IsFinite(s.centre) || !std::isfinite(s.radius) || !(s.radius > 0)) {
                std::abort();
            }
        }
    }
    const auto& deepest = tree->levelSpheres[tree->DeepestLevel()];
    if (deepest.empty()) std::abort();
    auto written = sphocc::FormatSph(deepest, "round-trip.sph");
    if (!written) return 0;  // a bounding sphere beyond float range
    auto again = sphocc::ParseSph(*written, "round-trip.sph");
    if (!again || again->levels != 2 || again->levelSpheres[1].size() != deepest.size()) {
        std::abort();
    }
    for (size_t i = 0; i < deepest.size(); ++i) {
        const auto &a = deepest[i], &b = again->levelSpheres[1][i];
        if (a.centre.x != b.centre.x || a.centre.y != b.centre.y || a.centre.z != b.centre.z ||
            a.radius != b.radius) {
            std::abort();
        }
    }
    return 0;
}
