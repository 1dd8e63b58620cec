// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// A test that cannot run in this build or on this machine. ctest counts a skipped test as passed,
// so a skip could hide a missing command or a broken setup: it is a failure unless the build
// allows skips (cmake -DSPHOCC_ALLOW_TEST_SKIPS=ON, docs/robustness.md). Use it as a statement
// with a reason streamed after it, like GTEST_SKIP(): SPHOCC_SKIP_OR_FAIL() << "why";
#pragma once

#include <gtest/gtest.h>

#ifdef SPHOCC_ALLOW_TEST_SKIPS
#define SPHOCC_SKIP_OR_FAIL() GTEST_SKIP()
#else
#define SPHOCC_SKIP_OR_FAIL() \
    FAIL() << "would skip (a failure unless configured with -DSPHOCC_ALLOW_TEST_SKIPS=ON): "
#endif
