// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Sphere-set generation pipeline (paper section 3, steps 1-5).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <optional>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <sphocc/core/log.h>
#include <sphocc/core/timer.h>
#include <sphocc/delaunay/delaunay.h>
#include <sphocc/math/rng.h>
#include <sphocc/mesh/surface_sampling.h>
#include <sphocc/spheres/generate.h>

namespace sphocc {

SphereD Circumsphere(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d) {
    Vec3d u = b - a, v = c - a, w = d - a;
    double det = Dot(u, Cross(v, w));
    Vec3d num = Cross(v, w) * LengthSquared(u) + Cross(w, u) * LengthSquared(v) +
                Cross(u, v) * LengthSquared(w);
    Vec3d offset = num / (2.0 * det);
    return {a + offset, Length(offset)};
}

size_t DefaultSphereSamples(const TriangleMesh& mesh) {
    // A large mesh's own stages (loading, the filters' BVH) take the time more samples need.
    const size_t cap = mesh.NumTriangles() > kLargeMeshTriangles ? kDefaultSphereSamplesLarge
                                                                 : kDefaultSphereSamples;
    return std::min<size_t>(cap, DefaultSampleCount(mesh));
}

std::vector<double> LocalThickness(const TriangleMesh& oriented, const TriangleBvh& bvh) {
    std::vector<double> thickness(oriented.NumTriangles(), std::numeric_limits<double>::infinity());
    // One ray per triangle, each written to its own slot (the same for every thread count),
    // issued in the BVH's leaf order so that consecutive rays share most of their nodes.
    const std::vector<uint32_t>& order = bvh.LeafOrder();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, order.size(), 1024), [&](const auto& r) {
        for (size_t k = r.begin(); k < r.end(); ++k) {
            const uint32_t t = order[k];
            if (t >= thickness.size()) continue;  // a cap's triangle
            const auto& tri = oriented.triangles[t];
            Vec3d a(oriented.positions[tri[0]]), b(oriented.positions[tri[1]]),
                c(oriented.positions[tri[2]]);
            Vec3d n = Cross(b - a, c - a);
            double len = Length(n);
            if (!(len > 0)) continue;
            thickness[t] = bvh.RayDistance((a + b + c) / 3.0, n / -len, t);
        }
    });
    return thickness;
}

std::vector<double> ThicknessWeights(const TriangleMesh& oriented,
                                     std::span<const double> thickness) {
    std::vector<double> weights(thickness.size(), 1.0);
    // The area-weighted median of the finite thicknesses (ties by index: deterministic).
    std::vector<uint32_t> order;
    double total = 0;
    for (uint32_t t = 0; t < thickness.size(); ++t) {
        if (std::isfinite(thickness[t])) {
            order.push_back(t);
            total += oriented.TriangleArea(t);
        }
    }
    if (order.empty() || !(total > 0)) return weights;
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        return thickness[a] < thickness[b] || (thickness[a] == thickness[b] && a < b);
    });
    double below = 0, median = thickness[order.back()];
    for (uint32_t t : order) {
        below += oriented.TriangleArea(t);
        if (below >= 0.5 * total) {
            median = thickness[t];
            break;
        }
    }
    for (uint32_t t : order) {
        double m = kThinScale * median / thickness[t];
        if (kThinExponent != 1.0) m = std::pow(m, kThinExponent);
        weights[t] = std::clamp(m, 1.0, kThinWeightCap);
    }
    return weights;
}

void ScaleRadii(std::vector<Sphere>& spheres, double factor) {
    for (Sphere& s : spheres) s.radius = float(s.radius * factor);
}

