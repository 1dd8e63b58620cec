// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// A thin width-generic SIMD layer: vfloat<N>/vbool<N> for N = 1 (scalar), 8 (AVX2) and 16
// (AVX-512), vdouble<N>/vdbool<N> for N = 1 and 8 (AVX-512), and the lane compressions and byte
// masks the kernels and the renderer need.
#pragma once

// Which widths exist follows the target flags of the including file: the library is compiled for
// x86-64-v2 (width 1) and its kernels once more for AVX2 (8) and AVX-512 (16), each in its own
// inline namespace (isa.h). kNativeWidth is the widest of them, or 1 when SPHOCC_SIMD_SCALAR is
// defined (CMake option SPHOCC_SIMD_SCALAR).
//
// Every operation is lane-wise and rounds exactly like its scalar counterpart (Fma is a fused
// multiply-add at every width, including N = 1 through std::fma), so a kernel written once over
// vfloat<N> gives bit-identical results for every N.

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>

// GCC 12 warns "may be used uninitialized" about the _mm*_undefined_*() placeholders inside
// several AVX-512 intrinsics once they are inlined and folded; the warning is spurious (the
// placeholder lanes are never read). Suppressed for the intrinsic headers' lines only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#if defined(__SSE2__) || defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
#include <immintrin.h>
#endif
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include <sphocc/simd/isa.h>

