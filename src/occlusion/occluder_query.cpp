// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// OccluderQuery: per-point precomputation, the linear and hierarchy-culled searches, soft
// occlusion, and the scalar reference (paper sections 2, 4 and 4.2).
#include "occlusion/occluder_query.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "occlusion/cone_test.h"
#include "occlusion/kernels.h"
#include "simd/simd.h"

namespace sphocc {

namespace {

constexpr int N = kNativeWidth;
constexpr size_t kPad = 16;
constexpr float kInf = std::numeric_limits<float>::infinity();

size_t RoundUp(size_t n) { return std::max(kPad, (n + kPad - 1) / kPad * kPad); }

// Sphere terms are kTermArrays arrays of `stride` floats: ux, uy, uz, k, t, sqrt(k).
constexpr int kTermArrays = 6;

void PadTerms(float* base, size_t stride, size_t from, size_t to) {
    for (size_t j = from; j < to; ++j) {
        base[j] = base[stride + j] = base[2 * stride + j] = 0;
        base[3 * stride + j] = -1.0f;
        base[4 * stride + j] = kInf;
        base[5 * stride + j] = -1.0f;
    }
}

SphereTermsSoA TermsView(const float* base, size_t stride) {
    return {base, base + stride, base + 2 * stride, base + 3 * stride, base + 4 * stride};
}

void StoreTerms(float* base, size_t stride, size_t j, const SphereTerms& s) {
    base[j] = s.ux;
    base[stride + j] = s.uy;
    base[2 * stride + j] = s.uz;
    base[3 * stride + j] = s.k;
    base[4 * stride + j] = s.t;
    base[5 * stride + j] = std::sqrt(s.k);
}

// The per-point rejections of cone_test.h and the self-shadow policy, in one place.
bool KeepSphere(const OccluderSet& set, size_t i, Vec3f x, Vec3f n, const QueryOptions& o) {
    float r = set.Radius()[i];
    if (!(r > 0)) return false;
    float cx = set.Cx()[i], cy = set.Cy()[i], cz = set.Cz()[i];
    if (o.selfShadow == SelfShadow::ExcludeObject && set.ObjectId(i) == o.object) return false;
    if (o.selfShadow == SelfShadow::DoubleRadius) {
        float dx = cx - x.x, dy = cy - x.y, dz = cz - x.z;
        float tt = std::fma(dz, dz, std::fma(dy, dy, dx * dx));
        if (tt < 4.0f * (r * r)) return false;
    }
    return !BehindTangentPlane(x, n, cx, cy, cz, r);
}

float SmoothStep(float a, float b, float v) {
    float s = std::clamp((v - a) / (b - a), 0.0f, 1.0f);
    return s * s * (3.0f - 2.0f * s);
}

}  // namespace

OccluderSearch ResolveSearch(OccluderSearch search, size_t nSpheres) {
    if (search != OccluderSearch::Auto) return search;
    return nSpheres >= kAutoTreeMinSpheres ? OccluderSearch::Tree : OccluderSearch::Linear;
}

bool OccluderQuery::Keep(size_t i) const { return KeepSphere(*set_, i, x_, n_, options_); }

void OccluderQuery::Reset(const OccluderSet& set, Vec3f x, Vec3f n, const QueryOptions& options) {
    set_ = &set;
    x_ = x;
    n_ = n;
    options_ = options;
    search_ = ResolveSearch(options.search, set.Size());
    nTerms_ = 0;
    if (search_ != OccluderSearch::Linear) {
        ResetClusters();
        return;
    }

    // Precompute u, t and the cone chord of every surviving sphere (paper section 2), N spheres
    // at a time; the survivors of the rejections are compacted to the front.
    size_t stride = RoundUp(set.Size());
    if (stride_ != stride || terms_.size() != kTermArrays * stride) {
        stride_ = stride;
        terms_.assign(kTermArrays * stride, 0.0f);
    }
    float* base = terms_.data();
    const float *cx = set.Cx(), *cy = set.Cy(), *cz = set.Cz(), *r = set.Radius();
    const bool doubleRadius = options.selfShadow == SelfShadow::DoubleRadius;
    const bool exclude = options.selfShadow == SelfShadow::ExcludeObject;
    alignas(64) float lanes[kTermArrays * N];
    for (size_t i = 0; i < set.Size(); i += N) {
        uint32_t keep = DeriveSphereVector<N>(x, n, cx, cy, cz, r, i, doubleRadius, lanes);
        while (keep) {
            int j = std::countr_zero(keep);
            keep &= keep - 1;
            if (exclude && set.ObjectId(i + j) == options.object) continue;
            for (int a = 0; a < kTermArrays; ++a) base[a * stride_ + nTerms_] = lanes[a * N + j];
            ++nTerms_;
        }
    }
    PadTerms(base, stride_, nTerms_, RoundUp(nTerms_));
}

// The light terms of cone_test.h's DeriveLight, N lights at a time (bit-identical: the same
// float operations; padding lanes have w = 0 and come out degenerate).
void OccluderQuery::DeriveLights(std::span<const Vec3f> lights) const {
    using vf = vfloat<N>;
    size_t stride = RoundUp(lights.size());
    if (lightStride_ < stride) {
        lightStride_ = stride;
        lightTerms_.assign(4 * stride, 0.0f);
    }
    float* base = lightTerms_.data();
    size_t s = lightStride_;
    float *vx = base, *vy = base + s, *vz = base + 2 * s, *z = base + 3 * s;
    for (size_t i = 0; i < lights.size(); ++i) {
        vx[i] = lights[i].x - x_.x, vy[i] = lights[i].y - x_.y, vz[i] = lights[i].z - x_.z;
    }
    for (size_t i = lights.size(); i < stride; ++i) vx[i] = vy[i] = vz[i] = 0;
    const vf zero(0.0f), inf(kInf);
    for (size_t i = 0; i < stride; i += N) {
        vf wx = vf::Load(vx + i), wy = vf::Load(vy + i), wz = vf::Load(vz + i);
        vf zz = Fma(wz, wz, Fma(wy, wy, wx * wx));
        vf d = Sqrt(zz);
        vbool<N> valid = (d > zero) & (zz < inf);
        Select(valid, wx / d, zero).Store(vx + i);
        Select(valid, wy / d, zero).Store(vy + i);
        Select(valid, wz / d, zero).Store(vz + i);
        Select(valid, d, vf(-1.0f)).Store(z + i);
    }
}

bool OccluderQuery::Occluded(Vec3f y) const {
    uint8_t blocked = 0;
    Occluded(std::span<const Vec3f>(&y, 1), std::span<uint8_t>(&blocked, 1));
    return blocked != 0;
}

void OccluderQuery::Occluded(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const {
    DCHECK(blocked.size() >= lights.size());
    if (lights.empty()) return;
    if (search_ == OccluderSearch::Linear) {
        LinearBatch(lights, blocked);
    } else {
        TreeBatch(lights, blocked);
    }
}

void OccluderQuery::LinearBatch(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const {
    if (lights.size() == 1) {
        LightTerms l = DeriveLight(x_, lights[0]);
        tests_ += RoundUp(nTerms_);
        blocked[0] = AnyKernel<N>(l, TermsView(terms_.data(), stride_), nTerms_) ? 1 : 0;
        return;
    }
    DeriveLights(lights);
    const float* lb = lightTerms_.data();
    LightTermsSoA lv{lb, lb + lightStride_, lb + 2 * lightStride_, lb + 3 * lightStride_};
    const float* zs = lv.z;
    float zMax = -1.0f;
    for (size_t i = 0; i < lights.size(); ++i) zMax = std::max(zMax, zs[i]);

    // Reject the spheres farther than every light (t > max z: z >= t cannot hold).
    SphereTermsSoA spheres = TermsView(terms_.data(), stride_);
    size_t nSpheres = nTerms_;
    if (lights.size() >= size_t(2 * N)) {
        if (scratch_.size() < kTermArrays * stride_) scratch_.assign(kTermArrays * stride_, 0.0f);
        scratchStride_ = scratch_.size() / kTermArrays;
        float* dst = scratch_.data();
        const float* src = terms_.data();
        size_t m = 0;
        for (size_t j = 0; j < nTerms_; ++j) {
            if (src[4 * stride_ + j] > zMax) continue;
            for (int a = 0; a < 5; ++a) dst[a * scratchStride_ + m] = src[a * stride_ + j];
            ++m;
        }
        spheres = TermsView(dst, scratchStride_);
        nSpheres = m;
    }
    tests_ += uint64_t((lights.size() + N - 1) / N * N) * nSpheres;
    BatchKernel<N>(lv, lights.size(), spheres, nSpheres, blocked.data());
}

// Tree, per point (paper section 4.1's acceleration): the cluster cones of every cluster not
// entirely behind the tangent plane, N clusters at a time, compacted.
void OccluderQuery::ResetClusters() {
    const OccluderSet& set = *set_;
    size_t nClusters = set.NumClusters();
    size_t stride = RoundUp(nClusters);
    if (clusterStride_ != stride || clusterTerms_.size() != 5 * stride) {
        clusterStride_ = stride;
        clusterTerms_.assign(5 * stride, 0.0f);
        clusterIds_.assign(stride, 0);
    }
    size_t lanes = nClusters * OccluderSet::kClusterSize;
    if (clusterLanes_ != lanes || clusterSpheres_.size() != kTermArrays * lanes) {
        clusterLanes_ = lanes;
        clusterSpheres_.assign(kTermArrays * lanes, 0.0f);
        derivedEpoch_.assign(nClusters, 0);
        epoch_ = 0;
    }
    if (++epoch_ == 0) {
        std::fill(derivedEpoch_.begin(), derivedEpoch_.end(), 0u);
        epoch_ = 1;
    }
    float nScale = std::max(1.0f, Length(n_)) * (1.0f + 1e-6f);
    float* base = clusterTerms_.data();
    alignas(64) float lanesOut[5 * N];
    nLiveClusters_ = 0;
    for (size_t i = 0; i < nClusters; i += N) {
        uint32_t keep = DeriveClusterVector<N>(x_, n_, nScale, set.ClusterCx(), set.ClusterCy(),
                                               set.ClusterCz(), set.ClusterRadius(), i, lanesOut);
        if (nClusters - i < size_t(N)) keep &= LowLanes<N>(int(nClusters - i));
        while (keep) {
            int j = std::countr_zero(keep);
            keep &= keep - 1;
            for (int a = 0; a < 5; ++a) base[a * stride + nLiveClusters_] = lanesOut[a * N + j];
            clusterIds_[nLiveClusters_++] = uint32_t(i + j);
        }
    }
    // Padding: tMin = inf never passes the cull's t test.
    for (size_t j = nLiveClusters_; j < stride; ++j) {
        base[j] = base[stride + j] = base[2 * stride + j] = 0;
        base[3 * stride + j] = -1.0f;
        base[4 * stride + j] = kInf;
    }
    nTerms_ = nLiveClusters_;
}

// The terms of one cluster's spheres (its kClusterSize lanes), rejected lanes neutralised.
void OccluderQuery::DeriveCluster(uint32_t cluster) const {
    const OccluderSet& set = *set_;
    constexpr size_t kLanes = OccluderSet::kClusterSize;
    const bool doubleRadius = options_.selfShadow == SelfShadow::DoubleRadius;
    const bool exclude = options_.selfShadow == SelfShadow::ExcludeObject;
    const uint32_t* index = set.ClusterSphereIndex();
    float* base = clusterSpheres_.data();
    size_t stride = clusterLanes_;
    alignas(64) float lanes[kTermArrays * N];
    for (size_t o = 0; o < kLanes; o += N) {
        size_t i = cluster * kLanes + o;
        uint32_t keep = DeriveSphereVector<N>(x_, n_, set.ClusterSphereCx(), set.ClusterSphereCy(),
                                              set.ClusterSphereCz(), set.ClusterSphereRadius(), i,
                                              doubleRadius, lanes);
        for (int j = 0; j < N; ++j) {
            bool kept = (keep >> j) & 1u;
            if (kept && exclude && set.ObjectId(index[i + j]) == options_.object) kept = false;
            if (kept) {
                for (int a = 0; a < kTermArrays; ++a) base[a * stride + i + j] = lanes[a * N + j];
            } else {
                PadTerms(base, stride, i + j, i + j + 1);
            }
        }
    }
    derivedEpoch_[cluster] = epoch_;
}

void OccluderQuery::TreeBatch(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const {
    DeriveLights(lights);
    const float* lb = lightTerms_.data();
    LightTermsSoA lv{lb, lb + lightStride_, lb + 2 * lightStride_, lb + 3 * lightStride_};
    const float* cb = clusterTerms_.data();
    size_t cs = clusterStride_;
    // The cluster terms in ConeCull's layout: sk in the k slot is unused there, tMin as t.
    SphereTermsSoA clusters{cb, cb + cs, cb + 2 * cs, cb + 3 * cs, cb + 4 * cs};
    const float* clusterSk = cb + 3 * cs;
    const float* sb = clusterSpheres_.data();
    size_t ss = clusterLanes_;
    SphereTermsSoA spheres = TermsView(sb, ss);
    const float* sphereSk = sb + 5 * ss;
    if (clusterHits_.size() < nLiveClusters_) clusterHits_.resize(nLiveClusters_);
    if (candidates_.size() < clusterLanes_) candidates_.resize(clusterLanes_);

    size_t nVectors = (lights.size() + N - 1) / N;
    for (size_t v = 0; v < nVectors; ++v) {
        // The vector's lights: mean direction m, chord radius cMax around it, farthest z.
        size_t begin = v * N, end = std::min(lights.size(), begin + N);
        float mx = 0, my = 0, mz = 0, zMax = -1.0f;
        int real = 0;
        for (size_t i = begin; i < end; ++i) {
            if (!(lv.z[i] >= 0)) continue;
            mx += lv.vx[i], my += lv.vy[i], mz += lv.vz[i];
            zMax = std::max(zMax, lv.z[i]);
            ++real;
        }
        if (real == 0) {
            for (size_t i = begin; i < end; ++i) blocked[i] = 0;
            continue;
        }
        Vec3f m = Vec3f(mx, my, mz) / float(real);
        float c2 = 0;
        for (size_t i = begin; i < end; ++i) {
            if (!(lv.z[i] >= 0)) continue;
            Vec3f d(lv.vx[i] - m.x, lv.vy[i] - m.y, lv.vz[i] - m.z);
            c2 = std::max(c2, LengthSquared(d));
        }
        float cMax = std::sqrt(c2);
        // Level 1: the clusters' cones; level 2: the spheres of each cluster that passes.
        size_t nHits =
            ConeCull<N>(clusters, clusterSk, nLiveClusters_, m, cMax, zMax, clusterHits_.data());
        size_t nc = 0;
        for (size_t h = 0; h < nHits; ++h) {
            uint32_t cluster = clusterIds_[clusterHits_[h]];
            if (derivedEpoch_[cluster] != epoch_) DeriveCluster(cluster);
            size_t o = size_t(cluster) * OccluderSet::kClusterSize;
            SphereTermsSoA local{spheres.ux + o, spheres.uy + o, spheres.uz + o, spheres.k + o,
                                 spheres.t + o};
            nc += ConeCull<N>(local, sphereSk + o, OccluderSet::kClusterSize, m, cMax, zMax,
                              candidates_.data() + nc, uint32_t(o));
        }
        tests_ += uint64_t(N) * nc;
        IndexedVectorKernel<N>(lv, v, lights.size(), spheres, candidates_.data(), nc,
                               blocked.data());
    }
}

float OccluderQuery::Transmittance(Vec3f y) const {
    const OccluderSet& set = *set_;
    LightTerms l = DeriveLight(x_, y);
    float w = std::clamp(options_.softness, 1e-3f, 0.999f);
    float transmittance = 1.0f;
    for (size_t i = 0; i < set.Size() && transmittance > 0; ++i) {
        if (!Keep(i)) continue;
        SphereTerms s = DeriveSphere(x_, set.Cx()[i], set.Cy()[i], set.Cz()[i], set.Radius()[i]);
        if (!(l.z >= s.t)) continue;
        float coverage = 1.0f;
        if (s.k != kInsideK) {
            float ex = l.vx - s.ux, ey = l.vy - s.uy, ez = l.vz - s.uz;
            float chord2 = std::fma(ez, ez, std::fma(ey, ey, ex * ex));
            coverage = 1.0f - SmoothStep(1.0f - w, 1.0f + w, std::sqrt(chord2 / s.k));
        }
        transmittance *= 1.0f - coverage;
    }
    return transmittance;
}

void OccluderQuery::Transmittance(std::span<const Vec3f> lights,
                                  std::span<float> transmittance) const {
    DCHECK(transmittance.size() >= lights.size());
    for (size_t i = 0; i < lights.size(); ++i) transmittance[i] = Transmittance(lights[i]);
}

bool OccludedReference(const OccluderSet& set, Vec3f x, Vec3f n, const QueryOptions& options,
                       Vec3f y) {
    LightTerms l = DeriveLight(x, y);
    for (size_t i = 0; i < set.Size(); ++i) {
        if (!KeepSphere(set, i, x, n, options)) continue;
        SphereTerms s = DeriveSphere(x, set.Cx()[i], set.Cy()[i], set.Cz()[i], set.Radius()[i]);
        if (ConeBlocks(s, l)) return true;
    }
    return false;
}

}  // namespace sphocc
