# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# sphocc: fast global illumination with spherical occluders.
cmake_minimum_required(VERSION 3.20)
project(sphocc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SPHOCC_NATIVE "Compile everything for this machine's CPU (-march=native), no run-time dispatch: for local experiments only" OFF)
option(SPHOCC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SPHOCC_BUILD_BENCH "Build the benchmarks" ON)
option(SPHOCC_BUILD_PYTHON "Build the Python module (pybind11) into build/python/" ON)
option(SPHOCC_BUILD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(SPHOCC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SPHOCC_WERROR "Treat warnings as errors" OFF)
option(SPHOCC_ALLOW_TEST_SKIPS "Let tests that cannot run here skip (ctest counts a skip as a pass) instead of failing" OFF)

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SphoccModule)
include(SphoccIsa)

find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(assimp REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(SPHOCC_WERROR)
    add_compile_options(-Werror)
endif()
# What is built runs on any x86-64 (x86-64-v2) and picks its SIMD kernels at run time
# (cmake/SphoccIsa.cmake); SPHOCC_NATIVE compiles everything for this machine instead.
if(SPHOCC_NATIVE)
    add_compile_options(-march=native)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
    add_compile_options(-march=x86-64-v2)
endif()
if(SPHOCC_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(src)
if(SPHOCC_BUILD_PYTHON)
    # The system Python (its numpy and pytest are Debian packages) unless -DPython3_EXECUTABLE
    # names another; the Python-driven tests use the same interpreter.
    if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
        set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python 3 interpreter")
    endif()
    add_subdirectory(python)
endif()

if(SPHOCC_BUILD_TESTS)
    enable_testing()
    find_package(GTest REQUIRED)
    add_subdirectory(tests)
endif()
if(SPHOCC_BUILD_BENCH)
    add_subdirectory(bench)
endif()
if(SPHOCC_BUILD_FUZZ)
    add_subdirectory(fuzz)
endif()

# Installation: libraries, public headers, and a CMake package so that other projects can
# find_package(sphocc [COMPONENTS occlusion spheres ...]) and link sphocc::core,
# sphocc::occlusion, ... (docs/api.md, "Building against sphocc"): one component per module,
# each loading only the modules and the packages it needs.
include(CMakePackageConfigHelpers)
sphocc_write_package(SPHOCC_PACKAGE_COMPONENTS)
configure_package_config_file(cmake/sphoccConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/sphoccConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sphocc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sphoccConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sphoccConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/sphoccConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sphocc)
