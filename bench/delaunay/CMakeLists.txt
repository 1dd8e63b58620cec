# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Delaunay speed and memory; compared with CGAL's Delaunay_triangulation_3 when CGAL is installed
# (benchmark only: the library never uses CGAL).
add_executable(delaunay_bench delaunay_bench.cpp)
target_link_libraries(delaunay_bench PRIVATE sphocc_delaunay sphocc_mesh sphocc_core)
target_compile_definitions(delaunay_bench PRIVATE SPHOCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
find_package(CGAL QUIET)
if(CGAL_FOUND)
    target_link_libraries(delaunay_bench PRIVATE CGAL::CGAL)
    target_compile_definitions(delaunay_bench PRIVATE SPHOCC_HAVE_CGAL=1)
    message(STATUS "delaunay_bench: comparing against CGAL ${CGAL_VERSION}")
else()
    message(STATUS "delaunay_bench: CGAL not found, no comparison")
endif()
