# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# sphocc render --pixel-bounds / --tile and sphocc assemble end to end: tiles of several shapes
# assemble bit-identical to the whole render; mixed, overlapping and missing tiles are refused.
sphocc_test(tiles_cli_test SOURCES tiles_cli_test.cpp
    DEPS sphocc_image nlohmann_json::nlohmann_json)
if(TARGET tiles_cli_test)
    target_compile_definitions(tiles_cli_test PRIVATE SPHOCC_EXE="$<TARGET_FILE:sphocc>")
    add_dependencies(tiles_cli_test sphocc)
endif()
