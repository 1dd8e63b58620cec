// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The call from a public entry point into the kernels of the instruction set that ActiveIsa()
// chose (isa.h; docs/api.md, "Instruction sets"). For the library's own dispatching sources:
// SPHOCC_DISPATCH_AVX512 / _AVX2 are defined for them by sphocc_isa_kernels
// (cmake/SphoccIsa.cmake).
#pragma once

#include <type_traits>

#include <sphocc/simd/isa.h>
#include <sphocc/simd/simd.h>

namespace sphocc {
inline namespace SPHOCC_ISA_NAMESPACE {

// f(std::integral_constant<int, N>()) for the active instruction set's width N. A build without
// dispatch (SPHOCC_NATIVE, SPHOCC_SIMD_SCALAR) holds one width, kNativeWidth of its flags.
template <class F>
decltype(auto) AtActiveWidth(F&& f) {
#if defined(SPHOCC_DISPATCH_AVX512) || defined(SPHOCC_DISPATCH_AVX2)
    switch (ActiveIsa()) {
#if defined(SPHOCC_DISPATCH_AVX512)
        case Isa::Avx512:
            return f(std::integral_constant<int, 16>());
#endif
#if defined(SPHOCC_DISPATCH_AVX2)
        case Isa::Avx2:
            return f(std::integral_constant<int, 8>());
#endif
        default:
            break;
    }
    static_assert(kNativeWidth == 1, "the baseline compilation holds the width-1 kernels");
#endif
    return f(std::integral_constant<int, kNativeWidth>());
}

}  // namespace SPHOCC_ISA_NAMESPACE
}  // namespace sphocc