namespace sphocc {
inline namespace SPHOCC_ISA_NAMESPACE {

#if defined(__AVX512F__)
#define SPHOCC_SIMD_HAS16 1
#endif
#if defined(__AVX2__) && defined(__FMA__)
#define SPHOCC_SIMD_HAS8 1
#endif
// vdouble<8> (8 doubles, one AVX-512 register; it converts to vfloat<8>).
#if defined(SPHOCC_SIMD_HAS16) && defined(SPHOCC_SIMD_HAS8)
#define SPHOCC_SIMD_HAS_DOUBLE8 1
#endif

#if defined(SPHOCC_SIMD_SCALAR)
inline constexpr int kNativeWidth = 1;
#elif defined(SPHOCC_SIMD_HAS16)
inline constexpr int kNativeWidth = 16;
#elif defined(SPHOCC_SIMD_HAS8)
inline constexpr int kNativeWidth = 8;
#else
inline constexpr int kNativeWidth = 1;
#endif
// The widest vfloat of any level (AVX-512): buffers that code of every level reads (the renderer's
// light arrays and connections) are padded for it.
inline constexpr int kMaxWidth = 16;

template <int N>
struct vfloat;
template <int N>
struct vbool;

// ---------------------------------------------------------------------------------------------
// N = 1: plain floats and bools.
template <>
struct vbool<1> {
    bool m = false;
    vbool() = default;
    explicit vbool(bool b) : m(b) {}
    friend vbool operator&(vbool a, vbool b) { return vbool(a.m && b.m); }
    friend vbool operator|(vbool a, vbool b) { return vbool(a.m || b.m); }
    friend vbool operator~(vbool a) { return vbool(!a.m); }
    // Bit i set when lane i is true.
    uint32_t Bits() const { return m ? 1u : 0u; }
    // Lane i true when bit i is set (the inverse of Bits()).
    static vbool FromBits(uint32_t bits) { return vbool((bits & 1u) != 0); }
};

template <>
struct vfloat<1> {
    static constexpr int kWidth = 1;
    float v = 0;
    vfloat() = default;
    explicit vfloat(float s) : v(s) {}
    static vfloat Load(const float* p) { return vfloat(*p); }
    static vfloat LoadU(const float* p) { return vfloat(*p); }
    static vfloat Broadcast(float s) { return vfloat(s); }
    void Store(float* p) const { *p = v; }
    void StoreU(float* p) const { *p = v; }
    float Lane(int) const { return v; }
    friend vfloat operator+(vfloat a, vfloat b) { return vfloat(a.v + b.v); }
    friend vfloat operator-(vfloat a, vfloat b) { return vfloat(a.v - b.v); }
    friend vfloat operator*(vfloat a, vfloat b) { return vfloat(a.v * b.v); }
    friend vfloat operator/(vfloat a, vfloat b) { return vfloat(a.v / b.v); }
    friend vbool<1> operator<(vfloat a, vfloat b) { return vbool<1>(a.v < b.v); }
    friend vbool<1> operator<=(vfloat a, vfloat b) { return vbool<1>(a.v <= b.v); }
    friend vbool<1> operator>(vfloat a, vfloat b) { return vbool<1>(a.v > b.v); }
    friend vbool<1> operator>=(vfloat a, vfloat b) { return vbool<1>(a.v >= b.v); }
};

inline vfloat<1> Fma(vfloat<1> a, vfloat<1> b, vfloat<1> c) {
    return vfloat<1>(std::fma(a.v, b.v, c.v));
}
inline vfloat<1> Fnma(vfloat<1> a, vfloat<1> b, vfloat<1> c) {
    return vfloat<1>(std::fma(-a.v, b.v, c.v));
}
inline vfloat<1> Sqrt(vfloat<1> a) { return vfloat<1>(std::sqrt(a.v)); }
inline vfloat<1> Min(vfloat<1> a, vfloat<1> b) { return vfloat<1>(b.v < a.v ? b.v : a.v); }
inline vfloat<1> Max(vfloat<1> a, vfloat<1> b) { return vfloat<1>(a.v < b.v ? b.v : a.v); }
inline vfloat<1> Select(vbool<1> m, vfloat<1> a, vfloat<1> b) { return m.m ? a : b; }
// Bitwise acc & (a | b) on the float bit patterns.
inline vfloat<1> AndOr(vfloat<1> acc, vfloat<1> a, vfloat<1> b) {
    return vfloat<1>(
        std::bit_cast<float>(std::bit_cast<uint32_t>(acc.v) &
                             (std::bit_cast<uint32_t>(a.v) | std::bit_cast<uint32_t>(b.v))));
}
// Horizontal sum and maximum of the lanes. The order of the sum differs between widths, so
// unlike every other operation these are not bit-identical across widths: use them only where
// the result need not be (bounds with an allowance).
inline float ReduceAdd(vfloat<1> a) { return a.v; }
inline float ReduceMax(vfloat<1> a) { return a.v; }
// Lanes whose sign bit is clear (+0, positive, +inf, and NaNs with a clear sign bit).
inline vbool<1> SignClear(vfloat<1> a) {
    return vbool<1>((std::bit_cast<uint32_t>(a.v) >> 31) == 0);
}

#if defined(SPHOCC_SIMD_HAS8)
// ---------------------------------------------------------------------------------------------
// N = 8: AVX2 + FMA.
template <>
struct vbool<8> {
    __m256 m = _mm256_setzero_ps();
    vbool() = default;
    explicit vbool(__m256 x) : m(x) {}
    friend vbool operator&(vbool a, vbool b) { return vbool(_mm256_and_ps(a.m, b.m)); }
    friend vbool operator|(vbool a, vbool b) { return vbool(_mm256_or_ps(a.m, b.m)); }
    friend vbool operator~(vbool a) {
        return vbool(_mm256_xor_ps(a.m, _mm256_castsi256_ps(_mm256_set1_epi32(-1))));
    }
    uint32_t Bits() const { return uint32_t(_mm256_movemask_ps(m)); }
    static vbool FromBits(uint32_t bits) {
        const __m256i lane = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
        const __m256i b = _mm256_and_si256(_mm256_set1_epi32(int(bits)), lane);
        return vbool(_mm256_castsi256_ps(_mm256_cmpeq_epi32(b, lane)));
    }
};

template <>
struct vfloat<8> {
    static constexpr int kWidth = 8;
    __m256 v = _mm256_setzero_ps();
    vfloat() = default;
    explicit vfloat(__m256 x) : v(x) {}
    explicit vfloat(float s) : v(_mm256_set1_ps(s)) {}
    static vfloat Load(const float* p) { return vfloat(_mm256_load_ps(p)); }
    static vfloat LoadU(const float* p) { return vfloat(_mm256_loadu_ps(p)); }
    static vfloat Broadcast(float s) { return vfloat(_mm256_set1_ps(s)); }
    void Store(float* p) const { _mm256_store_ps(p, v); }
    void StoreU(float* p) const { _mm256_storeu_ps(p, v); }
    float Lane(int i) const {
        alignas(32) float tmp[8];
        _mm256_store_ps(tmp, v);
        return tmp[i];
    }
    friend vfloat operator+(vfloat a, vfloat b) { return vfloat(_mm256_add_ps(a.v, b.v)); }
    friend vfloat operator-(vfloat a, vfloat b) { return vfloat(_mm256_sub_ps(a.v, b.v)); }
    friend vfloat operator*(vfloat a, vfloat b) { return vfloat(_mm256_mul_ps(a.v, b.v)); }
    friend vfloat operator/(vfloat a, vfloat b) { return vfloat(_mm256_div_ps(a.v, b.v)); }
    friend vbool<8> operator<(vfloat a, vfloat b) {
        return vbool<8>(_mm256_cmp_ps(a.v, b.v, _CMP_LT_OQ));
    }
    friend vbool<8> operator<=(vfloat a, vfloat b) {
        return vbool<8>(_mm256_cmp_ps(a.v, b.v, _CMP_LE_OQ));
    }
    friend vbool<8> operator>(vfloat a, vfloat b) {
        return vbool<8>(_mm256_cmp_ps(a.v, b.v, _CMP_GT_OQ));
    }
    friend vbool<8> operator>=(vfloat a, vfloat b) {
        return vbool<8>(_mm256_cmp_ps(a.v, b.v, _CMP_GE_OQ));
    }
};

inline vfloat<8> Fma(vfloat<8> a, vfloat<8> b, vfloat<8> c) {
    return vfloat<8>(_mm256_fmadd_ps(a.v, b.v, c.v));
}
inline vfloat<8> Fnma(vfloat<8> a, vfloat<8> b, vfloat<8> c) {
    return vfloat<8>(_mm256_fnmadd_ps(a.v, b.v, c.v));
}
inline vfloat<8> Sqrt(vfloat<8> a) { return vfloat<8>(_mm256_sqrt_ps(a.v)); }
// Same NaN/ordering convention as the scalar Min/Max: the second operand when unordered.
inline vfloat<8> Min(vfloat<8> a, vfloat<8> b) { return vfloat<8>(_mm256_min_ps(b.v, a.v)); }
inline vfloat<8> Max(vfloat<8> a, vfloat<8> b) { return vfloat<8>(_mm256_max_ps(b.v, a.v)); }
inline vfloat<8> Select(vbool<8> m, vfloat<8> a, vfloat<8> b) {
    return vfloat<8>(_mm256_blendv_ps(b.v, a.v, m.m));
}
inline vfloat<8> AndOr(vfloat<8> acc, vfloat<8> a, vfloat<8> b) {
    return vfloat<8>(_mm256_and_ps(acc.v, _mm256_or_ps(a.v, b.v)));
}
inline float ReduceAdd(vfloat<8> a) {
    __m128 s = _mm_add_ps(_mm256_castps256_ps128(a.v), _mm256_extractf128_ps(a.v, 1));
    s = _mm_add_ps(s, _mm_movehl_ps(s, s));
    s = _mm_add_ss(s, _mm_movehdup_ps(s));
    return _mm_cvtss_f32(s);
}
inline float ReduceMax(vfloat<8> a) {
    __m128 s = _mm_max_ps(_mm256_castps256_ps128(a.v), _mm256_extractf128_ps(a.v, 1));
    s = _mm_max_ps(s, _mm_movehl_ps(s, s));
    s = _mm_max_ss(s, _mm_movehdup_ps(s));
    return _mm_cvtss_f32(s);
}
inline vbool<8> SignClear(vfloat<8> a) {
    return vbool<8>(
        _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_castps_si256(a.v), _mm256_set1_epi32(-1))));
}
#endif

