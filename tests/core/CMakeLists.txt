# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Reading and writing files (exact contents, limits, errors for bad paths); buffers that own
# their cache lines.
sphocc_test(file_test SOURCES file_test.cpp DEPS sphocc_core)
sphocc_test(cache_line_test SOURCES cache_line_test.cpp DEPS sphocc_core)
