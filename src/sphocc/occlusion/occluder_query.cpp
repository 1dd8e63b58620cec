// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// OccluderQuery: per-point precomputation, the linear and cone-culled (Tree) searches, soft
// occlusion, and the scalar reference (paper sections 2, 4, 4.1 and 4.2).
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include <sphocc/occlusion/cone_test.h>
#include <sphocc/occlusion/kernels.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/simd/simd.h>

namespace sphocc {

namespace {

constexpr int N = kNativeWidth;
constexpr size_t kPad = 16;
constexpr float kInf = std::numeric_limits<float>::infinity();
// Chord radius of a light vector beyond which Tree culls at cluster level only, four vectors at
// a time (measured: docs/occlusion.md; 0.3 and no limit were slower).
constexpr float kWideVector = 0.6f;
// Tree buckets the lights by cone (BucketTreeBatch) for batches of at least kBucketMinVectors
// light vectors, or on sets with at most kBucketMaxClusters live clusters; it culls per light
// vector (TreeBatch) otherwise (measured: docs/occlusion.md).
constexpr size_t kBucketMinVectors = 8;
constexpr size_t kBucketMaxClusters = 16;
// Live clusters per group of BucketTreeBatch's first level (measured: docs/occlusion.md).
constexpr size_t kGroupClusters = 8;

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

// Whether the double-radius rule applies to a sphere of object `id`: the query's own object's
// spheres, or every sphere when the query names no object (paper section 4.2: it is a
// self-shadowing policy; other objects' spheres are tested as under every other policy).
bool DoubleRadiusApplies(uint32_t id, const QueryOptions& o) {
    return o.selfShadow == SelfShadow::DoubleRadius && (o.object == kNoObject || id == o.object);
}

// The lanes j < N of ids[0 .. N) the double-radius rule applies to (bit j), for
// DeriveSphereVector.
uint32_t DoubleRadiusLanes(const uint32_t* ids, const QueryOptions& o) {
    if (o.selfShadow != SelfShadow::DoubleRadius) return 0;
    uint32_t lanes = 0;
    for (int j = 0; j < N; ++j) lanes |= uint32_t(DoubleRadiusApplies(ids[j], o)) << j;
    return lanes;
}

// The per-point rejections of cone_test.h and the self-shadow policy, in one place.
bool KeepSphere(const OccluderSet& set, size_t i, Vec3f x, Vec3f n, const QueryOptions& o) {
    float r = set.Radius()[i];
    if (!(r > 0)) return false;
    float cx = set.Cx()[i], cy = set.Cy()[i], cz = set.Cz()[i];
    if (o.selfShadow == SelfShadow::ExcludeObject && set.ObjectId(i) == o.object) return false;
    if (DoubleRadiusApplies(set.ObjectId(i), o)) {
        float dx = cx - x.x, dy = cy - x.y, dz = cz - x.z;
        float tt = std::fma(dz, dz, std::fma(dy, dy, dx * dx));
        if (tt < 4.0f * (r * r)) return false;
    }
    return !BehindTangentPlane(x, n, cx, cy, cz, r);
}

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

float SmoothStep(float a, float b, float v) {
    float s = std::clamp((v - a) / (b - a), 0.0f, 1.0f);
    return s * s * (3.0f - 2.0f * s);
}

// Appends the lanes `bits` of light vector [o, o + N) (terms and indices) to the gathered
// arrays; returns how many. The AVX-512 version compresses in registers and stores whole
// vectors (the arrays have N lanes of slack), without a branch per light.
template <int W>
inline size_t Gather(const LightTermsSoA& lv, size_t o, uint32_t bits, float* gx, float* gy,
                     float* gz, float* gd, uint32_t* gi) {
#if defined(SPHOCC_SIMD_HAS16)
    if constexpr (W == 16) {
        const __mmask16 m = __mmask16(bits);
        _mm512_storeu_ps(gx, _mm512_maskz_compress_ps(m, _mm512_load_ps(lv.vx + o)));
        _mm512_storeu_ps(gy, _mm512_maskz_compress_ps(m, _mm512_load_ps(lv.vy + o)));
        _mm512_storeu_ps(gz, _mm512_maskz_compress_ps(m, _mm512_load_ps(lv.vz + o)));
        _mm512_storeu_ps(gd, _mm512_maskz_compress_ps(m, _mm512_load_ps(lv.z + o)));
        const __m512i iota =
            _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
        const __m512i idx = _mm512_add_epi32(_mm512_set1_epi32(int(o)), iota);
        _mm512_storeu_si512(gi, _mm512_maskz_compress_epi32(m, idx));
        return size_t(std::popcount(bits));
    }
#endif
    size_t n = 0;
    for (; bits; bits &= bits - 1) {
        const size_t i = o + size_t(std::countr_zero(bits));
        gx[n] = lv.vx[i], gy[n] = lv.vy[i], gz[n] = lv.vz[i], gd[n] = lv.z[i];
        gi[n++] = uint32_t(i);
    }
    return n;
}

// The light terms of cone_test.h's DeriveLight for one vector of N lights, from w = y - x:
// v = w * (1 / |w|) and z = |w| (v = 0 and z = -1 where |w| is 0 or not finite). DeriveLights
// and OccludedTile share it, so both give the same floats.
inline void StoreLightTerms(vfloat<N> wx, vfloat<N> wy, vfloat<N> wz, float* vx, float* vy,
                            float* vz, float* z) {
    using vf = vfloat<N>;
    const vf zero(0.0f), inf(kInf);
    vf zz = Fma(wz, wz, Fma(wy, wy, wx * wx));
    vf d = Sqrt(zz);
    vbool<N> valid = (d > zero) & (zz < inf);
    const vf inv = vf(1.0f) / d;
    Select(valid, wx * inv, zero).Store(vx);
    Select(valid, wy * inv, zero).Store(vy);
    Select(valid, wz * inv, zero).Store(vz);
    Select(valid, d, vf(-1.0f)).Store(z);
}

}  // namespace

OccluderSearch ResolveSearch(OccluderSearch search, size_t nSpheres) {
    if (search != OccluderSearch::Auto) return search;
    return nSpheres >= kAutoTreeMinSpheres ? OccluderSearch::Tree : OccluderSearch::Linear;
}

void OccluderQuery::Reset(const OccluderSet& set, Vec3f x, Vec3f n, const QueryOptions& options) {
    set_ = &set;
    x_ = x;
    n_ = n;
    options_ = options;
    search_ = ResolveSearch(options.search, set.Size());
    autoSearch_ = options.search == OccluderSearch::Auto;
    linearReady_ = false;
    clustersReady_ = false;
    nTerms_ = 0;
    sphereEpochReady_ = false;
    if (options.tileOnly) {
        // OccludedTile only: the cluster cones (it derives the clusters' spheres on first use).
        ResetClusters();
    } else if (search_ == OccluderSearch::Linear) {
        DeriveLinearTerms();
    } else {
        ResetClusters();
    }
}

// Precompute u, t and the cone chord of every surviving sphere (paper section 2), N spheres at
// a time; the survivors of the rejections are compacted to the front.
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
    for (size_t i = 0; i < stride; i += N) {
        StoreLightTerms(vf::Load(vx + i), vf::Load(vy + i), vf::Load(vz + i), vx + i, vy + i,
                        vz + i, z + i);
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
        if (lights.size() > 1) DeriveLights(lights);
        LinearBatch(lights, blocked);
        return;
    }
    DeriveLights(lights);
    // Auto: small batches of wide light vectors (a few dozen VPLs, say) are answered fastest by
    // the linear scan; large ones by the bucketed Tree (docs/occlusion.md).
    if (autoSearch_ && lights.size() >= size_t(2 * N) && lights.size() < kBucketMinVectors * N) {
        const float* lb = lightTerms_.data();
        LightTermsSoA lv{lb, lb + lightStride_, lb + 2 * lightStride_, lb + 3 * lightStride_};
        if (VectorBoundsOf<N>(lv, 0).cMax > kWideVector ||
            VectorBoundsOf<N>(lv, 1).cMax > kWideVector) {
            if (!linearReady_) DeriveLinearTerms();
            LinearBatch(lights, blocked);
            return;
        }
    }
    TreeBatch(lights, blocked);
}

