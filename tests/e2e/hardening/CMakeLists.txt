# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Special files, symlinks, aliased paths, integer flags and quoted input through the sphocc CLI.
sphocc_test(hardening_test SOURCES hardening_test.cpp)
if(TARGET hardening_test)
    target_compile_definitions(hardening_test PRIVATE SPHOCC_EXE="$<TARGET_FILE:sphocc>")
    add_dependencies(hardening_test sphocc)
endif()
