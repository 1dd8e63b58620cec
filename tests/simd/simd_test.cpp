// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Tests for the width-generic SIMD layer: every width rounds like the scalar width, lane by lane.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <vector>

#include <sphocc/math/rng.h>
#include <sphocc/simd/simd.h>

namespace sphocc {
namespace {

template <int N>
void CheckWidthAgainstScalar() {
    Rng rng(7);
    alignas(64) float a[N], b[N], c[N], out[N];
    for (int round = 0; round < 2000; ++round) {
        for (int j = 0; j < N; ++j) {
            a[j] = (rng.Uniform() - 0.5f) * 4.0f;
            b[j] = (rng.Uniform() - 0.5f) * 4.0f;
            c[j] = (rng.Uniform() - 0.5f) * 4.0f;
        }
        // Exercise equal values and signed zeros too.
        if (round % 7 == 0) b[0] = a[0];
        if (round % 11 == 0) c[N - 1] = -0.0f;
        using vf = vfloat<N>;
        vf va = vf::Load(a), vb = vf::Load(b), vc = vf::Load(c);
        auto check = [&](vf r, auto scalarOp, const char* what) {
            r.Store(out);
            for (int j = 0; j < N; ++j) {
                float expect = scalarOp(vfloat<1>(a[j]), vfloat<1>(b[j]), vfloat<1>(c[j])).v;
                ASSERT_EQ(std::bit_cast<uint32_t>(out[j]), std::bit_cast<uint32_t>(expect))
                    << what << " lane " << j << " width " << N;
            }
        };
        check(
            va + vb, [](auto x, auto y, auto) { return x + y; }, "add");
        check(
            va - vb, [](auto x, auto y, auto) { return x - y; }, "sub");
        check(
            va * vb, [](auto x, auto y, auto) { return x * y; }, "mul");
        check(
            Fma(va, vb, vc), [](auto x, auto y, auto z) { return Fma(x, y, z); }, "fma");
        check(
            Fnma(va, vb, vc), [](auto x, auto y, auto z) { return Fnma(x, y, z); }, "fnma");
        check(
            Min(va, vb), [](auto x, auto y, auto) { return Min(x, y); }, "min");
        check(
            Max(va, vb), [](auto x, auto y, auto) { return Max(x, y); }, "max");
        check(
            AndOr(va, vb, vc), [](auto x, auto y, auto z) { return AndOr(x, y, z); }, "andor");
        check(
            Select(va < vb, vc, va), [](auto x, auto y, auto z) { return Select(x < y, z, x); },
            "select");
        // Reductions: any order of the sum (within rounding), the exact maximum.
        float sum = 0, max = a[0];
        for (int j = 0; j < N; ++j) sum += a[j], max = std::max(max, a[j]);
        EXPECT_NEAR(ReduceAdd(va), sum, 1e-5f * N * 2.0f);
        EXPECT_EQ(ReduceMax(va), max);
        uint32_t lt = (va < vb).Bits(), ge = (va >= vb).Bits(), sc = SignClear(vc).Bits();
        for (int j = 0; j < N; ++j) {
            EXPECT_EQ((lt >> j) & 1u, a[j] < b[j] ? 1u : 0u);
            EXPECT_EQ((ge >> j) & 1u, a[j] >= b[j] ? 1u : 0u);
            EXPECT_EQ((sc >> j) & 1u, std::signbit(c[j]) ? 0u : 1u);
        }
    }
}

TEST(Vfloat, ScalarWidthIsPlainFloat) {
    vfloat<1> x(2.0f), y(3.0f);
    EXPECT_EQ(Fma(x, y, vfloat<1>(1.0f)).v, 7.0f);
    EXPECT_EQ(Fnma(x, y, vfloat<1>(1.0f)).v, -5.0f);
    EXPECT_EQ(SignClear(vfloat<1>(-0.0f)).Bits(), 0u);
    EXPECT_EQ(SignClear(vfloat<1>(0.0f)).Bits(), 1u);
    // acc & (a | b): the sign bit survives only if acc and one of a, b have it.
    EXPECT_TRUE(std::signbit(AndOr(vfloat<1>(-1.0f), vfloat<1>(-2.0f), vfloat<1>(3.0f)).v));
    EXPECT_FALSE(std::signbit(AndOr(vfloat<1>(-1.0f), vfloat<1>(2.0f), vfloat<1>(3.0f)).v));
    EXPECT_FALSE(std::signbit(AndOr(vfloat<1>(1.0f), vfloat<1>(-2.0f), vfloat<1>(-3.0f)).v));
}

TEST(Vfloat, NativeWidthMatchesTargetFlags) {
#if defined(SPHOCC_SIMD_SCALAR)
    EXPECT_EQ(kNativeWidth, 1);
#elif defined(__AVX512F__)
    EXPECT_EQ(kNativeWidth, 16);
#elif defined(__AVX2__) && defined(__FMA__)
    EXPECT_EQ(kNativeWidth, 8);
#else
    EXPECT_EQ(kNativeWidth, 1);
#endif
}

#if defined(SPHOCC_SIMD_HAS8)
TEST(Vfloat, Width8MatchesScalarBitForBit) { CheckWidthAgainstScalar<8>(); }
#endif
#if defined(SPHOCC_SIMD_HAS16)
TEST(Vfloat, Width16MatchesScalarBitForBit) { CheckWidthAgainstScalar<16>(); }
#endif

}  // namespace
}  // namespace sphocc
