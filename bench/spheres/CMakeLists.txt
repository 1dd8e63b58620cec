# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Sphere-set generation on the real meshes: stage times, GSSA ratio and Jaccard per count.
# The GSSA fit (paper 3.3.5): Monte-Carlo table of P(1, r/R, d/R) and closed-form fits.
if(TARGET sphocc_delaunay)
    add_executable(spheres_bench spheres_bench.cpp)
    target_link_libraries(spheres_bench PRIVATE sphocc_spheres sphocc_mesh TBB::tbb)
    target_compile_definitions(spheres_bench PRIVATE SPHOCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/gssa_fit_bench.cpp)
    add_executable(gssa_fit_bench gssa_fit_bench.cpp)
    target_link_libraries(gssa_fit_bench PRIVATE sphocc_spheres TBB::tbb)
endif()
