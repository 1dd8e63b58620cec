# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# examples/slurm run for real: a single-node Slurm (slurmctld, slurmd, munged from a temporary
# folder) renders 4 tiles as an array job and assembles them; the image must equal the
# single-process render. Needs root, slurm-wlm, munge (scripts/install-deps.sh) and Python (for
# free ports and the stats check).
if(NOT Python3_Interpreter_FOUND)
    return()  # only with SPHOCC_ALLOW_TEST_SKIPS (tests/CMakeLists.txt)
endif()
add_test(NAME slurm_tiles
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:sphocc> ${PROJECT_SOURCE_DIR}
            ${PROJECT_BINARY_DIR}/e2e-slurm)
set_tests_properties(slurm_tiles PROPERTIES LABELS slow TIMEOUT 300 RUN_SERIAL TRUE)