#if defined(SPHOCC_SIMD_HAS16)
// ---------------------------------------------------------------------------------------------
// N = 16: AVX-512F, masks in k registers.
template <>
struct vbool<16> {
    __mmask16 m = 0;
    vbool() = default;
    explicit vbool(__mmask16 x) : m(x) {}
    friend vbool operator&(vbool a, vbool b) { return vbool(__mmask16(a.m & b.m)); }
    friend vbool operator|(vbool a, vbool b) { return vbool(__mmask16(a.m | b.m)); }
    friend vbool operator~(vbool a) { return vbool(__mmask16(~a.m)); }
    uint32_t Bits() const { return uint32_t(m); }
    static vbool FromBits(uint32_t bits) { return vbool(__mmask16(bits)); }
};

template <>
struct vfloat<16> {
    static constexpr int kWidth = 16;
    __m512 v = _mm512_setzero_ps();
    vfloat() = default;
    explicit vfloat(__m512 x) : v(x) {}
    explicit vfloat(float s) : v(_mm512_set1_ps(s)) {}
    static vfloat Load(const float* p) { return vfloat(_mm512_load_ps(p)); }
    static vfloat LoadU(const float* p) { return vfloat(_mm512_loadu_ps(p)); }
    static vfloat Broadcast(float s) { return vfloat(_mm512_set1_ps(s)); }
    void Store(float* p) const { _mm512_store_ps(p, v); }
    void StoreU(float* p) const { _mm512_storeu_ps(p, v); }
    float Lane(int i) const {
        alignas(64) float tmp[16];
        _mm512_store_ps(tmp, v);
        return tmp[i];
    }
    friend vfloat operator+(vfloat a, vfloat b) { return vfloat(_mm512_add_ps(a.v, b.v)); }
    friend vfloat operator-(vfloat a, vfloat b) { return vfloat(_mm512_sub_ps(a.v, b.v)); }
    friend vfloat operator*(vfloat a, vfloat b) { return vfloat(_mm512_mul_ps(a.v, b.v)); }
    friend vfloat operator/(vfloat a, vfloat b) { return vfloat(_mm512_div_ps(a.v, b.v)); }
    friend vbool<16> operator<(vfloat a, vfloat b) {
        return vbool<16>(_mm512_cmp_ps_mask(a.v, b.v, _CMP_LT_OQ));
    }
    friend vbool<16> operator<=(vfloat a, vfloat b) {
        return vbool<16>(_mm512_cmp_ps_mask(a.v, b.v, _CMP_LE_OQ));
    }
    friend vbool<16> operator>(vfloat a, vfloat b) {
        return vbool<16>(_mm512_cmp_ps_mask(a.v, b.v, _CMP_GT_OQ));
    }
    friend vbool<16> operator>=(vfloat a, vfloat b) {
        return vbool<16>(_mm512_cmp_ps_mask(a.v, b.v, _CMP_GE_OQ));
    }
};

