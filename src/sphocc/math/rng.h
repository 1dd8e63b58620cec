// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Deterministic random numbers: PCG32 streams keyed by (seed, purpose, index) so results do not
// depend on thread count or scheduling.
#pragma once

#include <cstdint>

namespace sphocc {

// SplitMix64 finaliser: a good 64-bit hash for deriving independent stream seeds.
constexpr uint64_t Mix64(uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}
constexpr uint64_t HashCombine(uint64_t a, uint64_t b) { return Mix64(a ^ Mix64(b)); }
constexpr uint64_t HashCombine(uint64_t a, uint64_t b, uint64_t c) {
    return HashCombine(HashCombine(a, b), c);
}

// PCG32 (O'Neill 2014), XSH-RR output.
class Rng {
  public:
    Rng() : Rng(0) {}
    explicit Rng(uint64_t seed, uint64_t stream = 0) { Seed(seed, stream); }
    void Seed(uint64_t seed, uint64_t stream = 0) {
        state_ = 0;
        inc_ = (Mix64(stream) << 1u) | 1u;
        NextU32();
        state_ += Mix64(seed);
        NextU32();
    }
    uint32_t NextU32() {
        uint64_t old = state_;
        state_ = old * 6364136223846793005ull + inc_;
        uint32_t xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
        uint32_t rot = static_cast<uint32_t>(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31));
    }
    uint64_t NextU64() { return (uint64_t(NextU32()) << 32) | NextU32(); }
    // Uniform in [0, 1): 24 random bits, never rounds up to 1.
    float Uniform() { return float(NextU32() >> 8) * 0x1p-24f; }
    // Uniform in [0, 1) with 53 bits.
    double UniformD() { return double(NextU64() >> 11) * 0x1p-53; }
    // Uniform integer in [0, n), n > 0 (Lemire's method without the rejection: bias < n / 2^32).
    uint32_t UniformInt(uint32_t n) { return uint32_t((uint64_t(NextU32()) * n) >> 32); }

  private:
    uint64_t state_ = 0, inc_ = 1;
};

}  // namespace sphocc
