// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The sphere-occluder back-end: per shading point one OccluderQuery (paper section 2's
// precomputation), exact rays for the rest, and the self-shadowing policies of section 4.2.
#include <algorithm>
#include <bit>
#include <cmath>
#include <map>
#include <optional>
#include <tbb/parallel_for.h>

#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/occlusion/tile_cull.h>
#include <sphocc/render/exact_visibility.h>
#include <sphocc/visibility/sphere_cache.h>
#include <sphocc/visibility/sphere_visibility.h>

namespace sphocc {

namespace {

SelfShadow QuerySelfShadow(SelfShadowMode mode) {
    switch (mode) {
        case SelfShadowMode::None:
            return SelfShadow::None;
        case SelfShadowMode::Exclude:
        case SelfShadowMode::Exact:
        case SelfShadowMode::Map:
            return SelfShadow::ExcludeObject;
        case SelfShadowMode::DoubleRadius:
            return SelfShadow::DoubleRadius;
    }
    return SelfShadow::None;
}

// The query options of a shading point x (paper section 4.2's policy for x's object). tileOnly:
// for OccludedTile / OccludedAmong, which use neither the search nor per-point search structures.
QueryOptions PointQueryOptions(const VisibilityOptions& opt, const ShadingPoint& x, bool tileOnly) {
    QueryOptions qo;
    qo.selfShadow = QuerySelfShadow(opt.selfShadow);
    qo.object = x.object;
    qo.search = opt.search;
    qo.tileOnly = tileOnly;
    return qo;
}

constexpr auto kRelaxed = std::memory_order_relaxed;

// Spatial order for the Tree search (SphereQuery): batches of at least kSpatialOrderMinLights
// lights whose linear scan would cost at least kSpatialOrderMinWork sphere-vector tests (spheres
// x vectors of 16 lights); below that, sorting costs more than it saves (measured on the scene
// suite: docs/visibility.md, "Spatial order").
constexpr size_t kSpatialOrderMinLights = 32;
constexpr size_t kSpatialOrderMinWork = 4096;

// Bits 0..2 of v spread to every third bit (the Morton code's interleave): 0, 1, 8, 9, 64, ...
constexpr uint16_t kSpread3[8] = {0, 1, 8, 9, 64, 65, 72, 73};

// The lights in Morton order of an 8^3 grid over their bounding cube (its side the largest
// extent), stable: keys[k] = the index of the k-th light in that order; sorted[k] =
// lights[keys[k]]. Ties keep the input order, so the order is a function of the lights alone.
// (A finer grid sorted fully costs as much as it saves on a query of 100 lights:
// docs/visibility.md, "Spatial order".) The 9-bit codes are sorted by two stable counting
// passes, on their low 5 and high 4 bits (32 and 16 buckets: one pass over 512 buckets cost a
// third of this function on 100 lights), which gives the same order as one stable pass.
void SpatialOrder(std::span<const Vec3f> lights, std::vector<uint64_t>& keys,
                  AlignedVector<Vec3f>& sorted) {
    Vec3f lo = lights[0], hi = lights[0];
    for (const Vec3f& p : lights) {
        lo = Vec3f(std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z));
        hi = Vec3f(std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z));
    }
    const float extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    constexpr int kBits = 3, kCells = 1 << kBits;
    constexpr uint32_t kLowBits = 5, kLow = 1u << kLowBits, kHigh = 1u << (3 * kBits - kLowBits);
    const float scale = extent > 0 && std::isfinite(extent) ? float(kCells) / extent : 0.0f;
    auto cell = [&](float v, float l) {
        // NaN: clamp keeps 0
        return uint32_t(std::clamp((v - l) * scale, 0.0f, float(kCells - 1)));
    };
    const size_t n = lights.size();
    thread_local std::vector<uint16_t> code;
    thread_local std::vector<uint32_t> byLow;
    code.resize(n);
    byLow.resize(n);
    uint32_t low[kLow + 1] = {}, high[kHigh + 1] = {};
    for (size_t i = 0; i < n; ++i) {
        const Vec3f& p = lights[i];
        const uint32_t c = uint32_t(kSpread3[cell(p.x, lo.x)]) |
                           (uint32_t(kSpread3[cell(p.y, lo.y)]) << 1) |
                           (uint32_t(kSpread3[cell(p.z, lo.z)]) << 2);
        code[i] = uint16_t(c);
        ++low[(c & (kLow - 1)) + 1];
        ++high[(c >> kLowBits) + 1];
    }
    for (uint32_t b = 0; b < kLow; ++b) low[b + 1] += low[b];
    for (uint32_t b = 0; b < kHigh; ++b) high[b + 1] += high[b];
    for (size_t i = 0; i < n; ++i) byLow[low[code[i] & (kLow - 1)]++] = uint32_t(i);
    keys.resize(n);
    for (size_t k = 0; k < n; ++k) {
        const uint32_t i = byLow[k];
        keys[high[code[i] >> kLowBits]++] = i;
    }
    sorted.resize(n);
    for (size_t k = 0; k < n; ++k) sorted[k] = lights[keys[k]];
}

