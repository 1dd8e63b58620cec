// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// OccluderQuery's front (paper sections 2, 4 and 4.2): the per-point terms of the spheres, the
// clusters and the lights that every search shares, the dispatch to the searches
// (linear_search.cpp, tree_search.cpp, tile_cull.cpp), soft occlusion, and the scalar reference.
#include <algorithm>
#include <bit>
#include <cmath>

#include <sphocc/occlusion/blocking_rule.h>
#include <sphocc/occlusion/kernels.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/occlusion/query_terms.h>
#include <sphocc/simd/simd.h>

namespace sphocc {

namespace {

constexpr int N = kNativeWidth;

float SmoothStep(float a, float b, float v) {
    float s = std::clamp((v - a) / (b - a), 0.0f, 1.0f);
    return s * s * (3.0f - 2.0f * s);
}

}  // namespace

#if !defined(SPHOCC_ISA_KERNELS_ONLY)  // once, in the baseline compilation
OccluderSearch ResolveSearch(OccluderSearch search, size_t nSpheres) {
    if (search != OccluderSearch::Auto) return search;
    return nSpheres >= kAutoTreeMinSpheres ? OccluderSearch::Tree : OccluderSearch::Linear;
}
#endif

template <int N>
void OccluderQuery::Reset(const OccluderSet& set, Vec3f x, Vec3f n, const QueryOptions& options) {
    set_ = &set;
    x_ = x;
    n_ = n;
    options_ = options;
    search_ = ResolveSearch(options.search, set.Size());
    autoSearch_ = options.search == OccluderSearch::Auto;
    linearReady_ = false;
    clustersReady_ = false;
    tileClustersReady_ = false;
    nTerms_ = 0;
    sphereEpochReady_ = false;
    if (options.tileOnly) {
        // OccludedTile and OccludedAmong only: both derive what they use on first use.
    } else if (search_ == OccluderSearch::Linear) {
        DeriveLinearTerms<N>();
    } else {
        ResetClusters<N>();
    }
}

// Precompute u, t and the cone chord of every surviving sphere (paper section 2), N spheres at
// a time; the survivors of the rejections are compacted to the front.
template <int N>
void OccluderQuery::DeriveLinearTerms() const {
    const OccluderSet& set = *set_;
    size_t stride = RoundUp(set.Size());
    if (stride_ != stride || terms_.size() != kTermArrays * stride) {
        stride_ = stride;
        terms_.assign(kTermArrays * stride, 0.0f);
    }
    float* base = terms_.data();
    const float *cx = set.Cx(), *cy = set.Cy(), *cz = set.Cz(), *r = set.Radius();
    const bool exclude = options_.selfShadow == SelfShadow::ExcludeObject;
    alignas(64) float lanes[kTermArrays * N];
    nTerms_ = 0;
    for (size_t i = 0; i < set.Size(); i += N) {
        uint32_t keep = DeriveSphereVector<N>(
            x_, n_, cx, cy, cz, r, i, DoubleRadiusLanes(set.ObjectIds() + i, options_), lanes);
        while (keep) {
            int j = std::countr_zero(keep);
            keep &= keep - 1;
            if (exclude && set.ObjectId(i + j) == options_.object) continue;
            for (int a = 0; a < kTermArrays; ++a) base[a * stride_ + nTerms_] = lanes[a * N + j];
            ++nTerms_;
        }
    }
    PadTerms(base, stride_, nTerms_, RoundUp(nTerms_));
    linearReady_ = true;
}

// The light terms of blocking_rule.h's DeriveLight, N lights at a time (bit-identical: the same
// float operations; padding lanes have w = 0 and come out degenerate).
template <int N>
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
    for (size_t i = 0; i < stride; i += N) {
        StoreLightTerms(vf::Load(vx + i), vf::Load(vy + i), vf::Load(vz + i), vx + i, vy + i,
                        vz + i, z + i);
    }
}

#if !defined(SPHOCC_ISA_KERNELS_ONLY)  // once, in the baseline compilation
bool OccluderQuery::Occluded(Vec3f y) const {
    uint8_t blocked = 0;
    Occluded(std::span<const Vec3f>(&y, 1), std::span<uint8_t>(&blocked, 1));
    return blocked != 0;
}
#endif

template <int N>
void OccluderQuery::Occluded(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const {
    DCHECK(blocked.size() >= lights.size());
    if (lights.empty()) return;
    if (search_ == OccluderSearch::Linear) {
        if (lights.size() > 1) DeriveLights<N>(lights);
        LinearBatch<N>(lights, blocked);
        return;
    }
    DeriveLights<N>(lights);
    TreeBatch<N>(lights, blocked);
}

#if !defined(SPHOCC_ISA_KERNELS_ONLY)  // once, in the baseline compilation
// The per-cluster sphere terms' buffers, and a new epoch: no cluster derived yet.
void OccluderQuery::NewClusterEpoch() {
    const size_t nClusters = set_->NumClusters();
    const size_t lanes = nClusters * OccluderSet::kClusterSize;
    if (clusterLanes_ != lanes || clusterSpheres_.size() != kTermArrays * lanes ||
        derivedEpoch_.size() != nClusters) {
        clusterLanes_ = lanes;
        clusterSpheres_.assign(kTermArrays * lanes, 0.0f);
        derivedEpoch_.assign(nClusters, 0);
        clusterKeep_.assign(nClusters, 0);
        epoch_ = 0;
    }
    if (++epoch_ == 0) {
        std::fill(derivedEpoch_.begin(), derivedEpoch_.end(), 0u);
        epoch_ = 1;
    }
    sphereEpochReady_ = true;
}
#endif

// Tree, per point (paper section 4.1's acceleration): the cluster cones of every cluster not
// entirely behind the tangent plane, N clusters at a time, compacted.
template <int N>
void OccluderQuery::ResetClusters() {
    const OccluderSet& set = *set_;
    size_t nClusters = set.NumClusters();
    size_t stride = RoundUp(nClusters);
    if (clusterStride_ != stride || clusterTerms_.size() != 5 * stride) {
        clusterStride_ = stride;
        clusterTerms_.assign(5 * stride, 0.0f);
        clusterIds_.assign(stride, 0);
    }
    NewClusterEpoch();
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
        base[4 * stride + j] = kInfinity;
    }
    clustersReady_ = true;
}