void OccluderQuery::LinearBatch(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const {
    if (lights.size() == 1) {
        LightTerms l = DeriveLight(x_, lights[0]);
        tests_ += RoundUp(nTerms_);
        blocked[0] = AnyKernel<N>(l, TermsView(terms_.data(), stride_), nTerms_) ? 1 : 0;
        return;
    }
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
        base[4 * stride + j] = kInf;
    }
    clustersReady_ = true;
}

// The terms of one cluster's spheres (its kClusterSize lanes), rejected lanes neutralised.
void OccluderQuery::DeriveCluster(uint32_t cluster) const {
    const OccluderSet& set = *set_;
    constexpr size_t kLanes = OccluderSet::kClusterSize;
    const bool exclude = options_.selfShadow == SelfShadow::ExcludeObject;
    const uint32_t* index = set.ClusterSphereIndex();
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
        // object's spheres under ExcludeObject are neutralised here.
        if (exclude) {
            for (uint32_t bits = keep; bits; bits &= bits - 1) {
                int j = std::countr_zero(bits);
                if (set.ObjectId(index[i + j]) == options_.object) {
                    keep &= ~(1u << j);
                    PadTerms(base, stride, i + size_t(j), i + size_t(j) + 1);
                }
            }
        }
        kept |= keep << o;
    }
    clusterKeep_[cluster] = kept;
    derivedEpoch_[cluster] = epoch_;
}

