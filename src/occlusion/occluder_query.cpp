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
    if (search_ != OccluderSearch::Linear) return;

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

void OccluderQuery::DeriveLights(std::span<const Vec3f> lights) const {
    size_t stride = RoundUp(lights.size());
    if (lightStride_ < stride) {
        lightStride_ = stride;
        lightTerms_.assign(4 * stride, 0.0f);
    }
    float* base = lightTerms_.data();
    size_t s = lightStride_;
    for (size_t i = 0; i < stride; ++i) {
        LightTerms l = i < lights.size() ? DeriveLight(x_, lights[i]) : LightTerms{0, 0, 0, -1};
        base[i] = l.vx;
        base[s + i] = l.vy;
        base[2 * s + i] = l.vz;
        base[3 * s + i] = l.z;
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

// Section 4.1's acceleration, first level: the spheres that may block any segment from x to the
// ball of the batch's lights, found by descending the hierarchy; their terms go to scratch_.
size_t OccluderQuery::CullCandidates(const BallD& lightBall) const {
    const OccluderSet& set = *set_;
    size_t stride = RoundUp(set.Size());
    if (scratch_.size() < kTermArrays * stride) scratch_.assign(kTermArrays * stride, 0.0f);
    scratchStride_ = scratch_.size() / kTermArrays;
    float* dst = scratch_.data();
    std::span<const SphereNode> nodes = set.Nodes();
    std::span<const uint32_t> order = set.Order();
    const float *cx = set.Cx(), *cy = set.Cy(), *cz = set.Cz(), *r = set.Radius();
    BallD point{Vec3d(x_), 0.0};
    size_t m = 0;
    if (!nodes.empty()) {
        stack_.clear();
        stack_.push_back(0);
        while (!stack_.empty()) {
            uint32_t index = stack_.back();
            stack_.pop_back();
            const SphereNode& node = nodes[index];
            // Cull the node's ball; at a leaf, each sphere.
            if (!SphereMayBlock(point, lightBall, Vec3d(node.cx, node.cy, node.cz), node.radius,
                                node.radius)) {
                continue;
            }
            if (node.count == 0) {
                stack_.push_back(node.first);
                stack_.push_back(index + 1);
                continue;
            }
            for (uint32_t k = node.first; k < node.first + node.count; ++k) {
                uint32_t i = order[k];
                if (!Keep(i)) continue;
                if (!SphereMayBlock(point, lightBall, Vec3d(cx[i], cy[i], cz[i]), r[i])) continue;
                StoreTerms(dst, scratchStride_, m++, DeriveSphere(x_, cx[i], cy[i], cz[i], r[i]));
            }
        }
    }
    PadTerms(dst, scratchStride_, m, RoundUp(m));
    return m;
}

void OccluderQuery::TreeBatch(std::span<const Vec3f> lights, std::span<uint8_t> blocked) const {
    DeriveLights(lights);
    const float* lb = lightTerms_.data();
    LightTermsSoA lv{lb, lb + lightStride_, lb + 2 * lightStride_, lb + 3 * lightStride_};

    // Level 1: the hierarchy against the ball of every (non-degenerate) light of the batch.
    Bounds3d box;
    for (size_t i = 0; i < lights.size(); ++i) {
        if (lv.z[i] >= 0) box.Extend(Vec3d(lights[i]));
    }
    if (box.Empty()) {
        for (size_t i = 0; i < lights.size(); ++i) blocked[i] = 0;
        return;
    }
    BallD ball{box.Centre(), 0.0};
    for (size_t i = 0; i < lights.size(); ++i) {
        if (lv.z[i] >= 0) {
            ball.radius = std::max(ball.radius, Distance(ball.centre, Vec3d(lights[i])));
        }
    }
    size_t m = CullCandidates(ball);
    SphereTermsSoA spheres = TermsView(scratch_.data(), scratchStride_);
    if (lights.size() == 1) {
        tests_ += RoundUp(m);
        blocked[0] = AnyKernel<N>(LightTerms{lv.vx[0], lv.vy[0], lv.vz[0], lv.z[0]}, spheres, m);
        return;
    }

    // Level 2: per vector of N lights, the cone cull of kernels.h, then the test on the rest.
    const float* sk = scratch_.data() + 5 * scratchStride_;
    if (candidates_.size() < m) candidates_.resize(m);
    size_t nVectors = (lights.size() + N - 1) / N;
    for (size_t v = 0; v < nVectors; ++v) {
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
        Vec3f mean = Vec3f(mx, my, mz) / float(real);
        float c2 = 0;
        for (size_t i = begin; i < end; ++i) {
            if (!(lv.z[i] >= 0)) continue;
            Vec3f d(lv.vx[i] - mean.x, lv.vy[i] - mean.y, lv.vz[i] - mean.z);
            c2 = std::max(c2, LengthSquared(d));
        }
        size_t nc = ConeCull<N>(spheres, sk, m, mean, std::sqrt(c2), zMax, candidates_.data());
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
