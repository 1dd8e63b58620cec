// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The SIMD occluder kernels at every available width against the scalar cone test, bit for bit.
#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <limits>
#include <vector>

#include <sphocc/math/rng.h>
#include <sphocc/occlusion/blocking_rule.h>
#include <sphocc/occlusion/kernels.h>
#include <sphocc/occlusion/occluder_set.h>

#include "random_scene.h"

namespace sphocc {
namespace {

constexpr size_t kPad = 16;
size_t RoundUp(size_t n) { return std::max(kPad, (n + kPad - 1) / kPad * kPad); }

// One shading point's derived terms: spheres and lights, scalar and packed SoA.
struct Workload {
    std::vector<SphereTerms> spheres;
    std::vector<LightTerms> lights;
    AlignedVector<float> ux, uy, uz, k, t;  // padded with k = -1, t = inf
    AlignedVector<float> vx, vy, vz, z;     // padded with v = 0, z = -1
    std::vector<uint32_t> index;            // 0 .. nSpheres - 1

    SphereTermsSoA SphereView() const {
        return {ux.data(), uy.data(), uz.data(), k.data(), t.data()};
    }
    LightTermsSoA LightView() const { return {vx.data(), vy.data(), vz.data(), z.data()}; }

    void Pack() {
        size_t ns = RoundUp(spheres.size()), nl = RoundUp(lights.size());
        ux.assign(ns, 0), uy.assign(ns, 0), uz.assign(ns, 0);
        k.assign(ns, -1.0f), t.assign(ns, std::numeric_limits<float>::infinity());
        for (size_t i = 0; i < spheres.size(); ++i) {
            ux[i] = spheres[i].ux, uy[i] = spheres[i].uy, uz[i] = spheres[i].uz;
            k[i] = spheres[i].k, t[i] = spheres[i].t;
        }
        vx.assign(nl, 0), vy.assign(nl, 0), vz.assign(nl, 0), z.assign(nl, -1.0f);
        for (size_t i = 0; i < lights.size(); ++i) {
            vx[i] = lights[i].vx, vy[i] = lights[i].vy, vz[i] = lights[i].vz, z[i] = lights[i].z;
        }
        index.resize(spheres.size());
        for (size_t i = 0; i < index.size(); ++i) index[i] = uint32_t(i);
    }
};

// Spheres around the shading point at the origin; half of the lights aimed at a random sphere's
// cone edge (angle gamma (1 +- 1e-3), distance t (1 +- 1e-3)) so that rounding decides.
Workload MakeWorkload(Rng& rng, size_t nSpheres, size_t nLights, float rMax) {
    Workload w;
    Vec3f x(0.0f);
    std::vector<Sphere> raw;
    for (size_t i = 0; i < nSpheres; ++i) {
        Vec3f c = testing::RandomIn(rng, Vec3f(-1), Vec3f(1));
        float r = rMax * (0.01f + rng.Uniform());
        if (i % 17 == 3) c = testing::RandomUnit(rng) * (r * 0.5f);  // x inside this sphere
        raw.push_back({c, r});
        w.spheres.push_back(DeriveSphere(x, c.x, c.y, c.z, r));
    }
    for (size_t j = 0; j < nLights; ++j) {
        Vec3f y;
        if (j % 2 == 0 && !raw.empty()) {
            const Sphere& s = raw[rng.UniformInt(uint32_t(raw.size()))];
            float t = Length(s.centre);
            Vec3f u = s.centre / t;
            float gamma = std::asin(std::min(1.0f, s.radius / t));
            float angle = gamma * (1.0f + 2e-3f * (rng.Uniform() - 0.5f));
            y = testing::DirectionAtAngle(u, angle, rng) *
                (t * (1.0f + 2e-3f * (rng.Uniform() - 0.5f)));
        } else {
            y = testing::RandomIn(rng, Vec3f(-2), Vec3f(2));
        }
        if (j % 29 == 5) y = x;  // degenerate light: never blocked
        w.lights.push_back(DeriveLight(x, y));
    }
    w.Pack();
    return w;
}

std::vector<uint8_t> ScalarAnswers(const Workload& w) {
    std::vector<uint8_t> out(w.lights.size(), 0);
    for (size_t j = 0; j < w.lights.size(); ++j) {
        for (const SphereTerms& s : w.spheres) {
            if (ConeBlocks(s, w.lights[j])) {
                out[j] = 1;
                break;
            }
        }
    }
    return out;
}

template <int N>
void CheckWidth(uint64_t seed) {
    Rng rng(seed, N);
    size_t nBlocked = 0, nTotal = 0;
    const size_t sphereCounts[] = {0, 1, 5, 16, 37, 200};
    const size_t lightCounts[] = {1, 3, 16, 17, 64, 65, 130};
    for (size_t ns : sphereCounts) {
        for (size_t nl : lightCounts) {
            for (float rMax : {0.02f, 0.3f}) {
                Workload w = MakeWorkload(rng, ns, nl, rMax);
                std::vector<uint8_t> expect = ScalarAnswers(w);

                std::vector<uint8_t> batch(nl, 7);
                BatchKernel<N>(w.LightView(), nl, w.SphereView(), ns, batch.data());

                std::vector<uint8_t> vector(nl, 7), indexed(nl, 7);
                for (size_t v = 0; v * N < nl; ++v) {
                    VectorKernel<N>(w.LightView(), v, nl, w.SphereView(), ns, vector.data());
                    IndexedVectorKernel<N>(w.LightView(), v, nl, w.SphereView(), w.index.data(), ns,
                                           indexed.data());
                }
                for (size_t j = 0; j < nl; ++j) {
                    bool any = AnyKernel<N>(w.lights[j], w.SphereView(), ns);
                    ASSERT_EQ(batch[j], expect[j]) << "BatchKernel<" << N << "> light " << j
                                                   << " of " << nl << ", " << ns << " spheres";
                    ASSERT_EQ(vector[j], expect[j]) << "VectorKernel<" << N << "> light " << j;
                    ASSERT_EQ(indexed[j], expect[j]) << "IndexedVectorKernel<" << N << "> " << j;
                    ASSERT_EQ(any ? 1 : 0, expect[j]) << "AnyKernel<" << N << "> light " << j;
                    nBlocked += expect[j];
                    ++nTotal;
                }
            }
        }
    }
    // The workload must exercise both answers.
    EXPECT_GT(nBlocked, nTotal / 10);
    EXPECT_LT(nBlocked, nTotal * 9 / 10);
}

TEST(Kernels, Width1MatchesScalarConeTest) { CheckWidth<1>(1); }
#if defined(SPHOCC_SIMD_HAS8)
TEST(Kernels, Width8MatchesScalarConeTest) { CheckWidth<8>(2); }
#endif
#if defined(SPHOCC_SIMD_HAS16)
TEST(Kernels, Width16MatchesScalarConeTest) { CheckWidth<16>(3); }
#endif
TEST(Kernels, NativeWidthMatchesScalarConeTest) { CheckWidth<kNativeWidth>(4); }

template <int N>
void CheckEarlyOutWhenEverythingIsBlocked() {
    // x inside a sphere that lies in front of every light: all lights blocked after one sphere,
    // the other spheres (all lights in front of them) never block.
    Workload w;
    Vec3f x(0.0f);
    w.spheres.push_back(DeriveSphere(x, 0.0f, 0.0f, 0.01f, 0.5f));
    for (int i = 0; i < 100; ++i) w.spheres.push_back(DeriveSphere(x, 0, 0, 50.0f + i, 1.0f));
    for (int j = 0; j < 70; ++j) w.lights.push_back(DeriveLight(x, {float(j % 7), 1.0f, 2.0f}));
    w.Pack();
    std::vector<uint8_t> blocked(w.lights.size(), 0);
    BatchKernel<N>(w.LightView(), w.lights.size(), w.SphereView(), w.spheres.size(),
                   blocked.data());
    for (uint8_t b : blocked) EXPECT_EQ(b, 1);
    // Without the first sphere nothing is blocked.
    BatchKernel<N>(w.LightView(), w.lights.size(), w.SphereView(), 0, blocked.data());
    for (uint8_t b : blocked) EXPECT_EQ(b, 0);
}

TEST(Kernels, EarlyOutKeepsAnswers) {
    CheckEarlyOutWhenEverythingIsBlocked<1>();
    CheckEarlyOutWhenEverythingIsBlocked<kNativeWidth>();
}

}  // namespace
}  // namespace sphocc
