// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// MakeVisibility and the CLI parse helpers.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <span>
#include <string>

#include <sphocc/core/log.h>
#include <sphocc/core/timer.h>
#include <sphocc/math/rng.h>
#include <sphocc/mesh/surface_sampling.h>
#include <sphocc/render/exact_visibility.h>
#include <sphocc/spheres/generate.h>
#include <sphocc/spheres/gssa.h>
#include <sphocc/spheres/mesh_prep.h>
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

// A set in mesh coordinates moved to world space by the object's transform or matrix, whose
// UniformScale is `scale`: centres through it, radii times the scale.
std::vector<Sphere> MoveToWorld(std::span<const Sphere> spheres, const SceneObject& o,
                                double scale) {
    if (!o.matrix) return TransformSpheres(spheres, o.transform);
    std::vector<Sphere> out;
    out.reserve(spheres.size());
    for (const Sphere& s : spheres) {
        out.push_back({o.matrix->Apply(s.centre), float(s.radius * scale)});
    }
    return out;
}

// The key of a cut set in the SphereSetMemo: its tree, the count and the calibration.
std::string SetKey(const std::string& treeKey, int n, const SphereGenParams& params) {
    return treeKey + "/" + std::to_string(n) + "/" + (params.calibrate ? "c" : "u") +
           std::to_string(params.calibrationLines);
}

}  // namespace

const std::string& SphereSetMemo::TreeKey(const std::shared_ptr<const TriangleMesh>& mesh,
                                          const SphereGenParams& params) {
    // The parameters' part of the key: SphereCacheKey of an empty mesh.
    auto [it, fresh] = treeKeys_.try_emplace({mesh.get(), SphereCacheKey(TriangleMesh{}, params)});
    if (fresh) it->second = {mesh, SphereCacheKey(*mesh, params)};
    return it->second.second;
}

const SphereSetMemo::Set* SphereSetMemo::Find(const std::string& key) const {
    const auto it = sets_.find(key);
    return it == sets_.end() ? nullptr : &it->second;
}

void SphereSetMemo::Add(const std::string& key, Set set) { sets_[key] = std::move(set); }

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

std::string ExactFallbackReason(size_t count, double jaccard, double bestJaccard) {
    if (!(jaccard < kLowJaccard) || !(bestJaccard < kLowJaccard)) return {};
    char text[200];
    std::snprintf(text, sizeof text,
                  "its %zu spheres give a line Jaccard of %.3f and no count of its tree reaches "
                  "%.1f (best %.3f): a thin or open surface",
                  count, jaccard, kLowJaccard, bestJaccard);
    return text;
}

