# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The sphere-occluder visibility test (paper sections 2 and 4): math, simd (and core's errors).
sphocc_module(occlusion
    SOURCES occluder_set.cpp occluder_query.cpp linear_search.cpp tree_search.cpp tile_cull.cpp
            dispatch.cpp
    HEADERS blocking_rule.h occluder_query.h occluder_set.h tile_cull.h
    INTERNAL_HEADERS hull_bound.h kernels.h query_terms.h
    DEPS sphocc_core sphocc_math sphocc_simd)
# The kernels, compiled once per instruction set (cmake/SphoccIsa.cmake).
sphocc_isa_kernels(sphocc_occlusion
    SOURCES occluder_query.cpp linear_search.cpp tree_search.cpp tile_cull.cpp
    CLASSES OccluderQuery TileCull
    DEPS sphocc_core sphocc_math sphocc_simd)
