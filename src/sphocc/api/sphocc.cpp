// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The embedding API behind sphocc.h: views checked and turned into the modules' types, the
// generator and the occluder query run in a task arena of the requested width.
#include <algorithm>
#include <cmath>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <utility>

#include <sphocc/api/sphocc.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/occlusion/occluder_set.h>
#include <sphocc/spheres/generate.h>
#include <sphocc/spheres/gssa.h>

namespace sphocc::api {
namespace {

static_assert(sizeof(Vec3f) == 3 * sizeof(float), "Vec3f must be three packed floats");

int ArenaThreads(int threads) { return threads > 0 ? threads : tbb::task_arena::automatic; }

Status CheckView(const void* data, size_t count, const std::string& name) {
    if (count > 0 && data == nullptr) return MakeError(name, "null data for a non-empty array");
    return {};
}

// The first record of `view` with a non-finite value, as an error naming it; ok when none.
template <typename T, size_t N>
Status CheckFinite(const StridedView<T, N>& view, const std::string& name) {
    SPHOCC_TRY_STATUS(CheckView(view.data, view.count, name));
    for (size_t i = 0; i < view.count; ++i) {
        const T* r = view.Record(i);
        for (size_t k = 0; k < N; ++k) {
            if (!std::isfinite(r[k])) {
                return MakeError(name + "[" + std::to_string(i) + "]",
                                 "coordinate " + std::to_string(k) + " is not finite");
            }
        }
    }
    return {};
}

// The mesh as the generator's type (the one copy it needs: the generator welds and orients
// its own mesh anyway), validated as LoadMesh validates a file's.
Result<TriangleMesh> ToMesh(const MeshView& view) {
    if (view.vertices.count == 0) return MakeError("mesh", "no vertices");
    if (view.triangles.count == 0) return MakeError("mesh", "no triangles");
    SPHOCC_TRY_STATUS(CheckFinite(view.vertices, "vertices"));
    SPHOCC_TRY_STATUS(CheckView(view.triangles.data, view.triangles.count, "triangles"));
    TriangleMesh mesh;
    mesh.name = "mesh";
    mesh.positions.resize(view.vertices.count);
    for (size_t i = 0; i < view.vertices.count; ++i) {
        const float* r = view.vertices.Record(i);
        mesh.positions[i] = {r[0], r[1], r[2]};
    }
    mesh.triangles.resize(view.triangles.count);
    for (size_t i = 0; i < view.triangles.count; ++i) {
        const uint32_t* r = view.triangles.Record(i);
        for (int k = 0; k < 3; ++k) {
            if (r[k] >= view.vertices.count) {
                return MakeError("triangles[" + std::to_string(i) + "]",
                                 "vertex index " + std::to_string(r[k]) + " out of range (" +
                                     std::to_string(view.vertices.count) + " vertices)");
            }
        }
        mesh.triangles[i] = {r[0], r[1], r[2]};
    }
    SPHOCC_TRY_STATUS(ValidateMesh(mesh, "mesh"));
    return mesh;
}

Result<std::vector<Sphere>> ToSpheres(const SphereArray& view) {
    if (view.count == 0) return MakeError("spheres", "no spheres");
    SPHOCC_TRY_STATUS(CheckFinite(view, "spheres"));
    std::vector<Sphere> out(view.count);
    for (size_t i = 0; i < view.count; ++i) {
        const float* r = view.Record(i);
        if (r[3] < 0) {
            return MakeError("spheres[" + std::to_string(i) + "]", "negative radius");
        }
        out[i] = {{r[0], r[1], r[2]}, r[3]};
    }
    return out;
}

}  // namespace

// SphereSets. ------------------------------------------------------------------------------------

struct SphereSets::Impl {
    GeneratedSpheres generated;
};

SphereSets::SphereSets(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SphereSets::SphereSets(SphereSets&&) noexcept = default;
SphereSets& SphereSets::operator=(SphereSets&&) noexcept = default;
SphereSets::~SphereSets() = default;

Result<SphereSets> SphereSets::Generate(const MeshView& view, const SphereOptions& options) {
    SPHOCC_TRY(TriangleMesh mesh, ToMesh(view));
    if (options.threads < 0) return MakeError("threads", "expected 0 or more");
    if (options.samples > 0 && options.samples < 4) {
        return MakeError("samples", "expected 0 (the default) or at least 4");
    }
    SphereGenParams params;  // the defaults of `sphocc spheres`
    params.seed = options.seed;
    params.nSamples = options.samples;
    params.calibrate = options.calibrate;
    params.threads = options.threads;
    tbb::task_arena arena(ArenaThreads(options.threads));
    Result<GeneratedSpheres> generated =
        arena.execute([&] { return GenerateSpheres(mesh, params); });
    if (!generated) return generated.error();
    auto impl = std::make_unique<Impl>();
    impl->generated = std::move(generated).value();
    return SphereSets(std::move(impl));
}

std::vector<Sphere> SphereSets::Spheres(size_t n) const {
    n = std::clamp<size_t>(n, 1, InitialCount());
    return impl_->generated.Spheres(n);
}

size_t SphereSets::InitialCount() const { return impl_->generated.tree.InitialCount(); }

// Occluders. -------------------------------------------------------------------------------------

struct Occluders::Impl {
    OccluderSet set;
};

Occluders::Occluders(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Occluders::Occluders(Occluders&&) noexcept = default;
Occluders& Occluders::operator=(Occluders&&) noexcept = default;
Occluders::~Occluders() = default;

Result<Occluders> Occluders::Create(const SphereArray& view) {
    SPHOCC_TRY(std::vector<Sphere> spheres, ToSpheres(view));
    SPHOCC_TRY(OccluderSet set, OccluderSet::Create(spheres));
    auto impl = std::make_unique<Impl>();
    impl->set = std::move(set);
    return Occluders(std::move(impl));
}

size_t Occluders::Size() const { return impl_->set.Size(); }

Status Occluders::Occluded(const Vec3Array& points, const Vec3Array& normals,
                           const Vec3Array& lights, std::span<uint8_t> blocked,
                           const QueryOptions& options) const {
    SPHOCC_TRY_STATUS(CheckFinite(points, "points"));
    SPHOCC_TRY_STATUS(CheckFinite(lights, "lights"));
    if (normals.count != 0 && normals.count != points.count) {
        return MakeError("normals", std::to_string(normals.count) + " normals for " +
                                        std::to_string(points.count) + " points");
    }
    SPHOCC_TRY_STATUS(CheckFinite(normals, "normals"));
    if (options.threads < 0) return MakeError("threads", "expected 0 or more");
    if (blocked.size() != points.count * lights.count) {
        return MakeError("blocked", "expected " + std::to_string(points.count * lights.count) +
                                        " bytes, got " + std::to_string(blocked.size()));
    }
    if (points.count == 0 || lights.count == 0) return {};
    // The lights as one packed span: the caller's memory when it is packed, else one gather.
    std::vector<Vec3f> gathered;
    std::span<const Vec3f> lightSpan;
    if (lights.Packed()) {
        lightSpan = {reinterpret_cast<const Vec3f*>(lights.data), lights.count};
    } else {
        gathered.resize(lights.count);
        for (size_t i = 0; i < lights.count; ++i) {
            const float* r = lights.Record(i);
            gathered[i] = {r[0], r[1], r[2]};
        }
        lightSpan = gathered;
    }
    const OccluderSet& set = impl_->set;
    const size_t nLights = lights.count;
    tbb::task_arena arena(ArenaThreads(options.threads));
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, points.count, 16),
                          [&](const tbb::blocked_range<size_t>& range) {
                              OccluderQuery query;
                              for (size_t p = range.begin(); p != range.end(); ++p) {
                                  const float* x = points.Record(p);
                                  Vec3f n{0.0f, 0.0f, 0.0f};
                                  if (normals.count) {
                                      const float* r = normals.Record(p);
                                      n = {r[0], r[1], r[2]};
                                  }
                                  query.Reset(set, {x[0], x[1], x[2]}, n);
                                  query.Occluded(lightSpan, blocked.subspan(p * nLights, nLights));
                              }
                          });
    });
    return {};
}

// GSSA. ------------------------------------------------------------------------------------------

Result<Gssa> MeasureGssa(const MeshView& view, const SphereArray& sphereView,
                         const GssaOptions& options) {
    SPHOCC_TRY(TriangleMesh mesh, ToMesh(view));
    SPHOCC_TRY(std::vector<Sphere> spheres, ToSpheres(sphereView));
    if (options.lines == 0) return MakeError("lines", "expected at least 1");
    SPHOCC_TRY(GssaMeter meter, GssaMeter::Build(mesh, options.lines, options.seed));
    const GssaResult r = meter.Measure(spheres);
    return Gssa{r.ratio, r.jaccard, r.pMesh, r.pSpheres};
}

}  // namespace sphocc::api
