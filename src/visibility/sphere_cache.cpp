// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The sphere-set cache: keys, file layout, validation and the load-or-generate policy.
#include "visibility/sphere_cache.h"

#include <bit>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <system_error>

#include "core/file.h"
#include "core/log.h"
#include "spheres/sphere_file.h"

namespace sphocc {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Two independent 64-bit streams (FNV-1a and a multiply-rotate one), finalised by the splitmix64
// mixer: 128 bits, so an accidental collision between cache entries is out of the question.
class Hasher {
  public:
    void Bytes(const void* data, size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i) {
            a_ = (a_ ^ p[i]) * 0x100000001b3ull;
            b_ = std::rotl(b_ ^ p[i], 23) * 0x9e3779b97f4a7c15ull;
        }
    }
    template <typename T>
    void Value(const T& v) {
        Bytes(&v, sizeof(T));
    }
    void String(const std::string& s) {
        Value(uint64_t(s.size()));
        Bytes(s.data(), s.size());
    }
    std::string Hex() const {
        char buf[33];
        std::snprintf(buf, sizeof buf, "%016llx%016llx", (unsigned long long)Mix(a_),
                      (unsigned long long)Mix(b_ + a_));
        return buf;
    }

  private:
    static uint64_t Mix(uint64_t z) {
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    uint64_t a_ = 0xcbf29ce484222325ull, b_ = 0x243f6a8885a308d3ull;
};

std::string TreeChecksum(const MergeTree& tree) {
    Hasher h;
    h.Value(uint64_t(tree.InitialCount()));
    for (const SphereD& s : tree.Initial()) {
        h.Value(s.centre.x), h.Value(s.centre.y), h.Value(s.centre.z), h.Value(s.radius);
    }
    h.Value(uint64_t(tree.NumMerges()));
    for (const MergeTree::Merge& m : tree.Merges()) {
        h.Value(m.a), h.Value(m.b), h.Value(m.distance);
        h.Value(m.result.centre.x), h.Value(m.result.centre.y), h.Value(m.result.centre.z);
        h.Value(m.result.radius);
    }
    h.Value(int(tree.Distance())), h.Value(int(tree.Area()));
    return h.Hex();
}

bool Writable(const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir, ec)) return false;
    return bool(CheckWritable(dir / "probe"));
}

double Number(const json& j, const std::string& where) {
    if (!j.is_number()) throw std::runtime_error(where + ": not a number");
    return j.get<double>();
}

}  // namespace

std::string SphereCacheKey(const TriangleMesh& mesh, const SphereGenParams& params) {
    Hasher h;
    h.String(kSphereCacheFormat);
    h.Value(kSphereCacheVersion);
    h.Value(kSphereFormatVersion);
    h.Value(uint64_t(mesh.positions.size()));
    if (!mesh.positions.empty()) h.Bytes(mesh.positions.data(), mesh.positions.size() * 12);
    h.Value(uint64_t(mesh.triangles.size()));
    if (!mesh.triangles.empty()) h.Bytes(mesh.triangles.data(), mesh.triangles.size() * 12);
    h.Value(uint64_t(params.nSamples));
    h.Value(int(params.distance));
    h.Value(int(params.area));
    h.Value(params.seed);
    h.Value(params.protrusion);
    h.Value(uint8_t(params.insideTest));
    h.Value(uint8_t(params.capHoles));
    return h.Hex();
}

fs::path ResolveSphereCacheDir(const fs::path& requested, const fs::path& sceneFile) {
    if (!requested.empty()) return Writable(requested) ? requested : fs::path();
    if (!sceneFile.empty()) {
        fs::path dir = sceneFile.parent_path();
        if (dir.empty()) dir = ".";
        dir /= ".sphocc-cache";
        if (Writable(dir)) return dir;
    }
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
        fs::path dir = fs::path(xdg) / "sphocc";
        if (Writable(dir)) return dir;
    }
    if (const char* home = std::getenv("HOME"); home && *home) {
        fs::path dir = fs::path(home) / ".cache" / "sphocc";
        if (Writable(dir)) return dir;
    }
    return {};
}

fs::path SphereCachePath(const fs::path& dir, const std::string& key) {
    return dir / ("spheres-" + key + ".json");
}

std::string FormatSphereCache(const MergeTree& tree, const std::string& key,
                              const std::string& meshName) {
    json j;
    j["format"] = kSphereCacheFormat;
    j["version"] = kSphereCacheVersion;
    j["key"] = key;
    j["mesh"] = meshName;
    j["distance"] = ToString(tree.Distance());
    j["area"] = ToString(tree.Area());
    json initial = json::array();
    for (const SphereD& s : tree.Initial()) {
        initial.push_back({s.centre.x, s.centre.y, s.centre.z, s.radius});
    }
    json merges = json::array();
    for (const MergeTree::Merge& m : tree.Merges()) {
        merges.push_back({m.a, m.b, m.result.centre.x, m.result.centre.y, m.result.centre.z,
                          m.result.radius, m.distance});
    }
    j["initial"] = std::move(initial);
    j["merges"] = std::move(merges);
    j["checksum"] = TreeChecksum(tree);
    return j.dump() + "\n";
}

