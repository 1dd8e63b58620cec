// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// OccluderQuery's Tree search (paper section 4.1's acceleration): cone culls through the
// hierarchy's leaves, per light vector (small batches) or by bucketing the lights (large ones).
#include <algorithm>
#include <bit>
#include <cmath>

#include <sphocc/occlusion/kernels.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/occlusion/query_terms.h>
#include <sphocc/simd/simd.h>

namespace sphocc {

namespace {

constexpr int N = kNativeWidth;
// Chord radius of a light vector beyond which Tree culls at cluster level only, four vectors at
// a time (measured: docs/occlusion.md; 0.3 and no limit were slower).
constexpr float kWideVector = 0.6f;
// Tree buckets the lights by cone (BucketTreeBatch) for batches of at least kBucketMinVectors
// light vectors, or on sets with at most kBucketMaxClusters live clusters; it culls per light
// vector (VectorTreeBatch) otherwise (measured: docs/occlusion.md).
constexpr size_t kBucketMinVectors = 8;
constexpr size_t kBucketMaxClusters = 16;
// Live clusters per group of BucketTreeBatch's first level (measured: docs/occlusion.md).
constexpr size_t kGroupClusters = 8;

// The bounds of light vector v: mean direction m, chord radius cMax around it, farthest z
// (real = 0: no light that could be blocked).
struct VectorBounds {
    Vec3f m;
    float cMax = 0, zMax = -1;
    int real = 0;
};

template <int W>
VectorBounds VectorBoundsOf(const LightTermsSoA& lv, size_t v) {
    using vf = vfloat<W>;
    size_t o = v * W;
    vf vx = vf::Load(lv.vx + o), vy = vf::Load(lv.vy + o), vz = vf::Load(lv.vz + o);
    vf z = vf::Load(lv.z + o), zero(0.0f);
    vbool<W> valid = z >= zero;
    VectorBounds b;
    b.real = std::popcount(valid.Bits());
    if (b.real == 0) return b;
    // Degenerate and padding lanes have v = 0 and add nothing to the sum.
    float inv = 1.0f / float(b.real);
    b.m = Vec3f(ReduceAdd(vx) * inv, ReduceAdd(vy) * inv, ReduceAdd(vz) * inv);
    vf dx = vx - vf::Broadcast(b.m.x), dy = vy - vf::Broadcast(b.m.y);
    vf dz = vz - vf::Broadcast(b.m.z);
    b.cMax = std::sqrt(ReduceMax(Select(valid, Fma(dz, dz, Fma(dy, dy, dx * dx)), zero)));
    b.zMax = ReduceMax(z);
    return b;
}

// Appends the lanes `bits` of light vector [o, o + N) (terms and indices) to the gathered
// arrays; returns how many. Where the compression is a register operation (AVX-512), whole
// vectors are stored (the arrays have N lanes of slack), without a branch per light.
template <int W>
inline size_t Gather(const LightTermsSoA& lv, size_t o, uint32_t bits, float* gx, float* gy,
                     float* gz, float* gd, uint32_t* gi) {
    if constexpr (kRegisterCompress<W>) {
        using vf = vfloat<W>;
        CompressStore(gx, vf::Load(lv.vx + o), bits);
        CompressStore(gy, vf::Load(lv.vy + o), bits);
        CompressStore(gz, vf::Load(lv.vz + o), bits);
        CompressStore(gd, vf::Load(lv.z + o), bits);
        CompressStoreIota<W>(gi, uint32_t(o), bits);
        return size_t(std::popcount(bits));
    }
    size_t n = 0;
    for (; bits; bits &= bits - 1) {
        const size_t i = o + size_t(std::countr_zero(bits));
        gx[n] = lv.vx[i], gy[n] = lv.vy[i], gz[n] = lv.vz[i], gd[n] = lv.z[i];
        gi[n++] = uint32_t(i);
    }
    return n;
}

}  // namespace

template <int N>
void OccluderQuery::TreeBatch(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const {
    // Auto: small batches of wide light vectors (a few dozen VPLs, say) are answered fastest by
    // the linear scan; large ones by the bucketed Tree (docs/occlusion.md).
    if (autoSearch_ && lights.size() >= size_t(2 * N) && lights.size() < kBucketMinVectors * N) {
        const LightTermsSoA lv = LightsView(lightTerms_.data(), lightStride_);
        if (VectorBoundsOf<N>(lv, 0).cMax > kWideVector ||
            VectorBoundsOf<N>(lv, 1).cMax > kWideVector) {
            if (!linearReady_) DeriveLinearTerms<N>();
            LinearBatch<N>(lights, blocked);
            return;
        }
    }
    // Small batches on large sets cull per light vector: there the clusters are many and one cone
    // cull per vector serves 16 lights; otherwise bucket (measured: docs/occlusion.md).
    if ((lights.size() + N - 1) / N >= kBucketMinVectors || nLiveClusters_ <= kBucketMaxClusters) {
        BucketTreeBatch<N>(lights, blocked);
        return;
    }
    VectorTreeBatch<N>(lights, blocked);
}

// The Tree search per light vector: each vector of N lights is culled as one cone (its mean
// direction and chord radius), through the clusters' cones, then (tight vectors) the spheres'.
template <int N>
void OccluderQuery::VectorTreeBatch(std::span<const Vec3f> lights,
                                    std::span<uint8_t> blocked) const {
    const LightTermsSoA lv = LightsView(lightTerms_.data(), lightStride_);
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

    using Bounds = VectorBounds;
    auto bounds = [&](size_t v) { return VectorBoundsOf<N>(lv, v); };
    // Level 1: the clusters' cones. Level 2 (tight bounds only): the spheres' own cones.
    auto gather = [&](const Bounds& b, bool sphereLevel) {
        size_t nHits = ConeCull<N>(clusters, clusterSk, nLiveClusters_, b.m, b.cMax, b.zMax,
                                   clusterHits_.data());
        size_t nc = 0;
        for (size_t h = 0; h < nHits; ++h) {
            uint32_t cluster = clusterIds_[clusterHits_[h]];
            if (derivedEpoch_[cluster] != epoch_) DeriveCluster<N>(cluster);
            size_t first = size_t(cluster) * OccluderSet::kClusterSize;
            if (!sphereLevel) {
                // Rejected and padding lanes are neutralised: they cost a test, never a block.
                for (size_t j = 0; j < OccluderSet::kClusterSize; ++j) {
                    candidates_[nc++] = uint32_t(first + j);
                }
                continue;
            }
            SphereTermsSoA local{spheres.ux + first, spheres.uy + first, spheres.uz + first,
                                 spheres.k + first, spheres.t + first};
            nc += ConeCull<N>(local, sphereSk + first, OccluderSet::kClusterSize, b.m, b.cMax,
                              b.zMax, candidates_.data() + nc, uint32_t(first));
        }
        return nc;
    };
    auto single = [&](size_t v, const Bounds& b) {
        if (b.real == 0) {
            for (size_t i = v * N, end = std::min(lights.size(), i + N); i < end; ++i) {
                blocked[i] = 0;
            }
            return;
        }
        size_t nc = gather(b, b.cMax <= kWideVector);
        tests_ += uint64_t(N) * nc;
        IndexedVectorKernel<N>(lv, v, lights.size(), spheres, candidates_.data(), nc,
                               blocked.data());
    };

    size_t nVectors = (lights.size() + N - 1) / N;
    size_t v = 0;
    for (; v + 4 <= nVectors; v += 4) {
        Bounds b[4];
        bool wide = false;
        for (int l = 0; l < 4; ++l) {
            b[l] = bounds(v + l);
            wide |= b[l].real > 0 && b[l].cMax > kWideVector;
        }
        if (!wide) {
            for (int l = 0; l < 4; ++l) single(v + l, b[l]);
            continue;
        }
        // Wide vectors cull little one by one: cull once for the four (|y - m| <= |y - m_l| +
        // |m_l - m|) and test them together, each sphere's terms loaded once for four vectors.
        Bounds g;
        Vec3f sum(0.0f);
        for (int l = 0; l < 4; ++l) {
            sum += b[l].m * float(b[l].real);
            g.real += b[l].real;
            g.zMax = std::max(g.zMax, b[l].zMax);
        }
        if (g.real == 0) {
            for (int l = 0; l < 4; ++l) single(v + l, b[l]);
            continue;
        }
        g.m = sum / float(g.real);
        for (int l = 0; l < 4; ++l) {
            if (b[l].real > 0) g.cMax = std::max(g.cMax, b[l].cMax + Length(b[l].m - g.m));
        }
        g.cMax *= 1.0f + 1e-6f;
        size_t nc = gather(g, false);
        tests_ += uint64_t(4 * N) * nc;
        IndexedBatchKernel4<N>(lv, v, lights.size(), spheres, candidates_.data(), nc,
                               blocked.data());
    }
    for (; v < nVectors; ++v) single(v, bounds(v));
}

// The Tree search for batches of many light vectors (VPLs, or many samples of an emitter): the
// lights are bucketed by cone instead of the cones being culled per light vector, so it does not
// need the lights of a vector to be close to one another (docs/occlusion.md):
//  - level 0, per group of kGroupClusters consecutive live clusters (nearby in the hierarchy's
//    leaf order): every open light against the group's cone (a cone containing the clusters'
//    cones), N lights per SIMD operation; the lights inside are gathered into a dense bucket;
//  - level 1, per cluster of the group: the group's open bucket lights against the cluster's cone
//    (ConeCull's bound with cMax = 0), gathered into a second bucket;
//  - level 2: that bucket against the cluster's spheres with the batch kernel's loop; the blocked
//    lights are written back and skipped from then on.
// A light outside every group cone costs one cull operation per group and no sphere test.
template <int N>
void OccluderQuery::BucketTreeBatch(std::span<const Vec3f> lights,
                                    std::span<uint8_t> blocked) const {
    using vf = vfloat<N>;
    const size_t nLights = lights.size();
    const size_t nV = (nLights + N - 1) / N;
    const size_t stride = RoundUp(nLights);
    const LightTermsSoA lv = LightsView(lightTerms_.data(), lightStride_);
    if (bucketStride_ < stride) {
        bucketStride_ = stride;
        // Two buckets of 4 arrays, N lanes of slack each: Gather stores whole vectors.
        bucketTerms_.assign(8 * (stride + N), 0.0f);
        bucketIndex_.assign(2 * (stride + N), 0);
    }
    if (blockedBits_.size() < 2 * nV) blockedBits_.resize(2 * nV);
    uint32_t* lightOpen = blockedBits_.data();  // per light vector: lanes still open
    uint32_t* groupOpen = lightOpen + nV;       // per group-bucket vector: lanes still open
    std::fill_n(lightOpen, nV, AllLanes<N>());
    lightOpen[nV - 1] = LowLanes<N>(int(nLights - (nV - 1) * N));  // padding lanes never open
    std::fill_n(blocked.begin(), nLights, uint8_t(0));

    const float* cb = clusterTerms_.data();
    const size_t cs = clusterStride_;
    const float *cux = cb, *cuy = cb + cs, *cuz = cb + 2 * cs, *csk = cb + 3 * cs;
    const float* ctm = cb + 4 * cs;
    const float* sb = clusterSpheres_.data();
    const size_t ss = clusterLanes_;
    const size_t bs = bucketStride_ + N;
    float* qx = bucketTerms_.data();  // group bucket
    float *qy = qx + bs, *qz = qy + bs, *qd = qz + bs;
    float* gx = qx + 4 * bs;  // cluster bucket
    float *gy = gx + bs, *gz = gy + bs, *gd = gz + bs;
    uint32_t* qi = bucketIndex_.data();  // group bucket: light index
    uint32_t* gi = qi + bs;              // cluster bucket: position in the group bucket
    const LightTermsSoA group{qx, qy, qz, qd}, gathered{gx, gy, gz, gd};
    const vf grow = vf::Broadcast(1.0f + kConeCullAllowance), tiny = vf::Broadcast(1e-30f);
    // Gathers the open lanes of `from` (nVectors vectors, open lanes per vector) inside the cone
    // (u, sk, tMin) into (tx, ty, tz, td, ti); returns the count, padded to whole vectors.
    auto bucket = [&](const LightTermsSoA& from, size_t nVectors, const uint32_t* open, float ux,
                      float uy, float uz, float sk, float tMin, float* tx, float* ty, float* tz,
                      float* td, uint32_t* ti) {
        const vf bx = vf::Broadcast(ux), by = vf::Broadcast(uy), bz = vf::Broadcast(uz);
        const vf bt = vf::Broadcast(tMin), skv = vf::Broadcast(sk);
        const vf keep2 = Fma(skv * skv, grow, tiny);
        size_t n = 0;
        for (size_t v = 0; v < nVectors; ++v) {
            const size_t o = v * N;
            vf dx = vf::Load(from.vx + o) - bx, dy = vf::Load(from.vy + o) - by;
            vf dz = vf::Load(from.vz + o) - bz;
            vf d2 = Fma(dz, dz, Fma(dy, dy, dx * dx));
            const uint32_t bits = ((d2 <= keep2) & (bt <= vf::Load(from.z + o))).Bits() & open[v];
            if (bits) n += Gather<N>(from, o, bits, tx + n, ty + n, tz + n, td + n, ti + n);
        }
        // The padding lanes of the last vector, one vector store per array (N lanes of slack).
        const vf zero(0.0f), minusOne(-1.0f);
        zero.StoreU(tx + n);
        zero.StoreU(ty + n);
        zero.StoreU(tz + n);
        minusOne.StoreU(td + n);
        return n;
    };

    for (size_t g0 = 0; g0 < nLiveClusters_; g0 += kGroupClusters) {
        const size_t g1 = std::min(nLiveClusters_, g0 + kGroupClusters);
        // The group's cone: around m = the mean of the clusters' directions (any point serves:
        // the chord is a metric of R^3), |v - m| <= |v - u_c| + |u_c - m| <= sk_c + |u_c - m|,
        // rounded up; tMin the smallest of the clusters'.
        Vec3f m(0.0f);
        float tMin = kInfinity;
        for (size_t h = g0; h < g1; ++h) {
            m += Vec3f(cux[h], cuy[h], cuz[h]);
            tMin = std::min(tMin, ctm[h]);
        }
        m = m / float(g1 - g0);
        float sk = 0;
        for (size_t h = g0; h < g1; ++h) {
            sk = std::max(sk, csk[h] + Length(Vec3f(cux[h], cuy[h], cuz[h]) - m));
        }
        sk *= 1.0f + 1e-6f;
        // Level 0.
        const size_t nq = bucket(lv, nV, lightOpen, m.x, m.y, m.z, sk, tMin, qx, qy, qz, qd, qi);
        if (nq == 0) continue;
        const size_t nQV = (nq + N - 1) / N;
        std::fill_n(groupOpen, nQV, AllLanes<N>());
        groupOpen[nQV - 1] = LowLanes<N>(int(nq - (nQV - 1) * N));
        for (size_t h = g0; h < g1; ++h) {
            // Level 1.
            const size_t nb = bucket(group, nQV, groupOpen, cux[h], cuy[h], cuz[h], csk[h], ctm[h],
                                     gx, gy, gz, gd, gi);
            if (nb == 0) continue;
            // Level 2: the gathered lights against the cluster's spheres (rejected lanes never
            // block), keeping the answers as lane bits: only the blocked lights are written back.
            const uint32_t cluster = clusterIds_[h];
            if (derivedEpoch_[cluster] != epoch_) DeriveCluster<N>(cluster);
            const size_t first = size_t(cluster) * OccluderSet::kClusterSize;
            SphereTermsSoA spheres{sb + first, sb + ss + first, sb + 2 * ss + first,
                                   sb + 3 * ss + first, sb + 4 * ss + first};
            const size_t nG = (nb + N - 1) / N;
            tests_ += uint64_t(nG * N) * OccluderSet::kClusterSize;
            auto scatter = [&](vf acc, size_t v) {
                uint32_t bits =
                    SignClear(acc).Bits() & LowLanes<N>(int(std::min<size_t>(N, nb - v * N)));
                for (; bits; bits &= bits - 1) {
                    const uint32_t p = gi[v * N + size_t(std::countr_zero(bits))];
                    const uint32_t i = qi[p];
                    blocked[i] = 1;
                    groupOpen[p / N] &= ~(1u << (p % N));
                    lightOpen[i / N] &= ~(1u << (i % N));
                }
            };
            size_t v = 0;
            for (; v + 4 <= nG; v += 4) {
                vf acc[4];
                for (int l = 0; l < 4; ++l) acc[l] = detail::InitialAcc<N>((v + l) * N, nb);
                detail::TestLightVectors<N, 4, false>(
                    gathered, v, spheres, nullptr, OccluderSet::kClusterSize, AllLanes<N>(), acc);
                for (int l = 0; l < 4; ++l) scatter(acc[l], v + l);
            }
            // The last one to three vectors in one pass (independent accumulators: the tests of
            // one vector alone would wait on each other's latency).
            auto tail = [&]<int L>() {
                vf acc[L];
                for (int l = 0; l < L; ++l) acc[l] = detail::InitialAcc<N>((v + l) * N, nb);
                detail::TestLightVectors<N, L, false>(
                    gathered, v, spheres, nullptr, OccluderSet::kClusterSize, AllLanes<N>(), acc);
                for (int l = 0; l < L; ++l) scatter(acc[l], v + l);
            };
            switch (nG - v) {
                case 3:
                    tail.template operator()<3>();
                    break;
                case 2:
                    tail.template operator()<2>();
                    break;
                case 1:
                    tail.template operator()<1>();
                    break;
                default:
                    break;
            }
        }
    }
}

// The kernels at this compilation's width: each instruction set's compilation of this file
// instantiates its own (isa.h; the public members dispatch in dispatch.cpp).
template void OccluderQuery::TreeBatch<kNativeWidth>(std::span<const Vec3f>,
                                                     std::span<uint8_t>) const;

}  // namespace sphocc
