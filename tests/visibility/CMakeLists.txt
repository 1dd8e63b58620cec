# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
sphocc_test(visibility_test
    SOURCES visibility_factory_test.cpp sphere_visibility_test.cpp sphere_cache_test.cpp
            self_visibility_test.cpp supporting_planes_test.cpp
    DEPS sphocc_visibility sphocc_render)
sphocc_test(triangle_occluder_test SOURCES triangle_occluder_test.cpp
    DEPS sphocc_visibility sphocc_exact)
# The same tests with the kernels forced to each lower instruction set (SPHOCC_ISA, isa.h).
if(SPHOCC_DISPATCH)
    foreach(isa avx2 scalar)
        add_test(NAME triangle_occluder_test_isa_${isa} COMMAND triangle_occluder_test)
        set_tests_properties(triangle_occluder_test_isa_${isa} PROPERTIES
                             ENVIRONMENT SPHOCC_ISA=${isa} LABELS smoke)
    endforeach()
endif()