inline vfloat<16> Fma(vfloat<16> a, vfloat<16> b, vfloat<16> c) {
    return vfloat<16>(_mm512_fmadd_ps(a.v, b.v, c.v));
}
inline vfloat<16> Fnma(vfloat<16> a, vfloat<16> b, vfloat<16> c) {
    return vfloat<16>(_mm512_fnmadd_ps(a.v, b.v, c.v));
}
// The zero-masked forms with a full mask: the same instructions, without GCC 12's spurious
// -Wmaybe-uninitialized on the _mm512_undefined_ps() inside the unmasked intrinsics.
inline vfloat<16> Sqrt(vfloat<16> a) { return vfloat<16>(_mm512_maskz_sqrt_ps(0xffff, a.v)); }
inline vfloat<16> Min(vfloat<16> a, vfloat<16> b) {
    return vfloat<16>(_mm512_maskz_min_ps(0xffff, b.v, a.v));
}
inline vfloat<16> Max(vfloat<16> a, vfloat<16> b) {
    return vfloat<16>(_mm512_maskz_max_ps(0xffff, b.v, a.v));
}
inline vfloat<16> Select(vbool<16> m, vfloat<16> a, vfloat<16> b) {
    return vfloat<16>(_mm512_mask_blend_ps(m.m, b.v, a.v));
}
// One vpternlogd: acc & (a | b) (truth table 0xE0 for operands acc, a, b).
inline vfloat<16> AndOr(vfloat<16> acc, vfloat<16> a, vfloat<16> b) {
    return vfloat<16>(_mm512_castsi512_ps(_mm512_ternarylogic_epi32(
        _mm512_castps_si512(acc.v), _mm512_castps_si512(a.v), _mm512_castps_si512(b.v), 0xE0)));
}
// Halves, then quarters, ... (GCC 12's _mm512_reduce_*_ps warn spuriously, as above).
inline __m128 ReduceQuarters(vfloat<16> a, bool max) {
    __m512 h = _mm512_maskz_shuffle_f32x4(0xffff, a.v, a.v, _MM_SHUFFLE(1, 0, 3, 2));
    h = max ? _mm512_maskz_max_ps(0xffff, a.v, h) : _mm512_add_ps(a.v, h);
    __m512 q = _mm512_maskz_shuffle_f32x4(0xffff, h, h, _MM_SHUFFLE(2, 3, 0, 1));
    q = max ? _mm512_maskz_max_ps(0xffff, h, q) : _mm512_add_ps(h, q);
    return _mm512_castps512_ps128(q);
}
inline float ReduceAdd(vfloat<16> a) {
    __m128 s = ReduceQuarters(a, false);
    s = _mm_add_ps(s, _mm_movehl_ps(s, s));
    return _mm_cvtss_f32(_mm_add_ss(s, _mm_movehdup_ps(s)));
}
inline float ReduceMax(vfloat<16> a) {
    __m128 s = ReduceQuarters(a, true);
    s = _mm_max_ps(s, _mm_movehl_ps(s, s));
    return _mm_cvtss_f32(_mm_max_ss(s, _mm_movehdup_ps(s)));
}
inline vbool<16> SignClear(vfloat<16> a) {
    return vbool<16>(_mm512_cmpge_epi32_mask(_mm512_castps_si512(a.v), _mm512_setzero_si512()));
}
#endif

