# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Checks of the source tree itself (python3, standard library only): the module layering against
# the CMake declarations and docs/architecture.md, and every path and link the docs and comments
# name, and the flags docs/cli.md documents. Each also has a self-test that plants faults in a
# temporary copy (or a flagless docs/cli.md) and expects them found.
if(NOT Python3_Interpreter_FOUND)
    return()  # only with SPHOCC_ALLOW_TEST_SKIPS (tests/CMakeLists.txt)
endif()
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

# Every flag each command's --help prints is documented in docs/cli.md (check_cli_docs.py); the
# second test runs it on a cli.md with every command's heading but no flags and expects failure.
add_test(NAME architecture_cli_docs
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_cli_docs.py
            --root ${PROJECT_SOURCE_DIR} --sphocc $<TARGET_FILE:sphocc>)
set(flagless ${CMAKE_CURRENT_BINARY_DIR}/flagless)
file(WRITE ${flagless}/docs/cli.md "# sphocc\n")
foreach(cmd demo render compare spheres gssa view)
    file(APPEND ${flagless}/docs/cli.md "## sphocc ${cmd}\n\nNo flags here.\n\n")
endforeach()
add_test(NAME architecture_cli_docs_can_fail
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_cli_docs.py
            --root ${flagless} --sphocc $<TARGET_FILE:sphocc>)
set_tests_properties(architecture_cli_docs architecture_cli_docs_can_fail
                     PROPERTIES LABELS "smoke" TIMEOUT 120)
set_tests_properties(architecture_cli_docs_can_fail PROPERTIES WILL_FAIL TRUE)
