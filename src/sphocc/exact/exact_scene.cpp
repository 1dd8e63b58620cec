// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// ExactScene on Embree 3: device and scene lifetime, error conversion, ray queries.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <embree3/rtcore.h>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include <sphocc/exact/exact_scene.h>

namespace sphocc {
namespace {

const char* EmbreeErrorName(RTCError code) {
    switch (code) {
        case RTC_ERROR_NONE:
            return "no error";
        case RTC_ERROR_INVALID_ARGUMENT:
            return "invalid argument";
        case RTC_ERROR_INVALID_OPERATION:
            return "invalid operation";
        case RTC_ERROR_OUT_OF_MEMORY:
            return "out of memory";
        case RTC_ERROR_UNSUPPORTED_CPU:
            return "unsupported CPU";
        case RTC_ERROR_CANCELLED:
            return "cancelled";
        default:
            return "unknown error";
    }
}

// Embree reports errors through a callback; keep the first message for the Error we return.
struct ErrorSink {
    std::mutex mutex;
    std::string message;
};

void OnEmbreeError(void* user, RTCError code, const char* str) {
    auto* sink = static_cast<ErrorSink*>(user);
    std::lock_guard<std::mutex> lock(sink->mutex);
    if (sink->message.empty()) {
        sink->message = std::string(EmbreeErrorName(code)) + (str ? std::string(": ") + str : "");
    }
}

}  // namespace

struct ExactScene::Impl {
    // An instance's scene (ExactScene::Instance): kept alive while this one lives.
    std::shared_ptr<const ExactScene> base;
    // An instance's cofactor matrix det(A) A^-T of its linear part A, row-major: it takes the
    // cross product of base's triangle edges to the world triangle's. Identity otherwise.
    std::array<float, 9> cofactor{1, 0, 0, 0, 1, 0, 0, 0, 1};
    ErrorSink errors;
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<RTCGeometry> geometries;  // retained, for the scenes of one geometry
    // One scene per geometry for OccludedGeometry, built on its first use (null until then): most
    // scenes never need them, and building them with the scene doubled every build.
    std::mutex singleMutex;
    std::vector<RTCScene> single;
    size_t nGeometries = 0;

    RTCScene Single(uint32_t geomId) {
        std::lock_guard<std::mutex> lock(singleMutex);
        if (single.empty()) single.assign(geometries.size(), nullptr);
        if (!single[geomId]) {
            RTCScene s = rtcNewScene(device);
            if (!s) return nullptr;
            rtcSetSceneFlags(s, RTC_SCENE_FLAG_ROBUST);
            rtcAttachGeometryByID(s, geometries[geomId], 0);
            rtcCommitScene(s);
            single[geomId] = s;
        }
        return single[geomId];
    }

    ~Impl() {
        for (RTCScene s : single) {
            if (s) rtcReleaseScene(s);
        }
        if (scene) rtcReleaseScene(scene);
        for (RTCGeometry g : geometries) rtcReleaseGeometry(g);
        if (device) rtcReleaseDevice(device);
    }
};

ExactScene::ExactScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ExactScene::ExactScene(ExactScene&&) noexcept = default;
ExactScene& ExactScene::operator=(ExactScene&&) noexcept = default;
ExactScene::~ExactScene() = default;
size_t ExactScene::NumGeometries() const { return impl_->nGeometries; }

Result<ExactScene> ExactScene::Build(std::span<const TriangleMesh* const> meshes,
                                     BuildQuality quality) {
    auto impl = std::make_unique<Impl>();
    impl->device = rtcNewDevice("verbose=0");
    if (!impl->device) {
        return MakeError("embree", std::string("cannot create device: ") +
                                       EmbreeErrorName(rtcGetDeviceError(nullptr)));
    }
    rtcSetDeviceErrorFunction(impl->device, OnEmbreeError, &impl->errors);
    auto fail = [&](const std::string& what) -> Error {
        std::string detail =
            impl->errors.message.empty() ? what : what + ": " + impl->errors.message;
        return MakeError("embree", detail);
    };
    RTCBuildQuality q = quality == BuildQuality::High     ? RTC_BUILD_QUALITY_HIGH
                        : quality == BuildQuality::Medium ? RTC_BUILD_QUALITY_MEDIUM
                                                          : RTC_BUILD_QUALITY_LOW;

    auto makeGeometry = [&](const TriangleMesh& mesh) -> RTCGeometry {
        RTCGeometry geom = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        if (!geom) return nullptr;
        rtcSetGeometryBuildQuality(geom, q);
        // Embree may read 16 bytes from the last vertex: allocate one float of padding.
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                              RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                              mesh.positions.size() + 1));
        auto* idx = static_cast<uint32_t*>(
            rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                    3 * sizeof(uint32_t), mesh.triangles.size()));
        if (!v || !idx) {
            rtcReleaseGeometry(geom);
            return nullptr;
        }
        std::memcpy(v, mesh.positions.data(), mesh.positions.size() * sizeof(Vec3f));
        v[3 * mesh.positions.size()] = v[3 * mesh.positions.size() + 1] =
            v[3 * mesh.positions.size() + 2] = 0.0f;
        std::memcpy(idx, mesh.triangles.data(), mesh.triangles.size() * 3 * sizeof(uint32_t));
        rtcCommitGeometry(geom);
        return geom;
    };

    impl->scene = rtcNewScene(impl->device);
    if (!impl->scene) return fail("cannot create scene");
    rtcSetSceneBuildQuality(impl->scene, q);
    rtcSetSceneFlags(impl->scene, RTC_SCENE_FLAG_ROBUST);
    for (size_t i = 0; i < meshes.size(); ++i) {
        RTCGeometry geom = makeGeometry(*meshes[i]);
        if (!geom) return fail("cannot create geometry " + std::to_string(i));
        rtcAttachGeometryByID(impl->scene, geom, static_cast<unsigned>(i));
        impl->geometries.push_back(geom);  // the reference of rtcNewGeometry, kept
    }
    impl->nGeometries = meshes.size();
    rtcCommitScene(impl->scene);
    if (rtcGetDeviceError(impl->device) != RTC_ERROR_NONE || !impl->errors.message.empty()) {
        return fail("scene build failed");
    }
    return ExactScene(std::move(impl));
}

