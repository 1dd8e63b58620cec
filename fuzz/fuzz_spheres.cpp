// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// libFuzzer target: the sphere-file parser. A file that parses must hold finite spheres of
// positive radius and survive a write/read round trip bit for bit.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <sphocc/spheres/sphere_file.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string text(reinterpret_cast<const char*>(data), size);
    auto file = sphocc::ParseSphereFile(text, "fuzz.json");
    if (!file) {
        if (file.error().Message().find('\n') != std::string::npos) std::abort();
        return 0;
    }
    if (file->spheres.empty()) std::abort();
    for (const auto& s : file->spheres) {
        if (!sphocc::IsFinite(s.centre) || !std::isfinite(s.radius) || !(s.radius > 0)) {
            std::abort();
        }
    }
    auto again = sphocc::ParseSphereFile(sphocc::FormatSphereFile(*file), "round-trip");
    if (!again || again->spheres.size() != file->spheres.size()) std::abort();
    for (size_t i = 0; i < file->spheres.size(); ++i) {
        const auto &a = file->spheres[i], &b = again->spheres[i];
        if (a.centre.x != b.centre.x || a.centre.y != b.centre.y || a.centre.z != b.centre.z ||
            a.radius != b.radius) {
            std::abort();
        }
    }
    return 0;
}
