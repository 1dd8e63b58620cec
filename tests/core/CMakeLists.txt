# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Reading and writing files (exact contents, limits, errors for bad paths, special files,
# symlinks, aliasing); strict JSON reading and excerpts of input in messages; buffers that own
# their cache lines; the log sink; the content hash's word-wise stream.
sphocc_test(file_test SOURCES file_test.cpp DEPS sphocc_core)
sphocc_test(cache_line_test SOURCES cache_line_test.cpp DEPS sphocc_core)
sphocc_test(json_strict_test SOURCES json_strict_test.cpp DEPS sphocc_core)
sphocc_test(log_test SOURCES log_test.cpp DEPS sphocc_core)
sphocc_test(hash_test SOURCES hash_test.cpp DEPS sphocc_core)