namespace {

// The cut's quality on JaccardSearchParams' cheap lines (seeded independently of the
// calibration's): its line Jaccard and, when that is below kLowJaccard, the best any count of
// the same tree reaches (with the low-Jaccard check of `sphocc spheres`, docs/cli.md,
// "Low-Jaccard warning": one warning naming the object, with the count that reaches
// kTargetJaccard, when `warn`). A cut read back from the cache is not measured again: its
// entry holds these figures (docs/visibility.md, "Cache").
Status MeasureCut(const TriangleMesh& mesh, const MergeTree& tree, CachedCut& cut,
                  const std::string& where, bool warn) {
    cut.jaccard = cut.bestJaccard = 1;
    if (cut.spheres.empty()) return {};
    const JaccardSearchParams params;
    SPHOCC_TRY(GssaMeter meter,
               GssaMeter::Build(mesh, params.lines, HashCombine(params.seed, 0x9551ull)));
    const double jaccard = meter.Measure(cut.spheres).jaccard;
    cut.jaccard = cut.bestJaccard = std::clamp(jaccard, 0.0, 1.0);
    if (!(jaccard < kLowJaccard)) return {};
    SPHOCC_TRY(JaccardSearch found, SearchCountForJaccard(mesh, tree, cut.spheres.size(), params));
    cut.bestJaccard = std::clamp(std::max(found.bestJaccard, jaccard), 0.0, 1.0);
    if (!warn) return {};
    const std::string text = LowJaccardText(cut.spheres.size(), jaccard, found,
                                            std::min(params.maxCount, tree.InitialCount()));
    LogWarning("%s: %s%s", where.c_str(), text.c_str(), found.count > 0 ? " (\"spheres\": N)" : "");
    return {};
}

// Whether p lies well inside a sphere of `set` (more than kEnclosedDepth of its radius deep).
constexpr float kEnclosedDepth = 0.05f;
bool InsideSet(Vec3f p, std::span<const Sphere> set) {
    for (const Sphere& s : set) {
        const float r = (1.0f - kEnclosedDepth) * s.radius;
        if (LengthSquared(p - s.centre) < r * r) return true;
    }
    return false;
}

// The containment check of the exact fallback (docs/visibility.md, "Exact fallback"): a
// generated set that encloses the camera, or at least kEnclosedShare of another object's surface
// in the open, holds other geometry in its filled spheres (a room seen from inside, an open box
// or a bowl with things in it, a lampshade around its lamp) and would cut off its light. Of the
// other object's kEnclosedSamples area-weighted samples (fixed seed), a sample counts when it is
// inside a sphere of the set and one of kEscapeDirections rays from it leaves the object's own
// mesh: the part of a ball sunk into a cube is inside the cube's spheres too, but hidden in the
// cube, so it does not count. `samples` caches each object's samples.
constexpr size_t kEnclosedSamples = 256;
constexpr double kEnclosedShare = 0.25;
constexpr int kEscapeDirections = 14;  // the 6 axes and the 8 diagonals
std::string EnclosureReason(const Scene& scene, size_t b, std::span<const Sphere> set,
                            std::vector<std::vector<SurfaceSample>>& samples) {
    if (set.empty()) return {};
    if (InsideSet(scene.camera.position, set)) return "its spheres enclose the camera";
    Bounds3f box;
    for (const Sphere& s : set) {
        box.Extend(s.centre - Vec3f(s.radius));
        box.Extend(s.centre + Vec3f(s.radius));
    }
    auto overlaps = [&box](const Bounds3f& m) {
        return !m.Empty() && m.lower.x <= box.upper.x && m.lower.y <= box.upper.y &&
               m.lower.z <= box.upper.z && box.lower.x <= m.upper.x && box.lower.y <= m.upper.y &&
               box.lower.z <= m.upper.z;
    };
    std::optional<TriangleBvh> own;  // the object's mesh, built when first needed
    std::array<Vec3d, kEscapeDirections> dirs;
    for (int k = 0; k < 6; ++k) {
        dirs[size_t(k)] = Vec3d(0.0);
        dirs[size_t(k)][k / 2] = k % 2 ? -1.0 : 1.0;
    }
    for (int k = 0; k < 8; ++k) {
        dirs[size_t(6 + k)] = Normalize(Vec3d(k & 1 ? -1 : 1, k & 2 ? -1 : 1, k & 4 ? -1 : 1));
    }
    for (size_t a = 0; a < scene.objects.size(); ++a) {
        const TriangleMesh& mesh = scene.objects[a].mesh;
        if (a == b || mesh.triangles.empty() || !overlaps(mesh.Bounds())) continue;
        if (samples[a].empty()) samples[a] = SampleSurface(mesh, kEnclosedSamples, 0xe5c105edull);
        std::vector<Vec3d> inside;
        for (const SurfaceSample& x : samples[a]) {
            if (InsideSet(x.position, set)) inside.push_back(Vec3d(x.position));
        }
        const size_t n = std::max<size_t>(1, samples[a].size());
        if (double(inside.size()) < kEnclosedShare * double(n)) continue;
        if (!own) own.emplace(scene.objects[b].mesh);
        size_t open = 0;
        for (const Vec3d& p : inside) {
            for (const Vec3d& d : dirs) {
                if (std::isinf(own->RayDistance(p, d, ~uint32_t(0)))) {
                    ++open;
                    break;
                }
            }
        }
        const double share = double(open) / double(n);
        if (share >= kEnclosedShare) {
            char text[256];
            std::snprintf(text, sizeof text,
                          "its spheres enclose %.0f%% of object \"%s\" (a room, a container or a "
                          "shade: the spheres fill what it holds)",
                          100.0 * share, scene.objects[a].name.c_str());
            return text;
        }
    }
    return {};
}

}  // namespace

