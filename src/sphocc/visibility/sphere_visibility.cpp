// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The sphere-occluder back-end: per shading point one OccluderQuery (paper section 2's
// precomputation), exact rays for the rest, and the self-shadowing policies of section 4.2.
#include <algorithm>
#include <bit>
#include <cmath>

#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/occlusion/tile_cull.h>
#include <sphocc/render/exact_visibility.h>
#include <sphocc/visibility/sphere_visibility.h>

namespace sphocc {

namespace {

SelfShadow QuerySelfShadow(SelfShadowMode mode) {
    switch (mode) {
        case SelfShadowMode::None:
            return SelfShadow::None;
        case SelfShadowMode::Exclude:
        case SelfShadowMode::Exact:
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
    const std::vector<std::vector<Sphere>>& spheres, const VisibilityOptions& opt) {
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
    std::vector<const TriangleMesh*> exactMeshes;
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const SceneObject& o = scene.objects[i];
        if (o.occluder == OccluderMode::Exact) exactMeshes.push_back(&o.mesh);
        if (o.occluder != OccluderMode::Spheres || i >= spheres.size() || spheres[i].empty()) {
            continue;
        }
        v->hasSpheres_[i] = 1;
        all.insert(all.end(), spheres[i].begin(), spheres[i].end());
        ids.insert(ids.end(), spheres[i].size(), uint32_t(i));
    }
    SPHOCC_TRY(v->set_, OccluderSet::Create(all, ids, where));
    // The "exact" self-shadow policy's rays: one Embree scene per sphere object.
    v->ownScenes_.resize(scene.objects.size());
    if (opt.selfShadow == SelfShadowMode::Exact) {
        for (size_t i = 0; i < scene.objects.size(); ++i) {
            if (!v->hasSpheres_[i]) continue;
            const TriangleMesh* mesh = &scene.objects[i].mesh;
            SPHOCC_TRY(ExactScene own, ExactScene::Build(std::span(&mesh, 1)));
            v->ownScenes_[i] = std::make_unique<ExactScene>(std::move(own));
        }
    }
    if (!exactMeshes.empty()) {
        SPHOCC_TRY(ExactScene exact, ExactScene::Build(exactMeshes));
        v->exactObjects_.emplace(std::move(exact));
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
    }
    return c;
}

void SphereVisibility::Occluded(const ShadingPoint& x, std::span<const Vec3f> lights,
                                LightKind kind, std::span<uint8_t> blocked) const {
    uint64_t sphereTests = 0, rays = 0;
    if (opt_.mode == VisibilityMode::Hybrid && kind == LightKind::Direct) {
        rays = OccludedExact(rs_->Exact(), rs_->Offset(), x, lights, blocked);
    } else {
        rays = SphereQuery(x, lights, blocked, &sphereTests);
    }
    uint64_t n = 0;
    for (size_t i = 0; i < lights.size(); ++i) n += blocked[i];
    Count(kind, lights.size(), n, sphereTests, rays);
}

void SphereVisibility::Count(LightKind kind, uint64_t queries, uint64_t blocked,
                             uint64_t sphereQueries, uint64_t rays) const {
    CounterSlot& slot = Slot();
    (kind == LightKind::Direct ? slot.direct : slot.indirect).fetch_add(queries, kRelaxed);
    if (blocked) slot.blocked.fetch_add(blocked, kRelaxed);
    if (sphereQueries) slot.sphereQueries.fetch_add(sphereQueries, kRelaxed);
    if (rays) slot.exactRays.fetch_add(rays, kRelaxed);
}

namespace {

// Direct queries of a block go through OccludedAmong when at most this many spheres meet the
// hull of the block and the emitters (docs/visibility.md, "Tile culling").
constexpr size_t kDirectAmongMaxSpheres = 48;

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
};

}  // namespace

std::unique_ptr<VisibilityTile> SphereVisibility::NewTile() const {
    const bool ownExact = opt_.selfShadow == SelfShadowMode::Exact;
    // At every sphere count (measured up to 5000 on the demo: docs/occlusion.md, "Tile culling").
    if (set_.Empty() || exactObjects_ || ownExact || opt_.soft) {
        return nullptr;
    }
    return std::make_unique<SphereTile>();
}

void SphereVisibility::BeginTile(VisibilityTile& tile, const Sphere& bound,
                                 std::span<const Vec3f> lights, const Sphere& emitters) const {
    SphereTile& st = static_cast<SphereTile&>(tile);
    // The queries start at x + n eps (|n| = 1 up to rounding): the ball grows by eps.
    const float eps = rs_->Offset();
    const bool finite = std::isfinite(bound.radius) && IsFinite(bound.centre);
    const Sphere origins{bound.centre, bound.radius + 1.01f * eps};
    st.ready = finite;
    if (st.ready) st.cull.Reset(set_, origins.centre, origins.radius, lights);
    // Hybrid answers Direct queries with exact rays: no culling there.
    const bool direct = finite && opt_.mode != VisibilityMode::Hybrid && emitters.radius >= 0 &&
                        IsFinite(emitters.centre) && std::isfinite(emitters.radius);
    const size_t nDirect =
        direct ? SpheresMayBlock(set_, origins, emitters, st.directSpheres) : set_.Size();
    st.directFree = direct && nDirect == 0;
    // A short list: the linear kernel over it beats the Tree search over the whole set.
    st.directAmong = direct && nDirect > 0 && nDirect <= kDirectAmongMaxSpheres;
}

void SphereVisibility::OccludedInTile(VisibilityTile& tile, const ShadingPoint& x,
                                      std::span<const Vec3f> lights,
                                      std::span<const uint32_t> selected, LightKind kind,
                                      std::span<uint8_t> blocked) const {
    SphereTile& st = static_cast<SphereTile&>(tile);
    if (kind == LightKind::Direct && st.directFree) {
        // No sphere meets the hull of the tile's origins and the emitters.
        std::fill(blocked.begin(), blocked.begin() + lights.size(), uint8_t(0));
        Count(LightKind::Direct, lights.size(), 0, lights.size());
        return;
    }
    const float eps = rs_->Offset();
    const Vec3f org = x.p + x.n * eps;
    const float minD2 = NearLightLimit2(eps);
    if (kind == LightKind::Direct && st.directAmong) {
        // tileOnly: only the cluster cones in Reset; OccludedAmong derives its spheres.
        st.query.Reset(set_, org, x.n, PointQueryOptions(opt_, x, true));
        st.query.OccludedAmong(st.directSpheres, lights, blocked);
        // The near-light rule (IsNearLight), as in SphereQuery.
        uint64_t n = 0;
        for (size_t j = 0; j < lights.size(); ++j) {
            if (blocked[j] && IsNearLight(lights[j], org, minD2)) blocked[j] = 0;
            n += blocked[j];
        }
        Count(LightKind::Direct, lights.size(), n, lights.size());
        return;
    }
    if (!st.ready || kind == LightKind::Direct) {
        Occluded(x, lights, kind, blocked);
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
    const uint64_t n =
        st.cull.Scatter(st.kept, st.blocked, org, minD2, blocked.first(lights.size()));
    Count(LightKind::Indirect, lights.size(), n, lights.size());
}

uint64_t SphereVisibility::SphereQuery(const ShadingPoint& x, std::span<const Vec3f> lights,
                                       std::span<uint8_t> blocked, uint64_t* sphereTests) const {
    // One query object per thread: Reset() reuses its buffers for every shading point. The
    // buffers own their cache lines (AlignedVector), as the tile context's.
    thread_local OccluderQuery query;
    thread_local AlignedVector<Vec3f> points, dirs;
    thread_local AlignedVector<float> tfar, trans;
    thread_local AlignedVector<uint32_t> index, rayIndex;
    thread_local AlignedVector<uint8_t> result;

    const float eps = rs_->Offset();
    const Vec3f org = x.p + x.n * eps;
    const float minD2 = NearLightLimit2(eps);
    // The near-light rule (IsNearLight, occluder_query.h). Usually every light is farther than
    // 2 eps: then query the caller's arrays in place. (No early exit: the count vectorises, and
    // the check is cheaper than a branch per light.)
    uint32_t nNear = 0;
    for (const Vec3f& y : lights) nNear += IsNearLight(y, org, minD2);
    const bool allFar = nNear == 0;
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
    if (!set_.Empty()) {
        query.Reset(set_, org, x.n, PointQueryOptions(opt_, x, false));
        if (opt_.soft) {
            trans.assign(pts.size(), 1.0f);
            query.Transmittance(pts, trans);
            for (size_t j = 0; j < pts.size(); ++j) res[j] = trans[j] < 0.5f;
        } else {
            query.Occluded(pts, res);
        }
        *sphereTests += pts.size();
    }

    // Exact rays for what the spheres left open: the "exact" objects, and under the "exact"
    // self-shadow policy the shading point's own sphere object.
    const bool ownExact = opt_.selfShadow == SelfShadowMode::Exact &&
                          x.object < hasSpheres_.size() && hasSpheres_[x.object];
    if (!exactObjects_ && !ownExact) {
        if (!allFar) {
            for (size_t j = 0; j < pts.size(); ++j) out(j) = res[j];
        }
        return 0;
    }
    dirs.clear();
    tfar.clear();
    rayIndex.clear();
    for (size_t j = 0; j < pts.size(); ++j) {
        if (res[j]) {
            out(j) = 1;
            continue;
        }
        Vec3f d = pts[j] - org;
        dirs.push_back(d);
        tfar.push_back(1.0f - eps / Length(d));
        rayIndex.push_back(allFar ? uint32_t(j) : index[j]);
    }
    if (dirs.empty()) return 0;
    uint64_t nRays = 0;
    thread_local AlignedVector<uint8_t> rays;
    rays.assign(dirs.size(), 0);
    if (exactObjects_) {
        exactObjects_->OccludedBatch(org, dirs, tfar, 0.0f, rays);
        nRays += dirs.size();
    }
    if (ownExact) {
        // The own object's triangles alone, 16 rays at a time: only the rays still open.
        thread_local AlignedVector<Vec3f> ownDirs;
        thread_local AlignedVector<float> ownTfar;
        thread_local AlignedVector<uint32_t> ownIndex;
        thread_local AlignedVector<uint8_t> ownRays;
        ownDirs.clear();
        ownTfar.clear();
        ownIndex.clear();
        for (size_t k = 0; k < dirs.size(); ++k) {
            if (rays[k]) continue;
            ownDirs.push_back(dirs[k]);
            ownTfar.push_back(tfar[k]);
            ownIndex.push_back(uint32_t(k));
        }
        if (!ownDirs.empty()) {
            ownRays.assign(ownDirs.size(), 0);
            ownScenes_[x.object]->OccludedBatch(org, ownDirs, ownTfar, 0.0f, ownRays);
            for (size_t m = 0; m < ownIndex.size(); ++m) rays[ownIndex[m]] = ownRays[m];
            nRays += ownDirs.size();
        }
    }
    for (size_t k = 0; k < dirs.size(); ++k) blocked[rayIndex[k]] = rays[k];
    return nRays;
}

}  // namespace sphocc
