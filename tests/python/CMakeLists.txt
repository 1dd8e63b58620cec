# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The Python module under pytest (test_sphocc.py): results equal to the CLI's, the occluder test
# against a numpy cone test, bad arrays. Needs the module (SPHOCC_BUILD_PYTHON) and the
# interpreter's numpy and pytest.
if(NOT Python3_Interpreter_FOUND OR NOT TARGET sphocc_python)
    return()  # only with SPHOCC_ALLOW_TEST_SKIPS (tests/CMakeLists.txt) or SPHOCC_BUILD_PYTHON=OFF
endif()
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, pytest"
                RESULT_VARIABLE missing OUTPUT_QUIET ERROR_QUIET)
if(missing)
    if(SPHOCC_ALLOW_TEST_SKIPS)
        message(WARNING "${Python3_EXECUTABLE} has no numpy or pytest: the Python tests are left out")
        return()
    endif()
    message(FATAL_ERROR "${Python3_EXECUTABLE} has no numpy or pytest (Debian: python3-numpy, "
                        "python3-pytest; scripts/install-deps.sh) for tests/python; "
                        "-DSPHOCC_ALLOW_TEST_SKIPS=ON leaves them out")
endif()
set(python_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "SPHOCC_BIN=$<TARGET_FILE:sphocc>"
               "SPHOCC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
if(SPHOCC_SANITIZE)
    # The interpreter is not instrumented: the sanitizer runtimes must be loaded before the module,
    # and what CPython itself still holds at exit is not the module's leak (the module's own
    # code runs under ASan and UBSan all the same).
    foreach(runtime asan ubsan)
        execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=lib${runtime}.so
                        OUTPUT_VARIABLE ${runtime}_lib OUTPUT_STRIP_TRAILING_WHITESPACE)
    endforeach()
    list(APPEND python_env "LD_PRELOAD=${asan_lib}:${ubsan_lib}"
         "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1:check_initialization_order=1")
endif()
add_test(NAME python_module
    COMMAND Python3::Interpreter -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
            --basetemp=${CMAKE_CURRENT_BINARY_DIR}/tmp)
set_tests_properties(python_module PROPERTIES LABELS "smoke" TIMEOUT 600
    ENVIRONMENT "${python_env}")
# Again with the AVX-512 kernels disabled (SPHOCC_ISA, src/sphocc/simd/isa.h): the dispatch to
# the AVX2 kernels behind the module's calls.
if(SPHOCC_DISPATCH)
    add_test(NAME python_module_isa_avx2
        COMMAND Python3::Interpreter -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
                --basetemp=${CMAKE_CURRENT_BINARY_DIR}/tmp-avx2)
    set_tests_properties(python_module_isa_avx2 PROPERTIES LABELS "smoke" TIMEOUT 600
        ENVIRONMENT "${python_env};SPHOCC_ISA=avx2")
endif()