Result<MergeTree> ParseSphereCache(const std::string& text, const std::string& key,
                                   const std::string& where) {
    json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object()) return MakeError(where, "not valid JSON");
    try {
        if (j.value("format", "") != kSphereCacheFormat) {
            return MakeError(where,
                             "\"format\" is not \"" + std::string(kSphereCacheFormat) + "\"");
        }
        if (!j.contains("version") || !j["version"].is_number_integer() ||
            j["version"].get<int>() != kSphereCacheVersion) {
            return MakeError(where, "\"version\" is not " + std::to_string(kSphereCacheVersion));
        }
        if (j.value("key", "") != key) return MakeError(where, "\"key\" does not match");
        MergeDistance distance;
        AreaEstimator area;
        if (!ParseMergeDistance(j.value("distance", "").c_str(), &distance)) {
            return MakeError(where, "\"distance\" is not a merge distance");
        }
        if (!ParseAreaEstimator(j.value("area", "").c_str(), &area)) {
            return MakeError(where, "\"area\" is not an area estimator");
        }
        const json& ji = j.at("initial");
        const json& jm = j.at("merges");
        if (!ji.is_array() || !jm.is_array()) {
            return MakeError(where, "\"initial\" and \"merges\" must be arrays");
        }
        std::vector<SphereD> initial;
        initial.reserve(ji.size());
        for (size_t i = 0; i < ji.size(); ++i) {
            const json& e = ji[i];
            std::string at = "initial[" + std::to_string(i) + "]";
            if (!e.is_array() || e.size() != 4) return MakeError(where, at + ": not 4 numbers");
            initial.push_back(
                {{Number(e[0], at), Number(e[1], at), Number(e[2], at)}, Number(e[3], at)});
        }
        std::vector<MergeTree::Merge> merges;
        merges.reserve(jm.size());
        if (jm.size() >= initial.size() && !initial.empty()) {
            return MakeError(where, "more merges than spheres");
        }
        for (size_t k = 0; k < jm.size(); ++k) {
            const json& e = jm[k];
            std::string at = "merges[" + std::to_string(k) + "]";
            if (!e.is_array() || e.size() != 7) return MakeError(where, at + ": not 7 numbers");
            if (!e[0].is_number_unsigned() || !e[1].is_number_unsigned()) {
                return MakeError(where, at + ": ids are not unsigned integers");
            }
            uint64_t a = e[0].get<uint64_t>(), b = e[1].get<uint64_t>();
            if (a >= initial.size() + k || b >= initial.size() + k || a == b) {
                return MakeError(where, at + ": sphere id out of range");
            }
            MergeTree::Merge m;
            m.a = uint32_t(a);
            m.b = uint32_t(b);
            m.result = {{Number(e[2], at), Number(e[3], at), Number(e[4], at)}, Number(e[5], at)};
            m.distance = Number(e[6], at);
            merges.push_back(m);
        }
        MergeTree tree(std::move(initial), std::move(merges), distance, area);
        if (j.value("checksum", "") != TreeChecksum(tree)) {
            return MakeError(where, "checksum mismatch");
        }
        return tree;
    } catch (const std::exception& e) {
        return MakeError(where, e.what());
    }
}

Result<MergeTree> CachedSphereTree(const TriangleMesh& mesh, const SphereGenParams& params,
                                   const fs::path& dir, const SphereGenerator& generate,
                                   bool* hit) {
    if (hit) *hit = false;
    const std::string key = SphereCacheKey(mesh, params);
    fs::path file;
    if (!dir.empty()) {
        file = SphereCachePath(dir, key);
        std::error_code ec;
        if (fs::exists(file, ec)) {
            Result<std::string> text = ReadFile(file);
            Result<MergeTree> tree = text ? ParseSphereCache(*text, key, file.string())
                                          : Result<MergeTree>(text.error());
            if (tree) {
                if (hit) *hit = true;
                LogVerbose("sphere cache hit: %s", file.string().c_str());
                return tree;
            }
            LogWarning("ignoring a bad sphere cache entry (%s); regenerating",
                       tree.error().Message().c_str());
        }
    }
    SPHOCC_TRY(MergeTree tree, generate(mesh, params));
    if (!file.empty()) {
        Status st = WriteFileAtomic(file, FormatSphereCache(tree, key, mesh.name));
        if (!st) LogWarning("cannot cache spheres: %s", st.error().Message().c_str());
    }
    return tree;
}

Result<MergeTree> GenerateSphereTree(const TriangleMesh& mesh, const SphereGenParams& params) {
#if SPHOCC_HAVE_SPHERE_GENERATION
    SPHOCC_TRY(GeneratedSpheres gen, GenerateSpheres(mesh, params));
    return std::move(gen.tree);
#else
    (void)params;
    return MakeError(mesh.name.empty() ? std::string("mesh") : mesh.name,
                     "this build cannot generate sphere sets (the delaunay module is missing); "
                     "give the object a \"spheres_file\"");
#endif
}

}  // namespace sphocc