std::vector<SphereD> InnerSpheres(std::span<const Vec3d> points, std::span<const Vec3f> normals,
                                  std::span<const std::array<uint32_t, 4>> tets,
                                  const TriangleMesh& filterMesh, const SphereGenParams& params,
                                  SphereGenStats* stats, const TriangleBvh* filterBvh) {
    enum Verdict : uint8_t { kRejected, kKept, kNonFinite, kOutsideBox, kProtruding, kOutside };
    Bounds3f fb = filterMesh.Bounds();
    Bounds3d box{Vec3d(fb.lower), Vec3d(fb.upper)};
    std::optional<TriangleBvh> own;
    if (!filterBvh) filterBvh = &own.emplace(filterMesh);
    const TriangleBvh& bvh = *filterBvh;
    std::vector<SphereD> spheres(tets.size());
    std::vector<uint8_t> verdict(tets.size(), kRejected);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, tets.size(), 512), [&](const auto& range) {
        for (size_t t = range.begin(); t < range.end(); ++t) {
            const auto& tet = tets[t];
            SphereD s =
                Circumsphere(points[tet[0]], points[tet[1]], points[tet[2]], points[tet[3]]);
            // Section 3.1: inner when the sphere's outward normal (p - c) and the surface
            // normal n make an angle of at most pi/2 at all four nodes. A non-finite centre
            // fails this comparison and is counted below.
            bool inner = true;
            for (int k = 0; k < 4 && inner; ++k) {
                Vec3d n(normals[tet[k]]);
                inner = Dot(n, points[tet[k]] - s.centre) >= 0;
            }
            if (!IsFinite(s.centre) || !std::isfinite(s.radius)) {
                verdict[t] = kNonFinite;
                continue;
            }
            if (!inner) continue;
            spheres[t] = s;
            // Filters, cheapest first (docs/paper_map.md#sphere-filters).
            const Vec3d& c = s.centre;
            if (c.x < box.lower.x || c.y < box.lower.y || c.z < box.lower.z || c.x > box.upper.x ||
                c.y > box.upper.y || c.z > box.upper.z) {
                verdict[t] = kOutsideBox;
                continue;
            }
            if (params.protrusion >= 0) {
                double reach = (1.0 - params.protrusion) * s.radius;
                if (bvh.AnyCloserThan(c, reach * reach)) {
                    verdict[t] = kProtruding;
                    continue;
                }
            }
            if (params.insideTest && bvh.WindingNumber(c) < 0.5) {
                verdict[t] = kOutside;
                continue;
            }
            verdict[t] = kKept;
        }
    });
    std::vector<SphereD> out;
    SphereGenStats local;
    for (size_t t = 0; t < tets.size(); ++t) {
        switch (verdict[t]) {
            case kKept:
                out.push_back(spheres[t]);
                break;
            case kNonFinite:
                local.nNonFinite++;
                break;
            case kOutsideBox:
                local.nOutsideBox++;
                break;
            case kProtruding:
                local.nProtruding++;
                break;
            case kOutside:
                local.nOutside++;
                break;
            default:
                break;
        }
        if (verdict[t] != kRejected && verdict[t] != kNonFinite) local.nNormalTest++;
    }
    if (stats) {
        stats->nNormalTest = local.nNormalTest;
        stats->nNonFinite = local.nNonFinite;
        stats->nOutsideBox = local.nOutsideBox;
        stats->nProtruding = local.nProtruding;
        stats->nOutside = local.nOutside;
        stats->nInitial = out.size();
    }
    return out;
}

