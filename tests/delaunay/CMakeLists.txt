# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
sphocc_test(delaunay_test SOURCES delaunay_test.cpp DEPS sphocc_delaunay)
sphocc_test(predicates_test SOURCES predicates_test.cpp spatial_sort_test.cpp DEPS sphocc_delaunay)
sphocc_test(delaunay_parallel_test SOURCES delaunay_parallel_test.cpp DEPS sphocc_delaunay)
