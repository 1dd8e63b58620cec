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
add_test(NAME python_module
    COMMAND Python3::Interpreter -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
            --basetemp=${CMAKE_CURRENT_BINARY_DIR}/tmp)
set_tests_properties(python_module PROPERTIES LABELS "smoke" TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SPHOCC_BIN=$<TARGET_FILE:sphocc>;SPHOCC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
