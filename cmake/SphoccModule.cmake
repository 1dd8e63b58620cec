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
    # One export file per module, so that find_package(sphocc COMPONENTS ...) loads only the
    # modules asked for and what they link (sphocc_write_package below).
    install(TARGETS ${target} EXPORT sphocc_${name}Targets
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
            LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(EXPORT sphocc_${name}Targets NAMESPACE sphocc::
            DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sphocc)
    install(FILES ${M_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sphocc/${name})
    set_property(GLOBAL APPEND PROPERTY SPHOCC_MODULES ${name})
    set_property(GLOBAL PROPERTY SPHOCC_MODULE_DEPS_${name} ${M_DEPS} ${M_PRIVATE_DEPS})
endfunction()

# The package an imported dependency target comes from, as find_dependency's arguments joined
# by "@" ("" for a sphocc module, which has no package of its own).
function(_sphocc_package_of dep out)
    if(dep MATCHES "^sphocc_")
        set(pkg "")
    elseif(dep STREQUAL "embree")
        set(pkg "embree@3")
    elseif(dep MATCHES "^TBB::")
        set(pkg "TBB")
    elseif(dep MATCHES "^assimp::")
        set(pkg "assimp")
    elseif(dep MATCHES "^OpenEXR::")
        set(pkg "OpenEXR")
    elseif(dep MATCHES "^PNG::")
        set(pkg "PNG")
    elseif(dep MATCHES "^JPEG::")
        set(pkg "JPEG")
    elseif(dep MATCHES "^nlohmann_json::")
        set(pkg "nlohmann_json@3")
    else()
        message(FATAL_ERROR "sphocc_module: no package is known for the dependency '${dep}' "
                            "(add it to _sphocc_package_of in cmake/SphoccModule.cmake)")
    endif()
    set(${out} "${pkg}" PARENT_SCOPE)
endfunction()

# Depth-first: `name`'s module dependencies before it, appended to `order`; packages to `pkgs`.
function(_sphocc_visit name order pkgs)
    set(o ${${order}})
    set(p ${${pkgs}})
    if(NOT name IN_LIST o)
        get_property(deps GLOBAL PROPERTY SPHOCC_MODULE_DEPS_${name})
        foreach(dep ${deps})
            _sphocc_package_of(${dep} pkg)
            if(pkg)
                if(NOT pkg IN_LIST p)
                    list(APPEND p ${pkg})
                endif()
            else()
                string(REGEX REPLACE "^sphocc_" "" m ${dep})
                _sphocc_visit(${m} o p)
            endif()
        endforeach()
        list(APPEND o ${name})
    endif()
    set(${order} ${o} PARENT_SCOPE)
    set(${pkgs} ${p} PARENT_SCOPE)
endfunction()

# sphocc_write_package(VAR): sets VAR to the CMake code that sphoccConfig.cmake.in runs to map
# each component (one per module) to the modules it needs, dependencies first, and the packages
# those link: static libraries carry their private dependencies to the consumer's link line.
function(sphocc_write_package var)
    get_property(modules GLOBAL PROPERTY SPHOCC_MODULES)
    set(code "set(_sphocc_all_components ${modules})\n")
    foreach(m ${modules})
        set(m_order "")
        set(m_pkgs "")
        _sphocc_visit(${m} m_order m_pkgs)
        string(APPEND code "set(_sphocc_modules_${m} ${m_order})\n")
        string(APPEND code "set(_sphocc_packages_${m} ${m_pkgs})\n")
    endforeach()
    set(${var} "${code}" PARENT_SCOPE)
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
