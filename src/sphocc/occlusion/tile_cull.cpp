// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Tile culling (docs/occlusion.md, "Tile culling"): TileCull, the lights that each cluster may
// block from some origin of a ball, SpheresMayBlock's bound for two balls, and OccluderQuery's
// search over a TileCull (OccludedTile).
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include <sphocc/occlusion/hull_bound.h>
#include <sphocc/occlusion/kernels.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/occlusion/query_terms.h>
#include <sphocc/occlusion/tile_cull.h>
#include <sphocc/simd/simd.h>

namespace sphocc {
namespace {

constexpr int N = kNativeWidth;

// An entry whose cluster keeps at least this many of a word's 16 lights skips the per-sphere
// shafts (TileCull::AddEntry): in callgrind instruction counts of the renders, 12 gave 3-5% fewer
// on the scenes of several objects (many, row, small-light) and 1% more on the demo; 8 gave
// 4-8% fewer there and 2% more on the demo (docs/journal/occlusion.md).
constexpr int kEntryKeepsWord = 12;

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
    entryCluster_.clear();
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
    OrderClusters();
    for (uint32_t c : clusterOrder_) CullCluster<N>(c);
    IndexByWord();
}

#if !defined(SPHOCC_ISA_KERNELS_ONLY)  // once, in the baseline compilation
// The order in which the entries are made, and so searched (OccludedTileWord stops a word once
// its lights are all blocked): the cluster groups nearest the block's ball first, by the distance
// from b to the group's ball (a blocker near the shading points subtends a wide cone from them
// and blocks many lights at once; on many objects the search ended about N times sooner), a
// group's clusters in their set order (the runs of OccludedTileWord stay whole). The answers do
// not depend on the order.
void TileCull::OrderClusters() {
    const OccluderSet& set = *set_;
    const size_t nGroups = set.NumGroups();
    groupKey_.resize(nGroups);
    groupOrder_.resize(nGroups);
    for (size_t g = 0; g < nGroups; ++g) {
        const Vec3f gc(set.GroupCx()[g], set.GroupCy()[g], set.GroupCz()[g]);
        const float key = Length(gc - b_) - set.GroupRadius()[g];
        groupKey_[g] = std::isnan(key) ? kInfinity : key;
        groupOrder_[g] = uint32_t(g);
    }
    std::sort(groupOrder_.begin(), groupOrder_.end(), [&](uint32_t a, uint32_t b) {
        return groupKey_[a] < groupKey_[b] || (groupKey_[a] == groupKey_[b] && a < b);
    });
    clusterOrder_.clear();
    const uint32_t* first = set.GroupFirst();
    for (uint32_t g : groupOrder_) {
        for (uint32_t c = first[g]; c < first[g + 1]; ++c) clusterOrder_.push_back(c);
    }
}

// The entries grouped by word (a counting sort, stable: cluster order within a word), the order
// in which OccludedTile visits them: a point's words without kept lights are skipped whole, and
// a word's search ends once its kept lights are all blocked.
void TileCull::IndexByWord() {
    const size_t nEntries = entryWord_.size();
    wordFirst_.assign(nWords_ + 1, 0u);
    for (size_t e = 0; e < nEntries; ++e) ++wordFirst_[entryWord_[e] + 1];
    for (size_t w = 0; w < nWords_; ++w) wordFirst_[w + 1] += wordFirst_[w];
    wordCluster_.resize(nEntries);
    wordBits_.resize(nEntries);
    wordSpheres_.resize(nEntries);
    // The cursor per word runs from wordFirst_; entries keep the order they were made in.
    cursor_.assign(wordFirst_.begin(), wordFirst_.end() - 1);
    for (size_t e = 0; e < nEntries; ++e) {
        const uint32_t at = cursor_[entryWord_[e]]++;
        wordCluster_[at] = entryCluster_[e];
        wordBits_[at] = entryBits_[e];
        wordSpheres_[at] = entrySpheres_[e];
    }
    // The runs: consecutive entries of a word whose clusters share a group.
    const uint32_t* group = set_->ClusterGroup();
    wordRuns_.assign(nWords_ + 1, 0u);
    runFirst_.clear();
    runGroup_.clear();
    runBits_.clear();
    for (size_t w = 0; w < nWords_; ++w) {
        wordRuns_[w] = uint32_t(runGroup_.size());
        for (uint32_t e = wordFirst_[w]; e < wordFirst_[w + 1]; ++e) {
            const uint32_t g = group[wordCluster_[e]];
            if (e == wordFirst_[w] || g != runGroup_.back()) {
                runFirst_.push_back(e);
                runGroup_.push_back(g);
                runBits_.push_back(0u);
            }
            runBits_.back() |= wordBits_[e];
        }
    }
    wordRuns_[nWords_] = uint32_t(runGroup_.size());
    runFirst_.push_back(uint32_t(nEntries));
}
#endif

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
// spheres; nothing when there are none. Where the cluster keeps kEntryKeepsWord lights or more,
// `bits` and `near` as they are.
template <int N>
void TileCull::AddEntry(size_t c, size_t w, uint32_t bits, uint32_t near) {
    using vf = vfloat<N>;
    constexpr size_t kCS = OccluderSet::kClusterSize;
    constexpr int kSphereVectors = int(kCS / size_t(N));
    const OccluderSet& set = *set_;
    const float *kcx = set.ClusterSphereCx(), *kcy = set.ClusterSphereCy();
    const float *kcz = set.ClusterSphereCz(), *kr = set.ClusterSphereRadius();
    uint32_t any = 0, spheres = 0;
    if (std::popcount(bits) >= kEntryKeepsWord) {
        // The cluster's shafts keep most of the word's lights: its spheres' would drop few,
        // for a pass over each of them (the entry is as the cluster's, its near spheres all).
        if (!near) return;
        any = bits, spheres = near;
    } else if (std::popcount(bits) * kSphereVectors < std::popcount(near)) {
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
    entryCluster_.push_back(uint32_t(c));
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
    for (size_t e = 0; e < entryWord_.size(); ++e) {
        if (entryCluster_[e] == cluster && entryWord_[e] == light / kWord) {
            return (entryBits_[e] >> (light % kWord)) & 1u;
        }
    }
    return false;
}
#endif

// Per point, word by word (the tile's entries grouped by word, TileCull::IndexByWord): only the
// words with kept lights that some entry names, each until its kept lights are all blocked
// (OccludedTileWord). The cluster cones are derived for this point first, by cluster id
// (DeriveTileClusters), the clusters' sphere terms on first use (DeriveCluster: rejected spheres
// never block).
template <int N>
void OccluderQuery::OccludedTile(const TileCull& tile, std::span<const uint32_t> kept,
                                 std::span<uint32_t> blocked) {
    static_assert(TileCull::kWord % size_t(N) == 0);
    const size_t nWords = tile.NumWords();
    DCHECK(kept.size() >= nWords && blocked.size() >= nWords);
    std::fill_n(blocked.begin(), nWords, 0u);
    if (nWords == 0 || set_->Empty()) return;
    for (size_t w = 0; w < nWords; ++w) {
        // Lights that no entry names cannot be blocked.
        const uint32_t open = kept[w] & tile.wordAny_[w];
        if (!open) continue;
        if (!tileClustersReady_) DeriveTileClusters<N>();
        blocked[w] = OccludedTileWord<N>(tile, w, open);
    }
}

// The cones from this point of every cluster and of every cluster group (DeriveBallCones).
template <int N>
void OccluderQuery::DeriveTileClusters() {
    const OccluderSet& set = *set_;
    if (!sphereEpochReady_) NewClusterEpoch();
    DeriveBallCones<N>(set.ClusterCx(), set.ClusterCy(), set.ClusterCz(), set.ClusterRadius(),
                       set.NumClusters(), tileClusterTerms_);
    DeriveBallCones<N>(set.GroupCx(), set.GroupCy(), set.GroupCz(), set.GroupRadius(),
                       set.NumGroups(), tileGroupTerms_);
    tileClustersReady_ = true;
}

// The cones from this point of n balls (SoA, padded to a multiple of 16), as the Tree search's
// cluster cones (DeriveClusterVector), stored by ball index in 5 arrays of RoundUp(n): ux, uy,
// uz, the cone test's bound keep2 = sk^2 (1 + kConeCullAllowance) + 1e-30 and tMin; a ball
// behind the tangent plane (and the padding) gets tMin = NaN, which fails every cone test.
template <int N>
void OccluderQuery::DeriveBallCones(const float* cx, const float* cy, const float* cz,
                                    const float* radius, size_t n,
                                    AlignedVector<float>& out) const {
    using vf = vfloat<N>;
    const size_t stride = RoundUp(n);
    if (out.size() != 5 * stride) out.assign(5 * stride, 0.0f);
    const float nScale = std::max(1.0f, Length(n_)) * (1.0f + 1e-6f);
    float* base = out.data();
    const vf grow = vf::Broadcast(1.0f + kConeCullAllowance), tiny = vf::Broadcast(1e-30f);
    const vf never = vf::Broadcast(std::numeric_limits<float>::quiet_NaN());
    alignas(64) float lanes[5 * N];
    for (size_t i = 0; i < stride; i += N) {
        uint32_t keep = DeriveClusterVector<N>(x_, n_, nScale, cx, cy, cz, radius, i, lanes);
        keep &= LowLanes<N>(int(std::min<size_t>(n - std::min(i, n), size_t(N))));
        const vf sk = vf::Load(lanes + 3 * N);
        vf::Load(lanes).Store(base + i);
        vf::Load(lanes + N).Store(base + stride + i);
        vf::Load(lanes + 2 * N).Store(base + 2 * stride + i);
        Fma(sk * sk, grow, tiny).Store(base + 3 * stride + i);
        Select(vbool<N>::FromBits(keep), vf::Load(lanes + 4 * N), never)
            .Store(base + 4 * stride + i);
    }
}

namespace {

// The lanes of a word's light vector (v, z) inside the cone of ball b of a DeriveBallCones
// array: the cluster cull of BucketTreeBatch's level 1 (conservative: a light that a sphere
// inside the ball blocks passes).
template <int N>
uint32_t ConeLanes(const float* cones, size_t stride, uint32_t b, vfloat<N> vx, vfloat<N> vy,
                   vfloat<N> vz, vfloat<N> z) {
    using vf = vfloat<N>;
    const vf dx = vx - vf::Broadcast(cones[b]), dy = vy - vf::Broadcast(cones[stride + b]);
    const vf dz = vz - vf::Broadcast(cones[2 * stride + b]);
    const vf d2 = Fma(dz, dz, Fma(dy, dy, dx * dx));
    return ((d2 <= vf::Broadcast(cones[3 * stride + b])) &
            (vf::Broadcast(cones[4 * stride + b]) <= z))
        .Bits();
}

}  // namespace

// Word w's lights `open` (kept, and named by an entry) against the word's entries, one run of a
// cluster group at a time: the group's cone first (its lanes: the light vectors with open lanes
// inside it; none: the run is passed over), then per entry of the run the light vectors with
// those lanes inside the cluster's cone (listed without a branch per entry), then those against
// the entry's spheres (the test of blocking_rule.h on whole vectors, no gathering). Blocked lanes
// leave the open set; the search ends when none is left. Returns the blocked lanes.
template <int N>
uint32_t OccluderQuery::OccludedTileWord(const TileCull& tile, size_t w, uint32_t open) {
    using vf = vfloat<N>;
    constexpr size_t kW = TileCull::kWord;
    constexpr size_t kSub = kW / size_t(N);  // light vectors per word
    constexpr size_t kMaxItems = OccluderSet::kGroupClusters * kSub;
    constexpr int kClusterVectors = int(OccluderSet::kClusterSize / size_t(N));
    // The word's light terms (the float operations of DeriveLights).
    alignas(64) float lt[4 * kW];
    const vf hx = vf::Broadcast(x_.x), hy = vf::Broadcast(x_.y), hz = vf::Broadcast(x_.z);
    for (size_t sub = 0; sub < kSub; ++sub) {
        const size_t o = w * kW + sub * N, l = sub * N;
        StoreLightTerms(vf::Load(tile.px_.data() + o) - hx, vf::Load(tile.py_.data() + o) - hy,
                        vf::Load(tile.pz_.data() + o) - hz, lt + l, lt + kW + l, lt + 2 * kW + l,
                        lt + 3 * kW + l);
    }
    vf vx[kSub], vy[kSub], vz[kSub], vzl[kSub];
    for (size_t sub = 0; sub < kSub; ++sub) {
        vx[sub] = vf::Load(lt + sub * N), vy[sub] = vf::Load(lt + kW + sub * N);
        vz[sub] = vf::Load(lt + 2 * kW + sub * N), vzl[sub] = vf::Load(lt + 3 * kW + sub * N);
    }
    const float* clusterCones = tileClusterTerms_.data();
    const size_t cs = tileClusterTerms_.size() / 5;
    const float* groupCones = tileGroupTerms_.data();
    const size_t gs = tileGroupTerms_.size() / 5;
    const float* sb = clusterSpheres_.data();
    const size_t ss = clusterLanes_;
    const uint32_t* entryCluster = tile.wordCluster_.data();
    const uint32_t* entryBits = tile.wordBits_.data();
    const uint32_t* entrySpheres = tile.wordSpheres_.data();
    const uint32_t* runFirst = tile.runFirst_.data();
    uint32_t item[kMaxItems], itemBits[kMaxItems];
    uint32_t blocked = 0;
    for (uint32_t r = tile.wordRuns_[w], r1 = tile.wordRuns_[w + 1]; r < r1 && open; ++r) {
        const uint32_t runOpen = tile.runBits_[r] & open;
        if (!runOpen) continue;
        uint32_t groupLanes = 0;
        for (size_t sub = 0; sub < kSub; ++sub) {
            groupLanes |=
                ConeLanes<N>(groupCones, gs, tile.runGroup_[r], vx[sub], vy[sub], vz[sub], vzl[sub])
                << (sub * N);
        }
        groupLanes &= runOpen;
        if (!groupLanes) continue;
        size_t nItems = 0;
        for (uint32_t e = runFirst[r]; e < runFirst[r + 1]; ++e) {
            const uint32_t bits = entryBits[e] & groupLanes;
            for (size_t sub = 0; sub < kSub; ++sub) {
                const uint32_t lanes = ConeLanes<N>(clusterCones, cs, entryCluster[e], vx[sub],
                                                    vy[sub], vz[sub], vzl[sub]) &
                                       ((bits >> (sub * N)) & AllLanes<N>());
                item[nItems] = uint32_t(e * kSub + sub);
                itemBits[nItems] = lanes;
                nItems += lanes != 0;
            }
        }
        for (size_t j = 0; j < nItems; ++j) {
            const uint32_t e = item[j] / kSub;
            const size_t sub = item[j] % kSub;
            // Lanes blocked by an earlier item of the run need no test.
            const uint32_t lanes = itemBits[j] & (open >> (sub * N));
            if (!lanes) continue;
            const uint32_t cluster = entryCluster[e];
            if (derivedEpoch_[cluster] != epoch_) DeriveCluster<N>(cluster);
            const uint32_t sphereBits = entrySpheres[e] & clusterKeep_[cluster];
            const size_t first = size_t(cluster) * OccluderSet::kClusterSize;
            const float *sux = sb + first, *suy = sb + ss + first, *suz = sb + 2 * ss + first;
            const float *sk = sb + 3 * ss + first, *st = sb + 4 * ss + first;
            if (std::popcount(lanes) * kClusterVectors < std::popcount(sphereBits)) {
                // Fewer open lights than candidate spheres: each light against the cluster's
                // spheres at once (the same operations on the same operands, the roles of
                // broadcast and vector swapped: the same answers).
                uint32_t hit = 0;
                for (uint32_t lb = lanes; lb; lb &= lb - 1) {
                    const int l = std::countr_zero(lb);
                    const size_t li = sub * N + size_t(l);
                    const vf lx = vf::Broadcast(lt[li]), ly = vf::Broadcast(lt[kW + li]);
                    const vf lz = vf::Broadcast(lt[2 * kW + li]);
                    const vf lzl = vf::Broadcast(lt[3 * kW + li]);
                    for (size_t k0 = 0; k0 < OccluderSet::kClusterSize; k0 += N) {
                        const uint32_t sm = (sphereBits >> k0) & AllLanes<N>();
                        if (!sm) continue;
                        const vf ex = lx - vf::Load(sux + k0), ey = ly - vf::Load(suy + k0);
                        const vf ez = lz - vf::Load(suz + k0);
                        const vf f = Fnma(ez, ez, Fnma(ey, ey, Fnma(ex, ex, vf::Load(sk + k0))));
                        const vf g = lzl - vf::Load(st + k0);
                        if (SignClear(AndOr(vf(-1.0f), f, g)).Bits() & sm) {
                            hit |= 1u << l;
                            break;
                        }
                    }
                }
                tests_ += uint64_t(N) * uint64_t(std::popcount(lanes)) * kClusterVectors;
                blocked |= hit << (sub * N);
                open &= ~(hit << (sub * N));
                continue;
            }
            vf acc(-1.0f);
            // The light vector against the entry's candidate spheres (rejected lanes have k = -1,
            // t = inf: never blocked), the test of blocking_rule.h.
            for (uint32_t sbits = sphereBits; sbits; sbits &= sbits - 1) {
                const int k = std::countr_zero(sbits);
                const vf ex = vx[sub] - vf::Broadcast(sux[k]), ey = vy[sub] - vf::Broadcast(suy[k]);
                const vf ez = vz[sub] - vf::Broadcast(suz[k]);
                const vf f = Fnma(ez, ez, Fnma(ey, ey, Fnma(ex, ex, vf::Broadcast(sk[k]))));
                acc = AndOr(acc, f, vzl[sub] - vf::Broadcast(st[k]));
            }
            tests_ += uint64_t(N) * uint64_t(std::popcount(sphereBits));
            const uint32_t hit = (SignClear(acc).Bits() & lanes) << (sub * N);
            blocked |= hit;
            open &= ~hit;
        }
    }
    return blocked;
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