// Mask with the low `lanes` lanes of an N-wide vector set.
template <int N>
constexpr uint32_t LowLanes(int lanes) {
    return lanes >= 32 ? 0xffffffffu : ((1u << lanes) - 1u);
}
template <int N>
constexpr uint32_t AllLanes() {
    return LowLanes<N>(N);
}

// ---------------------------------------------------------------------------------------------
// Texel quads of a row-major uint16 map (rows of `row` texels), for bilinear lookups: per lane,
// at c = cell[lane], t[0..3] = the texels c, c + 1, c + row, c + row + 1 as floats (exact), and
// live[q] = that texel differs from `skip`. Two 32-bit gathers at byte offset 2 c, each a texel
// and its right neighbour, so map[c + row + 1] must be readable. cell: N int32, unaligned.
template <int N>
void TexelQuads(const uint16_t* map, int row, const int32_t* cell, uint16_t skip, vfloat<N> t[4],
                vbool<N> live[4]);
#if defined(SPHOCC_SIMD_HAS8)
template <>
inline void TexelQuads<8>(const uint16_t* map, int row, const int32_t* cell, uint16_t skip,
                          vfloat<8> t[4], vbool<8> live[4]) {
    const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(cell));
    const __m256i g0 = _mm256_i32gather_epi32(reinterpret_cast<const int*>(map), c, 2);
    const __m256i g1 = _mm256_i32gather_epi32(reinterpret_cast<const int*>(map + row), c, 2);
    const __m256i low = _mm256_set1_epi32(0xffff), s = _mm256_set1_epi32(skip);
    const __m256i ts[4] = {_mm256_and_si256(g0, low), _mm256_srli_epi32(g0, 16),
                           _mm256_and_si256(g1, low), _mm256_srli_epi32(g1, 16)};
    for (int q = 0; q < 4; ++q) {
        t[q] = vfloat<8>(_mm256_cvtepi32_ps(ts[q]));
        live[q] = ~vbool<8>(_mm256_castsi256_ps(_mm256_cmpeq_epi32(ts[q], s)));
    }
}
#endif
#if defined(SPHOCC_SIMD_HAS16)
template <>
inline void TexelQuads<16>(const uint16_t* map, int row, const int32_t* cell, uint16_t skip,
                           vfloat<16> t[4], vbool<16> live[4]) {
    const __m512i c = _mm512_loadu_si512(cell);
    const __m512i g0 = _mm512_i32gather_epi32(c, map, 2);
    const __m512i g1 = _mm512_i32gather_epi32(c, map + row, 2);
    const __m512i low = _mm512_set1_epi32(0xffff), s = _mm512_set1_epi32(skip);
    const __m512i ts[4] = {_mm512_and_si512(g0, low), _mm512_srli_epi32(g0, 16),
                           _mm512_and_si512(g1, low), _mm512_srli_epi32(g1, 16)};
    for (int q = 0; q < 4; ++q) {
        t[q] = vfloat<16>(_mm512_cvtepi32_ps(ts[q]));
        live[q] = vbool<16>(_mm512_cmpneq_epi32_mask(ts[q], s));
    }
}
#endif

