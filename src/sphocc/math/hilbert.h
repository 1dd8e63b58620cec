// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The 3-D Hilbert curve over a 2^bits grid: the keys that order the Delaunay's insertion and the
// renderer's VPLs.
#pragma once

#include <cstdint>

#include <sphocc/simd/bits.h>

namespace sphocc {

// The position of cell (x, y, z) (each below 2^bits) along a 3-D Hilbert curve over a 2^bits cube,
// in [0, 2^(3 bits)); bits in [1, 21]. Cells at consecutive keys share a face, and the cells of key
// 0 and of the largest key lie in octants that share a face. Skilling's transpose algorithm
// ("Programming the Hilbert curve", AIP Conf. Proc. 707, 2004).
inline uint64_t HilbertKey3(uint32_t x, uint32_t y, uint32_t z, int bits) {
    // Skilling's transposed-index algorithm, without branches (the bit tests are not
    // predictable): per level, invert the low bits of X[0] where X[i] has the level's bit, else
    // exchange the low bits of X[0] and X[i].
    auto maskIf = [](uint32_t v, uint32_t bit) { return 0u - uint32_t((v & bit) != 0); };
    uint32_t X[3] = {x, y, z};
    const uint32_t m = 1u << (bits - 1);
    for (uint32_t q = m; q > 1; q >>= 1) {
        const uint32_t p = q - 1;
        for (int i = 0; i < 3; ++i) {
            const uint32_t set = maskIf(X[i], q);  // all ones where X[i] has the bit, else 0
            const uint32_t t = (X[0] ^ X[i]) & p & ~set;
            X[0] ^= (p & set) | t;
            X[i] ^= t;
        }
    }
    // Gray encode.
    X[1] ^= X[0];
    X[2] ^= X[1];
    uint32_t t = 0;
    for (uint32_t q = m; q > 1; q >>= 1) t ^= (q - 1) & maskIf(X[2], q);
    for (uint32_t& c : X) c ^= t;
    // The transposed index holds the key's bits interleaved, most significant first: bit b of
    // X[i] goes to bit 3 b + 2 - i of the key. (The masks stop at bit 3 bits, so the portable
    // deposit takes `bits` steps per axis.)
    constexpr uint64_t kEvery3 = 0x1249249249249249ull;  // bits 0, 3, 6, ...
    const uint64_t below = ~uint64_t(0) >> (64 - 3 * bits);
    return DepositBits(X[0], (kEvery3 << 2) & below) | DepositBits(X[1], (kEvery3 << 1) & below) |
           DepositBits(X[2], kEvery3 & below);
}

}  // namespace sphocc