Result<std::vector<std::vector<Sphere>>> MakeSphereSets(const Scene& scene,
                                                        const VisibilityOptions& opt,
                                                        VisibilityInfo& inf, SphereSetMemo* memo,
                                                        std::vector<uint8_t>* exactFallback) {
    const std::string where = scene.file.empty() ? std::string("scene") : scene.file.string();
    SphereSetMemo callMemo;
    SphereSetMemo& sets = memo ? *memo : callMemo;
    inf.spheresPerObject.clear();
    inf.exactFallbacks.clear();
    inf.smallMeshObjects.clear();
    // Per object: whether it blocks light by exact rays instead, whether its set was cut from a
    // generated tree (not read from a sphere file), and whether it is tested as a small mesh.
    std::vector<uint8_t> fallback(scene.objects.size(), 0), generatedSet(scene.objects.size(), 0),
        small(scene.objects.size(), 0);
    inf.cacheHits = inf.cacheMisses = inf.setsReused = inf.cutCacheHits = 0;
    inf.calibrationHits = inf.calibrationMisses = 0;
    inf.tMoveSpheresS = 0;
    Timer timer;
    std::vector<std::vector<Sphere>> spheres(scene.objects.size());
    std::optional<fs::path> cacheDir;  // resolved on the first generated set
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const SceneObject& o = scene.objects[i];
        if (o.occluder != OccluderMode::Spheres) continue;
        const std::string ow = where + ": object \"" + o.name + "\"";
        // Spheres in mesh coordinates stay spheres only under a similarity (one scale factor).
        const std::optional<double> scale = o.UniformScale();
        if (opt.spheresOverride < 0 && !o.spheresFile.empty()) {
            // Resolved once, by the scene reader, relative to the scene file's folder. A
            // non-uniform scale is refused rather than covered by inflating every radius.
            if (!scale) {
                return MakeError(ow, "spheres_file " + o.spheresFile.string() + ": the object's " +
                                         NonUniformText(o) +
                                         ", which a sphere set in mesh coordinates cannot follow "
                                         "(leave out spheres_file to generate the set in the "
                                         "scaled space)");
            }
            Result<SphereFile> sf = ReadSphereFile(o.spheresFile);
            if (!sf) return MakeError(ow, sf.error().Message());
            spheres[i] = MoveToWorld(sf->spheres, o, *scale);
        } else {
            const int n = opt.spheresOverride >= 0 ? opt.spheresOverride
                                                   : o.nSpheres.value_or(kDefaultSpheresPerObject);
            if (n == 0) {
                LogWarning("%s: 0 spheres: it casts no sphere shadows", ow.c_str());
            } else if (o.mesh.NumTriangles() <= opt.smallMeshTriangles) {
                // A few triangles: tested exactly, cheaper than spheres (docs/visibility.md,
                // "Small meshes"). No set is generated.
                small[i] = 1;
                inf.smallMeshObjects.push_back(o.name);
                inf.spheresPerObject.emplace_back(o.name, 0);
                continue;
            } else {
                // Under a similarity, the set of the mesh in its own coordinates (shared by
                // instances and frames), then moved; else the world-space mesh's.
                const bool meshSpace = o.objectMesh && scale;
                const TriangleMesh& mesh = meshSpace ? *o.objectMesh : o.mesh;
                SphereGenParams params;
                params.seed = opt.seed;
                params.nSamples = opt.nSamples;
                const std::string treeKey =
                    meshSpace ? sets.TreeKey(o.objectMesh, params) : SphereCacheKey(mesh, params);
                const std::string setKey = SetKey(treeKey, n, params);
                const SphereSetMemo::Set* set = sets.Find(setKey);
                if (set) {
                    inf.setsReused++;
                } else {
                    if (!cacheDir) {
                        cacheDir = ResolveSphereCacheDir(opt.cacheDir, scene.file);
                        if (cacheDir->empty()) {
                            LogWarning(
                                "no writable sphere cache directory%s; sphere sets are not cached",
                                opt.cacheDir.empty()
                                    ? ""
                                    : (" (" + opt.cacheDir.string() + ")").c_str());
                        }
                    }
                    // The calibrated cut itself first: on a hit neither the tree nor the
                    // factor is read (it counts as both a tree and a factor cache hit).
                    if (std::optional<CachedCut> cached =
                            ReadCutCache(*cacheDir, treeKey, size_t(n), params, mesh)) {
                        inf.cacheHits++;
                        inf.cutCacheHits++;
                        if (params.calibrate) inf.calibrationHits++;
                        std::string why = ExactFallbackReason(cached->spheres.size(),
                                                              cached->jaccard, cached->bestJaccard);
                        sets.Add(setKey,
                                 {std::move(cached->spheres), cached->available, std::move(why)});
                    } else {
                        bool hit = false;
                        Result<MergeTree> tree =
                            CachedSphereTree(mesh, params, *cacheDir, GenerateSphereTree, &hit);
                        if (!tree) {
                            // No set at all (the generator's errors on a valid mesh: no
                            // interior, every sample in one plane): exact rays instead.
                            inf.cacheMisses++;
                            sets.Add(setKey, {{}, 0, "no sphere set (" + tree.error().what + ")"});
                        } else {
                            (hit ? inf.cacheHits : inf.cacheMisses)++;
                            CachedCut cut{tree->Cut(size_t(n)), tree->InitialCount()};
                            CalibrationSource source = CalibrationSource::None;
                            Status cal = CalibrateCut(mesh, params, cut.spheres, *cacheDir, treeKey,
                                                      &source);
                            if (!cal) return MakeError(ow, cal.error().Message());
                            if (source == CalibrationSource::Cached) inf.calibrationHits++;
                            if (source == CalibrationSource::Computed) inf.calibrationMisses++;
                            Status q = MeasureCut(mesh, *tree, cut, ow,
                                                  source != CalibrationSource::Cached);
                            if (!q) return MakeError(ow, q.error().Message());
                            StoreCutCache(*cacheDir, treeKey, size_t(n), params, cut);
                            std::string why = ExactFallbackReason(cut.spheres.size(), cut.jaccard,
                                                                  cut.bestJaccard);
                            sets.Add(setKey,
                                     {std::move(cut.spheres), cut.available, std::move(why)});
                        }
                    }
                    set = sets.Find(setKey);
                    if (!set->fallback.empty()) {
                        LogWarning("%s: %s; it blocks light by exact rays instead", ow.c_str(),
                                   set->fallback.c_str());
                    }
                }
                if (!set->fallback.empty()) {
                    fallback[i] = 1;
                    inf.spheresPerObject.emplace_back(o.name, 0);
                    continue;
                }
                if (set->available < size_t(n)) {
                    LogWarning("%s: only %zu spheres available (asked for %d)", ow.c_str(),
                               set->available, n);
                }
                generatedSet[i] = 1;
                if (meshSpace) {
                    Timer move;
                    spheres[i] = MoveToWorld(set->spheres, o, *scale);
                    inf.tMoveSpheresS += move.Seconds();
                } else {
                    spheres[i] = set->spheres;
                }
            }
        }
        inf.spheresPerObject.emplace_back(o.name, spheres[i].size());
    }
    // Generated sets that hold other geometry (EnclosureReason), with every set in world space.
    std::vector<std::vector<SurfaceSample>> samples(scene.objects.size());
    size_t entry = 0;
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        if (scene.objects[i].occluder != OccluderMode::Spheres) continue;
        const size_t at = entry++;
        if (!generatedSet[i]) continue;
        const std::string why = EnclosureReason(scene, i, spheres[i], samples);
        if (why.empty()) continue;
        LogWarning("%s: object \"%s\": %s; it blocks light by exact rays instead", where.c_str(),
                   scene.objects[i].name.c_str(), why.c_str());
        spheres[i].clear();
        fallback[i] = 1;
        inf.spheresPerObject[at].second = 0;
    }
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        if (fallback[i]) inf.exactFallbacks.push_back(scene.objects[i].name);
    }
    if (exactFallback) {
        *exactFallback = fallback;
        for (size_t i = 0; i < small.size(); ++i) (*exactFallback)[i] |= small[i];
    }
    inf.tSpheresS = timer.Seconds();
    return spheres;
}

