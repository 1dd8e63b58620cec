// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The exact Visibility back-end: Embree occlusion rays with self-intersection offsets.
#include <vector>

#include <sphocc/core/cache_line.h>
#include <sphocc/render/exact_visibility.h>
#include <sphocc/render/render_scene.h>

namespace sphocc {

namespace {

// Both ends of a connection lie on surfaces. The origin moves off its surface along the shading
// normal by the shading point's offset (RenderScene::OffsetAt); the light points come lifted off
// theirs by their own (VPLs, emitter samples), and the far end is pulled back along the segment
// by the origin's offset as well (tfar = 1 - offset / length with the unnormalised direction
// y - origin), for a light point given on a surface. Segments shorter than twice the offset are
// reported unblocked. See docs/rendering.md, "Self-intersection offsets".
class ExactVisibility final : public Visibility {
  public:
    explicit ExactVisibility(std::shared_ptr<const RenderScene> rs) : rs_(std::move(rs)) {}

    void Occluded(const ShadingPoint& x, std::span<const Vec3f> lights, LightKind,
                  std::span<uint8_t> blocked) const override {
        OccludedExact(rs_->Exact(), rs_->OffsetAt(x), x, lights, blocked);
    }

    const char* Name() const override { return "exact"; }

  private:
    std::shared_ptr<const RenderScene> rs_;
};

}  // namespace

uint64_t OccludedExact(const ExactScene& scene, float offset, const ShadingPoint& x,
                       std::span<const Vec3f> lights, std::span<uint8_t> blocked) {
    // Per-thread scratch on cache lines of its own (cache_line.h).
    thread_local CacheLineVector<Vec3f> dirs;
    thread_local CacheLineVector<float> tfar;
    thread_local CacheLineVector<uint32_t> index;
    thread_local CacheLineVector<uint8_t> result;
    const float eps = offset;
    const Vec3f org = x.p + x.n * eps;
    dirs.clear();
    tfar.clear();
    index.clear();
    for (size_t i = 0; i < lights.size(); ++i) {
        Vec3f d = lights[i] - org;
        float len = Length(d);
        blocked[i] = 0;
        if (!(len > 2.0f * eps)) continue;
        dirs.push_back(d);
        tfar.push_back(1.0f - eps / len);
        index.push_back(uint32_t(i));
    }
    if (dirs.empty()) return 0;
    result.assign(dirs.size(), 0);
    scene.OccludedBatch(org, dirs, tfar, 0.0f, result);
    for (size_t j = 0; j < index.size(); ++j) blocked[index[j]] = result[j];
    return dirs.size();
}

std::unique_ptr<Visibility> MakeExactVisibility(std::shared_ptr<const RenderScene> rs) {
    return std::make_unique<ExactVisibility>(std::move(rs));
}

}  // namespace sphocc
