// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// libFuzzer target: the glTF scene reader (LoadGltfScene, docs/gltf.md) as `sphocc render` uses
// it. The first byte picks the extension (even: .gltf, odd: .glb), the rest is written to a
// temporary file. A returned scene has objects with triangles, finite coordinates, a surface
// albedo (textures) that fits their meshes and an emitter; an error is one line.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <sphocc/core/log.h>
#include <sphocc/scene/gltf_scene.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::filesystem::path dir = [] {
        auto d = std::filesystem::temp_directory_path() /
                 ("sphocc-fuzz-gltf-" + std::to_string(getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    if (size == 0) return 0;
    sphocc::SetLogLevel(sphocc::LogLevel::Quiet);
    const std::filesystem::path file = dir / (data[0] % 2 ? "scene.glb" : "scene.gltf");
    {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
    }
    auto scene = sphocc::LoadGltfScene(file);
    if (!scene) {
        if (scene.error().Message().find('\n') != std::string::npos) std::abort();
        return 0;
    }
    bool emitter = false;
    for (const sphocc::SceneObject& o : scene->objects) {
        if (o.mesh.triangles.empty()) std::abort();
        for (const auto& p : o.mesh.positions) {
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) std::abort();
        }
        for (const auto& t : o.mesh.triangles) {
            for (uint32_t i : t) {
                if (i >= o.mesh.positions.size()) std::abort();
            }
        }
        // A base colour texture's albedo fits the mesh: one entry per triangle, all finite.
        if (o.surfaceAlbedo && !o.surfaceAlbedo->Check(o.mesh.triangles.size(), o.name)) {
            std::abort();
        }
        emitter = emitter || o.IsEmitter();
    }
    if (!emitter) std::abort();
    return 0;
}
