# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# libFuzzer targets for every input path (docs/robustness.md). Needs clang; fuzz/run.sh
# configures a separate build with the whole library instrumented
# (CMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined) and runs each target briefly.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SPHOCC_BUILD_FUZZ needs clang++ (libFuzzer); see fuzz/run.sh")
endif()

function(sphocc_fuzzer name)
    cmake_parse_arguments(F "" "" "DEPS" ${ARGN})
    foreach(dep ${F_DEPS})
        if(NOT TARGET ${dep})
            message(WARNING "fuzz target ${name} skipped: ${dep} is not built")
            return()
        endif()
    endforeach()
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE ${F_DEPS})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

sphocc_fuzzer(fuzz_mesh DEPS sphocc_mesh)
sphocc_fuzzer(fuzz_scene DEPS sphocc_scene)
sphocc_fuzzer(fuzz_gltf DEPS sphocc_scene)
sphocc_fuzzer(fuzz_spheres DEPS sphocc_spheres)
sphocc_fuzzer(fuzz_sph DEPS sphocc_spheres)
sphocc_fuzzer(fuzz_delaunay DEPS sphocc_delaunay)
