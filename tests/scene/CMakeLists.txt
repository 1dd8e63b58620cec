# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The scene parser (example scenes, defaults, transforms and a table of bad scenes), the built-in
# scenes, and glTF scenes (gltf/: test scenes with their JSON equivalents, from gltf/generate.py).
sphocc_test(scene_json_test SOURCES scene_json_test.cpp builtin_scenes_test.cpp animation_test.cpp
    scene_import_test.cpp DEPS sphocc_scene)
sphocc_test(gltf_scene_test SOURCES gltf_scene_test.cpp
    DEPS sphocc_scene assimp::assimp nlohmann_json::nlohmann_json)
sphocc_test(materials_test SOURCES materials_test.cpp DEPS sphocc_scene assimp::assimp)
