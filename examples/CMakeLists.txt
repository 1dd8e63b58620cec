# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# A program that uses an installed sphocc through find_package, as another renderer would.
cmake_minimum_required(VERSION 3.20)
project(sphocc_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(sphocc REQUIRED)
add_executable(minimal minimal.cpp)
target_link_libraries(minimal PRIVATE sphocc::mesh sphocc::spheres sphocc::occlusion sphocc::exact)

# Mesh arrays to spheres to occlusion queries through the embedding API (docs/api.md) alone,
# built for the x86-64 baseline the API's header needs and with a header of the program's own
# named math/vec.h on the include path (sphocc's headers are all <sphocc/...>).
add_executable(mesh_to_occlusion mesh_to_occlusion.cpp)
target_link_libraries(mesh_to_occlusion PRIVATE sphocc::api)
target_include_directories(mesh_to_occlusion PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/consumer_include)
target_compile_options(mesh_to_occlusion PRIVATE -march=x86-64-v2)
