# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Sphere-set generation (paper section 3): estimators, merging, filters, files, line measurement.
sphocc_module(spheres
    SOURCES estimators.cpp merge_tree.cpp mesh_prep.cpp sphere_file.cpp gssa.cpp generate.cpp refine.cpp
    HEADERS estimators.h merge_tree.h mesh_prep.h sphere_file.h gssa.h generate.h refine.h
    INTERNAL_HEADERS merge_search.h
    DEPS sphocc_core sphocc_math sphocc_mesh sphocc_exact sphocc_delaunay
         nlohmann_json::nlohmann_json)
# The merge search's leaf scan (merge_tree.cpp) is a plain loop with a square root that the
# compiler vectorises only when sqrt need not set errno; the values are the same either way
# (the square root is correctly rounded), no other result of the file depends on errno.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    set_source_files_properties(merge_tree.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
endif()
