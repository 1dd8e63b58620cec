# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Tests mirror src/: tests/<module>/<file>_test.cpp; tests/e2e runs the CLI.
foreach(dir core math simd mesh exact delaunay spheres occlusion image scene render visibility cli e2e examples)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
        add_subdirectory(${dir})
    endif()
endforeach()
