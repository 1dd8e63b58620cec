# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# End-to-end tests of the sphocc executable, one sub-folder per area (each with its own
# CMakeLists.txt), listed by name so that a deleted folder is a configure error, never a silently
# smaller suite. They find the binary as $<TARGET_FILE:sphocc>. Their wall-clock limits are
# multiplied by SPHOCC_TEST_TIMEOUT_SCALE (cli_runner.h): 4 in a sanitizer build, which runs
# several times slower.
if(SPHOCC_SANITIZE)
    add_compile_definitions(SPHOCC_TEST_TIMEOUT_SCALE=4)
endif()
foreach(d bad_input gltf hardening isa kubernetes paths property readme_tour render reproduce
        robustness signals slurm spheres suite tiles)
    add_subdirectory(${d})
endforeach()
