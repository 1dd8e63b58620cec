# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The JSON scene description (docs/scene-format.md) and glTF scenes (docs/gltf.md) -> Scene, its
# limits, and the built-in scenes.
sphocc_module(scene
    SOURCES scene_json.cpp gltf_scene.cpp gltf_lights.cpp builtin_scenes.cpp animation.cpp
            surface_albedo.cpp mesh_materials.cpp gltf_textures.cpp
    HEADERS scene.h scene_json.h gltf_scene.h limits.h builtin_scenes.h animation.h
            surface_albedo.h mesh_materials.h
    INTERNAL_HEADERS gltf_lights.h gltf_textures.h
    DEPS sphocc_core sphocc_math sphocc_mesh sphocc_image
    PRIVATE_DEPS nlohmann_json::nlohmann_json assimp::assimp)
