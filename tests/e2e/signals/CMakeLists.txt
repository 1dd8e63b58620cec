# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Every catchable terminating signal cleans up; a file-size limit is a write error.
sphocc_test(signals_test SOURCES signals_test.cpp)
target_compile_definitions(signals_test PRIVATE SPHOCC_EXE="$<TARGET_FILE:sphocc>")
add_dependencies(signals_test sphocc)
