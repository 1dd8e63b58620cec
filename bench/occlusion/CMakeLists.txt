# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Occluder query throughput (Linear vs Tree over 10..5000 spheres) against Embree shadow rays on
# the same scene, and the bare kernel's sphere tests per second (docs/occlusion.md).
find_package(Threads REQUIRED)
add_executable(occlusion_bench occlusion_bench.cpp)
target_link_libraries(occlusion_bench PRIVATE sphocc_occlusion sphocc_exact sphocc_mesh sphocc_core
                                              Threads::Threads)
# The queries go through the library's run-time dispatch; the bare-kernel rows call the kernel
# templates of this file's own width, so it is compiled for the highest instruction set the
# build holds (AVX-512: it needs a CPU with it).
if(SPHOCC_DISPATCH)
    target_compile_options(occlusion_bench PRIVATE ${SPHOCC_ISA_FLAGS_avx512})
endif()
