# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Reading and writing files: exact contents, limits, and the errors for bad paths.
sphocc_test(file_test SOURCES file_test.cpp DEPS sphocc_core)
