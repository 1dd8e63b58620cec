# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
sphocc_test(occluder_set_test SOURCES occluder_set_test.cpp DEPS sphocc_occlusion)
sphocc_test(blocking_rule_test SOURCES blocking_rule_test.cpp DEPS sphocc_occlusion)
sphocc_test(kernels_test SOURCES kernels_test.cpp DEPS sphocc_occlusion)
sphocc_test(occluder_query_test SOURCES occluder_query_test.cpp DEPS sphocc_occlusion)
sphocc_test(tile_cull_test SOURCES tile_cull_test.cpp DEPS sphocc_occlusion)
# The kernel templates compiled for AVX2 and AVX-512 (widths 8 and 16).
sphocc_isa_test(kernels_test SOURCES kernels_test.cpp DEPS sphocc_occlusion)
# The same tests with the kernels forced to each lower instruction set (SPHOCC_ISA, isa.h): the
# answers must equal the reference's at every level (the plain runs above use the CPU's best).
if(SPHOCC_DISPATCH)
    foreach(isa avx2 scalar)
        foreach(t kernels_test occluder_query_test tile_cull_test)
            add_test(NAME ${t}_isa_${isa} COMMAND ${t})
            set_tests_properties(${t}_isa_${isa} PROPERTIES ENVIRONMENT SPHOCC_ISA=${isa}
                                 LABELS smoke)
        endforeach()
    endforeach()
endif()
