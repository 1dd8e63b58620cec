# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The README's command-line tour runs as written (after the quick start, from the checkout's
# root): readme_tour.py takes the commands from README.md, runs them against the built sphocc in a
# temporary directory with a copy of data/, and checks their exit status and output files.
if(NOT Python3_Interpreter_FOUND)
    return()  # only with SPHOCC_ALLOW_TEST_SKIPS (tests/CMakeLists.txt)
endif()
add_test(NAME e2e_readme_tour
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/readme_tour.py
                 $<TARGET_FILE:sphocc> ${PROJECT_SOURCE_DIR}/README.md
                 ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(e2e_readme_tour PROPERTIES TIMEOUT 300 LABELS "e2e")
