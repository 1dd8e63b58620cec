# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Script for the example_find_package test (cmake -P).
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples -B ${WORK_DIR}/build
                        -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "configuring examples/ against the installed package failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "building examples/ failed (${rc})")
endif()
# find_package(sphocc COMPONENTS ...) loads only what the components need: occlusion alone
# needs no Embree, assimp, OpenEXR or libpng (and loads no other module than its own
# dependencies); spheres and occlusion need no OpenEXR or libpng. An unknown component fails.
function(check_components tag want not_loaded absent program link)
    set(dir ${WORK_DIR}/components-${tag})
    execute_process(COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_LIST_DIR}/components -B ${dir}
                            -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                            "-DWANT=${want}" "-DNOT_LOADED=${not_loaded}" "-DABSENT=${absent}"
                            -DPROGRAM=${CMAKE_CURRENT_LIST_DIR}/components/${program}
                            "-DLINK=${link}"
                    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    if(NOT rc EQUAL 0)
        message(FATAL_ERROR "find_package(sphocc COMPONENTS ${want}) failed (${rc}):\n${out}${err}")
    endif()
    execute_process(COMMAND ${CMAKE_COMMAND} --build ${dir} RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
        message(FATAL_ERROR "building against COMPONENTS ${want} failed (${rc})")
    endif()
    execute_process(COMMAND ${dir}/uses_components RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
        message(FATAL_ERROR "the program built against COMPONENTS ${want} failed (${rc})")
    endif()
endfunction()
check_components(occlusion "occlusion" "mesh;exact;spheres;image;scene;render;visibility;api"
                 "embree;assimp::assimp;OpenEXR::OpenEXR;PNG::PNG;JPEG::JPEG" occlusion_only.cpp
                 "sphocc::occlusion")
check_components(spheres-occlusion "spheres;occlusion" "image;scene;render;visibility;api"
                 "OpenEXR::OpenEXR;PNG::PNG;JPEG::JPEG" occlusion_only.cpp
                 "sphocc::occlusion;sphocc::spheres")
execute_process(COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_LIST_DIR}/components
                        -B ${WORK_DIR}/components-unknown -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix
                        -DWANT=nosuchmodule -DPROGRAM=occlusion_only.cpp
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "sphocc has no component 'nosuchmodule'")
    message(FATAL_ERROR "an unknown component did not fail with its name (${rc}):\n${err}")
endif()
# Each program at the CPU's best instruction set and with the kernels forced lower (SPHOCC_ISA,
# src/sphocc/simd/isa.h): the same output at every level.
foreach(program minimal mesh_to_occlusion)
    unset(first)
    foreach(isa "" avx2 scalar)
        execute_process(COMMAND ${CMAKE_COMMAND} -E env SPHOCC_ISA=${isa}
                                ${WORK_DIR}/build/${program}
                        RESULT_VARIABLE rc OUTPUT_VARIABLE out)
        if(NOT rc EQUAL 0)
            message(FATAL_ERROR "the example program ${program} failed (${rc}, SPHOCC_ISA=${isa})")
        endif()
        if(NOT DEFINED first)
            set(first "${out}")
        elseif(NOT out STREQUAL first)
            message(FATAL_ERROR "${program} printed differently with SPHOCC_ISA=${isa}:\n${out}\n"
                                "and at the best level:\n${first}")
        endif()
    endforeach()
endforeach()
# The installed static libraries run on any x86-64-v2 CPU: AVX instructions only in the
# per-instruction-set kernel objects.
if(SCAN_ISA)
    file(GLOB libs ${WORK_DIR}/prefix/lib*/libsphocc_*.a)
    execute_process(COMMAND ${PYTHON} ${CMAKE_CURRENT_LIST_DIR}/isa_scan.py ${OBJDUMP} ${libs}
                    RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
        message(FATAL_ERROR "AVX instructions in the baseline objects of the installed libraries")
    endif()
endif()
