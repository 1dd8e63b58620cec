# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# sphocc render SCENE.gltf end to end (docs/gltf.md): colours, the camera, JSON equivalents.
sphocc_test(gltf_cli_test SOURCES gltf_cli_test.cpp DEPS sphocc_image)
if(TARGET gltf_cli_test)
    target_compile_definitions(gltf_cli_test PRIVATE SPHOCC_EXE="$<TARGET_FILE:sphocc>")
    add_dependencies(gltf_cli_test sphocc)
endif()
