// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The Hilbert curve: a bijection with unit steps, its end octants adjacent, and the keys of the
// two implementations it replaced.
#include <array>
#include <cstdint>
#include <cstdlib>
#include <gtest/gtest.h>
#include <vector>

#include <sphocc/math/hilbert.h>
#include <sphocc/math/rng.h>

namespace sphocc {
namespace {

TEST(Hilbert, VisitsNeighbouringCells) {
    // On a 2^bits-per-axis grid the keys are a bijection onto [0, 8^bits) and consecutive keys
    // are face neighbours: the defining property of a Hilbert curve.
    for (int bits : {1, 2, 3, 4}) {
        const int side = 1 << bits;
        std::vector<std::array<int, 3>> byKey(size_t(side * side * side), {-1, -1, -1});
        for (int x = 0; x < side; ++x)
            for (int y = 0; y < side; ++y)
                for (int z = 0; z < side; ++z) {
                    const uint64_t k = HilbertKey3(uint32_t(x), uint32_t(y), uint32_t(z), bits);
                    ASSERT_LT(k, byKey.size());
                    ASSERT_EQ(byKey[k][0], -1) << "key " << k << " taken twice";
                    byKey[k] = {x, y, z};
                }
        for (size_t k = 1; k < byKey.size(); ++k) {
            const int d = std::abs(byKey[k][0] - byKey[k - 1][0]) +
                          std::abs(byKey[k][1] - byKey[k - 1][1]) +
                          std::abs(byKey[k][2] - byKey[k - 1][2]);
            EXPECT_EQ(d, 1) << "bits " << bits << ", keys " << k - 1 << " and " << k;
        }
    }
}

// The parallel Delaunay passes join the curve's two end ranges into one zone
// (delaunay_parallel.cpp): that is a compact region because the first and the last octant share a
// face.
TEST(Hilbert, FirstAndLastOctantsShareAFace) {
    for (int bits : {2, 5, 12, 21}) {
        const uint32_t side = 1u << bits, half = side / 2;
        uint32_t first[3] = {0, 0, 0}, last[3] = {0, 0, 0};
        bool seenFirst = false, seenLast = false;
        // The cells with key 0 and with the largest key, found among the 8 corner cells.
        for (uint32_t c = 0; c < 8; ++c) {
            const uint32_t x = c & 1 ? side - 1 : 0, y = c & 2 ? side - 1 : 0,
                           z = c & 4 ? side - 1 : 0;
            const uint64_t k = HilbertKey3(x, y, z, bits);
            if (k == 0) {
                first[0] = x, first[1] = y, first[2] = z;
                seenFirst = true;
            }
            if (k == (uint64_t(1) << (3 * bits)) - 1) {
                last[0] = x, last[1] = y, last[2] = z;
                seenLast = true;
            }
        }
        ASSERT_TRUE(seenFirst && seenLast) << bits;
        int differ = 0;
        for (int i = 0; i < 3; ++i) differ += (first[i] >= half) != (last[i] >= half);
        EXPECT_EQ(differ, 1) << "bits " << bits;
    }
}

// The Delaunay spatial sort's former HilbertIndex3: Skilling's algorithm with masks for the bit
// tests and, up to 21 bits, a 64-bit deposit per axis (BMI2's pdep, which DepositBits is there) or
// else a bit loop, both kept here.
uint64_t FormerSpatialSortKey(uint32_t x, uint32_t y, uint32_t z, int bits, bool deposit) {
    auto maskIf = [](uint32_t v, uint32_t bit) { return 0u - uint32_t((v & bit) != 0); };
    uint32_t X[3] = {x, y, z};
    const uint32_t m = 1u << (bits - 1);
    for (uint32_t q = m; q > 1; q >>= 1) {
        const uint32_t p = q - 1;
        for (int i = 0; i < 3; ++i) {
            const uint32_t set = maskIf(X[i], q);
            const uint32_t t = (X[0] ^ X[i]) & p & ~set;
            X[0] ^= (p & set) | t;
            X[i] ^= t;
        }
    }
    X[1] ^= X[0];
    X[2] ^= X[1];
    uint32_t t = 0;
    for (uint32_t q = m; q > 1; q >>= 1) t ^= (q - 1) & maskIf(X[2], q);
    for (uint32_t& c : X) c ^= t;
    if (deposit && bits <= 21) {
        constexpr uint64_t kEvery3 = 0x1249249249249249ull;
        return DepositBits(X[0], kEvery3 << 2) | DepositBits(X[1], kEvery3 << 1) |
               DepositBits(X[2], kEvery3);
    }
    uint64_t key = 0;
    for (int b = bits - 1; b >= 0; --b)
        for (int i = 0; i < 3; ++i) key = (key << 1) | ((X[i] >> b) & 1u);
    return key;
}

// The renderer's former HilbertKey3 (photons.cpp): the same algorithm with branches.
uint64_t FormerPhotonKey(uint32_t x, uint32_t y, uint32_t z, int bits) {
    uint32_t X[3] = {x, y, z};
    const uint32_t M = 1u << (bits - 1);
    for (uint32_t Q = M; Q > 1; Q >>= 1) {
        const uint32_t P = Q - 1;
        for (uint32_t& xi : X) {
            if (xi & Q) {
                X[0] ^= P;
            } else {
                const uint32_t t = (X[0] ^ xi) & P;
                X[0] ^= t;
                xi ^= t;
            }
        }
    }
    X[1] ^= X[0];
    X[2] ^= X[1];
    uint32_t t = 0;
    for (uint32_t Q = M; Q > 1; Q >>= 1) {
        if (X[2] & Q) t ^= Q - 1;
    }
    for (uint32_t& xi : X) xi ^= t;
    uint64_t key = 0;
    for (int b = bits - 1; b >= 0; --b) {
        for (uint32_t xi : X) key = (key << 1) | ((xi >> b) & 1u);
    }
    return key;
}

TEST(Hilbert, SameKeysAsTheFormerImplementations) {
    Rng rng(11);
    for (int bits = 1; bits <= 21; ++bits) {
        const uint32_t side = 1u << bits;
        for (int k = 0; k < 20000; ++k) {
            // Uniform cells, and every tenth one on the grid's faces (coordinates 0 or side - 1).
            uint32_t c[3];
            for (uint32_t& v : c) {
                v = rng.UniformInt(side);
                if (k % 10 == 0) v = v & 1 ? side - 1 : 0;
            }
            const uint64_t key = HilbertKey3(c[0], c[1], c[2], bits);
            ASSERT_EQ(key, FormerSpatialSortKey(c[0], c[1], c[2], bits, true))
                << "bits " << bits << " cell " << c[0] << " " << c[1] << " " << c[2];
            ASSERT_EQ(key, FormerSpatialSortKey(c[0], c[1], c[2], bits, false))
                << "bits " << bits << " cell " << c[0] << " " << c[1] << " " << c[2];
            ASSERT_EQ(key, FormerPhotonKey(c[0], c[1], c[2], bits))
                << "bits " << bits << " cell " << c[0] << " " << c[1] << " " << c[2];
        }
    }
}

}  // namespace
}  // namespace sphocc
