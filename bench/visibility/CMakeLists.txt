# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Sphere vs exact visibility in whole renders: time and image error per sphere count and mode.
if(TARGET sphocc_visibility AND TARGET sphocc_image)
    add_executable(visibility_bench visibility_bench.cpp)
    target_link_libraries(visibility_bench PRIVATE sphocc_visibility sphocc_render sphocc_image
                                                   sphocc_mesh)
endif()
