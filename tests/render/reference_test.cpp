// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The accuracy check of docs/rendering.md: the VPL renderer against the converged path tracer on
// the Cornell box, region by region (direct light within 2%, full global illumination within 5%).
#include <gtest/gtest.h>

#include <sphocc/render/exact_visibility.h>
#include <sphocc/render/path_tracer.h>
#include <sphocc/render/region_compare.h>
#include <sphocc/render/render.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/scene/builtin_scenes.h>

namespace sphocc {
namespace {

struct Pair {
    Image vpl, reference;
};

Pair RenderBoth(const Scene& scene, const PathTracerOptions& pt) {
    auto rs = PrepareScene(scene);
    EXPECT_TRUE(rs.ok());
    auto vis = MakeExactVisibility(*rs);
    RenderOptions options;
    auto a = Render(scene, *rs, *vis, options);
    auto b = RenderPathTraced(scene, *rs, pt, options);
    EXPECT_TRUE(a.ok() && b.ok());
    return {std::move(a).value(), std::move(b).value()};
}

void ExpectRegionsWithin(const Scene& scene, const Pair& p, double tolerance) {
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs.ok());
    std::vector<uint32_t> ids = (*rs)->PixelObjects(scene.camera);
    auto regions = CompareObjectRegions(p.vpl, p.reference, ids, scene, 16);
    ASSERT_GE(regions.size(), 7u);
    for (const RegionComparison& r : regions) {
        EXPECT_LT(std::abs(r.relDiff), tolerance)
            << r.name << ": " << r.pixels << " px, VPL " << r.meanA.x << " " << r.meanA.y << " "
            << r.meanA.z << " vs reference " << r.meanB.x << " " << r.meanB.y << " " << r.meanB.z;
    }
}

TEST(Reference, CornellDirectLightWithinTwoPercent) {
    CornellSceneOptions co;
    co.width = co.height = 32;
    Scene scene = MakeCornellScene(co);
    scene.render.photons = 0;
    scene.render.lightSamples = 64;
    scene.render.spp = 4;
    PathTracerOptions pt;
    pt.directOnly = true;
    pt.spp = 64;
    pt.lightSamples = 8;
    ExpectRegionsWithin(scene, RenderBoth(scene, pt), 0.02);
}

// The blocks' visible faces get no direct light: their indirect light comes from the VPLs on the
// floor and walls next to them, few at any budget, so their region means carry the VPL set's
// noise (about 10% at 2000 photons, 5% at 8000, 1-2% at 32000; docs/rendering.md). 32000 photons
// bring that noise well below the 5% bound, so what the test measures is the bias (the clamp's,
// under 1% in every region when converged). The path tracer needs 1024 paths per pixel to be
// converged to about 1% in the blocks' regions.
TEST(Reference, CornellGlobalIlluminationWithinFivePercent) {
    CornellSceneOptions co;
    co.width = co.height = 32;
    Scene scene = MakeCornellScene(co);
    scene.render.photons = 32000;
    scene.render.lightSamples = 16;
    scene.render.spp = 1;
    PathTracerOptions pt;
    pt.spp = 1024;
    pt.lightSamples = 2;
    ExpectRegionsWithin(scene, RenderBoth(scene, pt), 0.05);
}

}  // namespace
}  // namespace sphocc
