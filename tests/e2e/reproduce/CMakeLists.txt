# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The reproduce harness (bench/reproduce/reproduce.py): its self-test checks the harness's own
# logic (crossover interpolation, the torus knot it writes for the mesh commands, scene placement,
# parsing of the tools' JSON) in about a second, without sphocc or matplotlib. The full smoke test,
# `reproduce.py --quick`, takes minutes and runs from CI instead (docs/results.md).
if(NOT Python3_Interpreter_FOUND)
    return()  # only with SPHOCC_ALLOW_TEST_SKIPS (tests/CMakeLists.txt)
endif()
add_test(NAME e2e_reproduce_self_test
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/reproduce/reproduce.py
                 --self-test)
set_tests_properties(e2e_reproduce_self_test PROPERTIES TIMEOUT 60 LABELS "e2e;reproduce")
