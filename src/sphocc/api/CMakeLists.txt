# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The embedding API (docs/api.md): strided mesh views, sphere sets, batch occluder queries, GSSA.
sphocc_module(api
    SOURCES sphocc.cpp
    HEADERS sphocc.h
    DEPS sphocc_core sphocc_math
    PRIVATE_DEPS sphocc_mesh sphocc_spheres sphocc_occlusion TBB::tbb)
