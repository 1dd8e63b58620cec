# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Occluder query throughput (Linear vs Tree over 10..5000 spheres) against Embree shadow rays on
# the same scene, and the bare kernel's sphere tests per second (docs/occlusion.md).
find_package(Threads REQUIRED)
add_executable(occlusion_bench occlusion_bench.cpp)
target_link_libraries(occlusion_bench PRIVATE sphocc_occlusion sphocc_exact sphocc_mesh sphocc_core
                                              Threads::Threads)
