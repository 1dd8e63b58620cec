# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Paths in a scene resolve once, relative to the scene's folder, from any working directory and
# through a symlinked folder (docs/robustness.md, "Paths in a scene").
if(NOT Python3_Interpreter_FOUND)
    return()  # only with SPHOCC_ALLOW_TEST_SKIPS (tests/CMakeLists.txt)
endif()
add_test(NAME e2e_scene_paths
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/paths_test.py $<TARGET_FILE:sphocc>)
set_tests_properties(e2e_scene_paths PROPERTIES LABELS "e2e;smoke" TIMEOUT 600)
