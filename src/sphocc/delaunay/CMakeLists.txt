# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
sphocc_module(delaunay
    SOURCES delaunay.cpp delaunay_insert.cpp delaunay_parallel.cpp delaunay_canonical.cpp
            predicates.cpp spatial_sort.cpp
    HEADERS delaunay.h predicates.h spatial_sort.h
    INTERNAL_HEADERS delaunay_builder.h delaunay_internal.h huge_pages.h parallel.h
                     predicates_filter.h
    DEPS sphocc_core sphocc_math)
# The predicate filters' error bounds assume every operation is rounded separately
# (predicates.h): no FMA contraction in this module.
target_compile_options(sphocc_delaunay PRIVATE -ffp-contract=off)
