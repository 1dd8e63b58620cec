// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// libFuzzer target: the scene JSON parser (ParseScene + ValidateSceneSettings). Relative mesh and
// sphere paths resolve in an empty temporary folder, so only built-in shapes load.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <unistd.h>

#include <sphocc/core/log.h>
#include <sphocc/scene/scene_json.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::filesystem::path file = [] {
        auto d = std::filesystem::temp_directory_path() /
                 ("sphocc-fuzz-scene-" + std::to_string(getpid()));
        std::filesystem::create_directories(d);
        return d / "scene.json";
    }();
    sphocc::SetLogLevel(sphocc::LogLevel::Quiet);
    std::string_view text(reinterpret_cast<const char*>(data), size);
    auto scene = sphocc::ParseScene(text, file);
    if (scene) {
        auto st = sphocc::ValidateSceneSettings(*scene, file.string());
        if (!st && st.error().Message().find('\n') != std::string::npos) std::abort();
    } else if (scene.error().Message().find('\n') != std::string::npos) {
        std::abort();
    }
    return 0;
}
