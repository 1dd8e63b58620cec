// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The sphere-set file (docs/sphere-format.md): versioned JSON with spheres in mesh coordinates;
// spheretree's .sph sphere trees in and out; sphere sets as icosphere meshes (OBJ, PLY, GLB).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <sphocc/core/error.h>
#include <sphocc/math/sphere.h>
#include <sphocc/mesh/triangle_mesh.h>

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
// four finite numbers, a radius that is not > 0. A file whose name ends in .sph (any case) is read
// as spheretree's format instead (ParseSph): its deepest level that holds a sphere is the set.
Result<SphereFile> ReadSphereFile(const std::filesystem::path& file);
Result<SphereFile> ParseSphereFile(const std::string& text, const std::string& where);

// Written atomically. Floats are written in their shortest exact form, so a read gives back the
// same bits. Non-finite values or radii <= 0 are an error (nothing is written).
Status WriteSphereFile(const std::filesystem::path& file, const SphereFile& contents);
std::string FormatSphereFile(const SphereFile& contents);

// spheretree's .sph sphere trees (docs/sphere-format.md, "spheretree .sph"): a line "levels
// degree", then the nodes breadth first, 1 + degree + degree^2 + ... of them, one line each of
// "x y z r" and optional extra numbers (4, 5, 9 or 10 in all; only x y z r are read); r <= 0 marks
// an unused node. Errors name the file and line: a malformed header, a line of another length, a
// number that is not finite or out of float range, a file that ends before the last node or goes
// on after it, more than kMaxSphLevels levels or kMaxSphNodes nodes, no sphere at all.
inline constexpr long long kMaxSphLevels = 64;
inline constexpr long long kMaxSphNodes = 1ll << 27;
struct SphTree {
    int levels = 0, degree = 0;
    std::vector<std::vector<Sphere>> levelSpheres;  // the used nodes (r > 0) of each level
    // The deepest level that holds a sphere (the finest approximation).
    size_t DeepestLevel() const;
};
Result<SphTree> ParseSph(std::string_view text, const std::string& where);
// A flat set as a two-level tree, as spheretree writes one: "2 N", a bounding sphere of the set,
// then the N spheres, each line "x y z r 1" (the 1 fills spheretree's occupancy column) with
// numbers in their shortest exact float form. Non-finite values or radii <= 0: an error.
Result<std::string> FormatSph(std::span<const Sphere> spheres, const std::string& where);

// The spheres as one closed mesh of icospheres (an icosahedron subdivided twice:
// kIcosphereTriangles triangles each, wound outward), for viewing.
inline constexpr int kIcosphereTriangles = 320;
TriangleMesh SpheresAsMesh(std::span<const Sphere> spheres);

// What WriteSphereSet writes for a file name's extension (any case).
enum class SphereOutputKind { Json, Sph, Obj, Ply, Glb };
SphereOutputKind SphereOutputKindOf(const std::filesystem::path& file);

// Writes `contents` atomically by the file's extension: .sph spheretree's format (FormatSph),
// .obj / .ply (binary little-endian) / .glb (glTF 2.0 binary: one shared icosphere mesh with
// normals, one node per sphere named sphere_<i> with its translation and scale) the spheres as
// icospheres; anything else the JSON sphere file (WriteSphereFile). Only the JSON file keeps
// `parameters` and `stats`. The same checks as WriteSphereFile: nothing is written on an error.
Status WriteSphereSet(const std::filesystem::path& file, const SphereFile& contents);

}  // namespace sphocc
