// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// OccluderQuery's linear search (paper section 2): every surviving sphere against the lights, and
// the same kernel over a given list of spheres (OccludedAmong).
#include <algorithm>

#include <sphocc/occlusion/kernels.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/occlusion/query_terms.h>
#include <sphocc/simd/simd.h>

namespace sphocc {

namespace {

constexpr int N = kNativeWidth;

}  // namespace

template <int N>
void OccluderQuery::LinearBatch(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const {
    if (lights.size() == 1) {
        LightTerms l = DeriveLight(x_, lights[0]);
        tests_ += RoundUp(nTerms_);
        blocked[0] = AnyKernel<N>(l, TermsView(terms_.data(), stride_), nTerms_) ? 1 : 0;
        return;
    }
    const LightTermsSoA lv = LightsView(lightTerms_.data(), lightStride_);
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

template <int N>
void OccluderQuery::OccludedAmong(std::span<const uint32_t> spheres, std::span<const Vec3f> lights,
                                  std::span<uint8_t> blocked) const {
    DCHECK(blocked.size() >= lights.size());
    if (lights.empty()) return;
    const OccluderSet& set = *set_;
    // The listed spheres' terms (blocking_rule.h's DeriveSphere: the reference's float operations)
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
    DeriveLights<N>(lights);
    const LightTermsSoA lv = LightsView(lightTerms_.data(), lightStride_);
    tests_ += uint64_t((lights.size() + N - 1) / N * N) * m;
    BatchKernel<N>(lv, lights.size(), TermsView(dst, ss), m, blocked.data());
}

// The kernels at this compilation's width: each instruction set's compilation of this file
// instantiates its own (isa.h; the public members dispatch in dispatch.cpp).
template void OccluderQuery::LinearBatch<kNativeWidth>(std::span<const Vec3f>,
                                                       std::span<uint8_t>) const;
template void OccluderQuery::OccludedAmong<kNativeWidth>(std::span<const uint32_t>,
                                                         std::span<const Vec3f>,
                                                         std::span<uint8_t>) const;

}  // namespace sphocc