// The self-visibility maps' probes (docs/visibility.md, "Self-visibility maps"), shared among
// the sphere objects by how much of the image each covers: only points the camera sees are
// shaded, so an object out of view needs no map and a small one few probes (at most one per
// pixel it covers). Coverage is counted on a preview of at most kCoverageSide pixels a side. A
// map has at least kMapMinProbes probes (or one per vertex): fewer stand too far from the points
// they answer for. An object gets a map when the rays it saves cost more than the rays that
// build it: the own-object queries its pixels ask are about kOwnQueryShare of spp x (light
// samples + photons) per pixel (the rest face away or are blocked before), and a ray from a
// surface point to a light costs about kRayCostRatio coherent map rays (both measured on the
// scene suite, docs/journal/visibility.md). Else its points cast rays, as under "exact". A mesh
// of fewer than kMapMinTriangles triangles casts rays too: its rays are about as cheap as lookups,
// and its vertices (the probes) stand too far apart on its large faces (a cube's corners).
constexpr size_t kMapProbesPerScene = 12'000;
constexpr size_t kMapMinProbes = 1'000;
constexpr size_t kMapMinTriangles = 1'000;
constexpr double kOwnQueryShare = 0.5;
constexpr double kRayCostRatio = 1.7;
constexpr int kCoverageSide = 128;

// Per object: its map's options, or maxProbes = 0 for no map. A mesh with fewer vertices than
// its share of probes gets finer directions instead (up to kMapMaxResolution) for about the
// same rays.
constexpr int kMapMaxResolution = 32;

std::vector<SelfVisibilityOptions> MapBudget(const RenderScene& rs, const Scene& scene,
                                             const std::vector<uint8_t>& hasSpheres) {
    Camera cam = scene.camera;
    const float f = float(kCoverageSide) / float(std::max({cam.width, cam.height, 1}));
    if (f < 1.0f) {
        cam.width = std::max(1, int(std::ceil(float(cam.width) * f)));
        cam.height = std::max(1, int(std::ceil(float(cam.height) * f)));
    }
    // Preview pixels per object, and what one preview pixel stands for in the full image.
    const double pixelScale = double(scene.camera.width) * double(scene.camera.height) /
                              (double(cam.width) * double(cam.height));
    std::vector<size_t> pixels(scene.objects.size(), 0);
    size_t total = 0;
    for (uint32_t id : rs.PixelObjects(cam, false)) {
        if (id < pixels.size() && hasSpheres[id]) {
            ++pixels[id];
            ++total;
        }
    }
    const RenderSettings& r = scene.render;
    const double queriesPerPixel =
        double(std::max(r.spp, 1)) *
        (double(std::max(r.lightSamples, 0)) + double(std::max(r.photons, 0)));
    std::vector<SelfVisibilityOptions> maps(scene.objects.size());
    for (size_t i = 0; i < maps.size(); ++i) {
        maps[i].maxProbes = 0;
        if (pixels[i] == 0 || scene.objects[i].mesh.NumTriangles() < kMapMinTriangles) continue;
        const size_t vertices = scene.objects[i].mesh.positions.size();
        const double fullPixels = double(pixels[i]) * pixelScale;
        const size_t share =
            size_t(double(kMapProbesPerScene) * double(pixels[i]) / double(total) + 0.5);
        const size_t target = std::max(kMapMinProbes, std::min(share, size_t(fullPixels + 0.5)));
        SelfVisibilityOptions so;
        so.maxProbes = std::min(vertices, target);
        const double finer = std::sqrt(double(target) / double(std::max<size_t>(so.maxProbes, 1)));
        so.resolution = std::min(kMapMaxResolution, 2 * int(0.5 * so.resolution * finer + 0.5));
        const double saved = fullPixels * queriesPerPixel * kOwnQueryShare * kRayCostRatio;
        if (saved >= double(so.maxProbes) * SelfVisibilityMap::CastDirections(so)) maps[i] = so;
    }
    return maps;
}

// Per object, the index of the mesh whose own-object BVH and supporting planes it shares, or -1
// for an object that builds its own: a sphere object with an objectMesh under a similarity
// (UniformScale), whose `mesh` has that mesh's triangles (up to the winding a mirror flips), and
// whose objectMesh two or more such objects share. Indices in the order of each mesh's first
// object.
std::vector<int> SharedOwnMeshes(const Scene& scene, const std::vector<uint8_t>& hasSpheres) {
    std::vector<int> shared(scene.objects.size(), -1);
    std::map<const TriangleMesh*, std::vector<size_t>> users;
    std::vector<const TriangleMesh*> order;
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const SceneObject& o = scene.objects[i];
        if (!hasSpheres[i] || !o.objectMesh || !o.UniformScale()) continue;
        const TriangleMesh& m = *o.objectMesh;
        // The same triangles (a mirroring transform swaps two corners of each: the same
        // triangle to a ray).
        const auto same = [](const auto& a, const auto& b) {
            return a[0] == b[0] &&
                   ((a[1] == b[1] && a[2] == b[2]) || (a[1] == b[2] && a[2] == b[1]));
        };
        if (m.positions.size() != o.mesh.positions.size() ||
            !std::equal(m.triangles.begin(), m.triangles.end(), o.mesh.triangles.begin(),
                        o.mesh.triangles.end(), same)) {
            continue;
        }
        auto [it, fresh] = users.try_emplace(&m);
        if (fresh) order.push_back(&m);
        it->second.push_back(i);
    }
    int next = 0;
    for (const TriangleMesh* m : order) {
        const std::vector<size_t>& objects = users[m];
        if (objects.size() < 2) continue;
        for (size_t i : objects) shared[i] = next;
        ++next;
    }
    return shared;
}

}  // namespace

