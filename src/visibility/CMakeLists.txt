# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The sphere-occluder Visibility back-end and the factory that picks exact / spheres / hybrid
# (issue 4; paper sections 2 and 4).
sphocc_module(visibility
    SOURCES visibility_factory.cpp
    HEADERS visibility_factory.h
    DEPS sphocc_core sphocc_math sphocc_render sphocc_occlusion sphocc_spheres sphocc_scene)
