// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// A 128-bit content hash for cache keys (the sphere cache, the self-visibility map cache).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

namespace sphocc {

// Two independent 64-bit streams (FNV-1a and a multiply-rotate one), finalised by the splitmix64
// mixer: 128 bits, so an accidental collision between cache entries is out of the question. Not
// a cryptographic hash: the keys name entries, they do not authenticate them.
class ContentHasher {
  public:
    void Bytes(const void* data, size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i) {
            a_ = (a_ ^ p[i]) * 0x100000001b3ull;
            b_ = std::rotl(b_ ^ p[i], 23) * 0x9e3779b97f4a7c15ull;
        }
    }
    // The same two streams fed 8 bytes at a time (little-endian words; the last n % 8 bytes as
    // by Bytes): 8 times fewer steps on large arrays, and another hash than Bytes of the same
    // data (a caller picks one per field, for good).
    void Words(const void* data, size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        size_t i = 0;
        for (; i + 8 <= n; i += 8) {
            uint64_t w;
            std::memcpy(&w, p + i, 8);
            if constexpr (std::endian::native == std::endian::big) w = ByteSwap(w);
            a_ = (a_ ^ w) * 0x100000001b3ull;
            b_ = std::rotl(b_ ^ w, 23) * 0x9e3779b97f4a7c15ull;
        }
        Bytes(p + i, n - i);
    }
    template <typename T>
    void Value(const T& v) {
        Bytes(&v, sizeof(T));
    }
    void String(const std::string& s) {
        Value(uint64_t(s.size()));
        Bytes(s.data(), s.size());
    }
    // 32 lowercase hex digits.
    std::string Hex() const {
        char buf[33];
        std::snprintf(buf, sizeof buf, "%016llx%016llx", (unsigned long long)Mix(a_),
                      (unsigned long long)Mix(b_ + a_));
        return buf;
    }
    // The first 64 bits of Hex() (checksums).
    uint64_t Low64() const { return Mix(a_); }

  private:
    static uint64_t ByteSwap(uint64_t v) {
        uint64_t r = 0;
        for (int k = 0; k < 8; ++k) r = (r << 8) | ((v >> (8 * k)) & 0xffu);
        return r;
    }
    static uint64_t Mix(uint64_t z) {
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    uint64_t a_ = 0xcbf29ce484222325ull, b_ = 0x243f6a8885a308d3ull;
};

}  // namespace sphocc