// ---------------------------------------------------------------------------------------------
// Compression: the lanes set in `bits`, in lane order, packed to the front.

// Whether CompressStore and CompressStoreIota are register compressions at width N (else loops
// over the set lanes, and a caller with several arrays may prefer one loop of its own).
template <int N>
inline constexpr bool kRegisterCompress = N == 16;

// The lanes of v set in bits to out[0 .. popcount(bits)); may write anything up to out[N - 1].
inline void CompressStore(float* out, vfloat<1> v, uint32_t) { out[0] = v.v; }
// Interleaved: the lanes set in bits as (x, y, z) triples to out[0 .. 3 popcount(bits)); may write
// anything up to out[3 N - 1].
inline void CompressStore3(float* out, vfloat<1> x, vfloat<1> y, vfloat<1> z, uint32_t) {
    out[0] = x.v, out[1] = y.v, out[2] = z.v;
}
#if defined(SPHOCC_SIMD_HAS8)
inline void CompressStore(float* out, vfloat<8> v, uint32_t bits) {
    alignas(32) float tmp[8];
    v.Store(tmp);
    for (int m = 0; bits; bits &= bits - 1) out[m++] = tmp[std::countr_zero(bits)];
}
inline void CompressStore3(float* out, vfloat<8> x, vfloat<8> y, vfloat<8> z, uint32_t bits) {
    alignas(32) float tx[8], ty[8], tz[8];
    x.Store(tx);
    y.Store(ty);
    z.Store(tz);
    for (int m = 0; bits; bits &= bits - 1, m += 3) {
        const int j = std::countr_zero(bits);
        out[m] = tx[j], out[m + 1] = ty[j], out[m + 2] = tz[j];
    }
}
#endif
#if defined(SPHOCC_SIMD_HAS16)
// Register compress and a full store (the memory form of vcompressps is slow on some cores).
inline void CompressStore(float* out, vfloat<16> v, uint32_t bits) {
    _mm512_storeu_ps(out, _mm512_maskz_compress_ps(__mmask16(bits), v.v));
}
// Compress each coordinate, then interleave the three vectors into 16 triples (48 floats, three
// stores) with two two-source permutes per output vector.
inline void CompressStore3(float* out, vfloat<16> x, vfloat<16> y, vfloat<16> z, uint32_t bits) {
    const __mmask16 k = __mmask16(bits);
    const __m512 cx = _mm512_maskz_compress_ps(k, x.v);
    const __m512 cy = _mm512_maskz_compress_ps(k, y.v);
    const __m512 cz = _mm512_maskz_compress_ps(k, z.v);
    // Output float g = 16 j + e is coordinate g % 3 of point g / 3. First permute: x (index p) or
    // y (16 + p), z's slots as 0; second: z (16 + p) into the z slots, the rest kept (e).
    // (constexpr: no initialisation guard to check per call.)
    struct Tables {
        alignas(64) int32_t xy[3][16];
        alignas(64) int32_t z[3][16];
    };
    static constexpr Tables tables = [] {
        Tables t{};
        for (int j = 0; j < 3; ++j) {
            for (int e = 0; e < 16; ++e) {
                const int g = 16 * j + e, point = g / 3, c = g % 3;
                t.xy[j][e] = c == 0 ? point : c == 1 ? 16 + point : 0;
                t.z[j][e] = c == 2 ? 16 + point : e;
            }
        }
        return t;
    }();
    for (int j = 0; j < 3; ++j) {
        const __m512 xy = _mm512_permutex2var_ps(
            cx, _mm512_load_si512(reinterpret_cast<const void*>(tables.xy[j])), cy);
        const __m512 v = _mm512_permutex2var_ps(
            xy, _mm512_load_si512(reinterpret_cast<const void*>(tables.z[j])), cz);
        _mm512_storeu_ps(out + 16 * j, v);
    }
}
#endif

