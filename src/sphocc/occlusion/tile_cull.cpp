// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Tile culling (docs/occlusion.md, "Tile culling"): TileCull, the lights that each cluster may
// block from some origin of a ball, SpheresMayBlock's bound for two balls, and OccluderQuery's
// search over a TileCull (OccludedTile).
#include <algorithm>
#include <bit>
#include <cmath>

#include <sphocc/occlusion/hull_bound.h>
#include <sphocc/occlusion/kernels.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/occlusion/query_terms.h>
#include <sphocc/occlusion/tile_cull.h>
#include <sphocc/simd/simd.h>

namespace sphocc {

namespace {

constexpr int N = kNativeWidth;

}  // namespace

// Tile culling (docs/occlusion.md, "Tile culling"): per cluster, the shaft test of its ball
// against every light, then of its spheres against the lights that passed, N lights at a time;
// both levels first against each word's ball of lights (hierarchical: one test per word).
//
// The shaft of light y is the convex hull of ball(b, rho) and y (hull_bound.h with rE = 0): a
// ball (c, R) that meets it has D*^2 (L^2 - rho^2) <= (R + rho (1 - s*) + margin)^2 L^2 (L = |y -
// b|), or L <= rho. Every light y of a word lies in the word's ball (e, rE), so every shaft of the
// word lies in the hull of ball(b, rho) and ball(e, rE) (the hull of the first ball and a point
// of the second is part of it): a ball that misses that hull (the same bound, with its margin)
// misses every shaft of the word, and the word's per-light tests are skipped.
template <int N>
void TileCull::Reset(const OccluderSet& set, Vec3f b, float rho, std::span<const Vec3f> lights) {
    set_ = &set;
    b_ = b;
    rho_ = rho;
    SetLights<N>(lights);
    const float far = DeriveShafts<N>();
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
    if (!std::isfinite(extent)) extent = kInfinity;
    margin_ = 1e-4f * extent;
    DeriveWordTerms<N>(extent);
    for (size_t c = 0; c < nClusters; ++c) {
        first_[c] = uint32_t(entryWord_.size());
        CullCluster<N>(c);
    }
    first_[nClusters] = uint32_t(entryWord_.size());
    maxEntries_ = 0;
    for (size_t c = 0; c < nClusters; ++c) {
        maxEntries_ = std::max<size_t>(maxEntries_, first_[c + 1] - first_[c]);
    }
}

// The lights, SoA and padded, and per word a ball containing them. They depend on the lights
// only: derived again only when the lights change (the renderer passes the same VPLs for every
// tile).
template <int N>
void TileCull::SetLights(std::span<const Vec3f> lights) {
    constexpr size_t kW = kWord;
    nLights_ = lights.size();
    nWords_ = (nLights_ + kW - 1) / kW;
    const bool sameLights =
        cachedLights_.size() == nLights_ &&
        std::equal(lights.begin(), lights.end(), cachedLights_.begin(),
                   [](Vec3f p, Vec3f q) { return p.x == q.x && p.y == q.y && p.z == q.z; });
    if (sameLights) return;
    const size_t padded = nWords_ * kW, wordStride = RoundUp(nWords_);
    cachedLights_.assign(lights.begin(), lights.end());
    px_.assign(padded, 0.0f);
    py_.assign(padded, 0.0f);
    pz_.assign(padded, 0.0f);
    for (size_t i = 0; i < nLights_; ++i) {
        px_[i] = lights[i].x, py_[i] = lights[i].y, pz_[i] = lights[i].z;
    }
    // Per word: the centre of the lights' bounding box and the largest distance to it, rounded
    // up; rE = -1 for a word with a non-finite light (it is never skipped).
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

// Per light, the shaft's terms: d = y - b, L^2, 1 / L^2 (0 for L = 0) and L^2 - rho^2; padding
// lanes are masked. Returns the largest L over the real lights (inf if one is not finite).
template <int N>
float TileCull::DeriveShafts() {
    using vf = vfloat<N>;
    const size_t padded = nWords_ * kWord;
    dx_.resize(padded);
    dy_.resize(padded);
    dz_.resize(padded);
    dd_.resize(padded);
    inv_.resize(padded);
    lw_.resize(padded);
    const vf zero(0.0f), one(1.0f), inf(kInfinity);
    const vf bxv(b_.x), byv(b_.y), bzv(b_.z), rho2(rho_ * rho_);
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
        if (!(dd < kInfinity)) nonFinite = 1;
        if (dd > farD2) farD2 = dd;
    }
    return nonFinite ? kInfinity : std::sqrt(farD2);
}

// Per word, relative to the block's ball: D = e - b, L^2 = |D|^2, 1 / L^2, L^2 - sigma^2 and
// sigma = rE - rho (hull_bound.h); -1 in the L^2 - sigma^2 slot keeps the word whatever (a
// non-finite light, or one ball inside the other). The word test's margin also covers the word
// balls' distances.
template <int N>
void TileCull::DeriveWordTerms(float extent) {
    const size_t wordStride = RoundUp(nWords_);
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
        const Vec3f d = e - b_;
        const float L2 = Dot(d, d), sigma = rE - rho_;
        const bool always = !(rE >= 0) || !(sigma * sigma < L2) || !std::isfinite(L2);
        wt[w] = d.x, wt[wordStride + w] = d.y, wt[2 * wordStride + w] = d.z;
        wt[3 * wordStride + w] = always ? 1.0f : L2;
        wt[4 * wordStride + w] = always ? 0.0f : 1.0f / L2;
        wt[5 * wordStride + w] = always ? -1.0f : L2 - sigma * sigma;
        wt[6 * wordStride + w] = always ? 0.0f : sigma;
        if (!always) wordExtent = std::max(wordExtent, std::sqrt(L2) + rE + rho_);
    }
    wordMargin_ = 1e-4f * wordExtent;
}