std::vector<Sphere> TransformSpheres(std::span<const Sphere> spheres, const Transform& t) {
    const float s = std::max({std::abs(t.scale.x), std::abs(t.scale.y), std::abs(t.scale.z)});
    std::vector<Sphere> out;
    out.reserve(spheres.size());
    for (const Sphere& sp : spheres) out.push_back({t.Apply(sp.centre), sp.radius * s});
    return out;
}

Result<std::unique_ptr<SphereVisibility>> SphereVisibility::Create(
    std::shared_ptr<const RenderScene> rs, const Scene& scene,
    const std::vector<std::vector<Sphere>>& spheres, const VisibilityOptions& opt,
    std::span<const uint8_t> asExact) {
    const std::string where = scene.file.empty() ? std::string("scene") : scene.file.string();
    if (!rs) return MakeError(where, "no prepared scene");
    if (rs->NumObjects() != scene.objects.size()) {
        return MakeError(where, "the prepared scene does not match the scene");
    }
    std::unique_ptr<SphereVisibility> v(new SphereVisibility());
    v->opt_ = opt;
    v->hasSpheres_.assign(scene.objects.size(), 0);

    // Gather every sphere object's set into one OccluderSet (object id = scene object index).
    std::vector<Sphere> all;
    std::vector<uint32_t> ids;
    std::vector<const TriangleMesh*> exactMeshes, smallMeshes;
    std::vector<float> exactEps;  // per exact mesh: its largest offset (RenderScene::ObjectOffset)
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const SceneObject& o = scene.objects[i];
        const bool fallback = i < asExact.size() && asExact[i];
        if (o.occluder == OccluderMode::Exact || fallback) {
            if (o.mesh.NumTriangles() <= opt.smallMeshTriangles) {
                smallMeshes.push_back(&o.mesh);
            } else {
                exactMeshes.push_back(&o.mesh);
                exactEps.push_back(rs->ObjectOffset(uint32_t(i)));
            }
        }
        if (fallback || o.occluder != OccluderMode::Spheres || i >= spheres.size() ||
            spheres[i].empty()) {
            continue;
        }
        v->hasSpheres_[i] = 1;
        all.insert(all.end(), spheres[i].begin(), spheres[i].end());
        ids.insert(ids.end(), spheres[i].size(), uint32_t(i));
    }
    SPHOCC_TRY(v->set_, OccluderSet::Create(all, ids, where));
    v->smallExact_ = TriangleOccluder::Build(smallMeshes);
    if (!v->smallExact_.Empty()) {
        SPHOCC_TRY(v->smallBounds_, OccluderSet::Create(v->smallExact_.GroupSpheres(), {}, where));
    }
    // The "exact" self-shadow policy's rays: one Embree scene per sphere object; the "map"
    // policy's maps, built with these scenes (and their rays for the points a map cannot answer).
    v->ownScenes_.resize(scene.objects.size());
    v->ownMaps_.resize(scene.objects.size());
    v->ownSupport_.resize(scene.objects.size());
    v->ownSmall_.resize(scene.objects.size());
    const bool mapPolicy = opt.selfShadow == SelfShadowMode::Map;
    const std::vector<SelfVisibilityOptions> maps =
        mapPolicy ? MapBudget(*rs, scene, v->hasSpheres_) : std::vector<SelfVisibilityOptions>();
    // The maps go through the sphere sets' cache folder (docs/visibility.md, "Cache").
    std::filesystem::path mapCache;
    if (mapPolicy && std::any_of(maps.begin(), maps.end(),
                                 [](const SelfVisibilityOptions& m) { return m.maxProbes > 0; })) {
        mapCache = ResolveSphereCacheDir(opt.cacheDir, scene.file);
    }
    if (opt.selfShadow == SelfShadowMode::Exact || mapPolicy) {
        // Each object's scene and supporting planes. The instances of one mesh (two or more
        // sphere objects with the same objectMesh under a similarity) share one BVH and one
        // plane test, built in the mesh's coordinates and moved; any other object builds its
        // own. Meshes, then objects, in parallel.
        const std::vector<int> shared = SharedOwnMeshes(scene, v->hasSpheres_);
        const int nShared =
            shared.empty() ? 0 : *std::max_element(shared.begin(), shared.end()) + 1;
        std::vector<const TriangleMesh*> sharedMesh(size_t(nShared), nullptr);
        for (size_t i = 0; i < shared.size(); ++i) {
            if (shared[i] >= 0) sharedMesh[size_t(shared[i])] = scene.objects[i].objectMesh.get();
        }
        v->ownMeshesShared_ = size_t(nShared);
        auto sharedScene = std::vector<std::shared_ptr<const ExactScene>>(size_t(nShared));
        auto sharedSupport = std::vector<std::optional<SupportingPlanes>>(size_t(nShared));
        std::vector<std::optional<Error>> failed(scene.objects.size() + size_t(nShared));
        tbb::parallel_for(size_t(0), size_t(nShared), [&](size_t k) {
            Result<ExactScene> base = ExactScene::Build(std::span(&sharedMesh[k], 1));
            if (!base) {
                failed[scene.objects.size() + k] = base.error();
                return;
            }
            sharedScene[k] = std::make_shared<const ExactScene>(std::move(*base));
            sharedSupport[k] = SupportingPlanes::Build(*sharedMesh[k]);
        });
        tbb::parallel_for(size_t(0), scene.objects.size(), [&](size_t i) {
            if (!v->hasSpheres_[i]) return;
            const SceneObject& o = scene.objects[i];
            const int k = shared[i];
            if (k >= 0 && sharedScene[size_t(k)]) {
                const std::array<double, 12> m = o.ObjectToWorld();
                Result<ExactScene> own = ExactScene::Instance(sharedScene[size_t(k)], m);
                if (!own) {
                    failed[i] = own.error();
                    return;
                }
                v->ownScenes_[i] = std::make_unique<ExactScene>(std::move(*own));
                v->ownSupport_[i] = std::make_unique<SupportingPlanes>(SupportingPlanes::Moved(
                    *sharedSupport[size_t(k)], m, *o.UniformScale(), o.mesh));
                return;
            }
            if (k >= 0) return;  // its mesh's build failed (reported below)
            const TriangleMesh* mesh = &o.mesh;
            Result<ExactScene> own = ExactScene::Build(std::span(&mesh, 1));
            if (!own) {
                failed[i] = own.error();
                return;
            }
            v->ownScenes_[i] = std::make_unique<ExactScene>(std::move(*own));
            v->ownSupport_[i] = std::make_unique<SupportingPlanes>(SupportingPlanes::Build(*mesh));
        });
        for (const std::optional<Error>& e : failed) {
            if (e) return *e;
        }
        for (size_t i = 0; i < scene.objects.size(); ++i) {
            if (!v->hasSpheres_[i]) continue;
            const TriangleMesh* mesh = &scene.objects[i].mesh;
            if (mesh->NumTriangles() <= opt.smallMeshTriangles) {
                v->ownSmall_[i] = std::make_unique<TriangleOccluder>(
                    TriangleOccluder::Build(std::span(&mesh, 1)));
            }
            // A convex mesh shadows itself only for the lights behind a point's own triangle
            // (those in front of its shading normal's plane): a few rays, no map.
            if (mapPolicy && maps[i].maxProbes > 0 && !v->ownSupport_[i]->Convex()) {
                bool hit = false;
                SPHOCC_TRY(SelfVisibilityMap map,
                           CachedSelfVisibilityMap(
                               *mesh, *v->ownScenes_[i],
                               v->OwnOffset(uint32_t(i), rs->ObjectOffset(uint32_t(i))), maps[i],
                               mapCache, &hit));
                (hit ? v->mapCacheHits_ : v->mapCacheMisses_)++;
                v->ownMaps_[i] = std::make_unique<SelfVisibilityMap>(std::move(map));
            }
        }
    }
    if (!exactMeshes.empty()) {
        SPHOCC_TRY(ExactScene exact, ExactScene::Build(exactMeshes));
        v->exactObjects_.emplace(std::move(exact));
        // Grown by twice the largest offset of the meshes inside (a conservative bound of the
        // points' per-triangle offsets) and by 1e-5 of the coordinates' magnitude, far above the
        // segment arithmetic's rounding.
        auto grown = [&](Bounds3f b, float eps) {
            float mag = 1.0f;
            for (int a = 0; a < 3; ++a) {
                mag = std::max({mag, std::abs(b.lower[a]), std::abs(b.upper[a])});
            }
            const Vec3f pad(2.0f * eps + 1e-5f * mag);
            b.lower = b.lower - pad;
            b.upper = b.upper + pad;
            return b;
        };
        Bounds3f all;
        for (const TriangleMesh* m : exactMeshes) all.Extend(m->Bounds());
        v->exactBoxes_.push_back(grown(all, *std::max_element(exactEps.begin(), exactEps.end())));
        if (exactMeshes.size() > 1 && exactMeshes.size() <= kMaxExactBoxes) {
            for (size_t m = 0; m < exactMeshes.size(); ++m) {
                v->exactBoxes_.push_back(grown(exactMeshes[m]->Bounds(), exactEps[m]));
            }
        }
    }
    v->rs_ = std::move(rs);
    return v;
}