// The indices first + j of the lanes j < N set in bits to out[0 .. popcount(bits)); may write
// anything up to out[N - 1].
template <int N>
inline void CompressStoreIota(uint32_t* out, uint32_t first, uint32_t bits) {
#if defined(SPHOCC_SIMD_HAS16)
    if constexpr (N == 16) {
        const __m512i iota =
            _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
        const __m512i idx = _mm512_add_epi32(_mm512_set1_epi32(int(first)), iota);
        _mm512_storeu_si512(out, _mm512_maskz_compress_epi32(__mmask16(bits), idx));
        return;
    }
#endif
    for (int m = 0; bits; bits &= bits - 1) out[m++] = first + uint32_t(std::countr_zero(bits));
}

// The bits of `bits` at the set positions of `mask`, packed to the low end (BMI2's pext).
inline uint32_t ExtractBits(uint32_t bits, uint32_t mask) {
#if defined(__BMI2__)
    return _pext_u32(bits, mask);
#else
    uint32_t out = 0;
    for (uint32_t k = mask, j = 0; k; k &= k - 1, ++j) {
        if (bits & (k & (0u - k))) out |= 1u << j;
    }
    return out;
#endif
}

// ---------------------------------------------------------------------------------------------
// Lane masks as bytes, N <= 16 lanes.

// out[j] = bit j of bits (0 or 1) for j < N.
template <int N>
inline void StoreLaneBytes(uint8_t* out, uint32_t bits) {
#if defined(__AVX512BW__) && defined(__AVX512VL__)
    if constexpr (N == 16) {
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm_maskz_set1_epi8(__mmask16(bits), 1));
        return;
    }
#endif
    for (int j = 0; j < N; ++j) out[j] = uint8_t((bits >> j) & 1u);
}

// Bit j set when p[j] != 0, for the N bytes at p.
template <int N>
inline uint32_t NonZeroBytes(const uint8_t* p) {
#if defined(__SSE2__)
    if constexpr (N == 16 || N == 8) {
        const __m128i b = N == 16 ? _mm_loadu_si128(reinterpret_cast<const __m128i*>(p))
                                  : _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p));
        const uint32_t zero = uint32_t(_mm_movemask_epi8(_mm_cmpeq_epi8(b, _mm_setzero_si128())));
        return ~zero & LowLanes<N>(N);
    }
#endif
    uint32_t bits = 0;
    for (int j = 0; j < N; ++j) bits |= uint32_t(p[j] != 0) << j;
    return bits;
}

// ---------------------------------------------------------------------------------------------
// vdouble<N>: doubles, N = 1 (scalar) and 8 (AVX-512F), for the few double-precision loops. The
// same rule as vfloat: every operation rounds like its scalar counterpart.
template <int N>
struct vdouble;
template <int N>
struct vdbool;