// The lanes `lanes` of word w's lights whose shafts may meet ball (c, r), N lights at a time. A
// NaN light is dropped: its query terms are degenerate and never blocked.
template <int N>
uint32_t TileCull::ShaftLanes(size_t w, Vec3f c, float r, uint32_t lanes) const {
    using vf = vfloat<N>;
    const vf qx(c.x - b_.x), qy(c.y - b_.y), qz(c.z - b_.z), allow0(r + rho_ + margin_);
    const vf sigma(-rho_);
    uint32_t bits = 0;
    for (size_t sub = 0; sub < kWord; sub += N) {
        if (!((lanes >> sub) & AllLanes<N>())) continue;
        const size_t o = w * kWord + sub;
        bits |=
            HullMayMeetBall<N>(qx, qy, qz, vf::Load(dx_.data() + o), vf::Load(dy_.data() + o),
                               vf::Load(dz_.data() + o), vf::Load(inv_.data() + o),
                               vf::Load(dd_.data() + o), vf::Load(lw_.data() + o), sigma, allow0)
            << sub;
    }
    return bits & lanes;
}

// The entries of cluster c: per word whose hull with the block's ball may meet the cluster's
// ball, the lights whose shafts meet the cluster's ball, then those of its spheres (AddEntry).
template <int N>
void TileCull::CullCluster(size_t c) {
    using vf = vfloat<N>;
    constexpr size_t kCS = OccluderSet::kClusterSize;
    const OccluderSet& set = *set_;
    const Vec3f cc(set.ClusterCx()[c], set.ClusterCy()[c], set.ClusterCz()[c]);
    const float cr = set.ClusterRadius()[c];
    if (!(cr > 0)) return;
    // The cluster's real spheres.
    uint32_t real = 0;
    for (size_t k = 0; k < kCS; ++k) {
        if (set.ClusterSphereRadius()[c * kCS + k] > 0) real |= 1u << k;
    }
    const size_t ws = RoundUp(nWords_);
    const float* wt = wordTerms_.data();
    const vf cqx(cc.x - b_.x), cqy(cc.y - b_.y), cqz(cc.z - b_.z);
    const vf allow0 = vf(cr) + vf(rho_ + wordMargin_);
    const uint32_t lastMask = nLights_ % kWord ? (1u << (nLights_ % kWord)) - 1 : 0xffffu;
    for (size_t w0 = 0; w0 < nWords_; w0 += N) {
        // The words whose hull with the block's ball may meet the cluster's ball.
        const float* t = wt + w0;
        uint32_t words =
            HullMayMeetBall<N>(cqx, cqy, cqz, vf::Load(t), vf::Load(t + ws), vf::Load(t + 2 * ws),
                               vf::Load(t + 4 * ws), vf::Load(t + 3 * ws), vf::Load(t + 5 * ws),
                               vf::Load(t + 6 * ws), allow0);
        if (nWords_ - w0 < size_t(N)) words &= LowLanes<N>(int(nWords_ - w0));
        for (; words; words &= words - 1) {
            const size_t w = w0 + size_t(std::countr_zero(words));
            uint32_t bits = ShaftLanes<N>(w, cc, cr, 0xffffu);
            if (w + 1 == nWords_) bits &= lastMask;
            if (bits) AddEntry<N>(c, w, bits, SpheresNearWord<N>(c, w) & real);
        }
    }
}