Result<GeneratedSpheres> GenerateSpheres(const TriangleMesh& mesh, const SphereGenParams& params) {
    Timer total;
    const double cpuStart = ProcessCpuSeconds();
    double cpu = cpuStart;
    auto lap = [&cpu]() {
        double now = ProcessCpuSeconds(), d = now - cpu;
        cpu = now;
        return d;
    };
    GeneratedSpheres result;
    SphereGenStats& st = result.stats;
    std::string where = mesh.name.empty() ? std::string("mesh") : mesh.name;
    if (mesh.triangles.empty()) return MakeError(where, "the mesh has no triangles");
    st.nTriangles = mesh.NumTriangles();

    // Prepare: consistent outward winding; caps over the holes for the filters.
    Timer timer;
    TriangleMesh oriented = OrientOutward(mesh, &st.orientation);
    const OrientationReport& o = st.orientation;
    TriangleMesh filterMesh =
        params.capHoles ? CapHoles(oriented, &st.orientation.nHoles) : oriented;
    if (o.nBoundaryEdges > 0 || o.nNonManifoldEdges > 0) {
        LogWarning(
            "%s is not closed (%zu boundary, %zu non-manifold edges, %zu holes%s); inner "
            "spheres are filtered against the mesh with its holes capped",
            where.c_str(), o.nBoundaryEdges, o.nNonManifoldEdges, o.nHoles,
            params.capHoles ? " capped" : ", not capped");
    }
    if (o.nConflicts > 0) {
        LogWarning("%s: %zu edges join triangles that cannot be oriented consistently",
                   where.c_str(), o.nConflicts);
    }
    // The filters' BVH, over the capped mesh (its first triangles are `oriented`'s).
    const TriangleBvh bvh(filterMesh);
    st.tPrepare = timer.Seconds();
    st.cpuPrepare = lap();

    // 1. Surface samples with (now outward) normals, weighted by local thickness (beyond the
    // paper) or by area alone.
    timer.Reset();
    size_t nSamples = params.nSamples > 0 ? params.nSamples : DefaultSphereSamples(oriented);
    std::vector<double> weights;
    if (params.adaptiveSampling)
        weights = ThicknessWeights(oriented, LocalThickness(oriented, bvh));
    std::vector<SurfaceSample> samples = SampleSurface(oriented, nSamples, params.seed, weights);
    st.nSamples = samples.size();
    std::vector<Vec3d> points(samples.size());
    std::vector<Vec3f> normals(samples.size());
    for (size_t i = 0; i < samples.size(); ++i) {
        points[i] = Vec3d(samples[i].position);
        normals[i] = samples[i].normal;
    }
    st.tSample = timer.Seconds();
    st.cpuSample = lap();

    // 2. Delaunay tetrahedralisation.
    timer.Reset();
    DelaunayOptions delaunayOptions;
    delaunayOptions.threads = params.threads;
    auto del = Delaunay3D(points, delaunayOptions);
    if (!del) return MakeError(where, "Delaunay of the surface samples: " + del.error().Message());
    st.nDuplicates = del->nDuplicates;
    st.nTets = del->tets.size();
    for (const auto& nb : del->neighbours) {
        if (nb[0] == kNoTet || nb[1] == kNoTet || nb[2] == kNoTet || nb[3] == kNoTet) {
            st.nHullTets++;
        }
    }
    st.tDelaunay = timer.Seconds();
    st.cpuDelaunay = lap();

    // 3-4. Inner tetrahedra and their circumspheres, filtered.
    timer.Reset();
    std::vector<SphereD> initial =
        InnerSpheres(points, normals, del->tets, filterMesh, params, &st, &bvh);
    st.tFilter = timer.Seconds();
    st.cpuFilter = lap();
    if (initial.empty()) {
        return MakeError(where, "no interior sphere survived the filters (" +
                                    std::to_string(st.nNormalTest) +
                                    " tetrahedra passed the normal test); is the mesh a solid?");
    }

    // 5. Greedy merging, recorded as a merge tree.
    timer.Reset();
    result.tree = GreedyMerge(initial, params.distance, params.area);
    st.tMerge = timer.Seconds();
    st.cpuMerge = lap();

    // 5b. Refinement of the tree's nodes for line Jaccard (beyond the paper), on lines of its
    // own seed against the mesh as given.
    if (params.refine) {
        timer.Reset();
        auto lines = GssaMeter::Build(mesh, kRefineLines, HashCombine(params.seed, 0x2ef1ull));
        if (lines) {
            RefineTree(result.tree, lines->Lines(), lines->MeshHits(), {}, &st.refine);
        } else {
            LogWarning("%s: the tree is not refined (%s)", where.c_str(),
                       lines.error().Message().c_str());
        }
        st.tRefine = timer.Seconds();
        st.cpuRefine = lap();
    }

    // Lines for the per-cut radius factor (against the mesh as given, holes and all: the factor
    // matches what a line test of the original mesh measures).
    if (params.calibrate) {
        timer.Reset();
        SPHOCC_TRY(GssaMeter meter, GssaMeter::Build(mesh, params.calibrationLines,
                                                     HashCombine(params.seed, 0xca1ull)));
        const double hits = meter.MeshProbability() * double(meter.Lines().Size());
        if (hits < double(kMinCalibrationHits)) {
            LogWarning(
                "%.0f of %zu calibration lines meet the mesh (fewer than %zu): radii are "
                "not calibrated (the parts are small against their enclosing sphere)",
                hits, meter.Lines().Size(), kMinCalibrationHits);
        }
        result.calibration = std::make_shared<const GssaMeter>(std::move(meter));
        st.tCalibrate = timer.Seconds();
        st.cpuCalibrate = lap();
    }
    st.tTotal = total.Seconds();
    st.cpuTotal = ProcessCpuSeconds() - cpuStart;
    return result;
}

