# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Interrupted renders, byte-identical outputs, stale caches and degenerate meshes through the CLI.
sphocc_test(robustness_test SOURCES robustness_test.cpp
    DEPS sphocc_image sphocc_mesh nlohmann_json::nlohmann_json)
if(TARGET robustness_test)
    target_compile_definitions(robustness_test PRIVATE SPHOCC_EXE="$<TARGET_FILE:sphocc>")
    add_dependencies(robustness_test sphocc)
endif()
