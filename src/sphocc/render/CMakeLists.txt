# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The renderer: VPL integrator, reference path tracer, exact Visibility back-end, and the preview
# of a mesh and its sphere set.
sphocc_module(render
    SOURCES render_scene.cpp exact_visibility.cpp photons.cpp render.cpp render_kernels.cpp
            path_tracer.cpp region_compare.cpp preview.cpp punctual_light.cpp
    HEADERS render.h visibility.h render_scene.h exact_visibility.h photons.h path_tracer.h tiles.h
            region_compare.h preview.h punctual_light.h
    INTERNAL_HEADERS render_kernels.h
    DEPS sphocc_core sphocc_math sphocc_mesh sphocc_exact sphocc_image sphocc_scene sphocc_simd
         TBB::tbb)
# The renderer's SIMD loops, compiled once per instruction set (cmake/SphoccIsa.cmake).
sphocc_isa_kernels(sphocc_render
    SOURCES render_kernels.cpp
    CLASSES RenderKernels EmitterPattern
    DEPS sphocc_core sphocc_math sphocc_mesh sphocc_exact sphocc_image sphocc_scene sphocc_simd
         TBB::tbb)
