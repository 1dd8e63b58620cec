// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// OBJ + MTL and PLY vertex colour materials behind mesh_materials.h.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <vector>

#include <sphocc/core/file.h>
#include <sphocc/core/json_strict.h>
#include <sphocc/core/log.h>
#include <sphocc/image/image_io.h>
#include <sphocc/scene/mesh_materials.h>

namespace sphocc {
namespace fs = std::filesystem;
namespace {

// MTL and texture files are refused past these sizes before they are read.
constexpr size_t kMaxMtlBytes = size_t(64) << 20;
constexpr size_t kMaxTextureFileBytes = size_t(256) << 20;

std::vector<std::string> Words(const std::string& line) {
    std::vector<std::string> out;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && std::isspace((unsigned char)line[i])) ++i;
        size_t j = i;
        while (j < line.size() && !std::isspace((unsigned char)line[j])) ++j;
        if (j > i) out.push_back(line.substr(i, j - i));
        i = j;
    }
    return out;
}

// Calls f(line number, words) for every non-empty, non-comment line of text.
template <typename F>
void ForEachLine(const std::string& text, F&& f) {
    size_t pos = 0, n = 0;
    while (pos <= text.size()) {
        size_t end = text.find('\n', pos);
        if (end == std::string::npos) end = text.size();
        ++n;
        std::vector<std::string> w = Words(text.substr(pos, end - pos));
        if (!w.empty() && w[0][0] != '#') f(n, w);
        pos = end + 1;
    }
}

struct MtlMaterial {
    std::optional<Vec3f> kd, ke;
    std::string mapKd;  // the texture's path, relative to the MTL file's folder
    fs::path folder;    // that folder
    std::string where;  // "<mtl>:<line>: " of map_Kd
};

// "Kd r [g b]": 1 or 3 finite numbers (g and b default to r), each in [lo, hi].
Vec3f Colour(const std::vector<std::string>& w, const std::string& where, const std::string& field,
             double hi) {
    const std::string& key = w[0];
    if (w.size() != 2 && w.size() != 4) JsonFail(field, where + key + ": expected 1 or 3 numbers");
    Vec3f c;
    for (int k = 0; k < 3; ++k) {
        const std::string& t = w[w.size() == 2 ? 1 : 1 + size_t(k)];
        char* end = nullptr;
        const double x = std::strtod(t.c_str(), &end);
        if (end == t.c_str() || *end != '\0' || !std::isfinite(x)) {
            JsonFail(field, where + key + ": expected 1 or 3 numbers");
        }
        if (x < 0 || x > hi) {
            JsonFail(field,
                     where + key + " " + JsonNumber(x) + " is outside [0, " + JsonNumber(hi) + "]");
        }
        c[k] = float(x);
    }
    return c;
}

// Every material of an MTL file by name (the first definition of a name wins); an unreadable
// file gives none.
// Returns whether the file was read.
bool ReadMtl(const fs::path& mtl, const std::string& field,
             std::map<std::string, MtlMaterial>& out) {
    Result<std::string> text = ReadFile(mtl, kMaxMtlBytes);
    if (!text) return false;
    std::map<std::string, MtlMaterial> here;
    MtlMaterial* cur = nullptr;
    ForEachLine(*text, [&](size_t line, const std::vector<std::string>& w) {
        const std::string where = mtl.string() + ":" + std::to_string(line) + ": ";
        if (w[0] == "newmtl") {
            cur = w.size() == 2 && !here.count(w[1]) ? &here[w[1]] : nullptr;
        } else if (cur && w[0] == "Kd") {
            cur->kd = Colour(w, where, field, 1.0);
        } else if (cur && w[0] == "Ke") {
            cur->ke = Colour(w, where, field, 1e9);
        } else if (cur && w[0] == "map_Kd") {
            // Options (-o, -s, -bm, ...) are not read: the last word is the file.
            if (w.size() < 2) JsonFail(field, where + "map_Kd: expected a file name");
            cur->mapKd = w.back();
            cur->folder = mtl.parent_path().empty() ? fs::path(".") : mtl.parent_path();
            cur->where = where;
        }
    });
    for (auto& [name, m] : here) out.emplace(name, std::move(m));
    return true;
}

std::shared_ptr<const Texture> LoadTextureFile(const fs::path& path, const std::string& where,
                                               const std::string& field) {
    Result<std::string> bytes = ReadFile(path, kMaxTextureFileBytes);
    if (!bytes) JsonFail(field, where + "map_Kd " + bytes.error().Message());
    Result<std::shared_ptr<Texture>> tex = DecodeTexture(*bytes, path.string());
    if (!tex) JsonFail(field, where + "map_Kd " + tex.error().Message());
    return std::move(tex.value());
}

