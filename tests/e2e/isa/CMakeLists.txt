# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The SIMD kernels' instruction sets (src/sphocc/simd/isa.h): renders with exact and with sphere
# visibility byte-identical under SPHOCC_ISA=avx512, avx2 and scalar; `sphocc --version` names
# the level; a bad SPHOCC_ISA is a one-line usage error. And in the linked sphocc, only the
# dispatch calls AVX code (tests/examples/isa_scan.py --linked).
if(SPHOCC_DISPATCH)
    add_test(NAME e2e_isa_identical_images
        COMMAND ${CMAKE_COMMAND} -DSPHOCC=$<TARGET_FILE:sphocc> -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
                -P ${CMAKE_CURRENT_SOURCE_DIR}/isa_images.cmake)
    set_tests_properties(e2e_isa_identical_images PROPERTIES LABELS "smoke" TIMEOUT 600)
    if(Python3_Interpreter_FOUND)
        add_test(NAME e2e_isa_only_dispatch_calls_avx
            COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tests/examples/isa_scan.py --linked
                    ${CMAKE_OBJDUMP} ${CMAKE_NM} $<TARGET_FILE:sphocc>)
        set_tests_properties(e2e_isa_only_dispatch_calls_avx PROPERTIES LABELS "smoke")
    endif()
endif()
