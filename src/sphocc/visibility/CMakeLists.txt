# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The sphere-occluder Visibility back-end and the factory that picks exact / spheres / hybrid
# (paper sections 2 and 4).
sphocc_module(visibility
    SOURCES visibility_factory.cpp sphere_visibility.cpp sphere_cache.cpp self_visibility.cpp
            self_visibility_kernels.cpp supporting_planes.cpp triangle_occluder.cpp
            triangle_occluder_kernels.cpp
    HEADERS visibility_factory.h sphere_visibility.h sphere_cache.h self_visibility.h
            supporting_planes.h triangle_occluder.h
    DEPS sphocc_core sphocc_math sphocc_mesh sphocc_exact sphocc_render sphocc_occlusion sphocc_spheres
         sphocc_scene sphocc_simd
    PRIVATE_DEPS nlohmann_json::nlohmann_json TBB::tbb)
# The self-visibility map's and the small meshes' query loops, compiled once per instruction
# set (cmake/SphoccIsa.cmake).
sphocc_isa_kernels(sphocc_visibility
    SOURCES self_visibility_kernels.cpp triangle_occluder_kernels.cpp
    CLASSES SelfVisibilityMap TriangleOccluder SegmentBoxFilter
    DEPS sphocc_core sphocc_math sphocc_mesh sphocc_exact sphocc_render sphocc_occlusion
         sphocc_spheres sphocc_scene sphocc_simd TBB::tbb)
