// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// libFuzzer target: mesh import exactly as sphocc uses it (LoadMesh: assimp + ValidateMesh).
// The first byte picks the file extension, the rest is the file; the input is written to a
// temporary file because assimp's format detection uses the name.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <sphocc/core/log.h>
#include <sphocc/mesh/triangle_mesh.h>

namespace {
const char* const kExtensions[] = {".off", ".obj", ".ply", ".stl", ".gltf", ".glb", ".dae", ".3ds"};

std::filesystem::path TempDir() {
    static std::filesystem::path dir = [] {
        const char* t = std::getenv("TMPDIR");
        auto d = std::filesystem::path(t ? t : "/tmp") /
                 ("sphocc-fuzz-mesh-" + std::to_string(getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    sphocc::SetLogLevel(sphocc::LogLevel::Quiet);
    const char* ext = kExtensions[data[0] % (sizeof kExtensions / sizeof *kExtensions)];
    auto file = TempDir() / (std::string("input") + ext);
    {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
    }
    auto mesh = sphocc::LoadMesh(file);
    if (mesh) {
        // ValidateMesh's promises: indices in range, finite coordinates, no zero-area triangle.
        const auto& m = *mesh;
        if (m.triangles.empty()) std::abort();
        for (const auto& t : m.triangles) {
            for (uint32_t i : t) {
                if (i >= m.positions.size()) std::abort();
            }
        }
        for (const auto& p : m.positions) {
            if (!sphocc::IsFinite(p)) std::abort();
        }
    } else if (mesh.error().Message().find('\n') != std::string::npos) {
        std::abort();  // messages must be one line
    }
    return 0;
}