// The spheres of cluster c (bit k: cluster lane k) that may meet the hull of the block's ball and
// word w's ball.
template <int N>
uint32_t TileCull::SpheresNearWord(size_t c, size_t w) const {
    using vf = vfloat<N>;
    constexpr size_t kCS = OccluderSet::kClusterSize;
    const OccluderSet& set = *set_;
    const size_t ws = RoundUp(nWords_);
    const float* t = wordTerms_.data() + w;
    const vf wx(t[0]), wy(t[ws]), wz(t[2 * ws]), l2(t[3 * ws]), il2(t[4 * ws]);
    const vf lw(t[5 * ws]), sg(t[6 * ws]), grow(rho_ + wordMargin_);
    const vf bx(b_.x), by(b_.y), bz(b_.z);
    uint32_t near = 0;
    for (size_t k0 = 0; k0 < kCS; k0 += N) {
        const size_t lane = c * kCS + k0;
        const vf qx = vf::Load(set.ClusterSphereCx() + lane) - bx;
        const vf qy = vf::Load(set.ClusterSphereCy() + lane) - by;
        const vf qz = vf::Load(set.ClusterSphereCz() + lane) - bz;
        const vf allow0 = vf::Load(set.ClusterSphereRadius() + lane) + grow;
        near |= HullMayMeetBall<N>(qx, qy, qz, wx, wy, wz, il2, l2, lw, sg, allow0) << k0;
    }
    return near;
}

// Entry (word w, cluster c): of the word's lights `bits` (their shafts meet the cluster's ball),
// those whose shafts meet a sphere of `near` (the cluster's spheres near the word), and those
// spheres; nothing when there are none.
template <int N>
void TileCull::AddEntry(size_t c, size_t w, uint32_t bits, uint32_t near) {
    using vf = vfloat<N>;
    constexpr size_t kCS = OccluderSet::kClusterSize;
    constexpr int kSphereVectors = int(kCS / size_t(N));
    const OccluderSet& set = *set_;
    const float *kcx = set.ClusterSphereCx(), *kcy = set.ClusterSphereCy();
    const float *kcz = set.ClusterSphereCz(), *kr = set.ClusterSphereRadius();
    uint32_t any = 0, spheres = 0;
    if (std::popcount(bits) * kSphereVectors < std::popcount(near)) {
        // Fewer lights than spheres: each light's shaft against the spheres at once (the same
        // bound, the roles of broadcast and vector swapped).
        const vf bx(b_.x), by(b_.y), bz(b_.z), rhoV(rho_), sigma(-rho_);
        for (uint32_t lb = bits; lb; lb &= lb - 1) {
            const size_t l = size_t(std::countr_zero(lb));
            const size_t i = w * kWord + l;
            const vf dx(dx_[i]), dy(dy_[i]), dz(dz_[i]), inv(inv_[i]), lw(lw_[i]), dd(dd_[i]);
            uint32_t sm = 0;
            for (size_t k0 = 0; k0 < kCS; k0 += N) {
                const size_t lane = c * kCS + k0;
                const vf allow0 = vf::Load(kr + lane) + rhoV + vf(margin_);
                sm |= HullMayMeetBall<N>(vf::Load(kcx + lane) - bx, vf::Load(kcy + lane) - by,
                                         vf::Load(kcz + lane) - bz, dx, dy, dz, inv, dd, lw, sigma,
                                         allow0)
                      << k0;
            }
            sm &= near;
            any |= uint32_t(sm != 0) << l;
            spheres |= sm;
        }
    } else {
        for (uint32_t kb = near; kb; kb &= kb - 1) {
            const size_t k = size_t(std::countr_zero(kb));
            const size_t lane = c * kCS + k;
            const uint32_t m =
                ShaftLanes<N>(w, Vec3f(kcx[lane], kcy[lane], kcz[lane]), kr[lane], bits);
            any |= m;
            if (m) spheres |= 1u << k;
        }
    }
    if (!any) return;
    entryWord_.push_back(uint32_t(w));
    entryBits_.push_back(any);
    entrySpheres_.push_back(spheres);
    wordAny_[w] |= any;
    nCandidates_ += size_t(std::popcount(any));
}