void OccluderQuery::TreeBatch(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const {
    // Small batches on large sets cull per light vector: there the clusters are many and one cone
    // cull per vector serves 16 lights; otherwise bucket (measured: docs/occlusion.md).
    if ((lights.size() + N - 1) / N >= kBucketMinVectors || nLiveClusters_ <= kBucketMaxClusters) {
        BucketTreeBatch(lights, blocked);
        return;
    }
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

    using Bounds = VectorBounds;
    auto bounds = [&](size_t v) { return VectorBoundsOf<N>(lv, v); };
    // Level 1: the clusters' cones. Level 2 (tight bounds only): the spheres' own cones.
    auto gather = [&](const Bounds& b, bool sphereLevel) {
        size_t nHits = ConeCull<N>(clusters, clusterSk, nLiveClusters_, b.m, b.cMax, b.zMax,
                                   clusterHits_.data());
        size_t nc = 0;
        for (size_t h = 0; h < nHits; ++h) {
            uint32_t cluster = clusterIds_[clusterHits_[h]];
            if (derivedEpoch_[cluster] != epoch_) DeriveCluster(cluster);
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
void OccluderQuery::BucketTreeBatch(std::span<const Vec3f> lights,
                                    std::span<uint8_t> blocked) const {
    using vf = vfloat<N>;
    const size_t nLights = lights.size();
    const size_t nV = (nLights + N - 1) / N;
    const size_t stride = RoundUp(nLights);
    const float* lb = lightTerms_.data();
    LightTermsSoA lv{lb, lb + lightStride_, lb + 2 * lightStride_, lb + 3 * lightStride_};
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
        float tMin = kInf;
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
            if (derivedEpoch_[cluster] != epoch_) DeriveCluster(cluster);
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

// Tile culling (docs/occlusion.md, "Tile culling"): per cluster, the shaft test of its ball
// against every light, then of its spheres against the lights that passed, N lights at a time;
// both levels first against each word's ball of lights (hierarchical: one test per word).
//
// The shaft of light y is the convex hull of ball(b, rho) and y: the union over s in [0, 1] of the
// balls (p(s) = b + s (y - b), rho (1 - s)). A ball (c, R) meets it iff g(s) = |c - p(s)| - R -
// rho (1 - s) <= 0 for some s. With s* the closest point of the segment to c (clamped) and D* =
// |c - p(s*)|, |c - p(s)|^2 >= D*^2 + ((s* - s) L)^2 for s <= s* (L = |y - b|), and g can only
// be smaller towards b, so min g >= D* sqrt(1 - rho^2 / L^2) - R - rho (1 - s*): the ball is
// kept when D*^2 (L^2 - rho^2) <= (R + rho (1 - s*) + margin)^2 L^2, or when L <= rho.
//
// Every light y of a word lies in the word's ball (e, rE), so every shaft of the word lies in the
// hull of ball(b, rho) and ball(e, rE) (the hull of the first ball and a point of the second is
// part of it): a ball that misses that hull (the bound of SpheresMayBlock below, with its margin)
// misses every shaft of the word, and the word's per-light tests are skipped.
void TileCull::Reset(const OccluderSet& set, Vec3f b, float rho, std::span<const Vec3f> lights) {
    using vf = vfloat<N>;
    constexpr size_t kW = kWord;
    set_ = &set;
    nLights_ = lights.size();
    nWords_ = (nLights_ + kW - 1) / kW;
    const size_t padded = nWords_ * kW;
    // The word balls depend on the lights only: derived again only when the lights change (the
    // renderer passes the same VPLs for every tile).
    const bool sameLights =
        cachedLights_.size() == nLights_ &&
        std::equal(lights.begin(), lights.end(), cachedLights_.begin(),
                   [](Vec3f p, Vec3f q) { return p.x == q.x && p.y == q.y && p.z == q.z; });
    const size_t wordStride = RoundUp(nWords_);
    if (!sameLights) {
        cachedLights_.assign(lights.begin(), lights.end());
        px_.assign(padded, 0.0f);
        py_.assign(padded, 0.0f);
        pz_.assign(padded, 0.0f);
        for (size_t i = 0; i < nLights_; ++i) {
            px_[i] = lights[i].x, py_[i] = lights[i].y, pz_[i] = lights[i].z;
        }
        // Per word: the centre of the lights' bounding box and the largest distance to it,
        // rounded up; rE = -1 for a word with a non-finite light (it is never skipped).
        wordBall_.assign(4 * wordStride, 0.0f);
        for (size_t w = 0; w < nWords_; ++w) {
            const size_t i0 = w * kW, i1 = std::min(nLights_, i0 + kW);
            Vec3f lo = lights[i0], hi = lights[i0];
            bool finite = true;
            for (size_t i = i0; i < i1; ++i) {
                const Vec3f y = lights[i];
                finite = finite && std::isfinite(y.x) && std::isfinite(y.y) && std::isfinite(y.z);
                lo = Vec3f(std::min(lo.x, y.x), std::min(lo.y, y.y), std::min(lo.z, y.z));
                hi = Vec3f(std::max(hi.x, y.x), std::max(hi.y, y.y), std::max(hi.z, y.z));
            }
            const Vec3f e = (lo + hi) * 0.5f;
            float r2 = 0;
            for (size_t i = i0; i < i1; ++i) r2 = std::max(r2, LengthSquared(lights[i] - e));
            const float rE = std::sqrt(r2) * (1.0f + 1e-5f);
            wordBall_[w] = e.x, wordBall_[wordStride + w] = e.y;
            wordBall_[2 * wordStride + w] = e.z;
            wordBall_[3 * wordStride + w] = finite && std::isfinite(rE) ? rE : -1.0f;
        }
    }
    // Per light: d = y - b, L^2, 1 / L^2 (0 for L = 0) and L^2 - rho^2; padding lanes are masked.
    dx_.resize(padded);
    dy_.resize(padded);
    dz_.resize(padded);
    dd_.resize(padded);
    inv_.resize(padded);
    lw_.resize(padded);
    const vf zero(0.0f), one(1.0f), rhoV(rho), inf(kInf);
    const vf bxv(b.x), byv(b.y), bzv(b.z), rho2(rho * rho);
    vf farDD = zero;
    uint32_t nonFinite = 0;
    const size_t fullVectors = nLights_ / N * N;  // farDD over the real lights only
    for (size_t o = 0; o < padded; o += N) {
        const vf dx = vf::Load(px_.data() + o) - bxv, dy = vf::Load(py_.data() + o) - byv;
        const vf dz = vf::Load(pz_.data() + o) - bzv;
        const vf dd = Fma(dz, dz, Fma(dy, dy, dx * dx));
        dx.Store(dx_.data() + o);
        dy.Store(dy_.data() + o);
        dz.Store(dz_.data() + o);
        dd.Store(dd_.data() + o);
        Select(dd > zero, one / dd, zero).Store(inv_.data() + o);
        (dd - rho2).Store(lw_.data() + o);
        if (o < fullVectors) {
            nonFinite |= (~(dd < inf)).Bits() & AllLanes<N>();
            farDD = Max(farDD, Select(dd < inf, dd, zero));
        }
    }
    float farD2 = ReduceMax(farDD);
    for (size_t i = fullVectors; i < nLights_; ++i) {
        const float dd = dd_[i];
        if (!(dd < kInf)) nonFinite = 1;
        if (dd > farD2) farD2 = dd;
    }
    const float far = nonFinite ? kInf : std::sqrt(farD2);
    const size_t nClusters = set.NumClusters();
    first_.assign(nClusters + 1, 0);
    entryWord_.clear();
    entryBits_.clear();
    entrySpheres_.clear();
    wordAny_.assign(nWords_, 0u);
    nCandidates_ = 0;
    // The margin covers the cone test's rounding (relative to the distances involved, about
    // 1e-6; docs/occlusion.md) and this test's own: 1e-4 of the largest distance involved.
    float extent = far + rho;
    for (size_t c = 0; c < nClusters; ++c) {
        Vec3f cc(set.ClusterCx()[c], set.ClusterCy()[c], set.ClusterCz()[c]);
        extent = std::max(extent, Length(cc - b) + set.ClusterRadius()[c] + rho);
    }
    if (!std::isfinite(extent)) extent = kInf;
    const float margin = 1e-4f * extent;
    // Per word, relative to the block's ball: D = e - b, L^2 = |D|^2, 1 / L^2, L^2 - sigma^2 and
    // sigma = rE - rho (SpheresMayBlock's bound); -1 in the L^2 - sigma^2 slot keeps the word
    // whatever (a non-finite light, or one ball inside the other). The word test's margin also
    // covers the word balls' distances.
    wordTerms_.resize(7 * wordStride);
    float* wt = wordTerms_.data();
    float wordExtent = extent;
    for (size_t w = 0; w < wordStride; ++w) {
        if (w >= nWords_) {
            for (int k = 0; k < 7; ++k) wt[k * wordStride + w] = 0.0f;
            continue;
        }
        const Vec3f e(wordBall_[w], wordBall_[wordStride + w], wordBall_[2 * wordStride + w]);
        const float rE = wordBall_[3 * wordStride + w];
        const Vec3f d = e - b;
        const float L2 = Dot(d, d), sigma = rE - rho;
        const bool always = !(rE >= 0) || !(sigma * sigma < L2) || !std::isfinite(L2);
        wt[w] = d.x, wt[wordStride + w] = d.y, wt[2 * wordStride + w] = d.z;
        wt[3 * wordStride + w] = always ? 1.0f : L2;
        wt[4 * wordStride + w] = always ? 0.0f : 1.0f / L2;
        wt[5 * wordStride + w] = always ? -1.0f : L2 - sigma * sigma;
        wt[6 * wordStride + w] = always ? 0.0f : sigma;
        if (!always) wordExtent = std::max(wordExtent, std::sqrt(L2) + rE + rho);
    }
    const float wordMargin = 1e-4f * wordExtent;
    const float* kcx = set.ClusterSphereCx();
    const float* kcy = set.ClusterSphereCy();
    const float* kcz = set.ClusterSphereCz();
    const float* kr = set.ClusterSphereRadius();
    // The lanes of light vector o whose shaft may meet ball (c, R). A NaN light is dropped: its
    // query terms are degenerate and never blocked.
    auto shaft = [&](size_t o, Vec3f c, float r) {
        const vf qx(c.x - b.x), qy(c.y - b.y), qz(c.z - b.z), base(r + rho + margin);
        const vf dx = vf::Load(dx_.data() + o), dy = vf::Load(dy_.data() + o);
        const vf dz = vf::Load(dz_.data() + o);
        vf s = Fma(qz, dz, Fma(qy, dy, qx * dx)) * vf::Load(inv_.data() + o);
        s = Select(s < zero, zero, Select(one < s, one, s));
        const vf ex = qx - s * dx, ey = qy - s * dy, ez = qz - s * dz;
        const vf d2 = Fma(ez, ez, Fma(ey, ey, ex * ex));
        const vf allow = base - rhoV * s;  // R + rho (1 - s) + margin
        const vf lw = vf::Load(lw_.data() + o);
        return ((d2 * lw <= allow * allow * vf::Load(dd_.data() + o)) | (lw <= zero)).Bits() &
               AllLanes<N>();
    };
    // The hull of ball(b, rho) and word ball(e, rE) against ball(c, R): q = c - b, the word's
    // terms (D, L^2, 1 / L^2, L^2 - sigma^2, sigma) as vectors (one lane per word or per ball).
    auto hull = [&](vf qx, vf qy, vf qz, vf R, vf wx, vf wy, vf wz, vf L2, vf invL2, vf lw,
                    vf sigma) {
        vf s = Fma(qz, wz, Fma(qy, wy, qx * wx)) * invL2;
        s = Select(s < zero, zero, Select(one < s, one, s));
        const vf ex = qx - s * wx, ey = qy - s * wy, ez = qz - s * wz;
        const vf d2 = Fma(ez, ez, Fma(ey, ey, ex * ex));
        const vf allow = Fma(s, sigma, R + vf(rho + wordMargin));
        return ((d2 * lw <= allow * allow * L2) | (lw <= zero)).Bits() & AllLanes<N>();
    };
    const float *wdx = wt, *wdy = wt + wordStride, *wdz = wt + 2 * wordStride;
    const float *wL2 = wt + 3 * wordStride, *wInv = wt + 4 * wordStride;
    const float *wLw = wt + 5 * wordStride, *wSig = wt + 6 * wordStride;
    const uint32_t lastMask = nLights_ % kW ? (1u << (nLights_ % kW)) - 1 : 0xffffu;
    constexpr size_t kCS = OccluderSet::kClusterSize;
    constexpr int kSphereVectors = int(kCS / size_t(N));
    for (size_t c = 0; c < nClusters; ++c) {
        first_[c] = uint32_t(entryWord_.size());
        const Vec3f cc(set.ClusterCx()[c], set.ClusterCy()[c], set.ClusterCz()[c]);
        const float cr = set.ClusterRadius()[c];
        if (!(cr > 0)) continue;
        // The cluster's real spheres.
        uint32_t real = 0;
        for (size_t k = 0; k < kCS; ++k) {
            if (kr[c * kCS + k] > 0) real |= 1u << k;
        }
        const vf cqx(cc.x - b.x), cqy(cc.y - b.y), cqz(cc.z - b.z), crv(cr);
        for (size_t w0 = 0; w0 < nWords_; w0 += N) {
            // The words whose hull with the block's ball may meet the cluster's ball.
            uint32_t words = hull(cqx, cqy, cqz, crv, vf::Load(wdx + w0), vf::Load(wdy + w0),
                                  vf::Load(wdz + w0), vf::Load(wL2 + w0), vf::Load(wInv + w0),
                                  vf::Load(wLw + w0), vf::Load(wSig + w0));
            if (nWords_ - w0 < size_t(N)) words &= LowLanes<N>(int(nWords_ - w0));
            for (; words; words &= words - 1) {
                const size_t w = w0 + size_t(std::countr_zero(words));
                uint32_t bits = 0;
                for (size_t sub = 0; sub < kW; sub += N) {
                    bits |= shaft(w * kW + sub, cc, cr) << sub;
                }
                if (w + 1 == nWords_) bits &= lastMask;
                if (!bits) continue;
                // The cluster's spheres whose hull with the word may meet them, then those
                // spheres' shafts for the lights the cluster's ball left.
                const vf wx(wdx[w]), wy(wdy[w]), wz(wdz[w]), l2(wL2[w]), il2(wInv[w]);
                const vf lw(wLw[w]), sg(wSig[w]);
                uint32_t near = 0;
                for (size_t k0 = 0; k0 < kCS; k0 += N) {
                    const size_t lane = c * kCS + k0;
                    const vf sqx = vf::Load(kcx + lane) - bxv, sqy = vf::Load(kcy + lane) - byv;
                    const vf sqz = vf::Load(kcz + lane) - bzv;
                    near |= hull(sqx, sqy, sqz, vf::Load(kr + lane), wx, wy, wz, l2, il2, lw, sg)
                            << k0;
                }
                near &= real;
                uint32_t any = 0, spheres = 0;
                const bool byLight = std::popcount(bits) * kSphereVectors < std::popcount(near);
                if (byLight) {
                    // Fewer lights than spheres: each light's shaft against the spheres at once
                    // (the same bound, the roles of broadcast and vector swapped).
                    for (uint32_t lb = bits; lb; lb &= lb - 1) {
                        const size_t l = size_t(std::countr_zero(lb));
                        const size_t i = w * kW + l;
                        const vf dx(dx_[i]), dy(dy_[i]), dz(dz_[i]), inv(inv_[i]);
                        const vf lw(lw_[i]), dd(dd_[i]);
                        uint32_t sm = 0;
                        for (size_t k0 = 0; k0 < kCS; k0 += N) {
                            const size_t lane = c * kCS + k0;
                            const vf qx = vf::Load(kcx + lane) - bxv;
                            const vf qy = vf::Load(kcy + lane) - byv;
                            const vf qz = vf::Load(kcz + lane) - bzv;
                            const vf base = vf::Load(kr + lane) + rhoV + vf(margin);
                            vf t = Fma(qz, dz, Fma(qy, dy, qx * dx)) * inv;
                            t = Select(t < zero, zero, Select(one < t, one, t));
                            const vf ex = qx - t * dx, ey = qy - t * dy, ez = qz - t * dz;
                            const vf d2 = Fma(ez, ez, Fma(ey, ey, ex * ex));
                            const vf allow = base - rhoV * t;
                            sm |= (((d2 * lw <= allow * allow * dd) | (lw <= zero)).Bits() &
                                   AllLanes<N>())
                                  << k0;
                        }
                        sm &= near;
                        any |= uint32_t(sm != 0) << l;
                        spheres |= sm;
                    }
                }
                for (uint32_t kb = byLight ? 0u : near; kb; kb &= kb - 1) {
                    const size_t k = size_t(std::countr_zero(kb));
                    const size_t lane = c * kCS + k;
                    const Vec3f sc(kcx[lane], kcy[lane], kcz[lane]);
                    uint32_t m = 0;
                    for (size_t sub = 0; sub < kW; sub += N) {
                        if ((bits >> sub) & AllLanes<N>())
                            m |= shaft(w * kW + sub, sc, kr[lane]) << sub;
                    }
                    m &= bits;
                    any |= m;
                    if (m) spheres |= 1u << k;
                }
                if (!any) continue;
                entryWord_.push_back(uint32_t(w));
                entryBits_.push_back(any);
                entrySpheres_.push_back(spheres);
                wordAny_[w] |= any;
                nCandidates_ += size_t(std::popcount(any));
            }
        }
    }
    first_[nClusters] = uint32_t(entryWord_.size());
    maxEntries_ = 0;
    for (size_t c = 0; c < nClusters; ++c) {
        maxEntries_ = std::max<size_t>(maxEntries_, first_[c + 1] - first_[c]);
    }
}

// The hull of balls (b, rho) and (e, rE) is the union over s in [0, 1] of the balls (p(s) = b +
// s (e - b), rho + s sigma), sigma = rE - rho. As for TileCull::Reset (whose shaft is the case
// rE = 0): with s* the clamped closest point to c and D* = |c - p(s*)|, |c - p(s)|^2 >= D*^2 +
// ((s - s*) L)^2 on the side where the radius grows, so min over s of |c - p(s)| - R - rho -
// s sigma >= D* sqrt(1 - sigma^2 / L^2) - (R + rho + s* sigma); the ball (c, R) is kept when
// D*^2 (L^2 - sigma^2) <= (R + rho + s* sigma + margin)^2 L^2, or when |sigma| >= L.
bool AnySphereMayBlock(const OccluderSet& set, const Sphere& a, const Sphere& b) {
    AlignedVector<uint32_t> spheres;
    return SpheresMayBlock(set, a, b, spheres) > 0;
}

size_t SpheresMayBlock(const OccluderSet& set, const Sphere& a, const Sphere& b,
                       AlignedVector<uint32_t>& out) {
    out.clear();
    auto all = [&] {
        for (size_t i = 0; i < set.Size(); ++i) out.push_back(uint32_t(i));
        return out.size();
    };
    if (set.Empty()) return 0;
    const Vec3f d = b.centre - a.centre;
    const float L2 = Dot(d, d), sigma = b.radius - a.radius;
    if (!(sigma * sigma < L2)) return all();  // one ball (nearly) inside the other; or NaN
    float extent = std::sqrt(L2) + a.radius + b.radius;
    const size_t nClusters = set.NumClusters();
    for (size_t c = 0; c < nClusters; ++c) {
        const Vec3f cc(set.ClusterCx()[c], set.ClusterCy()[c], set.ClusterCz()[c]);
        extent = std::max(extent, Length(cc - a.centre) + set.ClusterRadius()[c] + a.radius);
    }
    if (!std::isfinite(extent)) return all();
    const float margin = 1e-4f * extent;
    auto meets = [&](Vec3f c, float r) {
        const Vec3f q = c - a.centre;
        const float s = std::clamp(Dot(q, d) / L2, 0.0f, 1.0f);
        const Vec3f e = q - d * s;
        const float allow = r + a.radius + s * sigma + margin;
        return !(Dot(e, e) * (L2 - sigma * sigma) > allow * allow * L2);
    };
    const float* kcx = set.ClusterSphereCx();
    const float* kcy = set.ClusterSphereCy();
    const float* kcz = set.ClusterSphereCz();
    const float* kr = set.ClusterSphereRadius();
    for (size_t c = 0; c < nClusters; ++c) {
        const float cr = set.ClusterRadius()[c];
        if (!(cr > 0)) continue;
        if (!meets(Vec3f(set.ClusterCx()[c], set.ClusterCy()[c], set.ClusterCz()[c]), cr)) continue;
        for (size_t k = 0; k < OccluderSet::kClusterSize; ++k) {
            const size_t lane = c * OccluderSet::kClusterSize + k;
            if (kr[lane] > 0 && meets(Vec3f(kcx[lane], kcy[lane], kcz[lane]), kr[lane])) {
                out.push_back(set.ClusterSphereIndex()[lane]);
            }
        }
    }
    return out.size();
}

void OccluderQuery::OccludedAmong(std::span<const uint32_t> spheres, std::span<const Vec3f> lights,
                                  std::span<uint8_t> blocked) const {
    DCHECK(blocked.size() >= lights.size());
    if (lights.empty()) return;
    const OccluderSet& set = *set_;
    // The listed spheres' terms (cone_test.h's DeriveSphere: the reference's float operations)
    // after the per-point rejections, padded with spheres that never block.
    const size_t stride = RoundUp(spheres.size());
    if (scratch_.size() < kTermArrays * stride) scratch_.assign(kTermArrays * stride, 0.0f);
    scratchStride_ = scratch_.size() / kTermArrays;
    float* dst = scratch_.data();
    const size_t ss = scratchStride_;
    size_t m = 0;
    for (uint32_t i : spheres) {
        if (!KeepSphere(set, i, x_, n_, options_)) continue;
        const SphereTerms t =
            DeriveSphere(x_, set.Cx()[i], set.Cy()[i], set.Cz()[i], set.Radius()[i]);
        dst[m] = t.ux, dst[ss + m] = t.uy, dst[2 * ss + m] = t.uz;
        dst[3 * ss + m] = t.k, dst[4 * ss + m] = t.t;
        ++m;
    }
    PadTerms(dst, ss, m, RoundUp(m));
    DeriveLights(lights);
    const float* lb = lightTerms_.data();
    LightTermsSoA lv{lb, lb + lightStride_, lb + 2 * lightStride_, lb + 3 * lightStride_};
    tests_ += uint64_t((lights.size() + N - 1) / N * N) * m;
    BatchKernel<N>(lv, lights.size(), TermsView(dst, ss), m, blocked.data());
}

size_t TileCull::Scatter(std::span<const uint32_t> kept, std::span<const uint32_t> blocked,
                         Vec3f org, float minD2, std::span<uint8_t> out) const {
    using vf = vfloat<N>;
    const size_t n = out.size();
    const vf ox(org.x), oy(org.y), oz(org.z), limit(minD2);
    size_t base = 0, count = 0;
    for (size_t w = 0; w < nWords_ && base < n; ++w) {
        const uint32_t kb = kept[w];
        if (!kb) continue;
        uint32_t bb = blocked[w] & kb;
        if (bb) {
            // The near-light rule (IsNearLight, occluder_query.h: its one definition), lane-wise:
            // the same operations, so the same answer as the scalar form for every light.
            uint32_t far = 0;
            for (size_t sub = 0; sub < kWord; sub += N) {
                if (!((bb >> sub) & AllLanes<N>())) continue;
                const size_t o = w * kWord + sub;
                const vf dx = vf::Load(px_.data() + o) - ox, dy = vf::Load(py_.data() + o) - oy;
                const vf dz = vf::Load(pz_.data() + o) - oz;
                const vf d2 = Fma(dz, dz, Fma(dx, dx, dy * dy));
                far |= (d2 > limit).Bits() << sub;
            }
            bb &= far;
        }
        // The blocked lanes in the order of the kept ones.
        uint32_t comp = 0;
#if defined(__BMI2__)
        comp = _pext_u32(bb, kb);
#else
        for (uint32_t k = kb, j = 0; k; k &= k - 1, ++j) {
            if (bb & (k & (0u - k))) comp |= 1u << j;
        }
#endif
        count += size_t(std::popcount(bb));
#if defined(__AVX512BW__) && defined(__AVX512VL__)
        if (base + 16 <= n) {
            // One 16-byte store; the bytes past this word's lights are rewritten by the next.
            _mm_storeu_si128(reinterpret_cast<__m128i*>(out.data() + base),
                             _mm_maskz_set1_epi8(__mmask16(comp), 1));
            base += size_t(std::popcount(kb));
            continue;
        }
#endif
        const size_t m = std::min<size_t>(size_t(std::popcount(kb)), n - base);
        for (size_t j = 0; j < m; ++j) out[base + j] = uint8_t((comp >> j) & 1u);
        base += m;
    }
    for (; base < n; ++base) out[base] = 0;
    return count;
}

bool TileCull::MayBlock(size_t cluster, size_t light) const {
    for (uint32_t e = first_[cluster]; e < first_[cluster + 1]; ++e) {
        if (entryWord_[e] == light / kWord) return (entryBits_[e] >> (light % kWord)) & 1u;
    }
    return false;
}

// Per point: for each live cluster (not entirely behind the tangent plane), each of the tile's
// entries (a word of 16 lights and the cluster's spheres that may block some of them): the
// word's lights still open and kept against those spheres, whole light vectors at a time, no
// gathering. The light terms are derived first for every word that some entry of the tile names
// and that has kept lights (the same float operations as DeriveLights), the sphere terms per
// cluster on first use (DeriveCluster: rejected spheres never block). Per cluster, the entries
// with open lanes, then the light vectors with lanes inside the cluster's cone, are listed without
// a branch per entry (the lists' lengths are the only data-dependent branches) before the sphere
// tests.
void OccluderQuery::OccludedTile(const TileCull& tile, std::span<const uint32_t> kept,
                                 std::span<uint32_t> blocked) {
    using vf = vfloat<N>;
    constexpr size_t kW = TileCull::kWord;
    constexpr size_t kSub = kW / size_t(N);  // light vectors per word
    static_assert(kW % size_t(N) == 0);
    const size_t nWords = tile.NumWords();
    DCHECK(kept.size() >= nWords && blocked.size() >= nWords);
    std::fill_n(blocked.begin(), nWords, 0u);
    if (nWords == 0 || set_->Empty()) return;
    // The clusters' spheres are derived on first use; the cluster cones are not needed (the
    // tile's entries replace them) and the rejected spheres drop out per cluster.
    if (!clustersReady_) ResetClusters();
    const size_t padded = nWords * kW;
    if (lightStride_ < padded) {
        lightStride_ = RoundUp(padded);
        lightTerms_.assign(4 * lightStride_, 0.0f);
    }
    if (wordOpen_.size() < nWords) wordOpen_.resize(nWords);
    const size_t maxItems = tile.maxEntries_ * kSub;
    if (itemList_.size() < std::max(nWords, maxItems)) itemList_.resize(std::max(nWords, maxItems));
    if (itemBits_.size() < maxItems) itemBits_.resize(maxItems);
    std::copy_n(kept.begin(), nWords, wordOpen_.begin());
    float* lb = lightTerms_.data();
    const size_t ls = lightStride_;
    float *lvx = lb, *lvy = lb + ls, *lvz = lb + 2 * ls, *lz = lb + 3 * ls;
    const vf hx = vf::Broadcast(x_.x), hy = vf::Broadcast(x_.y), hz = vf::Broadcast(x_.z);
    // The words to derive: named by an entry and with kept lights, listed without branches.
    uint32_t* list = itemList_.data();
    size_t nDerive = 0;
    for (size_t w = 0; w < nWords; ++w) {
        list[nDerive] = uint32_t(w);
        nDerive += (tile.wordAny_[w] & kept[w]) != 0;
    }
    for (size_t j = 0; j < nDerive; ++j) {
        for (size_t o = size_t(list[j]) * kW, end = o + kW; o < end; o += N) {
            StoreLightTerms(vf::Load(tile.px_.data() + o) - hx, vf::Load(tile.py_.data() + o) - hy,
                            vf::Load(tile.pz_.data() + o) - hz, lvx + o, lvy + o, lvz + o, lz + o);
        }
    }

    const float* sb = clusterSpheres_.data();
    const size_t ss = clusterLanes_;
    uint32_t* open = wordOpen_.data();
    const float* cb = clusterTerms_.data();
    const size_t cs = clusterStride_;
    const float *cux = cb, *cuy = cb + cs, *cuz = cb + 2 * cs, *csk = cb + 3 * cs;
    const float* ctm = cb + 4 * cs;
    const vf grow = vf::Broadcast(1.0f + kConeCullAllowance), tiny = vf::Broadcast(1e-30f);
    const uint32_t* entryWord = tile.entryWord_.data();
    const uint32_t* entryBits = tile.entryBits_.data();
    const uint32_t* entrySpheres = tile.entrySpheres_.data();
    uint32_t* item = list;  // per cluster: entry * kSub + sub of the light vectors to test
    uint32_t* itemBits = itemBits_.data();
    for (size_t h = 0; h < nLiveClusters_; ++h) {
        const uint32_t cluster = clusterIds_[h];
        const uint32_t e0 = tile.first_[cluster], e1 = tile.first_[cluster + 1];
        if (e0 == e1) continue;
        // The cluster's cone from this point (BucketTreeBatch's level 1), per light vector of the
        // entries' open lanes.
        const vf bx = vf::Broadcast(cux[h]), by = vf::Broadcast(cuy[h]), bz = vf::Broadcast(cuz[h]);
        const vf bt = vf::Broadcast(ctm[h]), skv = vf::Broadcast(csk[h]);
        const vf keep2 = Fma(skv * skv, grow, tiny);
        size_t nItems = 0;
        for (uint32_t e = e0; e < e1; ++e) {
            const size_t w = entryWord[e];
            const uint32_t bits = entryBits[e] & open[w];
            for (size_t sub = 0; sub < kSub; ++sub) {
                const size_t o = w * kW + sub * N;
                const vf dx = vf::Load(lvx + o) - bx, dy = vf::Load(lvy + o) - by;
                const vf dz = vf::Load(lvz + o) - bz;
                const vf d2 = Fma(dz, dz, Fma(dy, dy, dx * dx));
                // Words without open lanes were perhaps not derived: their lanes are masked out.
                const uint32_t lanes = ((d2 <= keep2) & (bt <= vf::Load(lz + o))).Bits() &
                                       ((bits >> (sub * N)) & AllLanes<N>());
                item[nItems] = uint32_t(e * kSub + sub);
                itemBits[nItems] = lanes;
                nItems += lanes != 0;
            }
        }
        if (nItems == 0) continue;
        if (derivedEpoch_[cluster] != epoch_) DeriveCluster(cluster);
        const uint32_t live = clusterKeep_[cluster];
        const size_t first = size_t(cluster) * OccluderSet::kClusterSize;
        const float *sux = sb + first, *suy = sb + ss + first, *suz = sb + 2 * ss + first;
        const float *sk = sb + 3 * ss + first, *st = sb + 4 * ss + first;
        for (size_t j = 0; j < nItems; ++j) {
            const uint32_t e = item[j] / kSub;
            const size_t sub = item[j] % kSub;
            const uint32_t sphereBits = entrySpheres[e] & live;
            const size_t w = entryWord[e];
            const size_t o = w * kW + sub * N;
            const vf vx = vf::Load(lvx + o), vy = vf::Load(lvy + o), vz = vf::Load(lvz + o);
            const vf z = vf::Load(lz + o);
            vf acc(-1.0f);
            // The word's lights against the cluster's candidate spheres (rejected lanes have
            // k = -1, t = inf: never blocked), the test of cone_test.h.
            for (uint32_t sbits = sphereBits; sbits; sbits &= sbits - 1) {
                const int k = std::countr_zero(sbits);
                const vf ex = vx - vf::Broadcast(sux[k]), ey = vy - vf::Broadcast(suy[k]);
                const vf ez = vz - vf::Broadcast(suz[k]);
                const vf f = Fnma(ez, ez, Fnma(ey, ey, Fnma(ex, ex, vf::Broadcast(sk[k]))));
                acc = AndOr(acc, f, z - vf::Broadcast(st[k]));
            }
            tests_ += uint64_t(N) * uint64_t(std::popcount(sphereBits));
            const uint32_t hit = (SignClear(acc).Bits() & itemBits[j]) << (sub * N);
            blocked[w] |= hit;
            open[w] &= ~hit;
        }
    }
}

float OccluderQuery::Transmittance(Vec3f y) const {
    // Over the linear terms (every search derives them on demand): the spheres that pass the
    // rejections, in input order.
    if (!linearReady_) DeriveLinearTerms();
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
