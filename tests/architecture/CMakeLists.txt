# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Checks of the source tree itself (python3, standard library only): the module layering against
# the CMake declarations and docs/architecture.md, and every path and link the docs and comments
# name. Each also has a self-test that plants faults in a temporary copy and expects them found.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(check layering docs)
    add_test(NAME architecture_${check}
        COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_${check}.py
                --root ${PROJECT_SOURCE_DIR})
    add_test(NAME architecture_${check}_self_test
        COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_${check}.py
                --root ${PROJECT_SOURCE_DIR} --self-test)
    set_tests_properties(architecture_${check} architecture_${check}_self_test
                         PROPERTIES LABELS "smoke" TIMEOUT 300)
endforeach()
