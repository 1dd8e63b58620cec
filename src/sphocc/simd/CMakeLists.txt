# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The width-generic SIMD layer (header only). SPHOCC_SIMD_SCALAR forces kNativeWidth = 1.
option(SPHOCC_SIMD_SCALAR "Build every SIMD kernel at width 1 (scalar)" OFF)
sphocc_module(simd HEADERS simd.h bits.h)
if(SPHOCC_SIMD_SCALAR)
    target_compile_definitions(sphocc_simd INTERFACE SPHOCC_SIMD_SCALAR=1)
endif()
