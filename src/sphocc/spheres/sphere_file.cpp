// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Reading and writing sphere-set files (docs/sphere-format.md): the JSON file, spheretree's .sph
// and icosphere meshes.
#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <utility>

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

// The first sphere that is not finite with r > 0, as an error naming `where`.
Status CheckSpheres(std::span<const Sphere> spheres, const std::string& where) {
    if (spheres.empty()) return MakeError(where, "no spheres to write");
    for (size_t i = 0; i < spheres.size(); ++i) {
        if (!ValidSphere(spheres[i])) {
            return MakeError(
                where, "sphere " + std::to_string(i) + " has a non-finite value or a radius <= 0");
        }
    }
    return {};
}

// The shortest text that reads back as float f.
std::string FloatText(float f) {
    char buffer[64];
    auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, f);
    return std::string(buffer, end);
}

std::string LowerExtension(const std::filesystem::path& file) {
    std::string ext = file.extension().string();
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    return ext;
}

// .sph reading -----------------------------------------------------------------------------------

// One number of a .sph line: what sscanf's %f takes from spheretree's own files (an optional
// sign, digits, a point, an exponent), finite and within float range.
bool ParseSphNumber(std::string_view t, float* out) {
    if (!t.empty() && t[0] == '+') t.remove_prefix(1);
    if (t.empty() || !(std::isdigit((unsigned char)t.back()) || t.back() == '.')) return false;
    double d = 0;
    auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), d);
    if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(d)) return false;
    if (std::abs(d) > double(std::numeric_limits<float>::max())) return false;
    *out = float(d);
    return true;
}

bool ParseSphInt(std::string_view t, long long* out) {
    auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), *out);
    return ec == std::errc() && end == t.data() + t.size();
}

// Splits a line into whitespace-separated fields (space, tab, CR, vertical tab, form feed).
std::vector<std::string_view> Fields(std::string_view line) {
    std::vector<std::string_view> out;
    size_t i = 0;
    auto space = [](char c) {
        return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
    };
    while (i < line.size()) {
        while (i < line.size() && space(line[i])) ++i;
        size_t j = i;
        while (j < line.size() && !space(line[j])) ++j;
        if (j > i) out.push_back(line.substr(i, j - i));
        i = j;
    }
    return out;
}

// Icospheres and mesh files
// --------------------------------------------------------------------------