Result<std::unique_ptr<Visibility>> MakeVisibility(std::shared_ptr<const RenderScene> rs,
                                                   const Scene& scene, const VisibilityOptions& opt,
                                                   VisibilityInfo* info, SphereSetMemo* memo) {
    if (!rs) {
        return MakeError(scene.file.empty() ? std::string("scene") : scene.file.string(),
                         "no prepared scene");
    }
    VisibilityInfo local;
    VisibilityInfo& inf = info ? *info : local;
    inf = VisibilityInfo{};
    inf.mode = ToString(opt.mode);
    if (opt.mode == VisibilityMode::Exact) {
        return std::unique_ptr<Visibility>(MakeExactVisibility(std::move(rs)));
    }
    // One sphere set per "spheres" object, in world space.
    std::vector<uint8_t> asExact;
    SPHOCC_TRY(std::vector<std::vector<Sphere>> spheres,
               MakeSphereSets(scene, opt, inf, memo, &asExact));
    Timer backend;
    SPHOCC_TRY(auto v, SphereVisibility::Create(std::move(rs), scene, spheres, opt, asExact));
    inf.tBackendS = backend.Seconds();
    inf.mapCacheHits = v->MapCacheHits();
    inf.mapCacheMisses = v->MapCacheMisses();
    return std::unique_ptr<Visibility>(std::move(v));
}

VisibilityCounters GetVisibilityCounters(const Visibility& visibility) {
    if (const auto* s = dynamic_cast<const SphereVisibility*>(&visibility)) return s->Counters();
    return {};
}

}  // namespace sphocc
