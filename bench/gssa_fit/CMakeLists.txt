# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The GSSA fit (paper 3.3.5): Monte-Carlo table of P(1, r/R, d/R) against the estimators and fits.
add_executable(gssa_fit_bench gssa_fit_bench.cpp)
target_link_libraries(gssa_fit_bench PRIVATE sphocc_spheres TBB::tbb)
