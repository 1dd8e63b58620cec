# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The sphocc executable: main.cpp, one cmd_<name>.cpp per subcommand, and the render job `render`
# and `demo` share (render_job.cpp). Nothing links it, and none of its headers is installed. CLI_DEPS is what its sources include (checked by
# tests/architecture/check_layering.py).
set(CLI_SOURCES main.cpp cmd_compare.cpp cmd_demo.cpp cmd_gssa.cpp cmd_render.cpp cmd_spheres.cpp
                cmd_view.cpp render_job.cpp render_tiles.cpp cmd_assemble.cpp
                frames.cpp)
set(CLI_DEPS sphocc_core sphocc_simd sphocc_math sphocc_mesh sphocc_spheres sphocc_image
             sphocc_scene sphocc_render sphocc_visibility)
add_executable(sphocc ${CLI_SOURCES})
target_link_libraries(sphocc PRIVATE ${CLI_DEPS} CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(sphocc PRIVATE ${PROJECT_SOURCE_DIR}/src)
set_target_properties(sphocc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS sphocc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
