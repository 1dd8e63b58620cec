# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# examples/kubernetes without a cluster: the Indexed Job's and the assemble Job's commands run as
# their pods would (JOB_COMPLETION_INDEX set, the volume mapped to a folder), and the image must
# equal the single-process render. Needs Python's yaml module (python3-yaml).
if(NOT Python3_Interpreter_FOUND)
    return()  # only with SPHOCC_ALLOW_TEST_SKIPS (tests/CMakeLists.txt)
endif()
add_test(NAME kubernetes_jobs
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/k8s_jobs_test.py
            $<TARGET_FILE:sphocc> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/e2e-kubernetes)
set_tests_properties(kubernetes_jobs PROPERTIES LABELS e2e TIMEOUT 300)