const char* SphereVisibility::Name() const {
    return opt_.mode == VisibilityMode::Hybrid ? "hybrid" : "spheres";
}

SphereVisibility::CounterSlot& SphereVisibility::Slot() const {
    static std::atomic<uint32_t> nextThread{0};
    thread_local const uint32_t thread = nextThread.fetch_add(1, kRelaxed);
    return counters_[thread % kSlots];
}

VisibilityCounters SphereVisibility::Counters() const {
    VisibilityCounters c;
    for (const CounterSlot& s : counters_) {
        c.directQueries += s.direct.load(kRelaxed);
        c.indirectQueries += s.indirect.load(kRelaxed);
        c.blocked += s.blocked.load(kRelaxed);
        c.sphereQueries += s.sphereQueries.load(kRelaxed);
        c.exactRays += s.exactRays.load(kRelaxed);
        c.mapLookups += s.mapLookups.load(kRelaxed);
        c.smallMeshSegments += s.smallMeshSegments.load(kRelaxed);
    }
    return c;
}

void SphereVisibility::Occluded(const ShadingPoint& x, std::span<const Vec3f> lights,
                                LightKind kind, std::span<uint8_t> blocked) const {
    OccludedCounted(x, lights, kind, blocked, true);
}

void SphereVisibility::OccludedCounted(const ShadingPoint& x, std::span<const Vec3f> lights,
                                       LightKind kind, std::span<uint8_t> blocked,
                                       bool small) const {
    uint64_t sphereTests = 0, rays = 0, lookups = 0, segments = 0;
    if (opt_.mode == VisibilityMode::Hybrid && kind == LightKind::Direct) {
        rays = OccludedExact(rs_->Exact(), rs_->OffsetAt(x), x, lights, blocked);
    } else {
        rays = SphereQuery(x, lights, blocked, &sphereTests, &lookups, &segments, small);
    }
    uint64_t n = 0;
    for (size_t i = 0; i < lights.size(); ++i) n += blocked[i];
    Count(kind, lights.size(), n, sphereTests, rays, lookups, segments);
}

