// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Bit deposit: the portable loop against a bit-by-bit reference, and DepositBits (BMI2's pdep
// where the target has it) against the portable loop.
#include <cstdint>
#include <gtest/gtest.h>

#include <sphocc/math/rng.h>
#include <sphocc/simd/bits.h>

namespace sphocc {
namespace {

// pdep by definition: the k-th set bit of mask (from the bottom) takes bit k of src.
uint64_t DepositReference(uint64_t src, uint64_t mask) {
    uint64_t out = 0;
    int k = 0;
    for (int b = 0; b < 64; ++b) {
        if ((mask >> b) & 1u) {
            out |= ((src >> k) & 1u) << b;
            ++k;
        }
    }
    return out;
}

TEST(Bits, DepositKnownValues) {
    static_assert(DepositBitsPortable(0b101, 0b111000) == 0b101000);
    EXPECT_EQ(DepositBits(0b101, 0b111000), 0b101000u);
    EXPECT_EQ(DepositBits(0b11, 0b1010), 0b1010u);
    EXPECT_EQ(DepositBits(~uint64_t(0), 0), 0u);
    EXPECT_EQ(DepositBits(0, ~uint64_t(0)), 0u);
    EXPECT_EQ(DepositBits(~uint64_t(0), ~uint64_t(0)), ~uint64_t(0));
    EXPECT_EQ(DepositBits(uint64_t(1) << 63, ~uint64_t(0)), uint64_t(1) << 63);
    EXPECT_EQ(DepositBits(1, uint64_t(1) << 63), uint64_t(1) << 63);
    // Every third bit, as the Hilbert keys interleave three axes.
    EXPECT_EQ(DepositBits(0b111, 0x1249249249249249ull), 0b1001001u);
}

TEST(Bits, DepositMatchesReferenceOnRandomInputs) {
    Rng rng(5);
    for (int i = 0; i < 200000; ++i) {
        const uint64_t src = rng.NextU64();
        uint64_t mask = rng.NextU64();
        // Sparse and dense masks too.
        if (i % 3 == 1) mask &= rng.NextU64() & rng.NextU64();
        if (i % 3 == 2) mask |= rng.NextU64() | rng.NextU64();
        const uint64_t want = DepositReference(src, mask);
        ASSERT_EQ(DepositBitsPortable(src, mask), want) << std::hex << src << " " << mask;
        ASSERT_EQ(DepositBits(src, mask), want) << std::hex << src << " " << mask;
    }
}

}  // namespace
}  // namespace sphocc
