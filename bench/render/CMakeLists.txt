# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# render_bench: the exact-visibility renderer on the built-in scene at reduced resolution; prints
# visibility queries per second and the time split (docs/rendering.md, "Speed").
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE sphocc_render sphocc_scene nlohmann_json::nlohmann_json)
set_target_properties(render_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

# render_scaling: exact, sphere and no visibility at 1..T threads; speed-ups and parallel
# efficiency (docs/rendering.md, "Speed").
add_executable(render_scaling render_scaling.cpp)
target_link_libraries(render_scaling PRIVATE sphocc_render sphocc_visibility sphocc_scene
                                             nlohmann_json::nlohmann_json)
set_target_properties(render_scaling PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                ${PROJECT_BINARY_DIR}/bench)
