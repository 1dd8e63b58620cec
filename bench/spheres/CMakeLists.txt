# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Sphere-set generation on the real meshes: stage times, GSSA ratio and Jaccard per count.
if(TARGET sphocc_delaunay)
    add_executable(spheres_bench spheres_bench.cpp)
    target_link_libraries(spheres_bench PRIVATE sphocc_spheres sphocc_mesh TBB::tbb)
    target_compile_definitions(spheres_bench PRIVATE SPHOCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
