// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Bit deposit (scatter of a value's low bits to the set bits of a mask): BMI2's pdep where the
// target has it (x86-64-v3 and up: the AVX2 and AVX-512 kernels), else a portable loop with the
// same result.
#pragma once

#include <cstdint>

#ifdef __BMI2__
#include <immintrin.h>
#endif

#include <sphocc/simd/isa.h>

namespace sphocc {
inline namespace SPHOCC_ISA_NAMESPACE {

// Whether DepositBits is one instruction on this target (BMI2).
#ifdef __BMI2__
inline constexpr bool kHasBmi2 = true;
#else
inline constexpr bool kHasBmi2 = false;
#endif

// The portable DepositBits, one step per set bit of `mask` (always compiled, so that tests can
// hold the BMI2 path to it).
constexpr uint64_t DepositBitsPortable(uint64_t src, uint64_t mask) {
    uint64_t out = 0;
    for (uint64_t bit = 1; mask != 0; bit <<= 1, mask &= mask - 1)
        if (src & bit) out |= mask & (~mask + 1);  // the lowest set bit of what is left of mask
    return out;
}

// The low bits of `src`, lowest first, written to the set bits of `mask`, lowest first; the
// other bits of the result are zero (pdep: DepositBits(0b101, 0b111000) == 0b101000).
inline uint64_t DepositBits(uint64_t src, uint64_t mask) {
#ifdef __BMI2__
    return _pdep_u64(src, mask);
#else
    return DepositBitsPortable(src, mask);
#endif
}

}  // namespace SPHOCC_ISA_NAMESPACE
}  // namespace sphocc
