// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The tile specs and render identity behind render_tiles.h.
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include <sphocc/cli/render_tiles.h>
#include <sphocc/core/file.h>
#include <sphocc/scene/scene_json.h>

namespace sphocc::cli {

namespace {

// A whole decimal integer in [lo, hi], or nothing.
std::optional<long long> ParseInt(const std::string& s, long long lo, long long hi) {
    if (s.empty() || s.size() > 18) return std::nullopt;
    size_t i = s[0] == '-' ? 1 : 0;
    if (i == s.size()) return std::nullopt;
    for (size_t j = i; j < s.size(); ++j) {
        if (s[j] < '0' || s[j] > '9') return std::nullopt;
    }
    const long long v = std::stoll(s);
    if (v < lo || v > hi) return std::nullopt;
    return v;
}

std::vector<std::string> Split(const std::string& s, char sep) {
    std::vector<std::string> parts;
    std::string part;
    std::istringstream in(s);
    while (std::getline(in, part, sep)) parts.push_back(part);
    if (!s.empty() && s.back() == sep) parts.push_back("");
    return parts;
}

std::string Size(int width, int height) {
    return std::to_string(width) + " x " + std::to_string(height);
}

}  // namespace

Result<PixelBounds> ParsePixelBounds(const std::string& text, int width, int height) {
    const std::string where = "--pixel-bounds " + text;
    const std::vector<std::string> parts = Split(text, ',');
    std::vector<long long> v;
    for (const std::string& p : parts) {
        auto n = ParseInt(p, -(1ll << 40), 1ll << 40);
        if (!n) break;
        v.push_back(*n);
    }
    if (parts.size() != 4 || v.size() != 4) {
        return MakeError(where,
                         "expected X0,X1,Y0,Y1: four whole numbers (pixels [X0, X1) x "
                         "[Y0, Y1))");
    }
    if (v[0] < 0 || v[2] < 0 || v[1] > width || v[3] > height) {
        return MakeError(where, "the range must lie inside the " + Size(width, height) + " image");
    }
    if (v[1] <= v[0] || v[3] <= v[2]) {
        return MakeError(where, "the range is empty (need X0 < X1 and Y0 < Y1)");
    }
    return PixelBounds{int(v[0]), int(v[1]), int(v[2]), int(v[3])};
}

Result<PixelBounds> ParseTileSpec(const std::string& text, int width, int height) {
    const std::string where = "--tile " + text;
    const std::vector<std::string> parts = Split(text, '/');
    std::optional<long long> k, n;
    if (parts.size() == 2) {
        k = ParseInt(parts[0], 0, 1ll << 40);
        n = ParseInt(parts[1], 1, 1ll << 40);
    }
    if (!k || !n) return MakeError(where, "expected K/N: tile K of N, 0 <= K < N");
    if (*k >= *n) return MakeError(where, "K must be less than N (tiles are numbered from 0)");
    if (*n > height) {
        return MakeError(where, "N is more than the image's " + std::to_string(height) + " rows");
    }
    const long long bands = (height + kTileRows - 1) / kTileRows;
    const long long unit = bands >= *n ? kTileRows : 1;
    const long long units = bands >= *n ? bands : height;
    const long long u0 = *k * units / *n, u1 = (*k + 1) * units / *n;
    return PixelBounds{0, width, int(std::min<long long>(u0 * unit, height)),
                       int(std::min<long long>(u1 * unit, height))};
}

Result<std::string> SceneHash(const Scene& scene) {
    uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a, 64 bits
    for (const RolePath& input : SceneInputFiles(scene)) {
        SPHOCC_TRY(std::string bytes, ReadFile(input.path));
        const uint64_t size = bytes.size();
        bytes.append(reinterpret_cast<const char*>(&size), sizeof size);  // file boundaries
        for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
    }
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)h);
    return std::string(buf);
}

std::map<std::string, std::string> RenderIdentity(const Scene& scene, const RenderJob& job,
                                                  const std::string& sceneHash, int frame) {
    const RenderSettings& r = scene.render;
    const VisibilityOptions& v = job.visibility;
    char clamp[32];
    std::snprintf(clamp, sizeof clamp, "%.9g", double(r.clamp));
    std::ostringstream s;
    s << "width=" << scene.camera.width << " height=" << scene.camera.height << " spp=" << r.spp
      << " photons=" << r.photons << " light_samples=" << r.lightSamples
      << " max_bounces=" << r.maxBounces << " clamp=" << clamp << " visibility=" << ToString(v.mode)
      << " self_shadow=" << ToString(v.selfShadow) << " spheres=" << v.spheresOverride;
    return {{kAttrSceneHash, sceneHash},
            {kAttrFrame, std::to_string(frame)},
            {kAttrSeed, std::to_string(r.seed)},
            {kAttrSettings, s.str()},
            {kAttrScene, scene.file.filename().string()}};
}

}  // namespace sphocc::cli
