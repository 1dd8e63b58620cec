# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The reproduce harness (bench/reproduce/reproduce.py): its self-test checks the harness's own
# logic (crossover interpolation, the torus knot it writes for the mesh commands, scene placement,
# parsing of the tools' JSON) in about a second, without sphocc or matplotlib. The full smoke test,
# `reproduce.py --quick`, takes minutes and runs from CI instead (docs/results.md).
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
    add_test(NAME e2e_reproduce_self_test
             COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/reproduce/reproduce.py
                     --self-test)
    set_tests_properties(e2e_reproduce_self_test PROPERTIES TIMEOUT 60 LABELS "e2e;reproduce")
else()
    if(SPHOCC_ALLOW_TEST_SKIPS)
        message(WARNING "tests/e2e/reproduce: no Python 3 interpreter; reproduce self-test skipped")
    else()
        message(FATAL_ERROR "tests/e2e/reproduce: no Python 3 interpreter for the reproduce "
                            "self-test (-DSPHOCC_ALLOW_TEST_SKIPS=ON leaves it out)")
    endif()
endif()