template <>
struct vdbool<1> {
    bool m = false;
    vdbool() = default;
    explicit vdbool(bool b) : m(b) {}
    uint32_t Bits() const { return m ? 1u : 0u; }
};

template <>
struct vdouble<1> {
    static constexpr int kWidth = 1;
    double v = 0;
    vdouble() = default;
    explicit vdouble(double s) : v(s) {}
    // Lane j holds j.
    static vdouble Iota() { return vdouble(0.0); }
    friend vdouble operator+(vdouble a, vdouble b) { return vdouble(a.v + b.v); }
    friend vdouble operator-(vdouble a, vdouble b) { return vdouble(a.v - b.v); }
    friend vdouble operator*(vdouble a, vdouble b) { return vdouble(a.v * b.v); }
    friend vdbool<1> operator<=(vdouble a, vdouble b) { return vdbool<1>(a.v <= b.v); }
    friend vdbool<1> operator>=(vdouble a, vdouble b) { return vdbool<1>(a.v >= b.v); }
};

inline vdouble<1> Select(vdbool<1> m, vdouble<1> a, vdouble<1> b) { return m.m ? a : b; }
inline vdouble<1> Min(vdouble<1> a, vdouble<1> b) { return vdouble<1>(b.v < a.v ? b.v : a.v); }
// Each lane rounded to a float.
inline vfloat<1> ToFloat(vdouble<1> a) { return vfloat<1>(float(a.v)); }
// Lanes holding integers in [0, 2^31), stored as uint32_t.
inline void StoreU32(uint32_t* p, vdouble<1> a) { *p = uint32_t(a.v); }

#if defined(SPHOCC_SIMD_HAS_DOUBLE8)
template <>
struct vdbool<8> {
    __mmask8 m = 0;
    vdbool() = default;
    explicit vdbool(__mmask8 x) : m(x) {}
    uint32_t Bits() const { return uint32_t(m); }
};

template <>
struct vdouble<8> {
    static constexpr int kWidth = 8;
    __m512d v = _mm512_setzero_pd();
    vdouble() = default;
    explicit vdouble(__m512d x) : v(x) {}
    explicit vdouble(double s) : v(_mm512_set1_pd(s)) {}
    static vdouble Iota() { return vdouble(_mm512_setr_pd(0, 1, 2, 3, 4, 5, 6, 7)); }
    friend vdouble operator+(vdouble a, vdouble b) { return vdouble(_mm512_add_pd(a.v, b.v)); }
    friend vdouble operator-(vdouble a, vdouble b) { return vdouble(_mm512_sub_pd(a.v, b.v)); }
    friend vdouble operator*(vdouble a, vdouble b) { return vdouble(_mm512_mul_pd(a.v, b.v)); }
    friend vdbool<8> operator<=(vdouble a, vdouble b) {
        return vdbool<8>(_mm512_cmp_pd_mask(a.v, b.v, _CMP_LE_OQ));
    }
    friend vdbool<8> operator>=(vdouble a, vdouble b) {
        return vdbool<8>(_mm512_cmp_pd_mask(a.v, b.v, _CMP_GE_OQ));
    }
};

inline vdouble<8> Select(vdbool<8> m, vdouble<8> a, vdouble<8> b) {
    return vdouble<8>(_mm512_mask_blend_pd(m.m, b.v, a.v));
}
inline vdouble<8> Min(vdouble<8> a, vdouble<8> b) {
    return vdouble<8>(_mm512_maskz_min_pd(0xff, b.v, a.v));
}
inline vfloat<8> ToFloat(vdouble<8> a) { return vfloat<8>(_mm512_maskz_cvtpd_ps(0xff, a.v)); }
inline void StoreU32(uint32_t* p, vdouble<8> a) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), _mm512_maskz_cvtpd_epi32(0xff, a.v));
}
#endif

}  // namespace SPHOCC_ISA_NAMESPACE
}  // namespace sphocc
