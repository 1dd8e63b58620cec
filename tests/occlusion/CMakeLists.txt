# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
sphocc_test(occluder_set_test SOURCES occluder_set_test.cpp DEPS sphocc_occlusion)
sphocc_test(blocking_rule_test SOURCES blocking_rule_test.cpp DEPS sphocc_occlusion)
sphocc_test(kernels_test SOURCES kernels_test.cpp DEPS sphocc_occlusion)
sphocc_test(occluder_query_test SOURCES occluder_query_test.cpp DEPS sphocc_occlusion)
sphocc_test(tile_cull_test SOURCES tile_cull_test.cpp DEPS sphocc_occlusion)