void SphereVisibility::Count(LightKind kind, uint64_t queries, uint64_t blocked,
                             uint64_t sphereQueries, uint64_t rays, uint64_t lookups,
                             uint64_t segments) const {
    CounterSlot& slot = Slot();
    (kind == LightKind::Direct ? slot.direct : slot.indirect).fetch_add(queries, kRelaxed);
    if (blocked) slot.blocked.fetch_add(blocked, kRelaxed);
    if (sphereQueries) slot.sphereQueries.fetch_add(sphereQueries, kRelaxed);
    if (rays) slot.exactRays.fetch_add(rays, kRelaxed);
    if (lookups) slot.mapLookups.fetch_add(lookups, kRelaxed);
    if (segments) slot.smallMeshSegments.fetch_add(segments, kRelaxed);
}

namespace {

// Direct queries of a block go through OccludedAmong when at most this many spheres meet the
// hull of the block and the emitters, or at most a quarter of the set (docs/occlusion.md, "Tile
// culling"): its per-sphere terms cost about as much as the linear search's terms and tests of
// four spheres (many objects: 20-35% less CPU in the render of the suite's "many" scene).
constexpr size_t kDirectAmongMaxSpheres = 48;
constexpr size_t kDirectAmongMaxShare = 4;  // at most 1 / kDirectAmongMaxShare of the set

// The per-thread tile context: the cull of the current tile and a query object. Written on every
// query by its thread: on cache lines of its own (alignas, and AlignedVector buffers), whatever
// the heap puts beside it (docs/visibility.md, "Per-thread scratch").
struct alignas(kCacheLinePair) SphereTile final : VisibilityTile {
    TileCull cull;
    OccluderQuery query;
    bool ready = false;
    bool directFree = false;  // no sphere can block a Direct query of the tile
    // Direct queries over these spheres alone (the ones meeting the hull of the tile's origins
    // and the emitters), when they are few.
    bool directAmong = false;
    AlignedVector<uint32_t> directSpheres;
    AlignedVector<uint32_t> kept, blocked;  // per word of TileCull::kWord lights
    // The small "exact" meshes (TriangleOccluder): the tile's lights their groups may block,
    // and whether they may block a Direct query of the tile; the candidates of one query.
    TileCull smallCull;
    bool smallDirect = true;
    AlignedVector<Vec3f> smallLights;
    AlignedVector<uint8_t> smallBlocked;
    AlignedVector<uint32_t> smallIndex;
};

}  // namespace

std::unique_ptr<VisibilityTile> SphereVisibility::NewTile() const {
    // The "exact" objects' rays and the "map" policy's own-object lookups run after the tile
    // paths; the "exact" policy casts rays per point. At every sphere count (measured up to 5000
    // on the demo: docs/occlusion.md, "Tile culling").
    if (set_.Empty() || opt_.selfShadow == SelfShadowMode::Exact) {
        return nullptr;
    }
    return std::make_unique<SphereTile>();
}

