// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// ContentHasher: Words against a plain two-stream loop written out here (the word step on each
// little-endian 8-byte word, the byte step on the tail), its sensitivity to every byte, and its
// independence of the buffer's alignment.
#include <bit>
#include <cstdint>
#include <cstdio>
#include <gtest/gtest.h>
#include <string>
#include <vector>

#include <sphocc/core/hash.h>

namespace sphocc {
namespace {

// The finaliser of ContentHasher::Hex (splitmix64's).
uint64_t Mix(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

std::string Reference(const std::vector<uint8_t>& data) {
    uint64_t a = 0xcbf29ce484222325ull, b = 0x243f6a8885a308d3ull;
    size_t i = 0;
    for (; i + 8 <= data.size(); i += 8) {
        uint64_t w = 0;
        for (int k = 7; k >= 0; --k) w = (w << 8) | data[i + size_t(k)];  // little-endian
        a = (a ^ w) * 0x100000001b3ull;
        b = std::rotl(b ^ w, 23) * 0x9e3779b97f4a7c15ull;
    }
    for (; i < data.size(); ++i) {
        a = (a ^ data[i]) * 0x100000001b3ull;
        b = std::rotl(b ^ data[i], 23) * 0x9e3779b97f4a7c15ull;
    }
    char buf[33];
    std::snprintf(buf, sizeof buf, "%016llx%016llx", (unsigned long long)Mix(a),
                  (unsigned long long)Mix(b + a));
    return buf;
}

std::vector<uint8_t> Pattern(size_t n) {
    std::vector<uint8_t> v(n);
    for (size_t i = 0; i < n; ++i) v[i] = uint8_t(i * 131u + 7u);
    return v;
}

TEST(ContentHasher, WordsMatchesTheWrittenOutStreams) {
    for (size_t n : {0, 1, 7, 8, 9, 15, 16, 17, 100, 1001}) {
        const std::vector<uint8_t> data = Pattern(n);
        ContentHasher h;
        h.Words(data.data(), data.size());
        EXPECT_EQ(h.Hex(), Reference(data)) << n << " bytes";
    }
}

TEST(ContentHasher, WordsSeesEveryByteAndIgnoresAlignment) {
    const std::vector<uint8_t> data = Pattern(64);
    ContentHasher base;
    base.Words(data.data(), data.size());
    for (size_t i = 0; i < data.size(); ++i) {
        std::vector<uint8_t> flipped = data;
        flipped[i] ^= 0x01;
        ContentHasher h;
        h.Words(flipped.data(), flipped.size());
        EXPECT_NE(h.Hex(), base.Hex()) << "byte " << i;
    }
    // The same bytes at every offset of a buffer hash alike (the words are read unaligned).
    for (size_t offset = 1; offset < 8; ++offset) {
        std::vector<uint8_t> shifted(offset, 0xee);
        shifted.insert(shifted.end(), data.begin(), data.end());
        ContentHasher h;
        h.Words(shifted.data() + offset, data.size());
        EXPECT_EQ(h.Hex(), base.Hex()) << "offset " << offset;
    }
    // Another hash than the byte-wise stream of the same data (16 bytes: two words).
    ContentHasher words, bytes;
    words.Words(data.data(), 16);
    bytes.Bytes(data.data(), 16);
    EXPECT_NE(words.Hex(), bytes.Hex());
}

}  // namespace
}  // namespace sphocc
