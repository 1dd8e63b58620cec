# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Script for e2e_isa_identical_images (cmake -P): SPHOCC, SOURCE_DIR, WORK_DIR.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

function(run_sphocc isa out_var)
    execute_process(COMMAND ${CMAKE_COMMAND} -E env SPHOCC_ISA=${isa} ${SPHOCC} ${ARGN}
                    WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                    ERROR_VARIABLE err)
    set(${out_var} "${rc}" PARENT_SCOPE)
    set(${out_var}_out "${out}" PARENT_SCOPE)
    set(${out_var}_err "${err}" PARENT_SCOPE)
endfunction()

# The version line names the level (the forced one; avx512 only where the CPU has it).
foreach(isa avx2 scalar)
    run_sphocc(${isa} rc --version)
    if(NOT rc EQUAL 0 OR NOT rc_out MATCHES "\\(kernels: ${isa}\\)")
        message(FATAL_ERROR "SPHOCC_ISA=${isa} sphocc --version: ${rc}: ${rc_out}${rc_err}")
    endif()
endforeach()
run_sphocc(avx9000 rc --version)
if(NOT rc EQUAL 2 OR NOT rc_err STREQUAL "sphocc: error: SPHOCC_ISA=avx9000: expected avx512, avx2 or scalar\n")
    message(FATAL_ERROR "SPHOCC_ISA=avx9000: expected exit 2 and one error line, got ${rc}: ${rc_err}")
endif()

set(scene ${SOURCE_DIR}/data/scenes/knot_in_box.json)
set(common --width 48 --height 36 --photons 3000 --threads 2 -q)
# name:arguments, the arguments separated by commas.
set(cases "exact:--visibility,exact" "spheres:--visibility,spheres,--spheres,64"
          "spheres-nocull:--visibility,spheres,--spheres,64,--no-tile-culling"
          "spheres-linear:--visibility,spheres,--spheres,64,--occluder-search,linear"
          "small-mesh:--visibility,spheres,--small-mesh,128")
# The small-mesh case renders the rock on the floor, its 80 triangles tested as a small mesh
# (TriangleOccluder, docs/visibility.md, "Small meshes").
set(small_scene ${SOURCE_DIR}/data/scenes/rock_on_floor.json)
foreach(case ${cases})
    string(REPLACE ":" ";" parts "${case}")
    string(REPLACE "," ";" parts "${parts}")
    list(POP_FRONT parts name)
    set(case_scene ${scene})
    if(name STREQUAL "small-mesh")
        set(case_scene ${small_scene})
    endif()
    foreach(isa avx512 avx2 scalar)
        run_sphocc(${isa} rc render ${case_scene} -o ${name}-${isa}.exr ${common} ${parts})
        if(NOT rc EQUAL 0)
            message(FATAL_ERROR "render ${name} at ${isa} failed (${rc}): ${rc_err}")
        endif()
    endforeach()
    foreach(isa avx2 scalar)
        execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK_DIR}/${name}-avx512.exr
                                ${WORK_DIR}/${name}-${isa}.exr RESULT_VARIABLE differ)
        if(differ)
            message(FATAL_ERROR "render ${name}: the image at ${isa} differs from avx512's")
        endif()
    endforeach()
    message(STATUS "render ${name}: byte-identical at avx512, avx2 and scalar")
endforeach()
