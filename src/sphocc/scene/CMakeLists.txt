# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The JSON scene description (docs/scene-format.md) -> Scene, and the built-in demo scene.
sphocc_module(scene
    SOURCES scene_json.cpp demo_scene.cpp
    HEADERS scene.h scene_json.h
    DEPS sphocc_core sphocc_math sphocc_mesh sphocc_image
    PRIVATE_DEPS nlohmann_json::nlohmann_json)
