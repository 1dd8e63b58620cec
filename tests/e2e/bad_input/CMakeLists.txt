# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The bad-input corpus (tests/corpus/) through the sphocc CLI: exit codes, messages, no leftovers.
sphocc_test(bad_input_test SOURCES bad_input_test.cpp
    DEPS sphocc_image nlohmann_json::nlohmann_json)
if(TARGET bad_input_test)
    target_compile_definitions(bad_input_test PRIVATE SPHOCC_EXE="$<TARGET_FILE:sphocc>")
    add_dependencies(bad_input_test sphocc)
endif()
