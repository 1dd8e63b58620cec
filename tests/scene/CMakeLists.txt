# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The scene parser (example scenes, defaults, transforms and a table of bad scenes) and the
# built-in scenes.
sphocc_test(scene_json_test SOURCES scene_json_test.cpp builtin_scenes_test.cpp animation_test.cpp
    DEPS sphocc_scene)
