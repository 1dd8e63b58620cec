# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
sphocc_test(render_test
    SOURCES render_test.cpp photons_test.cpp visibility_test.cpp preview_test.cpp
            punctual_light_test.cpp albedo_test.cpp
    DEPS sphocc_render)
sphocc_test(gltf_materials_test SOURCES gltf_materials_test.cpp
    DEPS sphocc_render sphocc_scene nlohmann_json::nlohmann_json)
sphocc_test(render_reference_test
    SOURCES reference_test.cpp
    DEPS sphocc_render
    LABELS slow)
