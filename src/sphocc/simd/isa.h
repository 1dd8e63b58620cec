// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The instruction sets the SIMD kernels are built for, the one chosen at run time, and the
// namespace that keeps each instruction set's inline code apart (docs/api.md, "Instruction sets").
#pragma once

#include <string>

// Every inline function and template of the SIMD layer (and of the kernel headers built on it)
// lives in the inline namespace sphocc::SPHOCC_ISA_NAMESPACE, named after the instruction set
// the including translation unit is compiled for. The kernels are compiled once per instruction
// set (SPHOCC_ISA_LEVEL: 2, 1, 0 for AVX-512, AVX2, baseline), so without it the linker would
// merge, say, the AVX-512 and the baseline copies of an inline function into one, and a CPU without
// AVX-512 could run the AVX-512 copy.
#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512BW__) && \
    defined(__AVX512VL__) && defined(__AVX2__) && defined(__FMA__)
#define SPHOCC_ISA_NAMESPACE isa_avx512
#define SPHOCC_ISA_LEVEL 2
#elif defined(__AVX2__) && defined(__FMA__)
#define SPHOCC_ISA_NAMESPACE isa_avx2
#define SPHOCC_ISA_LEVEL 1
#else
#define SPHOCC_ISA_NAMESPACE isa_scalar
#define SPHOCC_ISA_LEVEL 0
#endif

namespace sphocc {

// The kernels' instruction sets, lowest first: Scalar (the baseline, x86-64-v2: width 1), Avx2
// (AVX2 + FMA, x86-64-v3: width 8), Avx512 (AVX-512 F/DQ/BW/VL, x86-64-v4: width 16). Every level
// gives the same answers and images bit for bit.
enum class Isa { Scalar = 0, Avx2 = 1, Avx512 = 2 };

// The level the kernels run at in this process: the highest that the CPU supports and the build
// holds, lowered by the environment variable SPHOCC_ISA (avx512, avx2 or scalar; a level above
// the CPU's is clamped with a warning, any other value is ignored with a warning). Chosen on the
// first call, then fixed.
Isa ActiveIsa();
// "avx512", "avx2" or "scalar".
const char* IsaName(Isa isa);
// The highest level this build holds kernels for and this CPU supports.
Isa BestIsa();
// Empty when SPHOCC_ISA is unset or names a level; else a one-line message saying what is wrong
// with its value (front ends report it as an error before running anything).
std::string IsaSettingError();

}  // namespace sphocc
