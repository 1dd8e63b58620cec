// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The sphere-set file (docs/sphere-format.md): versioned JSON with spheres in mesh coordinates.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <sphocc/core/error.h>
#include <sphocc/math/sphere.h>

namespace sphocc {

inline constexpr const char* kSphereFormatName = "sphocc-spheres";
inline constexpr int kSphereFormatVersion = 1;

// What a sphere file holds. `parameters` and `stats` are free-form objects (how the set was made
// and its measured quality); readers must not depend on their keys.
struct SphereFile {
    std::string mesh;  // name of the mesh the set approximates
    nlohmann::json parameters = nlohmann::json::object();
    nlohmann::json stats = nlohmann::json::object();
    std::vector<Sphere> spheres;
};

// Errors name the file and the field: unreadable file, malformed JSON, wrong "format", a
// "version" other than kSphereFormatVersion, missing or empty "spheres", an entry that is not
// four finite numbers, a radius that is not > 0.
Result<SphereFile> ReadSphereFile(const std::filesystem::path& file);
Result<SphereFile> ParseSphereFile(const std::string& text, const std::string& where);

// Written atomically. Floats are written in their shortest exact form, so a read gives back the
// same bits. Non-finite values or radii <= 0 are an error (nothing is written).
Status WriteSphereFile(const std::filesystem::path& file, const SphereFile& contents);
std::string FormatSphereFile(const SphereFile& contents);

}  // namespace sphocc
