// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Run-time choice of the kernels' instruction set (isa.h).
#include <cstdlib>
#include <cstring>
#include <optional>

#include <sphocc/core/log.h>
#include <sphocc/simd/isa.h>

namespace sphocc {

namespace {

// The highest level built: every level up to it when the kernels are dispatched, else the one
// level the whole build is compiled for.
Isa BuiltIsa() {
#if defined(SPHOCC_DISPATCH_AVX512)
    return Isa::Avx512;
#elif defined(SPHOCC_DISPATCH_AVX2)
    return Isa::Avx2;
#elif defined(SPHOCC_SIMD_SCALAR)
    return Isa::Scalar;
#else
    return Isa(SPHOCC_ISA_LEVEL);
#endif
}

bool CpuSupports(Isa isa) {
#if defined(__x86_64__) && defined(__GNUC__)
    __builtin_cpu_init();
    switch (isa) {
        case Isa::Avx512:
            return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                   __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
                   CpuSupports(Isa::Avx2);
        case Isa::Avx2:
            return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
                   __builtin_cpu_supports("bmi2");
        case Isa::Scalar:
            return true;
    }
    return false;
#else
    return isa == Isa::Scalar;
#endif
}

std::optional<Isa> ParseIsa(const char* s) {
    for (Isa isa : {Isa::Avx512, Isa::Avx2, Isa::Scalar}) {
        if (std::strcmp(s, IsaName(isa)) == 0) return isa;
    }
    return std::nullopt;
}

Isa ChooseIsa() {
    Isa best = BestIsa();
    const char* env = std::getenv("SPHOCC_ISA");
    if (!env || !*env) return best;
    const std::optional<Isa> asked = ParseIsa(env);
    if (!asked) {
        LogWarning("%s; using %s", IsaSettingError().c_str(), IsaName(best));
        return best;
    }
    if (int(*asked) > int(best)) {
        LogWarning("SPHOCC_ISA=%s: %s; using %s", env,
                   int(*asked) > int(BuiltIsa()) ? "this build has no such kernels"
                                                 : "this CPU does not support it",
                   IsaName(best));
        return best;
    }
    return *asked;
}

}  // namespace

const char* IsaName(Isa isa) {
    switch (isa) {
        case Isa::Avx512:
            return "avx512";
        case Isa::Avx2:
            return "avx2";
        case Isa::Scalar:
            return "scalar";
    }
    return "scalar";
}

Isa BestIsa() {
    for (Isa isa = BuiltIsa(); isa != Isa::Scalar; isa = Isa(int(isa) - 1)) {
        if (CpuSupports(isa)) return isa;
    }
    return Isa::Scalar;
}

std::string IsaSettingError() {
    const char* env = std::getenv("SPHOCC_ISA");
    if (!env || !*env || ParseIsa(env)) return {};
    return std::string("SPHOCC_ISA=") + env + ": expected avx512, avx2 or scalar";
}

Isa ActiveIsa() {
    static const Isa active = ChooseIsa();
    return active;
}

}  // namespace sphocc