MeshMaterials ObjMaterials(const fs::path& file, const std::string& object,
                           const std::string& field, const MeshSurface& surface) {
    MeshMaterials out;
    Result<std::string> text = ReadFile(file);
    if (!text) return out;  // LoadMesh read it a moment ago; nothing more to add
    const fs::path folder = file.parent_path().empty() ? fs::path(".") : file.parent_path();
    std::map<std::string, MtlMaterial> mtl;
    ForEachLine(*text, [&](size_t, const std::vector<std::string>& w) {
        if (w[0] != "mtllib") return;
        for (size_t k = 1; k < w.size(); ++k) {
            fs::path p(w[k]);
            if (p.is_relative()) p = folder / p;
            if (ReadMtl(p, field, mtl)) out.files.push_back(p);
        }
    });
    // The materials the triangles use, in order of first use.
    std::vector<uint32_t> used, slot(surface.materials.size(), UINT32_MAX);
    for (uint32_t m : surface.material) {
        if (m < slot.size() && slot[m] == UINT32_MAX) {
            slot[m] = uint32_t(used.size());
            used.push_back(m);
        }
    }
    // Faces without usemtl get assimp's default material: nothing the file says.
    auto named = [&](uint32_t m) { return surface.materials[m] != "DefaultMaterial"; };
    if (std::none_of(used.begin(), used.end(), named)) return out;
    SurfaceAlbedo albedo;
    std::vector<std::optional<Vec3f>> emission;
    bool textured = false;
    for (uint32_t m : used) {
        AlbedoMaterial am;
        const std::string& name = surface.materials[m];
        auto it = mtl.find(name);
        if (it == mtl.end() || (!it->second.kd && it->second.mapKd.empty())) {
            if (named(m)) {
                LogWarning(
                    "%s: object \"%s\": no Kd found for material \"%s\" in its mtllib files; "
                    "it takes the default albedo 0.8",
                    file.string().c_str(), object.c_str(), name.c_str());
            }
            emission.push_back(it == mtl.end() ? std::nullopt : it->second.ke);
            albedo.materials.push_back(am);
            continue;
        }
        const MtlMaterial& mm = it->second;
        // map_Kd is multiplied by Kd (1 when not given), as the MTL format says.
        am.factor = mm.kd.value_or(Vec3f(mm.mapKd.empty() ? 0.8f : 1.0f));
        if (!mm.mapKd.empty()) {
            fs::path p(mm.mapKd);
            if (p.is_relative()) p = mm.folder / p;
            am.texture = LoadTextureFile(p, mm.where, field);
            out.files.push_back(p);
            textured = true;
        }
        emission.push_back(mm.ke);
        albedo.materials.push_back(am);
    }
    // Emission: the Ke of every face's material, when they all agree.
    if (std::adjacent_find(emission.begin(), emission.end(), [](const auto& a, const auto& b) {
            return a.value_or(Vec3f(0.0f)) != b.value_or(Vec3f(0.0f));
        }) == emission.end()) {
        if (emission[0] && *emission[0] != Vec3f(0.0f)) out.emission = emission[0];
    } else {
        LogWarning(
            "%s: object \"%s\": its materials' Ke differ; per-face emission is not supported, "
            "so it emits no light (give \"emission\" to make it a light)",
            file.string().c_str(), object.c_str());
    }
    if (used.size() == 1 && !textured) {
        auto it = mtl.find(surface.materials[used[0]]);
        if (it != mtl.end() && it->second.kd) out.albedo = it->second.kd;
        return out;
    }
    albedo.material.reserve(surface.material.size());
    for (uint32_t m : surface.material) albedo.material.push_back(slot[m]);
    if (textured) {
        if (surface.uv.empty()) {
            JsonFail(field, file.string() +
                                ": map_Kd needs texture coordinates (vt), and the file has none");
        }
        albedo.uv = surface.uv;
        for (auto& c : albedo.uv) {
            for (Vec2f& p : c) p.y = 1.0f - p.y;  // OBJ's v runs up from the image's bottom row
        }
    }
    Status ok = albedo.Check(surface.material.size(), file.string());
    if (!ok) JsonFail(field, ok.error().Message());
    out.surface = std::make_shared<const SurfaceAlbedo>(std::move(albedo));
    return out;
}

MeshMaterials PlyMaterials(const fs::path& file, const std::string& field,
                           const MeshSurface& surface) {
    MeshMaterials out;
    if (surface.colour.empty()) return out;
    SurfaceAlbedo albedo;
    albedo.materials.push_back({Vec3f(1.0f), nullptr});
    albedo.colour = surface.colour;
    for (size_t i = 0; i < albedo.colour.size(); ++i) {
        for (Vec3f& c : albedo.colour[i]) {
            for (int k = 0; k < 3; ++k) {
                if (!(c[k] >= 0 && c[k] <= 1)) {
                    JsonFail(field, file.string() + ": triangle " + std::to_string(i) +
                                        ": vertex colour " + JsonNumber(c[k]) +
                                        " is outside [0, 1] (255 for uchar)");
                }
            }
            c = Vec3f(SrgbToLinear(c.x), SrgbToLinear(c.y), SrgbToLinear(c.z));
        }
    }
    out.surface = std::make_shared<const SurfaceAlbedo>(std::move(albedo));
    return out;
}

}  // namespace

MeshMaterials ReadMeshMaterials(const fs::path& file, const std::string& object,
                                const std::string& field, const MeshSurface& surface) {
    std::string ext = file.extension().string();
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    if (ext == ".obj") return ObjMaterials(file, object, field, surface);
    if (ext == ".ply") return PlyMaterials(file, field, surface);
    return {};
}

}  // namespace sphocc
