# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
sphocc_test(simd_test SOURCES simd_test.cpp DEPS sphocc_simd sphocc_math)
sphocc_test(simd_bits_test SOURCES bits_test.cpp DEPS sphocc_simd sphocc_math)
sphocc_isa_test(simd_test SOURCES simd_test.cpp DEPS sphocc_math)