void SphereVisibility::BeginTile(VisibilityTile& tile, const Sphere& bound,
                                 std::span<const Vec3f> lights, const Sphere& emitters) const {
    SphereTile& st = static_cast<SphereTile&>(tile);
    // The queries start at x + n eps (|n| = 1 up to rounding): the ball grows by eps, here the
    // bound of every point's offset (the tile's points are not known yet).
    const float eps = rs_->MaxOffset();
    const bool finite = std::isfinite(bound.radius) && IsFinite(bound.centre);
    const Sphere origins{bound.centre, bound.radius + 1.01f * eps};
    st.ready = finite;
    if (st.ready) {
        st.cull.Reset(set_, origins.centre, origins.radius, lights);
        // A segment that meets a small mesh's triangle meets its group's ball: the same cull.
        if (!smallBounds_.Empty()) {
            st.smallCull.Reset(smallBounds_, origins.centre, origins.radius, lights);
        }
    }
    st.smallDirect = !finite || smallBounds_.Empty() || !(emitters.radius >= 0) ||
                     !IsFinite(emitters.centre) || !std::isfinite(emitters.radius) ||
                     AnySphereMayBlock(smallBounds_, origins, emitters);
    // Hybrid answers Direct queries with exact rays: no culling there.
    const bool direct = finite && opt_.mode != VisibilityMode::Hybrid && emitters.radius >= 0 &&
                        IsFinite(emitters.centre) && std::isfinite(emitters.radius);
    const size_t nDirect =
        direct ? SpheresMayBlock(set_, origins, emitters, st.directSpheres) : set_.Size();
    st.directFree = direct && nDirect == 0;
    // A short list: the linear kernel over it beats the Tree search over the whole set.
    st.directAmong =
        direct && nDirect > 0 &&
        (nDirect <= kDirectAmongMaxSpheres || kDirectAmongMaxShare * nDirect <= set_.Size());
}

void SphereVisibility::OccludedInTile(VisibilityTile& tile, const ShadingPoint& x,
                                      std::span<const Vec3f> lights,
                                      std::span<const uint32_t> selected, LightKind kind,
                                      std::span<uint8_t> blocked) const {
    SphereTile& st = static_cast<SphereTile&>(tile);
    const float eps = rs_->OffsetAt(x);
    const Vec3f org = x.p + x.n * eps;
    const float minD2 = NearLightLimit2(eps);
    // The "exact" objects' rays and the own object under the "map" policy, after the sphere
    // answers (ExactObjects, OwnObject).
    // small: whether the small "exact" meshes are tested on every light (else by the tile's
    // cull, or not at all); segments: those already tested against them.
    auto own = [&](uint64_t n, uint64_t sphereQueries, bool small, uint64_t segments = 0) {
        uint64_t lookups = 0;
        std::span<uint8_t> b = blocked.first(lights.size());
        const uint64_t rays = ExactObjects(org, eps, lights, b, &segments, small) +
                              OwnObject(x, org, lights, b, &lookups, &segments);
        if (rays || lookups || segments) {
            n = 0;
            for (uint8_t v : b) n += v;
        }
        Count(kind, lights.size(), n, sphereQueries, rays, lookups, segments);
    };
    if (kind == LightKind::Direct && st.directFree) {
        // No sphere meets the hull of the tile's origins and the emitters.
        std::fill(blocked.begin(), blocked.begin() + lights.size(), uint8_t(0));
        own(0, lights.size(), st.smallDirect);
        return;
    }
    if (kind == LightKind::Direct && st.directAmong) {
        // tileOnly: nothing derived in Reset; OccludedAmong derives its spheres.
        st.query.Reset(set_, org, x.n, PointQueryOptions(opt_, x, true));
        st.query.OccludedAmong(st.directSpheres, lights, blocked);
        // The near-light rule (IsNearLight), as in SphereQuery.
        uint64_t n = 0;
        for (size_t j = 0; j < lights.size(); ++j) {
            if (blocked[j] && IsNearLight(lights[j], org, minD2)) blocked[j] = 0;
            n += blocked[j];
        }
        own(n, lights.size(), st.smallDirect);
        return;
    }
    if (!st.ready || kind == LightKind::Direct) {
        // Occluded, with the tile's cull of the small meshes for its Direct queries.
        OccludedCounted(x, lights, kind, blocked, kind != LightKind::Direct || st.smallDirect);
        return;
    }
    const size_t nWords = st.cull.NumWords();
    st.kept.resize(nWords);
    st.blocked.resize(nWords);
    // The 16-light words are the halves of the caller's 32-bit words (a loop that vectorises).
    static_assert(TileCull::kWord == 16);
    const size_t pairs = std::min(selected.size(), nWords / 2);
    uint32_t* kept = st.kept.data();
    for (size_t j = 0; j < pairs; ++j) {
        kept[2 * j] = selected[j] & 0xffffu;
        kept[2 * j + 1] = selected[j] >> 16;
    }
    for (size_t w = 2 * pairs; w < nWords; ++w) {
        kept[w] = w / 2 < selected.size() ? (selected[w / 2] >> (16 * (w % 2))) & 0xffffu : 0u;
    }
    st.query.Reset(set_, org, x.n, PointQueryOptions(opt_, x, true));
    st.query.OccludedTile(st.cull, st.kept, st.blocked);
    // Back to the caller's compacted order (lights[j] = the j-th selected tile light), with the
    // near-light rule (IsNearLight), as in SphereQuery.
    uint64_t n = st.cull.Scatter(st.kept, st.blocked, org, minD2, blocked.first(lights.size()));
    uint64_t segments = 0;
    if (!smallBounds_.Empty()) {
        // The small meshes, on the lights their groups may block from the tile (still open).
        st.smallLights.clear();
        st.smallIndex.clear();
        size_t base = 0;
        for (size_t w = 0; w < nWords; ++w) {
            const uint32_t kb = kept[w];
            if (!kb) continue;
            for (uint32_t c = kb & st.smallCull.WordLanes(w); c; c &= c - 1) {
                const uint32_t j = uint32_t(base) +
                                   uint32_t(std::popcount(kb & ((1u << std::countr_zero(c)) - 1u)));
                if (j < lights.size() && !blocked[j]) {
                    st.smallLights.push_back(lights[j]);
                    st.smallIndex.push_back(j);
                }
            }
            base += size_t(std::popcount(kb));
        }
        if (!st.smallIndex.empty()) {
            st.smallBlocked.assign(st.smallIndex.size(), 0);
            segments = smallExact_.Occluded(org, eps, st.smallLights, st.smallBlocked, minD2);
            for (size_t k = 0; k < st.smallIndex.size(); ++k) {
                if (st.smallBlocked[k]) {
                    blocked[st.smallIndex[k]] = 1;
                    ++n;
                }
            }
        }
    }
    own(n, lights.size(), false, segments);
}

