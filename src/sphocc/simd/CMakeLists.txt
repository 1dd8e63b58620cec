# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The width-generic SIMD layer (headers) and the run-time choice of the instruction set (isa.cpp).
# SPHOCC_SIMD_SCALAR forces kNativeWidth = 1 (and no dispatch).
option(SPHOCC_SIMD_SCALAR "Build every SIMD kernel at width 1 (scalar)" OFF)
sphocc_module(simd SOURCES isa.cpp HEADERS dispatch.h isa.h simd.h bits.h DEPS sphocc_core)
if(SPHOCC_ISA_DEFINITIONS)
    target_compile_definitions(sphocc_simd PRIVATE ${SPHOCC_ISA_DEFINITIONS})
endif()
if(SPHOCC_SIMD_SCALAR)
    target_compile_definitions(sphocc_simd PUBLIC SPHOCC_SIMD_SCALAR=1)
endif()
