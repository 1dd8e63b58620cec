// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// MakeVisibility and the CLI parse helpers.
#include "visibility/visibility_factory.h"

#include <array>
#include <string>

namespace sphocc {

namespace {

template <typename E, size_t N>
Result<E> ParseEnum(std::string_view text, const std::array<std::pair<const char*, E>, N>& table,
                    const char* what) {
    std::string accepted;
    for (const auto& [name, value] : table) {
        if (text == name) return value;
        if (!accepted.empty()) accepted += ", ";
        accepted += name;
    }
    return MakeError(
        what, "unknown value '" + std::string(text) + "' (expected one of: " + accepted + ")");
}

constexpr std::array<std::pair<const char*, VisibilityMode>, 3> kModes{{
    {"exact", VisibilityMode::Exact},
    {"spheres", VisibilityMode::Spheres},
    {"hybrid", VisibilityMode::Hybrid},
}};
constexpr std::array<std::pair<const char*, SelfShadowMode>, 4> kSelfShadows{{
    {"none", SelfShadowMode::None},
    {"exclude", SelfShadowMode::Exclude},
    {"exact", SelfShadowMode::Exact},
    {"double-radius", SelfShadowMode::DoubleRadius},
}};
constexpr std::array<std::pair<const char*, OccluderSearch>, 3> kSearches{{
    {"linear", OccluderSearch::Linear},
    {"tree", OccluderSearch::Tree},
    {"auto", OccluderSearch::Auto},
}};

template <typename E, size_t N>
const char* NameOf(E value, const std::array<std::pair<const char*, E>, N>& table) {
    for (const auto& [name, v] : table)
        if (v == value) return name;
    return "?";
}

}  // namespace

Result<VisibilityMode> ParseVisibilityMode(std::string_view text) {
    return ParseEnum(text, kModes, "--visibility");
}
Result<SelfShadowMode> ParseSelfShadow(std::string_view text) {
    return ParseEnum(text, kSelfShadows, "--self-shadow");
}
Result<OccluderSearch> ParseOccluderSearch(std::string_view text) {
    return ParseEnum(text, kSearches, "--occluder-search");
}
const char* ToString(VisibilityMode mode) { return NameOf(mode, kModes); }
const char* ToString(SelfShadowMode mode) { return NameOf(mode, kSelfShadows); }
const char* ToString(OccluderSearch search) { return NameOf(search, kSearches); }

Result<std::unique_ptr<Visibility>> MakeVisibility(std::shared_ptr<const RenderScene> rs,
                                                   const Scene& scene, const VisibilityOptions& opt,
                                                   VisibilityInfo* info) {
    if (!rs) return MakeError("visibility", "no prepared scene");
    if (info) *info = VisibilityInfo{};
    if (opt.mode == VisibilityMode::Exact) {
        if (info) info->mode = "exact";
        return std::unique_ptr<Visibility>(MakeExactVisibility(std::move(rs)));
    }
    const std::string where = scene.file.empty() ? std::string("scene") : scene.file.string();
    return MakeError(where,
                     std::string("--visibility ") + ToString(opt.mode) + " is not implemented yet");
}

VisibilityCounters GetVisibilityCounters(const Visibility&) { return {}; }

}  // namespace sphocc
