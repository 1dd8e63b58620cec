# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# End-to-end tests of the sphocc executable, one sub-folder per area (each with its own
# CMakeLists.txt), listed by name so that a deleted folder is a configure error, never a silently
# smaller suite. They find the binary as $<TARGET_FILE:sphocc>.
foreach(d bad_input hardening paths readme_tour render reproduce robustness signals spheres suite)
    add_subdirectory(${d})
endforeach()
