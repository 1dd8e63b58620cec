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
