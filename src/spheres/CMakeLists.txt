# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Sphere-set generation (paper section 3): estimators, merging, filters, files, line measurement.
set(spheres_sources estimators.cpp merge_tree.cpp mesh_prep.cpp sphere_file.cpp gssa.cpp)
set(spheres_deps sphocc_core sphocc_math sphocc_mesh sphocc_exact nlohmann_json::nlohmann_json)
if(TARGET sphocc_delaunay)
    list(APPEND spheres_sources generate.cpp)
    list(APPEND spheres_deps sphocc_delaunay)
endif()
sphocc_module(spheres
    SOURCES ${spheres_sources}
    HEADERS estimators.h merge_tree.h mesh_prep.h sphere_file.h gssa.h sphere_set.h
    DEPS ${spheres_deps})
