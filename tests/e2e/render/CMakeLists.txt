# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# sphocc render / compare / demo end to end: images and stats written, metrics printed, exit codes.
sphocc_test(render_cli_test SOURCES render_cli_test.cpp
    DEPS sphocc_image nlohmann_json::nlohmann_json)
if(TARGET render_cli_test)
    target_compile_definitions(render_cli_test PRIVATE SPHOCC_EXE="$<TARGET_FILE:sphocc>")
    add_dependencies(render_cli_test sphocc)
endif()
