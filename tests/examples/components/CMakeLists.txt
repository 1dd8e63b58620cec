# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# A consumer of the installed package that asks for some components only (-DWANT="a;b") and
# checks that find_package(sphocc) then defined exactly those modules' targets and what they
# link, and none of the packages listed in -DABSENT (the example_find_package test).
cmake_minimum_required(VERSION 3.20)
project(sphocc_components LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(sphocc REQUIRED COMPONENTS ${WANT})
foreach(m ${WANT})
    if(NOT TARGET sphocc::${m})
        message(FATAL_ERROR "COMPONENTS ${WANT}: no target sphocc::${m}")
    endif()
endforeach()
foreach(m ${NOT_LOADED})
    if(TARGET sphocc::${m})
        message(FATAL_ERROR "COMPONENTS ${WANT}: sphocc::${m} was loaded too")
    endif()
endforeach()
foreach(t ${ABSENT})
    if(TARGET ${t})
        message(FATAL_ERROR "COMPONENTS ${WANT}: the dependency ${t} was loaded")
    endif()
endforeach()
add_executable(uses_components ${PROGRAM})
target_link_libraries(uses_components PRIVATE ${LINK})
target_compile_options(uses_components PRIVATE -march=x86-64-v2)
