// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Reading and writing sphere-set files (docs/sphere-format.md).
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>

#include <sphocc/core/file.h>
#include <sphocc/core/json_strict.h>
#include <sphocc/spheres/sphere_file.h>

namespace sphocc {
namespace {

// The double whose shortest decimal form is that of float f, so "0.1" is written, not
// "0.10000000149011612", and reading it back as float gives f exactly.
double ShortestDouble(float f) {
    char buffer[64];
    auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, f);
    *end = '\0';
    return std::strtod(buffer, nullptr);
}

bool ValidSphere(const Sphere& s) {
    return IsFinite(s.centre) && std::isfinite(s.radius) && s.radius > 0;
}

}  // namespace

Result<SphereFile> ParseSphereFile(const std::string& text, const std::string& where) {
    nlohmann::json doc;
    try {
        // Duplicate keys are refused, as in scenes (nlohmann would keep the last one silently).
        JsonParseWatcher watcher(std::numeric_limits<int>::max());
        doc = nlohmann::json::parse(text, std::ref(watcher));
    } catch (const JsonFieldError& e) {
        return MakeError(where + ": field \"" + e.path + "\"", e.what);
    } catch (const nlohmann::json::exception& e) {
        // parse_error, and out_of_range for a number beyond double (found by fuzz_spheres).
        return MakeError(where, "not valid JSON: " + ShortenJsonError(e.what()));
    }
    if (!doc.is_object()) return MakeError(where, "expected a JSON object at the top level");
    auto format = doc.find("format");
    if (format == doc.end() || !format->is_string() || *format != kSphereFormatName) {
        return MakeError(where + ": field \"format\"",
                         std::string("expected \"") + kSphereFormatName + "\"");
    }
    auto version = doc.find("version");
    if (version == doc.end() || !version->is_number_integer()) {
        return MakeError(where + ": field \"version\"", "missing or not an integer");
    }
    if (version->get<long long>() != kSphereFormatVersion) {
        return MakeError(where + ": field \"version\"",
                         "unsupported version " + std::to_string(version->get<long long>()) +
                             " (this build reads version " + std::to_string(kSphereFormatVersion) +
                             ")");
    }
    SphereFile out;
    if (auto mesh = doc.find("mesh"); mesh != doc.end()) {
        if (!mesh->is_string()) return MakeError(where + ": field \"mesh\"", "expected a string");
        out.mesh = mesh->get<std::string>();
    }
    if (auto p = doc.find("parameters"); p != doc.end()) {
        if (!p->is_object()) {
            return MakeError(where + ": field \"parameters\"", "expected an object");
        }
        out.parameters = *p;
    }
    if (auto s = doc.find("stats"); s != doc.end()) {
        if (!s->is_object()) return MakeError(where + ": field \"stats\"", "expected an object");
        out.stats = *s;
    }
    auto spheres = doc.find("spheres");
    if (spheres == doc.end() || !spheres->is_array()) {
        return MakeError(where + ": field \"spheres\"", "missing or not an array");
    }
    if (spheres->empty()) return MakeError(where + ": field \"spheres\"", "is empty");
    out.spheres.reserve(spheres->size());
    for (size_t i = 0; i < spheres->size(); ++i) {
        const auto& e = (*spheres)[i];
        std::string field = where + ": field \"spheres\"[" + std::to_string(i) + "]";
        if (!e.is_array() || e.size() != 4) return MakeError(field, "expected [x, y, z, r]");
        float v[4];
        for (int k = 0; k < 4; ++k) {
            if (!e[k].is_number()) return MakeError(field, "expected four numbers [x, y, z, r]");
            double x = e[k].get<double>();
            v[k] = float(x);
            if (!std::isfinite(x) || !std::isfinite(v[k])) {
                return MakeError(field, "non-finite or out-of-range number");
            }
        }
        if (!(v[3] > 0)) return MakeError(field, "radius must be > 0");
        out.spheres.push_back({Vec3f(v[0], v[1], v[2]), v[3]});
    }
    return out;
}

Result<SphereFile> ReadSphereFile(const std::filesystem::path& file) {
    SPHOCC_TRY(std::string text, ReadFile(file, size_t(1) << 30));
    return ParseSphereFile(text, file.string());
}

std::string FormatSphereFile(const SphereFile& contents) {
    // Hand-assembled so that each sphere sits on one line; the header goes through nlohmann.
    nlohmann::json header = nlohmann::json::object();
    header["format"] = kSphereFormatName;
    header["version"] = kSphereFormatVersion;
    header["mesh"] = contents.mesh;
    header["parameters"] = contents.parameters;
    header["stats"] = contents.stats;
    std::string text = "{\n";
    for (const char* key : {"format", "version", "mesh", "parameters", "stats"}) {
        text += "  \"" + std::string(key) + "\": " + header[key].dump() + ",\n";
    }
    text += "  \"spheres\": [\n";
    for (size_t i = 0; i < contents.spheres.size(); ++i) {
        const Sphere& s = contents.spheres[i];
        nlohmann::json row = {ShortestDouble(s.centre.x), ShortestDouble(s.centre.y),
                              ShortestDouble(s.centre.z), ShortestDouble(s.radius)};
        text += "    " + row.dump() + (i + 1 < contents.spheres.size() ? ",\n" : "\n");
    }
    text += "  ]\n}\n";
    return text;
}

Status WriteSphereFile(const std::filesystem::path& file, const SphereFile& contents) {
    if (contents.spheres.empty()) return MakeError(file.string(), "no spheres to write");
    for (size_t i = 0; i < contents.spheres.size(); ++i) {
        if (!ValidSphere(contents.spheres[i])) {
            return MakeError(file.string(), "sphere " + std::to_string(i) +
                                                " has a non-finite value or a radius <= 0");
        }
    }
    return WriteFileAtomic(file, FormatSphereFile(contents));
}

}  // namespace sphocc
