# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# End-to-end tests of the sphocc executable, one sub-folder per area (each with its own
# CMakeLists.txt). They find the binary as $<TARGET_FILE:sphocc>.
file(GLOB e2e_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(d ${e2e_dirs})
    if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
        add_subdirectory(${d})
    endif()
endforeach()
