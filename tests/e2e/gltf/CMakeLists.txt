# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# sphocc render SCENE.gltf end to end (docs/gltf.md): colours, the camera, JSON equivalents; and
# scene files that import glTF files (docs/scene-format.md).
sphocc_test(gltf_cli_test SOURCES gltf_cli_test.cpp DEPS sphocc_image)
if(TARGET gltf_cli_test)
    target_compile_definitions(gltf_cli_test PRIVATE SPHOCC_EXE="$<TARGET_FILE:sphocc>")
    add_dependencies(gltf_cli_test sphocc)
endif()
sphocc_test(import_cli_test SOURCES import_cli_test.cpp DEPS sphocc_image)
if(TARGET import_cli_test)
    target_compile_definitions(import_cli_test PRIVATE SPHOCC_EXE="$<TARGET_FILE:sphocc>")
    add_dependencies(import_cli_test sphocc)
endif()
