# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Tests mirror src/sphocc/: tests/<module>/<file>_test.cpp; tests/e2e runs the CLI, tests/examples
# builds examples/ against the installed package, tests/architecture checks layering and docs,
# tests/sanitizer checks the sanitizer set-up (sanitizer builds only).
# A test that cannot run here fails unless skips are allowed (tests/skip_or_fail.h).
if(SPHOCC_ALLOW_TEST_SKIPS)
    add_compile_definitions(SPHOCC_ALLOW_TEST_SKIPS)
endif()
foreach(dir core math simd mesh exact delaunay spheres occlusion image scene render visibility e2e
            examples architecture sanitizer)
    add_subdirectory(${dir})
endforeach()