uint64_t SphereVisibility::SphereQuery(const ShadingPoint& x, std::span<const Vec3f> lights,
                                       std::span<uint8_t> blocked, uint64_t* sphereTests,
                                       uint64_t* lookups, uint64_t* segments, bool small) const {
    // One query object per thread: Reset() reuses its buffers for every shading point. The
    // buffers own their cache lines (AlignedVector), as the tile context's.
    thread_local OccluderQuery query;
    thread_local AlignedVector<Vec3f> points;
    thread_local AlignedVector<uint32_t> index;
    thread_local AlignedVector<uint8_t> result, sortedRes;
    thread_local AlignedVector<Vec3f> sorted;
    thread_local std::vector<uint64_t> keys;

    const float eps = rs_->OffsetAt(x);
    const Vec3f org = x.p + x.n * eps;
    if (set_.Empty()) {
        // No spheres: the exact objects and the own object alone (each applies the near-light
        // rule itself).
        std::fill(blocked.begin(), blocked.begin() + lights.size(), uint8_t(0));
        return ExactObjects(org, eps, lights, blocked, segments, small) +
               OwnObject(x, org, lights, blocked, lookups, segments);
    }
    const float minD2 = NearLightLimit2(eps);
    // The near-light rule (IsNearLight, occluder_query.h). Usually every light is farther than
    // 2 eps: then query the caller's arrays in place. (Counted at the active instruction set:
    // IsNearLight's fused multiply-adds are calls into libm in this baseline code.)
    const bool allFar = OccluderQuery::CountNearLights(lights, org, minD2) == 0;
    std::span<const Vec3f> pts = lights;
    std::span<uint8_t> res = blocked.first(lights.size());
    if (!allFar) {
        points.clear();
        index.clear();
        for (size_t i = 0; i < lights.size(); ++i) {
            blocked[i] = 0;
            if (IsNearLight(lights[i], org, minD2)) continue;
            points.push_back(lights[i]);
            index.push_back(uint32_t(i));
        }
        if (points.empty()) return 0;
        result.resize(points.size());
        pts = points;
        res = result;
    }
    auto out = [&](size_t j) -> uint8_t& { return allFar ? blocked[j] : blocked[index[j]]; };
    std::fill(res.begin(), res.end(), uint8_t(0));

    // Sphere test (section 2), with the section 4.2 self-shadowing policy.
    {
        query.Reset(set_, org, x.n, PointQueryOptions(opt_, x, false));
        if (query.Search() == OccluderSearch::Tree && pts.size() >= kSpatialOrderMinLights &&
            set_.Size() * ((pts.size() + 15) / 16) >= kSpatialOrderMinWork) {
            // Area-light samples in lattice order spread every light vector over the whole
            // emitter; in Morton order a vector covers a patch of it, which the Tree search's
            // per-vector cone cull can use (SpatialOrder). Each light's answer is the same.
            SpatialOrder(pts, keys, sorted);
            sortedRes.assign(pts.size(), 0);
            query.Occluded(sorted, sortedRes);
            for (size_t k = 0; k < pts.size(); ++k) res[uint32_t(keys[k])] = sortedRes[k];
        } else {
            query.Occluded(pts, res);
        }
        *sphereTests += pts.size();
    }

    // Exact rays for what the spheres left open: the "exact" objects; then the shading point's
    // own sphere object under the "exact" and "map" self-shadow policies (OwnObject).
    if (!allFar) {
        for (size_t j = 0; j < pts.size(); ++j) out(j) = res[j];
    }
    uint64_t nRays = ExactObjects(org, eps, lights, blocked, segments, small);
    nRays += OwnObject(x, org, lights, blocked, lookups, segments);
    return nRays;
}

