# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Tests mirror src/sphocc/: tests/<module>/<file>_test.cpp; tests/e2e runs the CLI, tests/examples
# builds examples/ against the installed package, tests/architecture checks layering and docs,
# tests/sanitizer checks the sanitizer set-up (sanitizer builds only).
# A test that cannot run here fails unless skips are allowed (tests/skip_or_fail.h).
if(SPHOCC_ALLOW_TEST_SKIPS)
    add_compile_definitions(SPHOCC_ALLOW_TEST_SKIPS)
endif()
# The Python-driven tests (tests/architecture, tests/python, e2e paths, readme_tour, reproduce,
# suite) need python3: without it configuring fails, or with skips allowed those folders are left out.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(NOT Python3_Interpreter_FOUND)
    if(SPHOCC_ALLOW_TEST_SKIPS)
        message(WARNING "no Python 3 interpreter: the Python-driven tests are left out")
    else()
        message(FATAL_ERROR "no Python 3 interpreter for the Python-driven tests (tests/architecture, "
                            "e2e paths, readme_tour, reproduce, suite); "
                            "-DSPHOCC_ALLOW_TEST_SKIPS=ON leaves them out")
    endif()
endif()
foreach(dir core math simd mesh exact delaunay spheres occlusion image scene render visibility e2e
            examples python architecture sanitizer)
    add_subdirectory(${dir})
endforeach()
