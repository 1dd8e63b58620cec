// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Linked into the tests compiled for one instruction set (sphocc_isa_test, cmake/SphoccIsa.cmake):
// before anything else runs, exits with 77 (ctest: skipped) when the CPU lacks that instruction
// set (SPHOCC_TEST_ISA: 1 = AVX2, 2 = AVX-512). This file is compiled for the baseline.
#include <cstdio>
#include <cstdlib>

#include <sphocc/simd/isa.h>

__attribute__((constructor(101))) static void RequireTestIsa() {
    if (int(sphocc::BestIsa()) < SPHOCC_TEST_ISA) {
        std::fprintf(stderr, "this CPU lacks the instruction set this test is compiled for\n");
        std::_Exit(77);
    }
}