// The unit icosphere: an icosahedron subdivided twice, vertices on the unit sphere (normalised in
// double precision), triangles wound outward.
const TriangleMesh& UnitIcosphere() {
    static const TriangleMesh mesh = [] {
        const double g = (1.0 + std::sqrt(5.0)) / 2.0;
        std::vector<Vec3d> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                                {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                                {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
        std::vector<std::array<uint32_t, 3>> f = {
            {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
            {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
            {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
        for (Vec3d& p : v) p = Normalize(p);
        for (int level = 0; level < 2; ++level) {
            std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
            auto midpoint = [&](uint32_t a, uint32_t b) {
                auto key = std::minmax(a, b);
                auto [it, fresh] = mid.emplace(key, uint32_t(v.size()));
                if (fresh) v.push_back(Normalize(v[a] + v[b]));
                return it->second;
            };
            std::vector<std::array<uint32_t, 3>> next;
            for (const auto& t : f) {
                uint32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]),
                         ca = midpoint(t[2], t[0]);
                next.push_back({t[0], ab, ca});
                next.push_back({t[1], bc, ab});
                next.push_back({t[2], ca, bc});
                next.push_back({ab, bc, ca});
            }
            f = std::move(next);
        }
        TriangleMesh m;
        for (const Vec3d& p : v) m.positions.push_back(Vec3f(p));
        for (auto t : f) {
            // Outward: the normal points the way of the face's centre.
            const Vec3d a = v[t[0]], b = v[t[1]], c = v[t[2]];
            if (Dot(Cross(b - a, c - a), a + b + c) < 0) std::swap(t[1], t[2]);
            m.triangles.push_back(t);
        }
        return m;
    }();
    return mesh;
}

// Appends the little-endian bytes of a 4-byte value.
template <typename T>
void PutLe(std::string& out, T value) {
    static_assert(sizeof(T) == 4);
    uint32_t u;
    std::memcpy(&u, &value, 4);
    for (int i = 0; i < 4; ++i) out.push_back(char((u >> (8 * i)) & 0xff));
}

std::string FormatObj(const TriangleMesh& mesh, size_t nSpheres) {
    const size_t perV = UnitIcosphere().positions.size();
    const size_t perT = UnitIcosphere().triangles.size();
    // One object per sphere while sphocc's own OBJ reader takes that many (10000 parts).
    const bool named = nSpheres <= 10000;
    std::string out = "# sphocc sphere set: " + std::to_string(nSpheres) +
                      " spheres as icospheres (" + std::to_string(perT) + " triangles each)\n";
    if (!named) out += "o spheres\n";
    for (size_t s = 0; s < nSpheres; ++s) {
        if (named) out += "o sphere_" + std::to_string(s) + "\n";
        for (size_t i = s * perV; i < (s + 1) * perV; ++i) {
            const Vec3f& p = mesh.positions[i];
            out += "v " + FloatText(p.x) + " " + FloatText(p.y) + " " + FloatText(p.z) + "\n";
        }
        for (size_t i = s * perT; i < (s + 1) * perT; ++i) {
            const auto& t = mesh.triangles[i];
            out += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " +
                   std::to_string(t[2] + 1) + "\n";
        }
    }
    return out;
}

std::string FormatPly(const TriangleMesh& mesh, size_t nSpheres) {
    std::string out = "ply\nformat binary_little_endian 1.0\ncomment sphocc sphere set: " +
                      std::to_string(nSpheres) + " spheres as icospheres\nelement vertex " +
                      std::to_string(mesh.positions.size()) +
                      "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                      std::to_string(mesh.triangles.size()) +
                      "\nproperty list uchar int vertex_indices\nend_header\n";
    out.reserve(out.size() + mesh.positions.size() * 12 + mesh.triangles.size() * 13);
    for (const Vec3f& p : mesh.positions) {
        PutLe(out, p.x);
        PutLe(out, p.y);
        PutLe(out, p.z);
    }
    for (const auto& t : mesh.triangles) {
        out.push_back(char(3));
        for (uint32_t i : t) PutLe(out, int32_t(i));
    }
    return out;
}

// glTF 2.0 binary: the header (magic "glTF", version 2, length), a JSON chunk padded with spaces
// and a BIN chunk padded with zeros, each to a multiple of 4 bytes.
std::string FormatGlb(std::span<const Sphere> spheres) {
    const TriangleMesh& ico = UnitIcosphere();
    std::string bin;
    for (const Vec3f& p : ico.positions) PutLe(bin, p.x), PutLe(bin, p.y), PutLe(bin, p.z);
    const size_t positionBytes = bin.size();
    for (const Vec3f& p : ico.positions) PutLe(bin, p.x), PutLe(bin, p.y), PutLe(bin, p.z);
    const size_t indexOffset = bin.size();
    for (const auto& t : ico.triangles)
        for (uint32_t i : t) PutLe(bin, i);
    const size_t indexBytes = bin.size() - indexOffset;
    Bounds3f box = ico.Bounds();
    using nlohmann::json;
    auto vec = [](const Vec3f& p) { return json::array({double(p.x), double(p.y), double(p.z)}); };
    json nodes = json::array();
    json children = json::array();
    for (size_t i = 0; i < spheres.size(); ++i) {
        const Sphere& s = spheres[i];
        const double r = ShortestDouble(s.radius);
        nodes.push_back(
            {{"name", "sphere_" + std::to_string(i)},
             {"mesh", 0},
             {"translation",
              {ShortestDouble(s.centre.x), ShortestDouble(s.centre.y), ShortestDouble(s.centre.z)}},
             {"scale", {r, r, r}}});
        children.push_back(i);
    }
    nodes.push_back({{"name", "spheres"}, {"children", children}});
    json doc = {
        {"asset", {{"version", "2.0"}, {"generator", "sphocc"}}},
        {"scene", 0},
        {"scenes", json::array({{{"nodes", json::array({spheres.size()})}}})},
        {"nodes", nodes},
        {"meshes", json::array({{{"name", "icosphere"},
                                 {"primitives",
                                  json::array({{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}},
                                                {"indices", 2},
                                                {"mode", 4}}})}}})},
        {"buffers", json::array({{{"byteLength", bin.size()}}})},
        {"bufferViews",
         json::array(
             {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", positionBytes}, {"target", 34962}},
              {{"buffer", 0},
               {"byteOffset", positionBytes},
               {"byteLength", positionBytes},
               {"target", 34962}},
              {{"buffer", 0},
               {"byteOffset", indexOffset},
               {"byteLength", indexBytes},
               {"target", 34963}}})},
        {"accessors", json::array({{{"bufferView", 0},
                                    {"componentType", 5126},
                                    {"count", ico.positions.size()},
                                    {"type", "VEC3"},
                                    {"min", vec(box.lower)},
                                    {"max", vec(box.upper)}},
                                   {{"bufferView", 1},
                                    {"componentType", 5126},
                                    {"count", ico.positions.size()},
                                    {"type", "VEC3"}},
                                   {{"bufferView", 2},
                                    {"componentType", 5125},
                                    {"count", ico.triangles.size() * 3},
                                    {"type", "SCALAR"}}})},
    };
    std::string text = doc.dump();
    while (text.size() % 4) text.push_back(' ');
    while (bin.size() % 4) bin.push_back('\0');
    std::string out;
    PutLe(out, uint32_t(0x46546C67));  // "glTF"
    PutLe(out, uint32_t(2));
    PutLe(out, uint32_t(12 + 8 + text.size() + 8 + bin.size()));
    PutLe(out, uint32_t(text.size()));
    PutLe(out, uint32_t(0x4E4F534A));  // "JSON"
    out += text;
    PutLe(out, uint32_t(bin.size()));
    PutLe(out, uint32_t(0x004E4942));  // "BIN"
    out += bin;
    return out;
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
    if (LowerExtension(file) == ".sph") {
        SPHOCC_TRY(SphTree tree, ParseSph(text, file.string()));
        const size_t level = tree.DeepestLevel();
        SphereFile out;
        out.parameters = {
            {"format", "sph"}, {"levels", tree.levels}, {"degree", tree.degree}, {"level", level}};
        out.spheres = std::move(tree.levelSpheres[level]);
        return out;
    }
    return ParseSphereFile(text, file.string());
}

size_t SphTree::DeepestLevel() const {
    for (size_t l = levelSpheres.size(); l-- > 0;) {
        if (!levelSpheres[l].empty()) return l;
    }
    return 0;
}

Result<SphTree> ParseSph(std::string_view text, const std::string& where) {
    SphTree tree;
    size_t pos = 0, lineNo = 0;
    // The next line that is not blank, split into fields; false at the end of the text.
    std::vector<std::string_view> f;
    auto next = [&]() {
        while (pos < text.size()) {
            size_t end = text.find('\n', pos);
            if (end == std::string_view::npos) end = text.size();
            std::string_view line = text.substr(pos, end - pos);
            pos = end + 1;
            ++lineNo;
            f = Fields(line);
            if (!f.empty()) return true;
        }
        return false;
    };
    auto at = [&]() { return where + ":" + std::to_string(lineNo); };
    if (!next()) return MakeError(where, "empty file, expected a line \"levels degree\"");
    long long levels = 0, degree = 0;
    if (f.size() != 2 || !ParseSphInt(f[0], &levels) || !ParseSphInt(f[1], &degree)) {
        return MakeError(at(), "expected the header \"levels degree\" (two integers)");
    }
    if (levels < 1) return MakeError(at(), "levels must be at least 1");
    if (levels > kMaxSphLevels) {
        return MakeError(at(), "levels must be at most " + std::to_string(kMaxSphLevels));
    }
    if (degree < 1) return MakeError(at(), "degree must be at least 1");
    // Nodes per level, and their total, checked against the limit before anything is read.
    std::vector<long long> perLevel;
    long long total = 0, n = 1;
    for (long long l = 0; l < levels; ++l) {
        if (total + n > kMaxSphNodes) {
            return MakeError(at(), std::to_string(levels) + " levels of degree " +
                                       std::to_string(degree) + " make more than " +
                                       std::to_string(kMaxSphNodes) + " nodes, the limit");
        }
        perLevel.push_back(n);
        total += n;
        if (l + 1 < levels) n = n > kMaxSphNodes / degree ? kMaxSphNodes + 1 : n * degree;
    }
    tree.levels = int(levels);
    tree.degree = int(degree);
    tree.levelSpheres.resize(size_t(levels));
    long long read = 0;
    for (long long l = 0; l < levels; ++l) {
        for (long long i = 0; i < perLevel[size_t(l)]; ++i, ++read) {
            if (!next()) {
                return MakeError(where, "ends after " + std::to_string(read) + " of the " +
                                            std::to_string(total) + " nodes that " +
                                            std::to_string(levels) + " levels of degree " +
                                            std::to_string(degree) + " need");
            }
            const size_t k = f.size();
            if (k != 4 && k != 5 && k != 9 && k != 10) {
                return MakeError(at(), "expected 4, 5, 9 or 10 numbers (x y z r ...), got " +
                                           std::to_string(k) + " fields");
            }
            float v[4];
            static const char* kNames[] = {"x", "y", "z", "r"};
            for (size_t c = 0; c < k; ++c) {
                float x;
                if (!ParseSphNumber(f[c], &x)) {
                    return MakeError(at(), "field " + std::to_string(c + 1) +
                                               (c < 4 ? std::string(" (") + kNames[c] + ")" : "") +
                                               " is not a finite number in float range");
                }
                if (c < 4) v[c] = x;
            }
            if (v[3] > 0) tree.levelSpheres[size_t(l)].push_back({Vec3f(v[0], v[1], v[2]), v[3]});
        }
    }
    if (next()) {
        return MakeError(at(), "more lines after the last of the " + std::to_string(total) +
                                   " nodes (" + std::to_string(levels) + " levels of degree " +
                                   std::to_string(degree) + ")");
    }
    if (tree.levelSpheres[tree.DeepestLevel()].empty()) {
        return MakeError(where,
                         "no sphere with r > 0 in any of the " + std::to_string(total) + " nodes");
    }
    return tree;
}

Result<std::string> FormatSph(std::span<const Sphere> spheres, const std::string& where) {
    SPHOCC_TRY_STATUS(CheckSpheres(spheres, where));
    // The bounding sphere: the centres' mean, and the farthest reach from it, rounded up.
    Vec3d c(0.0);
    for (const Sphere& s : spheres) c = c + Vec3d(s.centre);
    c = c / double(spheres.size());
    double reach = 0;
    for (const Sphere& s : spheres) reach = std::max(reach, Length(Vec3d(s.centre) - c) + s.radius);
    const Vec3f cf(c);
    double r = reach + Length(Vec3d(cf) - c);
    float rf = float(r);
    if (double(rf) < r) rf = std::nextafter(rf, std::numeric_limits<float>::infinity());
    if (!std::isfinite(rf) || !IsFinite(cf)) {
        return MakeError(where, "the set's bounding sphere is beyond float range");
    }
    std::string out = "2 " + std::to_string(spheres.size()) + "\n";
    auto line = [&](const Vec3f& p, float radius) {
        out += FloatText(p.x) + " " + FloatText(p.y) + " " + FloatText(p.z) + " " +
               FloatText(radius) + " 1\n";
    };
    line(cf, rf);
    for (const Sphere& s : spheres) line(s.centre, s.radius);
    return out;
}

TriangleMesh SpheresAsMesh(std::span<const Sphere> spheres) {
    const TriangleMesh& ico = UnitIcosphere();
    TriangleMesh out;
    out.positions.reserve(spheres.size() * ico.positions.size());
    out.triangles.reserve(spheres.size() * ico.triangles.size());
    for (const Sphere& s : spheres) {
        const uint32_t base = uint32_t(out.positions.size());
        for (const Vec3f& p : ico.positions) {
            out.positions.push_back(Vec3f(Vec3d(s.centre) + Vec3d(p) * double(s.radius)));
        }
        for (const auto& t : ico.triangles) {
            out.triangles.push_back({base + t[0], base + t[1], base + t[2]});
        }
    }
    return out;
}

SphereOutputKind SphereOutputKindOf(const std::filesystem::path& file) {
    const std::string ext = LowerExtension(file);
    if (ext == ".sph") return SphereOutputKind::Sph;
    if (ext == ".obj") return SphereOutputKind::Obj;
    if (ext == ".ply") return SphereOutputKind::Ply;
    if (ext == ".glb") return SphereOutputKind::Glb;
    return SphereOutputKind::Json;
}

Status WriteSphereSet(const std::filesystem::path& file, const SphereFile& contents) {
    const SphereOutputKind kind = SphereOutputKindOf(file);
    if (kind == SphereOutputKind::Json) return WriteSphereFile(file, contents);
    SPHOCC_TRY_STATUS(CheckSpheres(contents.spheres, file.string()));
    // The meshes' vertex indices are 32-bit.
    const size_t maxSpheres = (size_t(1) << 31) / UnitIcosphere().positions.size();
    if (kind != SphereOutputKind::Sph && contents.spheres.size() > maxSpheres) {
        return MakeError(file.string(), std::to_string(contents.spheres.size()) +
                                            " spheres are more than a mesh file holds (" +
                                            std::to_string(maxSpheres) + ")");
    }
    std::string text;
    switch (kind) {
        case SphereOutputKind::Sph: {
            SPHOCC_TRY(text, FormatSph(contents.spheres, file.string()));
            break;
        }
        case SphereOutputKind::Obj:
            text = FormatObj(SpheresAsMesh(contents.spheres), contents.spheres.size());
            break;
        case SphereOutputKind::Ply:
            text = FormatPly(SpheresAsMesh(contents.spheres), contents.spheres.size());
            break;
        default:
            text = FormatGlb(contents.spheres);
            break;
    }
    return WriteFileAtomic(file, text);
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
    SPHOCC_TRY_STATUS(CheckSpheres(contents.spheres, file.string()));
    return WriteFileAtomic(file, FormatSphereFile(contents));
}

}  // namespace sphocc
