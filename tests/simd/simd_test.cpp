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

// The compressions and byte masks at width N against their definitions, for random lane masks.
template <int N>
void CheckCompressionAndBytes() {
    Rng rng(11);
    alignas(64) float x[N], y[N], z[N];
    for (int round = 0; round < 500; ++round) {
        for (int j = 0; j < N; ++j) {
            x[j] = rng.Uniform(), y[j] = rng.Uniform() - 2.0f, z[j] = rng.Uniform() + 2.0f;
        }
        const uint32_t bits = round == 0   ? 0u
                              : round == 1 ? AllLanes<N>()
                                           : rng.UniformInt(1u << N);
        using vf = vfloat<N>;
        float out[N], out3[3 * N];
        uint32_t idx[N];
        CompressStore(out, vf::Load(x), bits);
        CompressStore3(out3, vf::Load(x), vf::Load(y), vf::Load(z), bits);
        CompressStoreIota<N>(idx, 100u + uint32_t(round), bits);
        int m = 0;
        for (int j = 0; j < N; ++j) {
            if (!((bits >> j) & 1u)) continue;
            EXPECT_EQ(out[m], x[j]) << "width " << N << " lane " << j;
            EXPECT_EQ(out3[3 * m], x[j]);
            EXPECT_EQ(out3[3 * m + 1], y[j]);
            EXPECT_EQ(out3[3 * m + 2], z[j]);
            EXPECT_EQ(idx[m], 100u + uint32_t(round) + uint32_t(j));
            ++m;
        }
        uint8_t bytes[N];
        StoreLaneBytes<N>(bytes, bits);
        for (int j = 0; j < N; ++j) EXPECT_EQ(bytes[j], (bits >> j) & 1u);
        for (int j = 0; j < N; ++j) bytes[j] = uint8_t(bytes[j] * (1 + rng.UniformInt(200)));
        EXPECT_EQ(NonZeroBytes<N>(bytes), bits);
    }
}

TEST(Simd, Width1CompressionAndBytes) { CheckCompressionAndBytes<1>(); }
#if defined(SPHOCC_SIMD_HAS8)
TEST(Simd, Width8CompressionAndBytes) { CheckCompressionAndBytes<8>(); }
#endif
#if defined(SPHOCC_SIMD_HAS16)
TEST(Simd, Width16CompressionAndBytes) { CheckCompressionAndBytes<16>(); }
#endif

TEST(Simd, ExtractBitsPacksTheMaskedBits) {
    Rng rng(5);
    for (int round = 0; round < 2000; ++round) {
        const uint32_t bits = rng.UniformInt(1u << 16), mask = rng.UniformInt(1u << 16);
        uint32_t want = 0;
        for (int j = 0, k = 0; j < 16; ++j) {
            if ((mask >> j) & 1u) want |= ((bits >> j) & 1u) << k++;
        }
        EXPECT_EQ(ExtractBits(bits, mask), want);
    }
}

#if defined(SPHOCC_SIMD_HAS_DOUBLE8)
TEST(Vdouble, Width8MatchesScalarBitForBit) {
    Rng rng(3);
    alignas(64) double a[8], b[8], c[8];
    for (int round = 0; round < 2000; ++round) {
        for (int j = 0; j < 8; ++j) {
            a[j] = rng.UniformD() * 4.0 - 2.0, b[j] = rng.UniformD() * 4.0 - 2.0;
            c[j] = std::floor(rng.UniformD() * 1000.0);
        }
        if (round % 7 == 0) b[0] = a[0];
        using vd = vdouble<8>;
        using v1 = vdouble<1>;
        const vd va(_mm512_load_pd(a)), vb(_mm512_load_pd(b)), vc(_mm512_load_pd(c));
        auto lanes = [](vd v) {
            std::vector<double> r(8);
            _mm512_storeu_pd(r.data(), v.v);
            return r;
        };
        auto same = [&](vd r, auto scalarOp, const char* what) {
            const std::vector<double> got = lanes(r);
            for (int j = 0; j < 8; ++j) {
                const double want = scalarOp(v1(a[j]), v1(b[j]), v1(c[j]), j).v;
                ASSERT_EQ(std::bit_cast<uint64_t>(got[j]), std::bit_cast<uint64_t>(want))
                    << what << " lane " << j;
            }
        };
        same(
            va + vb, [](v1 x, v1 y, v1, int) { return x + y; }, "add");
        same(
            va - vb, [](v1 x, v1 y, v1, int) { return x - y; }, "sub");
        same(
            va * vb, [](v1 x, v1 y, v1, int) { return x * y; }, "mul");
        same(
            Min(va, vb), [](v1 x, v1 y, v1, int) { return Min(x, y); }, "min");
        same(
            Select(va <= vb, vc, va), [](v1 x, v1 y, v1 z, int) { return Select(x <= y, z, x); },
            "select <=");
        same(
            Select(va >= vb, vc, va), [](v1 x, v1 y, v1 z, int) { return Select(x >= y, z, x); },
            "select >=");
        same(
            vd::Iota() + va, [](v1 x, v1, v1, int j) { return v1(double(j)) + x; }, "iota");
        alignas(32) float f[8];
        ToFloat(va).Store(f);
        uint32_t u[8];
        StoreU32(u, vc);
        for (int j = 0; j < 8; ++j) {
            EXPECT_EQ(std::bit_cast<uint32_t>(f[j]), std::bit_cast<uint32_t>(ToFloat(v1(a[j])).v));
            uint32_t w;
            StoreU32(&w, v1(c[j]));
            EXPECT_EQ(u[j], w);
        }
    }
}
#endif

}  // namespace
}  // namespace sphocc