#if !defined(SPHOCC_ISA_KERNELS_ONLY)  // once, in the baseline compilation
// The spheres that may block a segment between ball a and ball b: those that may meet the hull of
// the two balls (hull_bound.h), clusters first.
bool AnySphereMayBlock(const OccluderSet& set, const Sphere& a, const Sphere& b) {
    AlignedVector<uint32_t> spheres;
    return SpheresMayBlock(set, a, b, spheres) > 0;
}
#endif

#if !defined(SPHOCC_ISA_KERNELS_ONLY)  // once, in the baseline compilation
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
    using v1 = vfloat<1>;
    const v1 dx(d.x), dy(d.y), dz(d.z), invL2(1.0f / L2), l2(L2), lw(L2 - sigma * sigma);
    const v1 sg(sigma);
    auto meets = [&](Vec3f c, float r) {
        const Vec3f q = c - a.centre;
        return HullMayMeetBall<1>(v1(q.x), v1(q.y), v1(q.z), dx, dy, dz, invL2, l2, lw, sg,
                                  v1(r + a.radius + margin)) != 0;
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
#endif

template <int N>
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
        const uint32_t comp = ExtractBits(bb, kb);
        count += size_t(std::popcount(bb));
        if (base + kWord <= n) {
            // One 16-byte store; the bytes past this word's lights are rewritten by the next.
            StoreLaneBytes<kWord>(out.data() + base, comp);
            base += size_t(std::popcount(kb));
            continue;
        }
        const size_t m = std::min<size_t>(size_t(std::popcount(kb)), n - base);
        for (size_t j = 0; j < m; ++j) out[base + j] = uint8_t((comp >> j) & 1u);
        base += m;
    }
    for (; base < n; ++base) out[base] = 0;
    return count;
}

#if !defined(SPHOCC_ISA_KERNELS_ONLY)  // once, in the baseline compilation
bool TileCull::MayBlock(size_t cluster, size_t light) const {
    for (uint32_t e = first_[cluster]; e < first_[cluster + 1]; ++e) {
        if (entryWord_[e] == light / kWord) return (entryBits_[e] >> (light % kWord)) & 1u;
    }
    return false;
}
#endif

// Per point: for each live cluster (not entirely behind the tangent plane), each of the tile's
// entries (a word of 16 lights and the cluster's spheres that may block some of them): the
// word's lights still open and kept against those spheres, whole light vectors at a time, no
// gathering. The light terms are derived first for every word that some entry of the tile names
// and that has kept lights (the same float operations as DeriveLights), the sphere terms per
// cluster on first use (DeriveCluster: rejected spheres never block). Per cluster, the entries
// with open lanes, then the light vectors with lanes inside the cluster's cone, are listed without
// a branch per entry (the lists' lengths are the only data-dependent branches) before the sphere
// tests.
template <int N>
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
    if (!clustersReady_) ResetClusters<N>();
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
        if (derivedEpoch_[cluster] != epoch_) DeriveCluster<N>(cluster);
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
            // k = -1, t = inf: never blocked), the test of blocking_rule.h.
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

// The kernels at this compilation's width: each instruction set's compilation of this file
// instantiates its own (isa.h; the public members dispatch in dispatch.cpp).
template void TileCull::Reset<kNativeWidth>(const OccluderSet&, Vec3f, float,
                                            std::span<const Vec3f>);
template size_t TileCull::Scatter<kNativeWidth>(std::span<const uint32_t>,
                                                std::span<const uint32_t>, Vec3f, float,
                                                std::span<uint8_t>) const;
template void OccluderQuery::OccludedTile<kNativeWidth>(const TileCull&, std::span<const uint32_t>,
                                                        std::span<uint32_t>);

}  // namespace sphocc
