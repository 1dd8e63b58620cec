# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# sphocc_module(NAME SOURCES a.cpp ... HEADERS a.h ... INTERNAL_HEADERS b.h ...
#               DEPS sphocc_x ... PRIVATE_DEPS ...)
# Defines the library target sphocc_NAME (exported as sphocc::NAME) for one folder,
# src/sphocc/NAME/. HEADERS are the public headers, installed as <sphocc/NAME/a.h>; INTERNAL_HEADERS
# are included only by the module's own sources (and its tests) and are not installed. DEPS are the
# modules (and libraries) whose headers this module's headers or sources include:
# tests/architecture/check_layering.py holds every #include to them. A module with no sources is an
# INTERFACE library.
function(sphocc_module name)
    cmake_parse_arguments(M "" "" "SOURCES;HEADERS;INTERNAL_HEADERS;DEPS;PRIVATE_DEPS" ${ARGN})
    set(target sphocc_${name})
    foreach(file ${M_SOURCES} ${M_HEADERS} ${M_INTERNAL_HEADERS})
        if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${file})
            message(FATAL_ERROR "sphocc_module(${name}): ${file} does not exist")
        endif()
    endforeach()
    if(M_SOURCES)
        add_library(${target} STATIC ${M_SOURCES} ${M_HEADERS} ${M_INTERNAL_HEADERS})
        target_include_directories(${target} PUBLIC
            $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
        target_link_libraries(${target} PUBLIC ${M_DEPS} PRIVATE ${M_PRIVATE_DEPS})
    else()
        add_library(${target} INTERFACE)
        target_include_directories(${target} INTERFACE
            $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
        target_link_libraries(${target} INTERFACE ${M_DEPS})
    endif()
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
    add_library(sphocc::${name} ALIAS ${target})
    install(TARGETS ${target} EXPORT sphoccTargets
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
            LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(FILES ${M_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sphocc/${name})
endfunction()

# sphocc_test(NAME SOURCES ... DEPS ... [LABELS smoke|slow])
# A source that does not exist is a configure error: a deleted test never vanishes silently.
function(sphocc_test name)
    cmake_parse_arguments(T "" "" "SOURCES;DEPS;LABELS" ${ARGN})
    foreach(src ${T_SOURCES})
        if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src})
            message(FATAL_ERROR "sphocc_test(${name}): ${src} does not exist")
        endif()
    endforeach()
    add_executable(${name} ${T_SOURCES})
    target_link_libraries(${name} PRIVATE ${T_DEPS} GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE
        SPHOCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SPHOCC_BINARY_DIR="${PROJECT_BINARY_DIR}")
    if(NOT T_LABELS)
        set(T_LABELS smoke)
    endif()
    include(GoogleTest)
    gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()
