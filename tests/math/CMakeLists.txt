# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
sphocc_test(math_hilbert_test SOURCES hilbert_test.cpp DEPS sphocc_math)
