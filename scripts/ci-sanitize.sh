#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Configures, builds and runs the whole test suite under AddressSanitizer + UndefinedBehavior-
# Sanitizer (CMake preset "asan", build-asan/). Any sanitizer report fails the test it occurs in.
# Usage: scripts/ci-sanitize.sh [extra ctest arguments, e.g. -R bad_input]
# Environment: SPHOCC_ASAN_JOBS (build and test parallelism, default 2).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here"
jobs="${SPHOCC_ASAN_JOBS:-2}"
start=$(date +%s)
cmake --preset asan
cmake --build --preset asan -- -j"$jobs"
built=$(date +%s)
# The test preset sets ASAN_OPTIONS, LSAN_OPTIONS (scripts/lsan-suppressions.txt) and UBSAN_OPTIONS;
# ctest passes them to every test and to the sphocc processes the e2e tests start.
ctest --preset asan --no-tests=error -j"$jobs" "$@"
end=$(date +%s)
echo "ci-sanitize: build $((built - start)) s, tests $((end - built)) s, total $((end - start)) s"
