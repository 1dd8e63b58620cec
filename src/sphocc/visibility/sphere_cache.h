// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The on-disk cache of generated sphere sets: merge trees keyed by mesh content and
// generation parameters, so a second render cuts its count from the cached tree instead of
// running the paper's section 3 pipeline again, the radius factor of each cut
// (docs/paper_map.md#radius-calibration), so it skips the calibration's line meter too, and the
// calibrated cuts themselves, so a render with a count met before reads neither tree nor factor.
// docs/visibility.md describes the files.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <sphocc/core/error.h>
#include <sphocc/core/hash.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/spheres/generate.h>
#include <sphocc/spheres/merge_tree.h>

namespace sphocc {

// Bumped whenever the cache file layout or the generator's output for the same parameters
// changes, so old entries miss instead of being trusted.
inline constexpr int kSphereCacheVersion = 6;
inline constexpr const char* kSphereCacheFormat = "sphocc-sphere-cache";

// 128-bit key (32 hex digits) of a mesh (positions and triangles, bit for bit) and every field
// of params that shapes the tree (all but calibrate and calibrationLines), plus
// kSphereCacheVersion and kSphereFormatVersion.
std::string SphereCacheKey(const TriangleMesh& mesh, const SphereGenParams& params);

// The mesh's part of a cache key (this cache's and the self-visibility maps'): the vertex count,
// the positions bit for bit, the triangle count and the triangles' indices.
void HashMesh(ContentHasher& h, const TriangleMesh& mesh);

// The cache directory to use: `requested` when not empty; else $SPHOCC_CACHE_DIR when set; else
// <dir of sceneFile>/.sphocc-cache when sceneFile is not empty and that folder can be created and
// written; else $XDG_CACHE_HOME/sphocc, else $HOME/.cache/sphocc. Empty when none is writable.
// Only the cache folder itself is created (and ~/.cache under an existing $HOME): never a
// requested folder's parents, $XDG_CACHE_HOME or $HOME.
std::filesystem::path ResolveSphereCacheDir(const std::filesystem::path& requested,
                                            const std::filesystem::path& sceneFile);

// The bound on a cache folder's entries (trees, radius factors and cuts together), 1 GiB unless
// $SPHOCC_CACHE_MAX gives another: bytes, or a number with a K, M or G suffix (binary units);
// 0 keeps nothing. A malformed value logs a warning (once) and the default holds.
inline constexpr uint64_t kDefaultSphereCacheMaxBytes = uint64_t(1) << 30;
uint64_t SphereCacheMaxBytes();

// Removes the least recently used entries of `dir` (spheres-*.bin, *.factor and *.cut, oldest
// modification time first: a hit touches its entry) until they hold at most maxBytes; `keep` (the
// entry just written) is never removed. Every write of an entry calls it with
// SphereCacheMaxBytes(); an entry larger than the bound is not written.
void TrimSphereCache(const std::filesystem::path& dir, uint64_t maxBytes,
                     const std::filesystem::path& keep = {});

// Writes an entry of the cache folder atomically and trims the folder to SphereCacheMaxBytes()
// (TrimSphereCache, keeping this entry); an entry larger than the bound is not written. A failed
// write logs a warning naming `what`.
void StoreCacheEntry(const std::filesystem::path& file, const std::string& bytes, const char* what);
// Marks an entry just read as the most recently used (its modification time, which
// TrimSphereCache orders by; access times are not kept on many file systems).
void TouchCacheEntry(const std::filesystem::path& file);

// The cache entry's file name for a key: <dir>/spheres-<key>.bin.
std::filesystem::path SphereCachePath(const std::filesystem::path& dir, const std::string& key);

// The tree as the cache stores it (binary, native byte order: the key, every double bit for bit
// and a checksum of the numbers; layout in sphere_cache.cpp) and back. ParseSphereCache fails on
// a truncated or resized entry, another magic/version, a key other than `key`, non-finite
// numbers, merge ids out of range or a checksum mismatch; the error names `where`.
std::string FormatSphereCache(const MergeTree& tree, const std::string& key,
                              const std::string& meshName);
Result<MergeTree> ParseSphereCache(const std::string& text, const std::string& key,
                                   const std::string& where);

// Whether a well-formed tree entry is one the generator can have made for `mesh` (bounds derived
// in sphere_cache.cpp: initial centres in the mesh's bounding box, radii up to its diagonal,
// merges between the larger part's radius and the parts' radii plus their distance). A tree that
// fails is treated as a bad entry: regenerated and overwritten.
Status CheckSphereTreePlausible(const MergeTree& tree, const TriangleMesh& mesh,
                                const std::string& where);

using SphereGenerator =
    std::function<Result<MergeTree>(const TriangleMesh& mesh, const SphereGenParams& params)>;

// The merge tree for (mesh, params): read from `dir` when a valid entry exists (*hit = true),
// else made by `generate` and written there atomically (*hit = false). A stale or corrupt entry
// logs a warning and is regenerated and overwritten, as is one that fails
// CheckSphereTreePlausible. A hit touches the entry; a write trims the folder to
// SphereCacheMaxBytes() (TrimSphereCache). An empty `dir` disables the cache; a failed write
// logs a warning and still returns the tree. Errors are the generator's.
// *key receives SphereCacheKey(mesh, params) when not null.
Result<MergeTree> CachedSphereTree(const TriangleMesh& mesh, const SphereGenParams& params,
                                   const std::filesystem::path& dir,
                                   const SphereGenerator& generate, bool* hit = nullptr,
                                   std::string* key = nullptr);

// Bumped whenever the factor file's layout or the factor for the same inputs changes
// (LineSet::Random, GssaMeter, RadiusFactor, kMinCalibrationHits), so old entries miss.
inline constexpr int kCalibrationCacheVersion = 1;
inline constexpr const char* kCalibrationCacheFormat = "sphocc-radius-factor";

// 128-bit key (32 hex digits) of a cut's radius factor: everything RadiusFactor's inputs depend
// on. treeKey = SphereCacheKey(mesh, params) stands for the mesh (the lines' ball and the mesh
// hits) and the seed (the lines'); then params.calibrationLines, the cut itself (its size and
// every number, bit for bit) and kCalibrationCacheVersion.
std::string CalibrationCacheKey(const std::string& treeKey, const SphereGenParams& params,
                                std::span<const Sphere> cut);

// The factor's file name, beside its tree's entry: <dir>/spheres-<treeKey>-<factorKey>.factor.
std::filesystem::path CalibrationCachePath(const std::filesystem::path& dir,
                                           const std::string& treeKey,
                                           const std::string& factorKey);

// The factor as the cache stores it (text, layout in sphere_cache.cpp: the factor as the u64
// bits of the double and as a hex float, which must agree) and back. ParseCalibrationCache fails
// on a truncated or extended entry, another format or version, a key other than `key`, bits and
// hex float that disagree or a factor that is not finite and > 0; the error names `where`.
std::string FormatCalibrationCache(double factor, const std::string& key);
Result<double> ParseCalibrationCache(const std::string& text, const std::string& key,
                                     const std::string& where);

// Whether `factor` is one RadiusFactor can give for `cut` (not yet scaled) of mesh's tree with
// params.calibrationLines lines: exactly 1, or within bounds derived in sphere_cache.cpp from the
// lines' ball and the cut's spheres. A cached factor outside them (say 1e300, which would break
// every later render) is treated as a bad entry: recomputed and overwritten.
Status CheckRadiusFactorPlausible(double factor, const TriangleMesh& mesh,
                                  const SphereGenParams& params, std::span<const Sphere> cut,
                                  const std::string& where);

// Where a cut's radius factor came from.
enum class CalibrationSource {
    None,      // not calibrated (params.calibrate off, or an empty cut)
    Computed,  // GssaMeter lines and RadiusFactor (a cache miss, or no cache directory)
    Cached,    // read from the cache directory
};

// The per-cut radius calibration of GeneratedSpheres::Spheres
// (docs/paper_map.md#radius-calibration): when params.calibrate, scales `spheres` (a cut of the
// tree of mesh) by the factor that matches the mesh's hit probability on the same random lines
// GenerateSpheres uses. With a cache directory `dir`, the factor is read from
// CalibrationCachePath when a valid entry exists, else computed and written there atomically; a
// stale or corrupt entry, or a factor that fails CheckRadiusFactorPlausible, logs a warning and
// is recomputed and overwritten; a failed write logs a warning. A cached factor is the computed
// double bit for bit,
// so the spheres are the same either way. treeKey: SphereCacheKey(mesh, params), computed here
// when empty. Errors: the line meter's.
Status CalibrateCut(const TriangleMesh& mesh, const SphereGenParams& params,
                    std::vector<Sphere>& spheres, const std::filesystem::path& dir = {},
                    const std::string& treeKey = {}, CalibrationSource* source = nullptr);

// The calibrated cut itself, so that a render whose sets are all cached reads neither the tree
// (megabytes for thousands of initial spheres) nor the factor:
// <dir>/spheres-<treeKey>-<cutKey>.cut, a text file (layout in sphere_cache.cpp) holding the cut's
// spheres after CalibrateCut, every float bit for bit, the tree's initial count and the cut's
// measured quality (what decides whether the object falls back to exact rays: visibility_factory.h,
// ExactFallbackReason). Written after a cut is calibrated; read before the tree. Bumped with the
// layout, or whenever the same inputs give another cut.
inline constexpr int kCutCacheVersion = 2;
inline constexpr const char* kCutCacheFormat = "sphocc-sphere-cut";

struct CachedCut {
    std::vector<Sphere> spheres;  // calibrated (CalibrateCut applied), in the mesh's coordinates
    size_t available = 0;         // the tree's initial count (MergeTree::InitialCount)
    // The cut's line Jaccard on JaccardSearchParams' lines, and the best any count of its tree
    // reaches there (SearchCountForJaccard; the cut's own when it is at least kLowJaccard).
    double jaccard = 0, bestJaccard = 0;
};

// 128-bit key of the cut of `count` spheres from the tree treeKey (SphereCacheKey(mesh, params):
// the mesh and every tree parameter), with params' calibration settings (calibrate,
// calibrationLines, seed), kCutCacheVersion and kCalibrationCacheVersion.
std::string CutCacheKey(const std::string& treeKey, size_t count, const SphereGenParams& params);
std::filesystem::path CutCachePath(const std::filesystem::path& dir, const std::string& treeKey,
                                   const std::string& cutKey);
std::string FormatCutCache(const CachedCut& cut, const std::string& key);
// Fails on a truncated or extended entry, another format or version, a key other than `key`,
// numbers that are not 8 (floats) or 16 (the quality's doubles) lowercase hex digits, a quality
// outside [0, 1], or any text off the form FormatCutCache writes; the error names `where`.
Result<CachedCut> ParseCutCache(const std::string& text, const std::string& key,
                                const std::string& where);
// Whether a well-formed cut is one the cache can have written for a cut of `count` spheres of
// `mesh`: min(count, available) spheres, at least one, finite centres within the mesh's bounding
// box grown by its diagonal, radii > 0 and at most 10 diagonals.
Status CheckCutPlausible(const CachedCut& cut, size_t count, const TriangleMesh& mesh,
                         const std::string& where);
// The cut from `dir` when a valid entry exists (touched as used); nothing when `dir` is empty or
// the entry is missing. A bad entry (ParseCutCache, CheckCutPlausible, unreadable) logs a
// warning and gives nothing: the caller cuts and calibrates again and StoreCutCache overwrites it.
std::optional<CachedCut> ReadCutCache(const std::filesystem::path& dir, const std::string& treeKey,
                                      size_t count, const SphereGenParams& params,
                                      const TriangleMesh& mesh);
// Writes the entry (StoreCacheEntry: atomic, the folder trimmed); nothing when `dir` is empty.
void StoreCutCache(const std::filesystem::path& dir, const std::string& treeKey, size_t count,
                   const SphereGenParams& params, const CachedCut& cut);

// GenerateSpheres(mesh, params).tree (calibration off: it is per cut), or an error when this build
// has no sphere generation (the delaunay module absent).
Result<MergeTree> GenerateSphereTree(const TriangleMesh& mesh, const SphereGenParams& params);

}  // namespace sphocc