uint64_t SphereVisibility::ExactObjects(const Vec3f& org, float eps, std::span<const Vec3f> lights,
                                        std::span<uint8_t> blocked, uint64_t* segments,
                                        bool small) const {
    const float minD2 = NearLightLimit2(eps);
    if (small) *segments += smallExact_.Occluded(org, eps, lights, blocked, minD2);
    if (!exactObjects_) return 0;
    thread_local AlignedVector<Vec3f> dirs;
    thread_local AlignedVector<float> tfar;
    thread_local AlignedVector<uint32_t> rayIndex;
    thread_local AlignedVector<uint8_t> rays;
    // The open segments that meet the boxes (SegmentBoxFilter: the slab test of SegmentMeetsBox,
    // lane-wise at the active instruction set).
    // (The buffers only grow: no fill per call.)
    const size_t need = lights.size() + SegmentBoxFilter::kSlack;
    if (dirs.size() < need) {
        dirs.resize(need);
        tfar.resize(need);
        rayIndex.resize(need);
    }
    const size_t n = SegmentBoxFilter::Candidates(org, eps, lights, blocked, minD2, exactBoxes_,
                                                  dirs.data(), tfar.data(), rayIndex.data());
    if (n == 0) return 0;
    rays.assign(n, 0);
    exactObjects_->OccludedBatch(org, std::span(dirs.data(), n), std::span(tfar.data(), n), 0.0f,
                                 rays);
    for (size_t k = 0; k < n; ++k) blocked[rayIndex[k]] = rays[k];
    return n;
}

float SphereVisibility::OwnOffset(uint32_t object, float eps) const {
    return std::max(eps, 2.0f * ownSupport_[object]->Margin());
}

uint64_t SphereVisibility::OwnObject(const ShadingPoint& x, const Vec3f& pointOrg,
                                     std::span<const Vec3f> lights, std::span<uint8_t> blocked,
                                     uint64_t* lookups, uint64_t* segments) const {
    if (x.object >= ownScenes_.size() || !ownScenes_[x.object]) return 0;
    const float pointEps = rs_->OffsetAt(x), eps = OwnOffset(x.object, pointEps);
    const Vec3f org = eps == pointEps ? pointOrg : x.p + x.n * eps;
    const float minD2 = NearLightLimit2(eps);
    // The lights in front of a supporting triangle: marked kFront while the map and the rays
    // skip them (both skip lights that are not 0), then unblocked.
    constexpr uint8_t kFront = 3;
    const size_t front = x.prim == ShadingPoint::kNoPrim
                             ? 0
                             : ownSupport_[x.object]->Clear(x.prim, org, lights, blocked, kFront);
    if (const TriangleOccluder* small = ownSmall_[x.object].get()) {
        // A small mesh (no map): its triangles, for the lights still 0.
        *segments += small->Occluded(org, eps, lights, blocked, minD2);
        if (front > 0) {
            for (uint8_t& b : blocked) b = b == kFront ? 0 : b;
        }
        return 0;
    }
    const SelfVisibilityMap* map = ownMaps_[x.object].get();
    // With a map, rays only for the lights it marks kAsk; without one, for every open light.
    const bool mapped = map && x.prim != ShadingPoint::kNoPrim &&
                        map->Occluded(x.prim, x.u, x.v, x.n, org, lights, blocked, minD2, lookups);
    // The own object's triangles alone, 16 rays at a time.
    thread_local AlignedVector<Vec3f> ownDirs;
    thread_local AlignedVector<float> ownTfar;
    thread_local AlignedVector<uint32_t> ownIndex;
    thread_local AlignedVector<uint8_t> ownRays;
    ownDirs.clear();
    ownTfar.clear();
    ownIndex.clear();
    for (size_t j = 0; j < lights.size(); ++j) {
        if (mapped ? blocked[j] != SelfVisibilityMap::kAsk
                   : blocked[j] || IsNearLight(lights[j], org, minD2)) {
            continue;
        }
        const Vec3f d = lights[j] - org;
        ownDirs.push_back(d);
        ownTfar.push_back(1.0f - eps / Length(d));
        ownIndex.push_back(uint32_t(j));
    }
    if (front > 0) {
        for (uint8_t& b : blocked) b = b == kFront ? 0 : b;
    }
    if (ownDirs.empty()) return 0;
    ownRays.assign(ownDirs.size(), 0);
    ownScenes_[x.object]->OccludedBatch(org, ownDirs, ownTfar, 0.0f, ownRays);
    for (size_t m = 0; m < ownIndex.size(); ++m) blocked[ownIndex[m]] = ownRays[m];
    return ownDirs.size();
}

}  // namespace sphocc
