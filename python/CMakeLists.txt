# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The Python module `sphocc` (pybind11, docs/python.md), built into build/python/ and installed
# into SPHOCC_PYTHON_INSTALL_DIR under the install prefix.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND)
    message(FATAL_ERROR "pybind11 not found (Debian: pybind11-dev, scripts/install-deps.sh); "
                        "-DSPHOCC_BUILD_PYTHON=OFF builds without the Python module")
endif()
set(SPHOCC_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages
    CACHE STRING "Where cmake --install puts the Python module, relative to the prefix")
pybind11_add_module(sphocc_python MODULE sphocc_python.cpp)
target_link_libraries(sphocc_python PRIVATE sphocc_api sphocc_mesh sphocc_image sphocc_scene
                                            sphocc_render sphocc_visibility)
set_target_properties(sphocc_python PROPERTIES OUTPUT_NAME sphocc
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
install(TARGETS sphocc_python LIBRARY DESTINATION ${SPHOCC_PYTHON_INSTALL_DIR})
