# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# One folder per pipeline stage under src/sphocc/, each its own library target (see
# docs/architecture.md). Order matters: a module comes after the modules it depends on.
foreach(module core simd math mesh exact delaunay spheres occlusion api image scene render visibility cli)
    add_subdirectory(sphocc/${module})
endforeach()
