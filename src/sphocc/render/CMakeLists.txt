# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The renderer: VPL integrator, reference path tracer, exact Visibility back-end, and the preview
# of a mesh and its sphere set.
sphocc_module(render
    SOURCES render_scene.cpp exact_visibility.cpp photons.cpp render.cpp path_tracer.cpp
            region_compare.cpp preview.cpp punctual_light.cpp
    HEADERS render.h visibility.h render_scene.h exact_visibility.h photons.h path_tracer.h tiles.h
            region_compare.h preview.h punctual_light.h
    DEPS sphocc_core sphocc_math sphocc_mesh sphocc_exact sphocc_image sphocc_scene sphocc_simd
         TBB::tbb)
