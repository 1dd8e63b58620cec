// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// MakeVisibility and the CLI parse helpers.
#include <array>
#include <cstdio>
#include <optional>
#include <string>

#include <sphocc/core/log.h>
#include <sphocc/core/timer.h>
#include <sphocc/render/exact_visibility.h>
#include <sphocc/spheres/sphere_file.h>
#include <sphocc/visibility/sphere_cache.h>
#include <sphocc/visibility/sphere_visibility.h>
#include <sphocc/visibility/visibility_factory.h>

namespace sphocc {

namespace fs = std::filesystem;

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
constexpr std::array<std::pair<const char*, SelfShadowMode>, 5> kSelfShadows{{
    {"none", SelfShadowMode::None},
    {"exclude", SelfShadowMode::Exclude},
    {"exact", SelfShadowMode::Exact},
    {"double-radius", SelfShadowMode::DoubleRadius},
    {"map", SelfShadowMode::Map},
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

// "scale (1, 2, 1) is not uniform" / "matrix scales the mesh's axes by (1, 2, 1) or shears it".
std::string NonUniformText(const SceneObject& o) {
    char buf[160];
    if (o.matrix) {
        std::snprintf(
            buf, sizeof buf, "matrix scales the mesh's axes by (%.9g, %.9g, %.9g) or shears them",
            o.matrix->ColumnLength(0), o.matrix->ColumnLength(1), o.matrix->ColumnLength(2));
    } else {
        std::snprintf(buf, sizeof buf, "scale (%.9g, %.9g, %.9g) is not uniform",
                      double(o.transform.scale.x), double(o.transform.scale.y),
                      double(o.transform.scale.z));
    }
    return buf;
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
    const std::string where = scene.file.empty() ? std::string("scene") : scene.file.string();
    if (!rs) return MakeError(where, "no prepared scene");
    VisibilityInfo local;
    VisibilityInfo& inf = info ? *info : local;
    inf = VisibilityInfo{};
    inf.mode = ToString(opt.mode);
    if (opt.mode == VisibilityMode::Exact) {
        return std::unique_ptr<Visibility>(MakeExactVisibility(std::move(rs)));
    }

    // One sphere set per "spheres" object, in world space.
    Timer timer;
    std::vector<std::vector<Sphere>> spheres(scene.objects.size());
    std::optional<fs::path> cacheDir;  // resolved on the first generated set
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const SceneObject& o = scene.objects[i];
        if (o.occluder != OccluderMode::Spheres) continue;
        const std::string ow = where + ": object \"" + o.name + "\"";
        if (opt.spheresOverride < 0 && !o.spheresFile.empty()) {
            // Resolved once, by the scene reader, relative to the scene file's folder.
            // Spheres in mesh coordinates stay spheres only under a uniform scale: a non-uniform
            // one is refused rather than covered by inflating every radius.
            const std::optional<double> scale = o.UniformScale();
            if (!scale) {
                return MakeError(ow, "spheres_file " + o.spheresFile.string() + ": the object's " +
                                         NonUniformText(o) +
                                         ", which a sphere set in mesh coordinates cannot follow "
                                         "(leave out spheres_file to generate the set in the "
                                         "scaled space)");
            }
            Result<SphereFile> sf = ReadSphereFile(o.spheresFile);
            if (!sf) return MakeError(ow, sf.error().Message());
            if (o.matrix) {
                spheres[i].reserve(sf->spheres.size());
                for (const Sphere& s : sf->spheres) {
                    spheres[i].push_back({o.matrix->Apply(s.centre), float(s.radius * *scale)});
                }
            } else {
                spheres[i] = TransformSpheres(sf->spheres, o.transform);
            }
        } else {
            const int n = opt.spheresOverride >= 0 ? opt.spheresOverride
                                                   : o.nSpheres.value_or(kDefaultSpheresPerObject);
            if (n == 0) {
                LogWarning("%s: 0 spheres: it casts no sphere shadows", ow.c_str());
            } else {
                if (!cacheDir) {
                    cacheDir = ResolveSphereCacheDir(opt.cacheDir, scene.file);
                    if (cacheDir->empty()) {
                        LogWarning(
                            "no writable sphere cache directory%s; sphere sets are not cached",
                            opt.cacheDir.empty() ? ""
                                                 : (" (" + opt.cacheDir.string() + ")").c_str());
                    }
                }
                SphereGenParams params;
                params.seed = opt.seed;
                params.nSamples = opt.nSamples;
                bool hit = false;
                std::string treeKey;
                Result<MergeTree> tree =
                    CachedSphereTree(o.mesh, params, *cacheDir, GenerateSphereTree, &hit, &treeKey);
                if (!tree) return MakeError(ow, tree.error().Message());
                (hit ? inf.cacheHits : inf.cacheMisses)++;
                if (tree->InitialCount() < size_t(n)) {
                    LogWarning("%s: only %zu spheres available (asked for %d)", ow.c_str(),
                               tree->InitialCount(), n);
                }
                spheres[i] = tree->Cut(size_t(n));
                CalibrationSource source = CalibrationSource::None;
                Status cal = CalibrateCut(o.mesh, params, spheres[i], *cacheDir, treeKey, &source);
                if (!cal) return MakeError(ow, cal.error().Message());
                if (source == CalibrationSource::Cached) inf.calibrationHits++;
                if (source == CalibrationSource::Computed) inf.calibrationMisses++;
            }
        }
        inf.spheresPerObject.emplace_back(o.name, spheres[i].size());
    }
    inf.tSpheresS = timer.Seconds();
    Timer backend;
    SPHOCC_TRY(auto v, SphereVisibility::Create(std::move(rs), scene, spheres, opt));
    inf.tBackendS = backend.Seconds();
    return std::unique_ptr<Visibility>(std::move(v));
}

VisibilityCounters GetVisibilityCounters(const Visibility& visibility) {
    if (const auto* s = dynamic_cast<const SphereVisibility*>(&visibility)) return s->Counters();
    return {};
}

}  // namespace sphocc
