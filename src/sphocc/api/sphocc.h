// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The embedding API (docs/api.md): mesh arrays in as strided views, sphere sets for several counts
// from one merge tree, an occluder set with a batch query, and the GSSA ratio and line Jaccard.
// Every failure is an Error in a Result or Status (core/error.h); nothing here throws or prints
// (warnings go to the log, core/log.h, whose sink SetLogSink routes).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <sphocc/core/error.h>
#include <sphocc/math/sphere.h>
#include <sphocc/math/vec.h>

namespace sphocc::api {

// A read-only view of `count` records in caller memory, record i at byte offset i * stride from
// `data` (stride 0: the records are packed; a negative stride walks backwards). Each record's
// values are contiguous. Nothing is copied when a view is made.
template <typename T, size_t kValues>
struct StridedView {
    const T* data = nullptr;
    size_t count = 0;
    ptrdiff_t stride = 0;  // bytes between records; 0 = kValues * sizeof(T)

    ptrdiff_t Stride() const { return stride ? stride : ptrdiff_t(kValues * sizeof(T)); }
    bool Packed() const { return Stride() == ptrdiff_t(kValues * sizeof(T)); }
    const T* Record(size_t i) const {
        return reinterpret_cast<const T*>(reinterpret_cast<const char*>(data) +
                                          ptrdiff_t(i) * Stride());
    }
};

using Vec3Array = StridedView<float, 3>;         // x, y, z per record
using TriangleArray = StridedView<uint32_t, 3>;  // three vertex indices per record
using SphereArray = StridedView<float, 4>;       // x, y, z, r per record

struct MeshView {
    Vec3Array vertices;
    TriangleArray triangles;
};

// Sphere sets (paper section 3). -----------------------------------------------------------------

struct SphereOptions {
    uint64_t seed = 1;   // as `sphocc spheres --seed`: the same seed gives the same spheres
    int threads = 0;     // 0: all cores; the spheres are the same for every value
    size_t samples = 0;  // surface samples; 0: the default (scales with the mesh, at most 7500)
    bool calibrate = true;  // scale each cut's radii to the mesh's random-line hit probability
};

// One merge tree, from which sets of any count are cut (the generator runs once).
class SphereSets {
  public:
    // Errors: an empty mesh, an index out of range, a non-finite coordinate (naming the record),
    // a mesh the generator cannot use (too few distinct or coplanar samples, no inner sphere).
    static Result<SphereSets> Generate(const MeshView& mesh, const SphereOptions& options = {});

    // The set of n spheres (n clamped to [1, InitialCount()]), in mesh coordinates, calibrated
    // when the options say so: the spheres `sphocc spheres -n N` writes for the same seed.
    std::vector<Sphere> Spheres(size_t n) const;
    size_t InitialCount() const;  // spheres before any merge: the largest set

    SphereSets(SphereSets&&) noexcept;
    SphereSets& operator=(SphereSets&&) noexcept;
    ~SphereSets();

  private:
    struct Impl;
    explicit SphereSets(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

// The occluder test (paper sections 2 and 4). --------------------------------------------------

struct QueryOptions {
    int threads = 0;  // 0: all cores; the answers are the same for every value
};

// A sphere set packed for queries: the renderer's occluder test (OccluderQuery, the cone test of
// occlusion/blocking_rule.h), every sphere as one object, no self-shadow exclusion.
class Occluders {
  public:
    // Errors: no sphere, a non-finite centre or radius, a negative radius.
    static Result<Occluders> Create(const SphereArray& spheres);

    // blocked[p * lights.count + l] = 1 when the segment from points[p] to lights[l] is blocked,
    // else 0. normals is empty (count 0) or one unit normal per point: a sphere entirely behind
    // the point's tangent plane is then skipped (the renderer's rejection; a zero normal turns it
    // off for that point). blocked.size() must be points.count * lights.count. A light at the
    // point itself is never blocked. Errors: mismatched sizes, a non-finite coordinate.
    Status Occluded(const Vec3Array& points, const Vec3Array& normals, const Vec3Array& lights,
                    std::span<uint8_t> blocked, const QueryOptions& options = {}) const;

    size_t Size() const;

    Occluders(Occluders&&) noexcept;
    Occluders& operator=(Occluders&&) noexcept;
    ~Occluders();

  private:
    struct Impl;
    explicit Occluders(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

// Quality (docs/sphere-generation.md).
// -------------------------------------------------------------

struct GssaOptions {
    size_t lines = 100000;  // isotropic random lines through the mesh's enclosing ball
    uint64_t seed = 1;      // as `sphocc gssa --seed`
};

struct Gssa {
    double ratio = 0;    // P(line hits spheres) / P(line hits mesh)
    double jaccard = 0;  // lines hitting both / lines hitting either
    double pMesh = 0, pSpheres = 0;
};

// The values `sphocc gssa MESH SPHERES --lines L --seed S` prints. Errors as for the mesh and the
// spheres above, and lines = 0.
Result<Gssa> MeasureGssa(const MeshView& mesh, const SphereArray& spheres,
                         const GssaOptions& options = {});

}  // namespace sphocc::api
