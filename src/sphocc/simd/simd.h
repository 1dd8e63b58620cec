// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// A thin width-generic SIMD layer: vfloat<N>/vbool<N> for N = 1 (scalar), 8 (AVX2) and 16
// (AVX-512).
#pragma once

// Which widths exist follows the target flags (-march=native by default). kNativeWidth is the
// widest of them, or 1 when SPHOCC_SIMD_SCALAR is defined (CMake option SPHOCC_SIMD_SCALAR), so a
// scalar build of every kernel can be forced and compared with the wide one.
//
// Every operation is lane-wise and rounds exactly like its scalar counterpart (Fma is a fused
// multiply-add at every width, including N = 1 through std::fma), so a kernel written once over
// vfloat<N> gives bit-identical results for every N.

#include <bit>
#include <cmath>
#include <cstdint>

// GCC 12 warns "may be used uninitialized" about the _mm*_undefined_*() placeholders inside
// several AVX-512 intrinsics once they are inlined and folded; the warning is spurious (the
// placeholder lanes are never read). Suppressed for the intrinsic headers' lines only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
#include <immintrin.h>
#endif
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace sphocc {

#if defined(__AVX512F__)
#define SPHOCC_SIMD_HAS16 1
#endif
#if defined(__AVX2__) && defined(__FMA__)
#define SPHOCC_SIMD_HAS8 1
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

}  // namespace sphocc