Result<ExactScene> ExactScene::Instance(std::shared_ptr<const ExactScene> base,
                                        const std::array<double, 12>& m) {
    if (!base || base->impl_->nGeometries != 1) {
        return MakeError("embree", "an instance needs a scene of one geometry");
    }
    // The cofactor matrix of the linear part: row r, column c = the (r, c) cofactor.
    auto a = [&](int r, int c) { return m[size_t(4 * r + c)]; };
    std::array<double, 9> cof{};
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            const int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
            cof[size_t(3 * r + c)] = a(r1, c1) * a(r2, c2) - a(r1, c2) * a(r2, c1);
        }
    }
    const double det = a(0, 0) * cof[0] + a(0, 1) * cof[1] + a(0, 2) * cof[2];
    const bool finite = std::all_of(m.begin(), m.end(), [](double x) { return std::isfinite(x); });
    if (!finite || !std::isfinite(det) || det == 0.0) {
        return MakeError("embree", "an instance needs a finite, invertible transform");
    }
    auto impl = std::make_unique<Impl>();
    impl->device = base->impl_->device;
    rtcRetainDevice(impl->device);
    for (size_t k = 0; k < 9; ++k) impl->cofactor[k] = float(cof[k]);
    // Errors go to base's device callback; the code names them here.
    auto fail = [&](const std::string& what) -> Error {
        return MakeError("embree", what + ": " + EmbreeErrorName(rtcGetDeviceError(impl->device)));
    };
    RTCGeometry geom = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_INSTANCE);
    if (!geom) return fail("cannot create an instance");
    impl->geometries.push_back(geom);
    rtcSetGeometryInstancedScene(geom, base->impl_->scene);
    std::array<float, 12> xfm{};
    for (size_t k = 0; k < 12; ++k) xfm[k] = float(m[k]);
    rtcSetGeometryTransform(geom, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, xfm.data());
    rtcCommitGeometry(geom);
    impl->scene = rtcNewScene(impl->device);
    if (!impl->scene) return fail("cannot create scene");
    rtcSetSceneFlags(impl->scene, RTC_SCENE_FLAG_ROBUST);
    rtcAttachGeometryByID(impl->scene, geom, 0);
    impl->nGeometries = 1;
    impl->base = std::move(base);
    rtcCommitScene(impl->scene);
    if (rtcGetDeviceError(impl->device) != RTC_ERROR_NONE) return fail("instance build failed");
    return ExactScene(std::move(impl));
}

namespace {

void FillRay(RTCRay& ray, const Vec3f& org, const Vec3f& dir, float tnear, float tfar) {
    ray.org_x = org.x;
    ray.org_y = org.y;
    ray.org_z = org.z;
    ray.dir_x = dir.x;
    ray.dir_y = dir.y;
    ray.dir_z = dir.z;
    ray.tnear = tnear;
    ray.tfar = tfar;
    ray.time = 0.0f;
    ray.mask = 0xffffffffu;
    ray.id = 0;
    ray.flags = 0;
}

bool OccludedIn(RTCScene scene, const Vec3f& org, const Vec3f& dir, float tnear, float tfar) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay ray;
    FillRay(ray, org, dir, tnear, tfar);
    rtcOccluded1(scene, &context, &ray);
    return ray.tfar < 0.0f;  // Embree sets tfar = -inf on a hit
}

}  // namespace

