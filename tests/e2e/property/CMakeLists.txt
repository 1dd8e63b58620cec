# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The property test over the whole CLI (cli_property.py, docs/robustness.md): seeded draws of
# every command with good and hostile inputs, outputs, limits and signals; every draw must end by
# itself with 0, 1 or 2 (or die by the signal sent), print one error line on failure, and leave
# no temporary and no partial output. Fewer draws and a longer bound in a sanitizer build.
if(NOT Python3_Interpreter_FOUND)
    return()  # only with SPHOCC_ALLOW_TEST_SKIPS (tests/CMakeLists.txt)
endif()
if(SPHOCC_SANITIZE)
    set(cases 36)
    set(bound 240)
else()
    set(cases 120)
    set(bound 60)
endif()
add_test(NAME e2e_cli_property
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_property.py
            $<TARGET_FILE:sphocc> ${PROJECT_SOURCE_DIR}/data ${PROJECT_BINARY_DIR}/e2e-property
            --cases ${cases} --seed 1 --timeout ${bound})
set_tests_properties(e2e_cli_property PROPERTIES LABELS e2e TIMEOUT 1200)
