# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The renderer: VPL integrator, reference path tracer, exact Visibility back-end.
sphocc_module(render
    SOURCES render_scene.cpp exact_visibility.cpp photons.cpp render.cpp path_tracer.cpp
            cornell_scene.cpp region_compare.cpp
    HEADERS render.h visibility.h render_scene.h photons.h path_tracer.h tiles.h cornell_scene.h
            region_compare.h
    DEPS sphocc_core sphocc_math sphocc_mesh sphocc_exact sphocc_image sphocc_scene sphocc_simd
         TBB::tbb)
