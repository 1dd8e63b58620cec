// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// libFuzzer target: the scene JSON parser (ParseScene + ValidateSceneSettings). Relative mesh and
// sphere paths resolve in an empty temporary folder, so only built-in shapes load, and the
// scene's triangle budget is a million (SceneReadOptions).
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
    // At most a million triangles: within every documented limit a few hundred bytes can ask for
    // 50 million (five subdivided cubes), seconds of work that would only time the run out.
    sphocc::SceneReadOptions options;
    options.maxTriangles = 1'000'000;
    auto scene = sphocc::ParseScene(text, file, options);
    if (scene) {
        auto st = sphocc::ValidateSceneSettings(*scene, file.string());
        if (!st && st.error().Message().find('\n') != std::string::npos) std::abort();
    } else if (scene.error().Message().find('\n') != std::string::npos) {
        std::abort();
    }
    return 0;
}