std::string LowJaccardText(size_t spheres, double jaccard, const JaccardSearch& found,
                           size_t maxTried) {
    char text[256];
    if (found.count > 0) {
        std::snprintf(text, sizeof text,
                      "%zu spheres give a line Jaccard of %.3f (below %.1f); about %zu spheres "
                      "reach %.1f",
                      spheres, jaccard, kLowJaccard, found.count, kTargetJaccard);
    } else {
        std::snprintf(text, sizeof text,
                      "%zu spheres give a line Jaccard of %.3f (below %.1f); no count up to %zu "
                      "reaches %.1f (best %.3f at %zu spheres)",
                      spheres, jaccard, kLowJaccard, maxTried, kTargetJaccard, found.bestJaccard,
                      found.bestCount);
    }
    return text;
}

Result<JaccardSearch> SearchCountForJaccard(const TriangleMesh& mesh, const MergeTree& tree,
                                            size_t from, const JaccardSearchParams& params) {
    SPHOCC_TRY(GssaMeter calibration,
               GssaMeter::Build(mesh, params.lines, HashCombine(params.seed, 0xca1ull)));
    SPHOCC_TRY(GssaMeter meter,
               GssaMeter::Build(mesh, params.lines, HashCombine(params.seed, 0x9551ull)));
    JaccardSearch out;
    auto jaccard = [&](size_t n) {
        std::vector<Sphere> spheres = tree.Cut(n);
        ScaleRadii(spheres,
                   RadiusFactor(calibration.Lines(), spheres, calibration.MeshProbability()));
        const double j = meter.Measure(spheres).jaccard;
        if (j > out.bestJaccard) {
            out.bestJaccard = j;
            out.bestCount = spheres.size();
        }
        return j;
    };
    const size_t top = std::min(params.maxCount, tree.InitialCount());
    size_t lo = std::clamp<size_t>(from, tree.MinCount(), top), hi = 0;
    if (jaccard(lo) >= params.target) {
        out.count = lo;
        return out;
    }
    // Doubling: lo fails, hi (when found) passes.
    for (size_t n = lo; n < top;) {
        n = std::min(top, 2 * n);
        if (jaccard(n) >= params.target) {
            hi = n;
            break;
        }
        lo = n;
    }
    if (hi == 0) return out;
    while (hi - lo > std::max<size_t>(1, hi / 32)) {
        const size_t mid = lo + (hi - lo) / 2;
        (jaccard(mid) >= params.target ? hi : lo) = mid;
    }
    out.count = hi;
    return out;
}

std::vector<Sphere> GeneratedSpheres::Spheres(size_t n, double* factor) const {
    std::vector<Sphere> spheres = tree.Cut(n);
    double f = 1.0;
    if (calibration && !spheres.empty()) {
        f = RadiusFactor(calibration->Lines(), spheres, calibration->MeshProbability());
        ScaleRadii(spheres, f);
    }
    if (factor) *factor = f;
    return spheres;
}

}  // namespace sphocc
