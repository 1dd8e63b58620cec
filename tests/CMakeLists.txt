# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Tests mirror src/sphocc/: tests/<module>/<file>_test.cpp; tests/e2e runs the CLI, tests/examples
# builds examples/ against the installed package, tests/architecture checks layering and docs.
foreach(dir core math simd mesh exact delaunay spheres occlusion image scene render visibility e2e
            examples architecture)
    add_subdirectory(${dir})
endforeach()