RayHit ExactScene::Intersect(const Vec3f& org, const Vec3f& dir, float tnear, float tfar) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    FillRay(rh.ray, org, dir, tnear, tfar);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->scene, &context, &rh);
    RayHit hit;
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
        hit.t = rh.ray.tfar;
        hit.geomId = rh.hit.geomID;
        hit.primId = rh.hit.primID;
        hit.u = rh.hit.u;
        hit.v = rh.hit.v;
        // An instance's hit normal is in base's coordinates (Embree does not move it).
        const std::array<float, 9>& c = impl_->cofactor;
        const float x = rh.hit.Ng_x, y = rh.hit.Ng_y, z = rh.hit.Ng_z;
        hit.ng = {c[0] * x + c[1] * y + c[2] * z, c[3] * x + c[4] * y + c[5] * z,
                  c[6] * x + c[7] * y + c[8] * z};
    }
    return hit;
}

bool ExactScene::Occluded(const Vec3f& org, const Vec3f& dir, float tnear, float tfar) const {
    return OccludedIn(impl_->scene, org, dir, tnear, tfar);
}

bool ExactScene::OccludedGeometry(uint32_t geomId, const Vec3f& org, const Vec3f& dir, float tnear,
                                  float tfar) const {
    if (geomId >= impl_->nGeometries) return false;
    if (impl_->nGeometries == 1) return OccludedIn(impl_->scene, org, dir, tnear, tfar);
    RTCScene single = impl_->Single(geomId);
    return single && OccludedIn(single, org, dir, tnear, tfar);
}

namespace {

// Lane k of a 16-ray packet: origin, direction, [tnear, tfar], the rest neutral.
void FillLane(RTCRay16& rays, size_t k, const Vec3f& org, const Vec3f& dir, float tnear,
              float tfar) {
    rays.org_x[k] = org.x;
    rays.org_y[k] = org.y;
    rays.org_z[k] = org.z;
    rays.dir_x[k] = dir.x;
    rays.dir_y[k] = dir.y;
    rays.dir_z[k] = dir.z;
    rays.tnear[k] = tnear;
    rays.tfar[k] = tfar;
    rays.time[k] = 0.0f;
    rays.mask[k] = 0xffffffffu;
    rays.id[k] = static_cast<unsigned>(k);
    rays.flags[k] = 0;
}

}  // namespace

void ExactScene::OccludedBatch(const Vec3f& org, std::span<const Vec3f> dirs,
                               std::span<const float> tfar, float tnear,
                               std::span<uint8_t> blocked) const {
    // Packets of 16 with a validity mask; Embree falls back to single rays inside as it sees fit.
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    const size_t n = dirs.size();
    for (size_t base = 0; base < n; base += 16) {
        alignas(64) RTCRay16 rays;
        alignas(64) int valid[16];
        size_t m = std::min<size_t>(16, n - base);
        for (size_t k = 0; k < 16; ++k) {
            size_t i = base + std::min(k, m - 1);
            valid[k] = k < m ? -1 : 0;
            FillLane(rays, k, org, dirs[i], tnear, tfar[i]);
        }
        rtcOccluded16(valid, impl_->scene, &context, &rays);
        for (size_t k = 0; k < m; ++k) blocked[base + k] = rays.tfar[k] < 0.0f ? 1 : 0;
    }
}

void ExactScene::IntersectBatch(const Vec3f& org, std::span<const Vec3f> dirs, float tnear,
                                float tfar, std::span<float> t) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    const size_t n = dirs.size();
    for (size_t base = 0; base < n; base += 16) {
        alignas(64) RTCRayHit16 rh;
        alignas(64) int valid[16];
        const size_t m = std::min<size_t>(16, n - base);
        for (size_t k = 0; k < 16; ++k) {
            const size_t i = base + std::min(k, m - 1);
            valid[k] = k < m ? -1 : 0;
            FillLane(rh.ray, k, org, dirs[i], tnear, tfar);
            rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, impl_->scene, &context, &rh);
        for (size_t k = 0; k < m; ++k) {
            t[base + k] = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID
                              ? rh.ray.tfar[k]
                              : std::numeric_limits<float>::infinity();
        }
    }
}

}  // namespace sphocc
