# Installs sphocc into a scratch prefix, builds examples/ against it with find_package, runs its
# programs (mesh_to_occlusion built with -march=x86-64-v2 and a math/vec.h of its own).
# Not in sanitizer builds: the installed libraries are then instrumented, and a consumer that is
# not built with the same -fsanitize flags cannot link them (that is not what this test checks).
if(NOT SPHOCC_SANITIZE)
    add_test(NAME example_find_package
        COMMAND ${CMAKE_COMMAND}
            -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/example
            -DSCAN_ISA=${SPHOCC_DISPATCH} -DOBJDUMP=${CMAKE_OBJDUMP} -DPYTHON=${Python3_EXECUTABLE}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/build_example.cmake)
    set_tests_properties(example_find_package PROPERTIES LABELS "smoke" TIMEOUT 600)
endif()
