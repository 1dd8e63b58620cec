# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
sphocc_test(visibility_test
    SOURCES visibility_factory_test.cpp sphere_visibility_test.cpp sphere_cache_test.cpp
            self_visibility_test.cpp supporting_planes_test.cpp
    DEPS sphocc_visibility sphocc_render)
