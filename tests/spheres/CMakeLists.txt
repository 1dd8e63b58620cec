# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
sphocc_test(spheres_estimators_test SOURCES estimators_test.cpp DEPS sphocc_spheres)
sphocc_test(spheres_merge_tree_test SOURCES merge_tree_test.cpp DEPS sphocc_spheres)
sphocc_test(spheres_sphere_file_test SOURCES sphere_file_test.cpp DEPS sphocc_spheres)
sphocc_test(spheres_mesh_prep_test SOURCES mesh_prep_test.cpp DEPS sphocc_spheres)
sphocc_test(spheres_gssa_test SOURCES gssa_test.cpp DEPS sphocc_spheres)
if(TARGET sphocc_delaunay)
    sphocc_test(spheres_generate_test SOURCES generate_test.cpp DEPS sphocc_spheres)
    sphocc_test(spheres_refine_test SOURCES refine_test.cpp DEPS sphocc_spheres)
    sphocc_test(spheres_merge_equality_test SOURCES merge_equality_test.cpp DEPS sphocc_spheres)
    sphocc_test(spheres_components_test SOURCES components_test.cpp DEPS sphocc_spheres)
    sphocc_test(spheres_adaptive_sampling_test SOURCES adaptive_sampling_test.cpp
                DEPS sphocc_spheres)
endif()
