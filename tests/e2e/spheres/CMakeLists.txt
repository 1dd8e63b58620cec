# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# `sphocc spheres`, `gssa` and `view` end to end on built-in shapes written to a temporary folder.
if(TARGET sphocc_delaunay)
    sphocc_test(spheres_cli_test SOURCES spheres_cli_test.cpp
        DEPS sphocc_spheres sphocc_mesh nlohmann_json::nlohmann_json)
    if(TARGET spheres_cli_test)
        target_compile_definitions(spheres_cli_test PRIVATE SPHOCC_EXE="$<TARGET_FILE:sphocc>")
        add_dependencies(spheres_cli_test sphocc)
    endif()
    # --threads 1 and 2 give the same files: about 140 000 initial spheres merged twice.
    sphocc_test(spheres_threads_cli_test SOURCES spheres_threads_cli_test.cpp DEPS sphocc_mesh
        LABELS slow)
    target_compile_definitions(spheres_threads_cli_test PRIVATE SPHOCC_EXE="$<TARGET_FILE:sphocc>")
    add_dependencies(spheres_threads_cli_test sphocc)
endif()