// The terms of one cluster's spheres (its kClusterSize lanes), rejected lanes neutralised.
template <int N>
void OccluderQuery::DeriveCluster(uint32_t cluster) const {
    const OccluderSet& set = *set_;
    constexpr size_t kLanes = OccluderSet::kClusterSize;
    const bool exclude = options_.selfShadow == SelfShadow::ExcludeObject;
    const uint32_t* object = set.ClusterSphereObject();
    float* base = clusterSpheres_.data();
    size_t stride = clusterLanes_;
    uint32_t kept = 0;
    for (size_t o = 0; o < kLanes; o += N) {
        size_t i = cluster * kLanes + o;
        uint32_t keep = DeriveSphereVector<N>(
            x_, n_, set.ClusterSphereCx(), set.ClusterSphereCy(), set.ClusterSphereCz(),
            set.ClusterSphereRadius(), i,
            DoubleRadiusLanes(set.ClusterSphereObject() + i, options_), base + i, stride, true);
        // Rejected lanes (and the cluster's padding) are written as never blocking; the own
        // object's spheres under ExcludeObject are neutralised here (the lanes' object ids, a
        // loop without branches; padding lanes hold kNoObject, and are rejected already).
        if (exclude) {
            uint32_t own = 0;
            for (int j = 0; j < N; ++j)
                own |= uint32_t(object[i + size_t(j)] == options_.object) << j;
            for (uint32_t bits = keep & own; bits; bits &= bits - 1) {
                const int j = std::countr_zero(bits);
                PadTerms(base, stride, i + size_t(j), i + size_t(j) + 1);
            }
            keep &= ~own;
        }
        kept |= keep << o;
    }
    clusterKeep_[cluster] = kept;
    derivedEpoch_[cluster] = epoch_;
}

template <int N>
float OccluderQuery::Transmittance(Vec3f y) const {
    // Over the linear terms (every search derives them on demand): the spheres that pass the
    // rejections, in input order.
    if (!linearReady_) DeriveLinearTerms<N>();
    LightTerms l = DeriveLight(x_, y);
    float w = std::clamp(options_.softness, 1e-3f, 0.999f);
    const float* base = terms_.data();
    const float *ux = base, *uy = base + stride_, *uz = base + 2 * stride_;
    const float *k = base + 3 * stride_, *t = base + 4 * stride_;
    float transmittance = 1.0f;
    for (size_t j = 0; j < nTerms_ && transmittance > 0; ++j) {
        if (!(l.z >= t[j])) continue;
        float coverage = 1.0f;
        if (k[j] != kInsideK) {
            float ex = l.vx - ux[j], ey = l.vy - uy[j], ez = l.vz - uz[j];
            float chord2 = std::fma(ez, ez, std::fma(ey, ey, ex * ex));
            coverage =
                k[j] > 0 ? 1.0f - SmoothStep(1.0f - w, 1.0f + w, std::sqrt(chord2 / k[j])) : 0.0f;
        }
        transmittance *= 1.0f - coverage;
    }
    return transmittance;
}

#if !defined(SPHOCC_ISA_KERNELS_ONLY)  // once, in the baseline compilation
void OccluderQuery::Transmittance(std::span<const Vec3f> lights,
                                  std::span<float> transmittance) const {
    DCHECK(transmittance.size() >= lights.size());
    for (size_t i = 0; i < lights.size(); ++i) transmittance[i] = Transmittance(lights[i]);
}
#endif

#if !defined(SPHOCC_ISA_KERNELS_ONLY)  // once, in the baseline compilation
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
#endif

template <int N>
size_t OccluderQuery::CountNearLights(std::span<const Vec3f> lights, Vec3f org, float limit2) {
    // IsNearLight itself: at AVX2 and AVX-512 its std::fma is one instruction (in the baseline
    // compilation a call into the C library).
    size_t n = 0;
    for (const Vec3f& y : lights) n += IsNearLight(y, org, limit2);
    return n;
}

// The kernels at this compilation's width: each instruction set's compilation of this file
// instantiates its own (isa.h; the public members dispatch in dispatch.cpp).
template void OccluderQuery::Reset<kNativeWidth>(const OccluderSet&, Vec3f, Vec3f,
                                                 const QueryOptions&);
template void OccluderQuery::Occluded<kNativeWidth>(std::span<const Vec3f>,
                                                    std::span<uint8_t>) const;
template float OccluderQuery::Transmittance<kNativeWidth>(Vec3f) const;
template size_t OccluderQuery::CountNearLights<kNativeWidth>(std::span<const Vec3f>, Vec3f, float);
template void OccluderQuery::DeriveLinearTerms<kNativeWidth>() const;
template void OccluderQuery::DeriveLights<kNativeWidth>(std::span<const Vec3f>) const;
template void OccluderQuery::ResetClusters<kNativeWidth>();
template void OccluderQuery::DeriveCluster<kNativeWidth>(uint32_t) const;

}  // namespace sphocc
