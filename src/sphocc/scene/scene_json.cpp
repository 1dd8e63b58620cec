// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The scene parser behind scene_json.h: strict JSON reading with field paths in every error.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include <sphocc/core/file.h>
#include <sphocc/core/json_strict.h>
#include <sphocc/core/log.h>
#include <sphocc/image/image_io.h>
#include <sphocc/mesh/mesh_surface.h>
#include <sphocc/scene/builtin_scenes.h>
#include <sphocc/scene/gltf_scene.h>
#include <sphocc/scene/mesh_materials.h>
#include <sphocc/scene/scene_json.h>

namespace sphocc {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Thrown inside the parser only, caught by ParseScene: `path` is the JSON field path.
using FieldError = JsonFieldError;

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
    throw FieldError{path, what};
}

std::string Join(const std::string& parent, const std::string& key) {
    return JsonPathJoin(parent, key);
}
std::string Index(const std::string& parent, size_t i) { return JsonPathIndex(parent, i); }

std::string TypeName(const json& v) {
    switch (v.type()) {
        case json::value_t::null:
            return "null";
        case json::value_t::object:
            return "an object";
        case json::value_t::array:
            return "an array";
        case json::value_t::string:
            return "a string";
        case json::value_t::boolean:
            return "a boolean";
        case json::value_t::number_integer:
        case json::value_t::number_unsigned:
            return "an integer";
        case json::value_t::number_float:
            return "a number";
        default:
            return "an unsupported value";
    }
}

std::string Num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.9g", v);
    return buf;
}

// Field readers: each checks the type and range and names the field path when it fails.
void CheckKeys(const json& obj, const std::string& path,
               std::initializer_list<const char*> allowed) {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
        bool known = std::any_of(allowed.begin(), allowed.end(),
                                 [&](const char* k) { return it.key() == k; });
        if (!known) {
            std::string list;
            for (const char* k : allowed) list += (list.empty() ? "" : ", ") + std::string(k);
            Fail(Join(path, it.key()), "unknown key (expected one of: " + list + ")");
        }
    }
}

const json& Object(const json& v, const std::string& path) {
    if (!v.is_object()) Fail(path, "expected an object, got " + TypeName(v));
    return v;
}

const json* Find(const json& obj, const char* key) {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
}

double Number(const json& v, const std::string& path, double lo, double hi) {
    if (!v.is_number()) Fail(path, "expected a number, got " + TypeName(v));
    double x = v.get<double>();
    if (!std::isfinite(x)) Fail(path, "expected a finite number");
    if (x < lo || x > hi)
        Fail(path, Num(x) + " is outside the allowed range [" + Num(lo) + ", " + Num(hi) + "]");
    return x;
}

long long Integer(const json& v, const std::string& path, long long lo, long long hi) {
    if (!v.is_number()) Fail(path, "expected an integer, got " + TypeName(v));
    long long x;
    if (v.is_number_unsigned()) {
        uint64_t u = v.get<uint64_t>();
        if (u > uint64_t(hi)) {
            Fail(path, std::to_string(u) + " exceeds the limit of " + std::to_string(hi));
        }
        x = (long long)u;
    } else if (v.is_number_integer()) {
        x = v.get<long long>();
    } else {
        double d = v.get<double>();
        if (!std::isfinite(d) || d != std::floor(d))
            Fail(path, "expected an integer, got " + Num(d));
        if (d > double(hi)) Fail(path, Num(d) + " exceeds the limit of " + std::to_string(hi));
        if (d < double(lo)) Fail(path, Num(d) + " is below the minimum of " + std::to_string(lo));
        x = (long long)d;
    }
    if (x > hi) Fail(path, std::to_string(x) + " exceeds the limit of " + std::to_string(hi));
    if (x < lo) Fail(path, std::to_string(x) + " is below the minimum of " + std::to_string(lo));
    return x;
}

uint64_t Seed(const json& v, const std::string& path) {
    if (v.is_number_unsigned()) return v.get<uint64_t>();
    if (v.is_number_integer() && v.get<long long>() >= 0) return uint64_t(v.get<long long>());
    if (v.is_number_integer()) Fail(path, "expected a non-negative integer");
    if (v.is_number_float()) {
        double d = v.get<double>();
        if (std::isfinite(d) && d >= 0 && d == std::floor(d) && d < 0x1p53) return uint64_t(d);
    }
    Fail(path, "expected a non-negative integer, got " + TypeName(v));
}

bool Bool(const json& v, const std::string& path) {
    if (!v.is_boolean()) Fail(path, "expected true or false, got " + TypeName(v));
    return v.get<bool>();
}

std::string String(const json& v, const std::string& path) {
    if (!v.is_string()) Fail(path, "expected a string, got " + TypeName(v));
    std::string s = v.get<std::string>();
    if (s.empty()) Fail(path, "must not be empty");
    if (s.find('\0') != std::string::npos) Fail(path, "must not contain NUL characters");
    return s;
}

Vec3f Vec3(const json& v, const std::string& path, double lo, double hi) {
    if (!v.is_array() || v.size() != 3) {
        Fail(path, "expected an array of 3 numbers, got " +
                       (v.is_array() ? "an array of " + std::to_string(v.size()) : TypeName(v)));
    }
    Vec3f out;
    for (int i = 0; i < 3; ++i) out[i] = float(Number(v[i], Index(path, i), lo, hi));
    return out;
}

// A number s (meaning [s, s, s]) or an array of 3 numbers.
Vec3f Vec3OrScalar(const json& v, const std::string& path, double lo, double hi) {
    if (v.is_number()) return Vec3f(float(Number(v, path, lo, hi)));
    if (!v.is_array() || v.size() != 3) {
        Fail(path, "expected a number or an array of 3 numbers, got " +
                       (v.is_array() ? "an array of " + std::to_string(v.size()) : TypeName(v)));
    }
    return Vec3(v, path, lo, hi);
}

// Coordinates: finite and within +-1e9 (so that products in the renderer stay finite in float).
constexpr double kMaxCoordinate = 1e9;

// A path the scene names, resolved once, relative to the scene file's folder. `..` is left to
// the operating system, which follows a symlinked folder to its target before going up: a
// lexical normalisation would drop "link/.." and look beside the link instead (docs/robustness.md,
// "Paths in a scene").
fs::path ResolvePath(const std::string& name, const fs::path& base) {
    fs::path p(name);
    if (p.is_relative() && base != ".") p = base / p;
    return p;
}

// Materials of mesh files
// ---------------------------------------------------------------------------

// The albedo a glTF mesh file's material gives (docs/scene-format.md, "Materials of mesh
// files"): the baseColorFactor of its one material (OBJ and PLY files: mesh_materials.h). Nothing
// when the file names no such material, or several (one object has one albedo; a warning names the
// object). What the reader of glTF scenes would also take from the file (a base colour texture,
// vertex colours, emission when the object gives none) is not read: one warning names the object
// and points to an "import". `field` names the mesh in errors.
std::optional<Vec3f> MeshFileAlbedo(const fs::path& file, const std::string& object,
                                    const std::string& field, bool emissionGiven) {
    std::string ext = file.extension().string();
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    Result<std::string> text = ReadFile(file);
    if (!text) return std::nullopt;  // LoadMesh read it a moment ago; nothing more to add
    auto several = [&](size_t n, const char* what) {
        LogWarning(
            "%s: object \"%s\": the mesh uses %zu %s; per-face materials are not "
            "supported, so it takes the default albedo 0.8 (give \"albedo\" to set one)",
            file.string().c_str(), object.c_str(), n, what);
    };
    if (ext != ".gltf" && ext != ".glb") return std::nullopt;
    std::string doc = *text;
    if (ext == ".glb") {  // the JSON chunk: 12-byte header, then length and type "JSON"
        auto u32 = [&](size_t at) {
            uint32_t v = 0;
            for (int i = 3; i >= 0; --i) v = (v << 8) | uint8_t(doc[at + i]);
            return v;
        };
        if (doc.size() < 20 || doc.compare(0, 4, "glTF") != 0 || u32(16) != 0x4E4F534Au ||
            u32(12) > doc.size() - 20) {
            return std::nullopt;  // assimp's reader took it; nothing here to read
        }
        doc = doc.substr(20, u32(12));
    }
    json g = json::parse(doc, nullptr, false);
    if (g.is_discarded() || !g.is_object()) return std::nullopt;
    std::set<long long> used;  // material indices of the primitives; -1 = none
    bool colours = false;      // a primitive has COLOR_0
    if (auto m = g.find("meshes"); m != g.end() && m->is_array()) {
        for (const json& mesh : *m) {
            if (!mesh.is_object() || !mesh.contains("primitives")) continue;
            const json& prims = mesh["primitives"];
            if (!prims.is_array()) continue;
            for (const json& p : prims) {
                auto mat = p.is_object() ? p.find("material") : p.end();
                used.insert(p.is_object() && mat != p.end() && mat->is_number_integer()
                                ? mat->get<long long>()
                                : -1);
                auto attrs = p.is_object() ? p.find("attributes") : p.end();
                colours = colours ||
                          (attrs != p.end() && attrs->is_object() && attrs->contains("COLOR_0"));
            }
        }
    }
    auto mats = g.find("materials");
    const bool materials = mats != g.end() && mats->is_array();
    // What a glTF scene's reader would render and a "mesh" leaves out (docs/scene-format.md).
    bool texture = false, emission = false;
    for (long long i : used) {
        if (!materials || i < 0 || size_t(i) >= mats->size() || !(*mats)[size_t(i)].is_object())
            continue;
        const json& mat = (*mats)[size_t(i)];
        auto pbr = mat.find("pbrMetallicRoughness");
        texture =
            texture || (pbr != mat.end() && pbr->is_object() && pbr->contains("baseColorTexture"));
        auto e = mat.find("emissiveFactor");
        if (e != mat.end() && e->is_array()) {
            for (const json& x : *e) emission = emission || (x.is_number() && x.get<double>() > 0);
        }
    }
    std::vector<std::string> unread;
    if (texture) unread.push_back("its base colour texture");
    if (colours) unread.push_back("its vertex colours (COLOR_0)");
    if (emission && !emissionGiven) unread.push_back("its emission");
    if (!unread.empty()) {
        std::string list = unread[0];
        for (size_t i = 1; i < unread.size(); ++i) {
            list += (i + 1 == unread.size() ? " and " : ", ") + unread[i];
        }
        LogWarning(
            "%s: object \"%s\": a glTF \"mesh\" gives the object its geometry and base colour "
            "factor only, not %s (an \"import\" of the file renders them)",
            file.string().c_str(), object.c_str(), list.c_str());
    }
    if (used.size() > 1) {
        several(used.size(), "materials (counting primitives without one)");
        return std::nullopt;
    }
    if (used.empty() || *used.begin() < 0) return std::nullopt;
    const long long index = *used.begin();
    if (!materials || size_t(index) >= mats->size()) return std::nullopt;
    const json& mat = (*mats)[size_t(index)];
    const std::string path = field + ": " + file.filename().string() + ": materials[" +
                             std::to_string(index) + "].pbrMetallicRoughness.baseColorFactor";
    if (!mat.is_object() || !mat.contains("pbrMetallicRoughness")) return std::nullopt;
    const json& pbr = mat["pbrMetallicRoughness"];
    if (!pbr.is_object()) return std::nullopt;
    auto f = pbr.find("baseColorFactor");
    if (f == pbr.end()) return std::nullopt;
    if (!f->is_array() || f->size() != 4) Fail(path, "expected an array of 4 numbers");
    Vec3f c;
    for (int k = 0; k < 3; ++k)
        c[k] = float(Number((*f)[k], path + "[" + std::to_string(k) + "]", 0.0, 1.0));
    return c;
}

// Reading the document ----------------------------------------------------------------------------

class SceneReader {
  public:
    SceneReader(const fs::path& file, long long maxTriangles)
        : file_(file), maxTriangles_(maxTriangles) {
        base_ = file.parent_path();
        if (base_.empty()) base_ = ".";
    }

    Scene Read(const json& root) {
        Object(root, "(top level)");
        CheckKeys(root, "",
                  {"format", "version", "description", "camera", "objects", "render", "frames",
                   "lights", "defaults"});
        if (const json* f = Find(root, "format")) {
            std::string format = String(*f, "format");
            if (format != kSceneFormatName) {
                Fail("format",
                     "expected \"" + std::string(kSceneFormatName) + "\", got \"" + format + "\"");
            }
        }
        if (const json* v = Find(root, "version")) {
            long long version = Integer(*v, "version", 1, std::numeric_limits<int>::max());
            version_ = int(version);
            if (version > kSceneFormatVersion) {
                Fail("version", "version " + std::to_string(version) +
                                    " is newer than this sphocc reads (up to " +
                                    std::to_string(kSceneFormatVersion) + ")");
            }
        }
        if (const json* d = Find(root, "description")) {
            if (!d->is_string()) Fail("description", "expected a string, got " + TypeName(*d));
        }
        Scene scene;
        scene.file = file_;
        // Without a camera of its own, a scene that imports a glTF file looks through the first
        // import's camera (ReadImport).
        const json* camera = Find(root, "camera");
        const json* objects = Find(root, "objects");
        if (!camera && !ImportsAny(objects)) Fail("camera", "missing (every scene needs a camera)");
        if (camera) scene.camera = ReadCamera(*camera, "camera");
        ownCamera_ = camera != nullptr;
        if (!objects) Fail("objects", "missing (every scene needs objects)");
        if (const json* d = Find(root, "defaults")) ReadDefaults(*d, "defaults");
        ReadObjects(*objects, "objects", scene);
        if (!camera) scene.camera = *importCamera_;
        if (const json* lights = Find(root, "lights")) ReadLights(*lights, "lights", scene);
        // The imports' point and spot lights, after the scene's own.
        if (scene.lights.size() + importLights_.size() > size_t(kMaxSceneLights)) {
            Fail("lights", std::to_string(scene.lights.size() + importLights_.size()) +
                               " lights with the imported ones exceed the limit of " +
                               std::to_string(kMaxSceneLights));
        }
        scene.lights.insert(scene.lights.end(), importLights_.begin(), importLights_.end());
        scene.inputs = std::move(inputs_);
        bool anyLight = !scene.lights.empty() ||
                        std::any_of(scene.objects.begin(), scene.objects.end(),
                                    [](const SceneObject& o) { return o.IsEmitter(); });
        if (!anyLight) {
            // The imported files need not light themselves (ReadImport): one error here.
            Fail("objects", std::string("no object emits light (give one an \"emission\"") +
                                (ImportsAny(objects)
                                     ? "; the imported files have no emissive material, and no "
                                       "point or spot light joins the scene)"
                                     : ")"));
        }
        if (const json* render = Find(root, "render")) {
            scene.render = ReadRender(*render, "render");
        }
        if (const json* frames = Find(root, "frames")) {
            RequireVersion3("frames");
            Object(*frames, "frames");
            CheckKeys(*frames, "frames", {"start", "end"});
            FrameRange r;
            for (auto [key, value] : {std::pair{"start", &r.start}, std::pair{"end", &r.end}}) {
                const json* x = Find(*frames, key);
                if (!x) Fail("frames", std::string("needs \"") + key + "\"");
                *value = int(Integer(*x, Join("frames", key), 0, kMaxFrame));
            }
            if (r.end < r.start) {
                Fail("frames.end",
                     "must not be before frames.start (" + std::to_string(r.start) + ")");
            }
            scene.frames = r;
        }
        return scene;
    }

  private:
    Camera ReadCamera(const json& v, const std::string& path) {
        Object(v, path);
        CheckKeys(v, path, {"position", "look_at", "up", "fov_y_deg", "width", "height"});
        Camera c;
        const json* position = Find(v, "position");
        const json* lookAt = Find(v, "look_at");
        if (!position) Fail(Join(path, "position"), "missing");
        if (!lookAt) Fail(Join(path, "look_at"), "missing");
        c.position = Vec3(*position, Join(path, "position"), -kMaxCoordinate, kMaxCoordinate);
        c.lookAt = Vec3(*lookAt, Join(path, "look_at"), -kMaxCoordinate, kMaxCoordinate);
        if (const json* up = Find(v, "up")) {
            c.up = Vec3(*up, Join(path, "up"), -kMaxCoordinate, kMaxCoordinate);
        }
        if (const json* fov = Find(v, "fov_y_deg")) {
            c.fovYDeg = float(Number(*fov, Join(path, "fov_y_deg"), 0.001, 179.0));
        }
        if (const json* w = Find(v, "width")) {
            c.width = int(Integer(*w, Join(path, "width"), 1, kMaxImageSide));
        }
        if (const json* h = Find(v, "height")) {
            c.height = int(Integer(*h, Join(path, "height"), 1, kMaxImageSide));
        }
        Vec3d forward = Vec3d(c.lookAt) - Vec3d(c.position);
        if (Length(forward) == 0.0) Fail(Join(path, "look_at"), "is the same point as position");
        Vec3d up(c.up);
        if (Length(up) == 0.0) Fail(Join(path, "up"), "must not be the zero vector");
        if (Length(Cross(Normalize(forward), Normalize(up))) < 1e-6) {
            Fail(Join(path, "up"), "is parallel to the viewing direction (look_at - position)");
        }
        Status size = CheckImageSize(c.width, c.height, "");
        if (!size) Fail(path, size.error().what);
        return c;
    }

    RenderSettings ReadRender(const json& v, const std::string& path) {
        Object(v, path);
        CheckKeys(v, path, {"photons", "light_samples", "spp", "seed", "clamp", "max_bounces"});
        RenderSettings r;
        if (const json* x = Find(v, "photons")) {
            r.photons = int(Integer(*x, Join(path, "photons"), 0, kMaxPhotons));
        }
        if (const json* x = Find(v, "light_samples")) {
            r.lightSamples = int(Integer(*x, Join(path, "light_samples"), 0, kMaxLightSamples));
        }
        if (const json* x = Find(v, "spp")) r.spp = int(Integer(*x, Join(path, "spp"), 1, kMaxSpp));
        if (const json* x = Find(v, "seed")) r.seed = Seed(*x, Join(path, "seed"));
        if (const json* x = Find(v, "clamp")) {
            // A number > 0, 0 for the scene-derived default, or "none" to disable clamping.
            if (x->is_string() && x->get<std::string>() == "none") {
                r.clamp = std::numeric_limits<float>::infinity();
            } else if (x->is_string()) {
                Fail(Join(path, "clamp"), "expected a number or \"none\"");
            } else {
                r.clamp = float(Number(*x, Join(path, "clamp"), 0.0, 1e30));
            }
        }
        if (const json* x = Find(v, "max_bounces")) {
            r.maxBounces = int(Integer(*x, Join(path, "max_bounces"), 1, kMaxBouncesLimit));
        }
        return r;
    }

    // "lights": point and spot lights (version 4). Intensity in W / sr (scene units), a spot's
    // direction normalised and its cone angles in degrees, 0 <= inner < outer <= 90.
    void ReadLights(const json& v, const std::string& path, Scene& scene) {
        if (version_ < 4) Fail(path, "needs \"version\": 4 (lights are a version 4 feature)");
        if (!v.is_array()) Fail(path, "expected an array of lights, got " + TypeName(v));
        if (v.size() > size_t(kMaxSceneLights)) {
            Fail(path, std::to_string(v.size()) + " lights exceed the limit of " +
                           std::to_string(kMaxSceneLights));
        }
        std::map<std::string, std::string> names;  // name -> field path of its light
        for (size_t i = 0; i < v.size(); ++i) {
            const std::string lp = Index(path, i);
            const json& o = Object(v[i], lp);
            CheckKeys(o, lp,
                      {"name", "type", "position", "intensity", "direction", "inner_cone_deg",
                       "outer_cone_deg"});
            PunctualLight light;
            const json* type = Find(o, "type");
            if (!type) Fail(Join(lp, "type"), "missing (\"point\" or \"spot\")");
            const std::string kind = String(*type, Join(lp, "type"));
            if (kind == "spot") {
                light.kind = PunctualKind::Spot;
            } else if (kind != "point") {
                Fail(Join(lp, "type"), "\"" + kind + "\" is not one of: point, spot");
            }
            light.name = kind + "#" + std::to_string(i);
            if (const json* n = Find(o, "name")) light.name = String(*n, Join(lp, "name"));
            auto [it, fresh] = names.emplace(light.name, lp);
            if (!fresh) {
                Fail(Join(lp, "name"), "\"" + light.name + "\" is already used by " + it->second);
            }
            const json* position = Find(o, "position");
            if (!position) Fail(Join(lp, "position"), "missing");
            light.position = Vec3(*position, Join(lp, "position"), -kMaxCoordinate, kMaxCoordinate);
            const json* intensity = Find(o, "intensity");
            if (!intensity) Fail(Join(lp, "intensity"), "missing");
            light.intensity = Vec3OrScalar(*intensity, Join(lp, "intensity"), 0.0, 1e15);
            const json* direction = Find(o, "direction");
            const json* inner = Find(o, "inner_cone_deg");
            const json* outer = Find(o, "outer_cone_deg");
            if (light.kind == PunctualKind::Point) {
                for (auto [key, x] :
                     {std::pair{"direction", direction}, std::pair{"inner_cone_deg", inner},
                      std::pair{"outer_cone_deg", outer}}) {
                    if (x) Fail(Join(lp, key), "is only for spot lights");
                }
            } else {
                if (!direction) Fail(Join(lp, "direction"), "missing (a spot light needs one)");
                const Vec3d d(
                    Vec3(*direction, Join(lp, "direction"), -kMaxCoordinate, kMaxCoordinate));
                if (!(Length(d) > 0)) Fail(Join(lp, "direction"), "must not be the zero vector");
                light.direction = Vec3f(Normalize(d));
                double innerDeg = 0, outerDeg = 45;
                if (inner) innerDeg = Number(*inner, Join(lp, "inner_cone_deg"), 0.0, 90.0);
                if (outer) outerDeg = Number(*outer, Join(lp, "outer_cone_deg"), 0.0, 90.0);
                if (!(innerDeg < outerDeg)) {
                    Fail(Join(lp, inner ? "inner_cone_deg" : "outer_cone_deg"),
                         "the inner cone (" + Num(innerDeg) +
                             " degrees) must be narrower than the outer cone (" + Num(outerDeg) +
                             ")");
                }
                light.innerConeRad = float(innerDeg * M_PI / 180);
                light.outerConeRad = float(outerDeg * M_PI / 180);
                // Rounding must not make them equal or put outer past pi / 2.
                light.outerConeRad = std::min(light.outerConeRad, float(M_PI / 2));
                if (!(light.innerConeRad < light.outerConeRad)) {
                    Fail(Join(lp, "inner_cone_deg"),
                         "the inner and outer cones are too close to tell apart");
                }
            }
            scene.lights.push_back(light);
        }
    }

    Transform ReadTransform(const json& v, const std::string& path) {
        Object(v, path);
        CheckKeys(v, path, {"scale", "rotate_deg", "translate"});
        Transform t;
        if (const json* s = Find(v, "scale")) {
            const std::string p = Join(path, "scale");
            // Positive only: a mirroring scale would flip which side of a light emits.
            t.scale = Vec3OrScalar(*s, p, -1e30, 1e30);
            for (int i = 0; i < 3; ++i) {
                if (!(t.scale[i] >= 1e-6f && t.scale[i] <= 1e6f)) {
                    Fail(p, "each scale factor must lie in [1e-06, 1e+06] (got " + Num(t.scale[i]) +
                                ")");
                }
            }
        }
        if (const json* r = Find(v, "rotate_deg")) {
            t.rotateDeg = Vec3(*r, Join(path, "rotate_deg"), -36000.0, 36000.0);
        }
        if (const json* tr = Find(v, "translate")) {
            t.translate = Vec3(*tr, Join(path, "translate"), -kMaxCoordinate, kMaxCoordinate);
        }
        return t;
    }

    void RequireVersion3(const std::string& path) {
        if (version_ < 3) Fail(path, "needs \"version\": 3 (animation is a version 3 feature)");
    }

    // "animation": keys in strictly increasing frame order; a key's missing translate, rotate_deg
    // or scale is the object's `transform` value.
    std::vector<Keyframe> ReadAnimation(const json& v, const std::string& path,
                                        const Transform& base) {
        RequireVersion3(path);
        if (!v.is_array() || v.empty()) {
            Fail(path, "expected a non-empty array of keys, got " + TypeName(v));
        }
        std::vector<Keyframe> keys;
        for (size_t i = 0; i < v.size(); ++i) {
            const std::string kp = Index(path, i);
            const json& k = Object(v[i], kp);
            CheckKeys(k, kp, {"frame", "translate", "rotate_deg", "scale"});
            const json* f = Find(k, "frame");
            if (!f) Fail(kp, "needs a \"frame\"");
            Keyframe key;
            key.frame = int(Integer(*f, Join(kp, "frame"), 0, kMaxFrame));
            if (!keys.empty() && key.frame <= keys.back().frame) {
                Fail(Join(kp, "frame"),
                     key.frame == keys.back().frame
                         ? "frame " + std::to_string(key.frame) + " is given twice"
                         : "frame " + std::to_string(key.frame) + " comes after frame " +
                               std::to_string(keys.back().frame) +
                               ": keys must be in increasing frame order");
            }
            json t = json::object();
            for (const char* field : {"translate", "rotate_deg", "scale"}) {
                if (const json* x = Find(k, field)) t[field] = *x;
            }
            key.transform = ReadTransform(t, kp);
            if (!Find(k, "translate")) key.transform.translate = base.translate;
            if (!Find(k, "rotate_deg")) key.transform.rotateDeg = base.rotateDeg;
            if (!Find(k, "scale")) key.transform.scale = base.scale;
            keys.push_back(key);
        }
        return keys;
    }

    // "matrix": 4 rows of 4 numbers (row-major: world = M [x, y, z, 1]), affine, with every
    // column of the linear part scaling by a factor in the range of "scale" and a positive
    // determinant well away from 0 (no mirroring, no collapse onto a plane).
    AffineMatrix ReadMatrix(const json& v, const std::string& path) {
        auto shape = [&](const json& x) {
            return x.is_array() ? "an array of " + std::to_string(x.size()) : TypeName(x);
        };
        if (!v.is_array() || v.size() != 4) {
            Fail(path, "expected 4 rows of 4 numbers (row-major), got " + shape(v));
        }
        double m[4][4];
        for (size_t r = 0; r < 4; ++r) {
            const std::string rp = Index(path, r);
            if (!v[r].is_array() || v[r].size() != 4) {
                Fail(rp, "expected a row of 4 numbers, got " + shape(v[r]));
            }
            for (size_t c = 0; c < 4; ++c) {
                m[r][c] = Number(v[r][c], Index(rp, c), -kMaxCoordinate, kMaxCoordinate);
            }
        }
        if (m[3][0] != 0 || m[3][1] != 0 || m[3][2] != 0 || m[3][3] != 1) {
            Fail(Index(path, 3), "must be [0, 0, 0, 1] (only affine transforms are allowed)");
        }
        AffineMatrix a;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) a.m[r * 4 + c] = m[r][c];
        for (int c = 0; c < 3; ++c) {
            const double l = a.ColumnLength(c);
            if (l < 1e-6 || l > 1e6) {
                Fail(path, "column " + std::to_string(c) + " of the linear part scales by " +
                               Num(l) + ", outside the allowed range [1e-06, 1e+06]");
            }
        }
        const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        // det / (product of the column lengths) is the volume of the unit cell's image relative
        // to a box of the same edge lengths: 1 for orthogonal columns, 0 for a singular matrix.
        const double shape3 = det / (a.ColumnLength(0) * a.ColumnLength(1) * a.ColumnLength(2));
        if (shape3 < 0) {
            Fail(path, "mirrors (negative determinant): it would flip which side of a light emits");
        }
        if (shape3 < 1e-6) Fail(path, "is singular or nearly so (determinant " + Num(det) + ")");
        return a;
    }

    // One named mesh of a (possibly multi-part) object, in object coordinates.
    struct Part {
        std::string suffix;  // "" or "/floor", ...
        TriangleMesh mesh;
        Vec3f albedo;
        bool emitter;
        std::shared_ptr<const SurfaceAlbedo> surface = nullptr;  // a mesh file's varying albedo
        std::optional<Vec3f> emission = std::nullopt;            // a mesh file's Ke
    };

    // With countOnly, checks the params and adds the shape's triangles to the scene's (Counted)
    // without building it; ReadObjects does that for every object before it builds any.
    std::vector<Part> ReadBuiltin(const std::string& kind, const json* params,
                                  const std::string& path, const std::string& paramsPath,
                                  bool countOnly) {
        static const json kEmpty = json::object();
        const json& p = params ? Object(*params, paramsPath) : kEmpty;
        auto get = [&](const char* key) { return Find(p, key); };
        auto at = [&](const char* key) { return Join(paramsPath, key); };
        std::vector<Part> parts;
        if (kind == "torus_knot") {
            CheckKeys(
                p, paramsPath,
                {"p", "q", "major_radius", "minor_radius", "tube_radius", "segments", "sides"});
            TorusKnotParams k;
            if (auto x = get("p")) k.p = int(Integer(*x, at("p"), 1, 100));
            if (auto x = get("q")) k.q = int(Integer(*x, at("q"), 1, 100));
            if (auto x = get("major_radius")) {
                k.majorRadius = float(Number(*x, at("major_radius"), 1e-6, 1e6));
            }
            if (auto x = get("minor_radius")) {
                k.minorRadius = float(Number(*x, at("minor_radius"), 0.0, 1e6));
            }
            if (auto x = get("tube_radius")) {
                k.tubeRadius = float(Number(*x, at("tube_radius"), 1e-6, 1e6));
            }
            if (auto x = get("segments")) k.segments = int(Integer(*x, at("segments"), 3, 1000000));
            if (auto x = get("sides")) k.sides = int(Integer(*x, at("sides"), 3, 10000));
            if (2ll * k.segments * k.sides > kMaxBuiltinTriangles) {
                Fail(paramsPath,
                     "segments x sides x 2 = " + std::to_string(2ll * k.segments * k.sides) +
                         " triangles exceeds the limit of " + std::to_string(kMaxBuiltinTriangles));
            }
            if (Counted(2ll * k.segments * k.sides, paramsPath, countOnly)) return parts;
            parts.push_back({"", TorusKnot(k), Vec3f(0.8f), false});
        } else if (kind == "sphere") {
            CheckKeys(p, paramsPath, {"stacks", "slices"});
            int stacks = 32, slices = 64;
            if (auto x = get("stacks")) stacks = int(Integer(*x, at("stacks"), 2, 100000));
            if (auto x = get("slices")) slices = int(Integer(*x, at("slices"), 3, 100000));
            if (2ll * stacks * slices > kMaxBuiltinTriangles) {
                Fail(paramsPath, "stacks x slices x 2 = " + std::to_string(2ll * stacks * slices) +
                                     " triangles exceeds the limit of " +
                                     std::to_string(kMaxBuiltinTriangles));
            }
            if (Counted(2ll * stacks * slices, paramsPath, countOnly)) return parts;
            parts.push_back({"", UvSphere(stacks, slices), Vec3f(0.8f), false});
        } else if (kind == "cube") {
            CheckKeys(p, paramsPath, {"subdivisions"});
            int n = 1;
            if (auto x = get("subdivisions")) n = int(Integer(*x, at("subdivisions"), 1, 1000));
            // 6 faces of n x n squares of 2 triangles, counted before any is built.
            const long long triangles = 12ll * n * n;
            if (triangles > kMaxBuiltinTriangles) {
                Fail(at("subdivisions"), std::to_string(n) + " gives " + GroupedCount(triangles) +
                                             " triangles, over the limit of " +
                                             GroupedCount(kMaxBuiltinTriangles));
            }
            if (Counted(triangles, at("subdivisions"), countOnly)) return parts;
            parts.push_back({"", Cube(n), Vec3f(0.8f), false});
        } else if (kind == "quad") {
            CheckKeys(p, paramsPath, {});
            if (Counted(2, path, countOnly)) return parts;
            parts.push_back({"", Quad(), Vec3f(0.8f), false});
        } else if (kind == "cornell_box") {
            CheckKeys(p, paramsPath, {"blocks", "light"});
            bool blocks = true, light = true;
            if (auto x = get("blocks")) blocks = Bool(*x, at("blocks"));
            if (auto x = get("light")) light = Bool(*x, at("light"));
            std::vector<CornellPart> box = CornellBoxParts(blocks, light);
            long long triangles = 0;
            for (const CornellPart& c : box) triangles += (long long)c.mesh.triangles.size();
            if (Counted(triangles, path, countOnly)) return parts;
            for (CornellPart& c : box) {
                parts.push_back({"/" + std::string(c.name), std::move(c.mesh), c.albedo,
                                 c.emission != Vec3f(0.0f)});
            }
        } else {
            Fail(path, "unknown built-in shape \"" + kind +
                           "\" (expected one of: torus_knot, cornell_box, quad, cube, sphere)");
        }
        return parts;
    }

    void ReadObjects(const json& v, const std::string& path, Scene& scene) {
        if (!v.is_array()) Fail(path, "expected an array of objects, got " + TypeName(v));
        if (v.empty()) Fail(path, "must contain at least one object");
        if (v.size() > size_t(kMaxSceneObjects)) {
            Fail(path, std::to_string(v.size()) + " objects exceed the limit of " +
                           std::to_string(kMaxSceneObjects));
        }
        // Every built-in shape's triangles, counted from its params before any geometry is
        // built, and how many objects name each mesh file (LoadMeshOnce); malformed objects are
        // left to the loop below, which names what is wrong.
        for (size_t i = 0; i < v.size(); ++i) {
            const std::string op = Index(path, i);
            if (!v[i].is_object()) continue;
            if (const json* mesh = Find(v[i], "mesh")) {
                if (mesh->is_string()) {
                    ++meshUses_[MeshFileKey(ResolvePath(mesh->get<std::string>(), base_))];
                }
                continue;
            }
            const json* builtin = Find(v[i], "builtin");
            if (!builtin || !builtin->is_string()) continue;
            ReadBuiltin(builtin->get<std::string>(), Find(v[i], "params"), Join(op, "builtin"),
                        Join(op, "params"), true);
        }
        std::map<std::string, std::string> names;  // name -> field path of its object
        for (size_t i = 0; i < v.size(); ++i) {
            const std::string op = Index(path, i);
            const json& o = Object(v[i], op);
            if (Find(o, "import")) {
                ReadImport(o, op, scene, names);
                continue;
            }
            CheckKeys(o, op,
                      {"name", "mesh", "builtin", "params", "transform", "matrix", "albedo",
                       "emission", "occluder", "spheres", "spheres_file", "animation"});
            const json* mesh = Find(o, "mesh");
            const json* builtin = Find(o, "builtin");
            const json* params = Find(o, "params");
            if (mesh && builtin) Fail(op, "give either \"mesh\" or \"builtin\", not both");
            if (!mesh && !builtin) Fail(op, "needs a \"mesh\" file or a \"builtin\" shape");
            if (mesh && params) {
                Fail(Join(op, "params"), "is only for built-in shapes, not for \"mesh\" files");
            }

            // Geometry, in object coordinates.
            std::vector<Part> parts;
            std::string source, defaultName;
            if (mesh) {
                std::string name = String(*mesh, Join(op, "mesh"));
                fs::path file = ResolvePath(name, base_);
                // The file may give at most what is left of the scene's triangles (and of one
                // mesh's), refused by its count before its triangles are copied out.
                const long long left = maxTriangles_ - sceneTriangles_;
                MeshSurface surface;
                const size_t limit = size_t(std::min<long long>(left, kMaxMeshTriangles));
                Result<TriangleMesh> loaded = LoadMeshOnce(file, limit, &surface);
                if (!loaded) {
                    std::string why = loaded.error().Message();
                    if (left < (long long)kMaxMeshTriangles) {
                        why += " (what is left of the scene's " + GroupedCount(maxTriangles_) +
                               " after the " + GroupedCount(sceneTriangles_) +
                               " of its built-in shapes and the mesh files before it)";
                    }
                    Fail(Join(op, "mesh"), why);
                }
                sceneTriangles_ += (long long)loaded->triangles.size();
                // The file's material gives the albedo unless the object sets one.
                MeshMaterials material;
                if (!Find(o, "albedo")) {
                    std::string shown = fs::path(name).stem().string();
                    if (const json* n = Find(o, "name"); n && n->is_string()) {
                        shown = n->get<std::string>();
                    }
                    material = ReadMeshMaterials(file, shown, Join(op, "mesh"), surface);
                    for (const fs::path& f : material.files) {
                        inputs_.push_back({"a material file of object '" + shown + "'", f});
                    }
                    if (!material.albedo && !material.surface) {
                        material.albedo = MeshFileAlbedo(file, shown, Join(op, "mesh"),
                                                         Find(o, "emission") != nullptr);
                    }
                }
                parts.push_back({"", std::move(loaded.value()),
                                 material.albedo.value_or(Vec3f(0.8f)), false, material.surface,
                                 material.emission});
                source = file.string();
                defaultName = fs::path(name).stem().string();
            } else {
                std::string kind = String(*builtin, Join(op, "builtin"));
                parts = ReadBuiltin(kind, params, Join(op, "builtin"), Join(op, "params"), false);
                source = "builtin:" + kind + (params ? params->dump() : "");
                defaultName = kind;
            }
            const bool multi = parts.size() > 1 || !parts[0].suffix.empty();

            // Name: unique across the scene.
            std::string name = defaultName + "#" + std::to_string(i);
            if (const json* n = Find(o, "name")) name = String(*n, Join(op, "name"));

            // Material.
            std::optional<Vec3f> albedo, emission;
            if (const json* a = Find(o, "albedo")) {
                if (multi) {
                    Fail(Join(op, "albedo"),
                         "not allowed for cornell_box, whose parts have the published colours");
                }
                albedo = Vec3OrScalar(*a, Join(op, "albedo"), 0.0, 1.0);
            }
            if (const json* e = Find(o, "emission")) {
                emission = Vec3OrScalar(*e, Join(op, "emission"), 0.0, 1e9);
            }

            // Occluder (paper section 4: exact, spheres or none); "defaults" when not given.
            std::optional<OccluderMode> occluder;
            if (const json* oc = Find(o, "occluder")) {
                occluder = ReadOccluder(*oc, Join(op, "occluder"));
            }
            std::optional<int> nSpheres = defaultSpheres_;
            if (const json* s = Find(o, "spheres")) nSpheres = ReadSpheres(*s, Join(op, "spheres"));
            fs::path spheresFile;
            if (const json* sf = Find(o, "spheres_file")) {
                spheresFile = ReadSpheresFile(*sf, Join(op, "spheres_file"));
            }

            Transform transform;
            if (const json* t = Find(o, "transform")) {
                transform = ReadTransform(*t, Join(op, "transform"));
            }
            std::optional<AffineMatrix> matrix;
            if (const json* m = Find(o, "matrix")) {
                if (Find(o, "transform")) {
                    Fail(Join(op, "matrix"), "give either \"transform\" or \"matrix\", not both");
                }
                matrix = ReadMatrix(*m, Join(op, "matrix"));
            }
            std::vector<Keyframe> animation;
            if (const json* a = Find(o, "animation")) {
                if (matrix) {
                    Fail(Join(op, "animation"),
                         "give either \"matrix\" or \"animation\", not both");
                }
                animation = ReadAnimation(*a, Join(op, "animation"), transform);
            }

            for (Part& part : parts) {
                SceneObject obj;
                obj.name = name + part.suffix;
                auto [it, fresh] = names.emplace(obj.name, op);
                if (!fresh) {
                    Fail(Join(op, "name"), "\"" + obj.name + "\" is already used by " + it->second);
                }
                obj.mesh = std::move(part.mesh);
                obj.source = multi ? source + part.suffix : source;
                if (!animation.empty() || matrix || Find(o, "transform")) {
                    obj.objectMesh = SharedObjectMesh(obj.source, obj.mesh);
                }
                obj.animation = animation;
                if (matrix) {
                    for (Vec3f& p : obj.mesh.positions) p = matrix->Apply(p);
                } else {
                    ApplyTransform(obj.mesh, transform);
                }
                const size_t before = obj.mesh.triangles.size();
                std::vector<uint32_t> kept;
                Status valid = ValidateMesh(obj.mesh, name + part.suffix, nullptr, &kept);
                if (!valid) {
                    Fail(mesh ? Join(op, "mesh") : op,
                         "after the transform: " + valid.error().Message());
                }
                obj.transform = transform;
                obj.matrix = matrix;
                obj.albedo = albedo.value_or(part.albedo);
                if (!albedo && part.surface) {
                    obj.surfaceAlbedo = part.surface;
                    if (kept.size() != before) {
                        // The per-triangle albedo follows the triangles the transform left.
                        if (!animation.empty()) {
                            Fail(Join(op, "animation"),
                                 "the transform makes triangles of zero area, which the mesh's "
                                 "per-face albedo cannot follow in an animation");
                        }
                        obj.surfaceAlbedo =
                            std::make_shared<const SurfaceAlbedo>(part.surface->Kept(kept));
                    }
                }
                if (multi) {
                    // cornell_box: "emission" sets the ceiling light's radiance.
                    obj.emission =
                        part.emitter ? emission.value_or(kCornellLightRadiance) : Vec3f(0.0f);
                } else {
                    obj.emission = emission.value_or(part.emission.value_or(Vec3f(0.0f)));
                }
                obj.occluder = occluder ? *occluder : DefaultOccluder(obj, OccluderMode::Exact);
                obj.nSpheres = nSpheres;
                obj.spheresFile = spheresFile;
                scene.objects.push_back(std::move(obj));
            }
        }
    }

    // "occluder": exact, spheres or none.
    OccluderMode ReadOccluder(const json& v, const std::string& path) {
        const std::string mode = String(v, path);
        if (mode == "exact") return OccluderMode::Exact;
        if (mode == "spheres") return OccluderMode::Spheres;
        if (mode == "none") return OccluderMode::None;
        Fail(path, "\"" + mode + "\" is not one of: exact, spheres, none");
    }

    int ReadSpheres(const json& v, const std::string& path) {
        return int(Integer(v, path, 1, kMaxSpheresPerObject));
    }

    // "spheres_file": resolved against the scene's folder; it must be a regular file.
    fs::path ReadSpheresFile(const json& v, const std::string& path) {
        const fs::path file = ResolvePath(String(v, path), base_);
        std::error_code ec;
        if (!fs::exists(file, ec)) Fail(path, file.string() + ": no such file");
        if (!fs::is_regular_file(file, ec)) Fail(path, file.string() + ": not a regular file");
        return file;
    }

    void RequireVersion5(const std::string& path, const char* what) {
        if (version_ < 5) {
            Fail(path, std::string("needs \"version\": 5 (") + what + " a version 5 feature)");
        }
    }

    // "defaults": the occluder and sphere count of every object that does not give its own.
    void ReadDefaults(const json& v, const std::string& path) {
        RequireVersion5(path, "defaults are");
        Object(v, path);
        CheckKeys(v, path, {"occluder", "spheres"});
        if (const json* oc = Find(v, "occluder")) {
            defaultOccluder_ = ReadOccluder(*oc, Join(path, "occluder"));
        }
        if (const json* s = Find(v, "spheres"))
            defaultSpheres_ = ReadSpheres(*s, Join(path, "spheres"));
    }

    // The occluder of an object that gives none: the "defaults" one, else `fallback`. A default
    // of spheres leaves emitters and flat objects exact, as the glTF reader does: a sphere set
    // needs a volume to fill.
    OccluderMode DefaultOccluder(const SceneObject& o, OccluderMode fallback) const {
        if (!defaultOccluder_) return fallback;
        if (*defaultOccluder_ == OccluderMode::Spheres && (o.IsEmitter() || IsPlanarMesh(o.mesh))) {
            return OccluderMode::Exact;
        }
        return *defaultOccluder_;
    }

    // Whether an entry of "objects" is an import (then the scene may leave out its camera).
    static bool ImportsAny(const json* objects) {
        if (!objects || !objects->is_array()) return false;
        return std::any_of(objects->begin(), objects->end(),
                           [](const json& o) { return o.is_object() && o.contains("import"); });
    }

    // An "objects" entry {"import": "file.glb", ...} (version 5): the objects of a glTF file as
    // LoadGltfScene reads it (gltf_scene.h), with "overrides" by object name, the "defaults",
    // and its point and spot lights unless "lights" is false. The first import's camera is the
    // scene's when the scene has none.
    void ReadImport(const json& o, const std::string& op, Scene& scene,
                    std::map<std::string, std::string>& names) {
        const std::string ip = Join(op, "import");
        RequireVersion5(ip, "import is");
        CheckKeys(o, op, {"import", "name", "overrides", "lights"});
        const fs::path file = ResolvePath(String(*Find(o, "import"), ip), base_);
        std::string prefix;
        if (const json* n = Find(o, "name")) prefix = String(*n, Join(op, "name")) + "/";
        bool lights = true;
        if (const json* l = Find(o, "lights")) lights = Bool(*l, Join(op, "lights"));
        const json* overrides = Find(o, "overrides");
        if (overrides) Object(*overrides, Join(op, "overrides"));
        if (!IsGltfPath(file)) {
            Fail(ip, file.string() +
                         ": not a glTF file (expected .gltf or .glb; other mesh files are an "
                         "object's \"mesh\")");
        }
        // The scene as a whole must be lit (Read), not each file it imports; the file's camera
        // is the scene's only without a camera of its own and for the first import.
        GltfSceneOptions options;
        options.requireLight = false;
        options.cameraUsed = !ownCamera_ && !importCamera_;
        Result<Scene> loaded = LoadGltfScene(file, options);
        if (!loaded) Fail(ip, loaded.error().Message());
        std::vector<SceneObject>& objects = loaded->objects;

        // Overrides, by the names the glTF reader gives (docs/gltf.md).
        std::map<std::string, const json*> byName;
        if (overrides) {
            for (auto it = overrides->begin(); it != overrides->end(); ++it) {
                const std::string at = Join(Join(op, "overrides"), it.key());
                if (std::none_of(objects.begin(), objects.end(),
                                 [&](const SceneObject& x) { return x.name == it.key(); })) {
                    std::vector<std::string> known;
                    for (const SceneObject& x : objects) known.push_back(x.name);
                    Fail(at, "no object of that name in " + file.string() +
                                 " (its objects: " + NameList(known) + ")");
                }
                byName[it.key()] = &Object(*it, at);
            }
        }
        long long triangles = 0;
        for (SceneObject& obj : objects) {
            auto ov = byName.find(obj.name);
            const json* over = ov == byName.end() ? nullptr : ov->second;
            const std::string at = over ? Join(Join(op, "overrides"), obj.name) : std::string();
            if (over) ApplyOverride(*over, at, obj);
            if (!over || !Find(*over, "occluder"))
                obj.occluder = DefaultOccluder(obj, obj.occluder);
            if (!over || !Find(*over, "spheres")) {
                obj.nSpheres = defaultSpheres_ ? defaultSpheres_ : obj.nSpheres;
            }
            obj.name = prefix + obj.name;
            auto [it, fresh] = names.emplace(obj.name, op);
            if (!fresh) {
                Fail(op, "\"" + obj.name + "\", an object of " + file.string() +
                             ", is already used by " + it->second +
                             " (a \"name\" on the import prefixes its objects' names)");
            }
            triangles += (long long)obj.mesh.triangles.size();
        }
        if (sceneTriangles_ + triangles > maxTriangles_) {
            Fail(ip, GroupedCount(triangles) + " triangles would bring the scene to " +
                         GroupedCount(sceneTriangles_ + triangles) + ", over its limit of " +
                         GroupedCount(maxTriangles_));
        }
        sceneTriangles_ += triangles;
        if (scene.objects.size() + objects.size() > size_t(kMaxSceneObjects)) {
            Fail(ip, std::to_string(scene.objects.size() + objects.size()) +
                         " objects with the imported ones exceed the limit of " +
                         std::to_string(kMaxSceneObjects));
        }
        for (SceneObject& obj : objects) scene.objects.push_back(std::move(obj));
        inputs_.insert(inputs_.end(), loaded->inputs.begin(), loaded->inputs.end());
        if (lights) {
            importLights_.insert(importLights_.end(), loaded->lights.begin(), loaded->lights.end());
        }
        if (!importCamera_) importCamera_ = loaded->camera;
    }

    // One entry of an import's "overrides" (`path` names it) on the imported object `o`: its
    // occluder, sphere count, sphere file, albedo, and a "matrix" applied on top of its node's
    // world transform.
    void ApplyOverride(const json& v, const std::string& path, SceneObject& o) {
        CheckKeys(v, path, {"occluder", "spheres", "spheres_file", "albedo", "matrix"});
        if (const json* oc = Find(v, "occluder"))
            o.occluder = ReadOccluder(*oc, Join(path, "occluder"));
        if (const json* s = Find(v, "spheres")) o.nSpheres = ReadSpheres(*s, Join(path, "spheres"));
        if (const json* sf = Find(v, "spheres_file")) {
            o.spheresFile = ReadSpheresFile(*sf, Join(path, "spheres_file"));
        }
        if (const json* a = Find(v, "albedo")) {
            o.albedo = Vec3OrScalar(*a, Join(path, "albedo"), 0.0, 1.0);
            o.surfaceAlbedo = nullptr;  // the file's texture or per-vertex colours too
        }
        if (const json* m = Find(v, "matrix")) {
            const std::string mp = Join(path, "matrix");
            const AffineMatrix on = ReadMatrix(*m, mp);
            const AffineMatrix node = o.matrix.value_or(AffineMatrix{});
            AffineMatrix world;  // on x node, in double
            for (int r = 0; r < 3; ++r) {
                for (int c = 0; c < 4; ++c) {
                    double x = c == 3 ? on.m[size_t(4 * r + 3)] : 0.0;
                    for (int k = 0; k < 3; ++k) {
                        x += on.m[size_t(4 * r + k)] * node.m[size_t(4 * k + c)];
                    }
                    world.m[size_t(4 * r + c)] = x;
                }
            }
            o.matrix = world;
            // The object's mesh again from its own coordinates (the triangles the reader kept,
            // in their winding), then the triangles this transform rounds to nothing dropped.
            const TriangleMesh& local = o.objectMesh ? *o.objectMesh : o.mesh;
            for (size_t i = 0; i < o.mesh.positions.size(); ++i) {
                o.mesh.positions[i] = world.Apply(local.positions[i]);
            }
            const size_t before = o.mesh.triangles.size();
            std::vector<uint32_t> kept;
            Status valid = ValidateMesh(o.mesh, o.name, nullptr, &kept);
            if (!valid) Fail(mp, "after the transform: " + valid.error().Message());
            if (o.surfaceAlbedo && kept.size() != before) {
                o.surfaceAlbedo =
                    std::make_shared<const SurfaceAlbedo>(o.surfaceAlbedo->Kept(kept));
            }
        }
    }

    // The key of a mesh file in meshUses_ and loadedFiles_.
    static std::string MeshFileKey(const fs::path& file) {
        return file.lexically_normal().string();
    }

    // LoadMesh, each file read once per scene: the objects that name one file (instances) get
    // copies of its first load (its warnings printed once), kept only while a later object
    // names it (meshUses_, counted before any file is read; the last one takes the kept load
    // itself). A copy larger than `maxTriangles` loads the file again, for LoadMesh's own error.
    Result<TriangleMesh> LoadMeshOnce(const fs::path& file, size_t maxTriangles,
                                      MeshSurface* surface) {
        const std::string key = MeshFileKey(file);
        int& uses = meshUses_[key];
        const bool later = --uses > 0;
        if (auto it = loadedFiles_.find(key);
            it != loadedFiles_.end() && it->second.first.triangles.size() <= maxTriangles) {
            if (later) {
                *surface = it->second.second;
                return it->second.first;
            }
            TriangleMesh mesh = std::move(it->second.first);
            *surface = std::move(it->second.second);
            loadedFiles_.erase(it);
            return mesh;
        }
        Result<TriangleMesh> loaded = LoadMesh(file, maxTriangles, surface);
        if (loaded && later) loadedFiles_[key] = {*loaded, *surface};
        return loaded;
    }

    // The object-coordinate mesh of a source: the one an earlier object of the same source kept
    // when its positions and triangles are the same bit for bit (instances share it, and so their
    // sphere sets' cache entry), else a new one.
    std::shared_ptr<const TriangleMesh> SharedObjectMesh(const std::string& source,
                                                         const TriangleMesh& mesh) {
        std::shared_ptr<const TriangleMesh>& kept = objectMeshes_[source];
        const bool same = kept && kept->triangles == mesh.triangles &&
                          kept->positions.size() == mesh.positions.size() &&
                          std::memcmp(kept->positions.data(), mesh.positions.data(),
                                      mesh.positions.size() * sizeof(Vec3f)) == 0;
        if (!same) kept = std::make_shared<const TriangleMesh>(mesh);
        return kept;
    }

    // In the counting pass, adds a built-in shape's triangles to the scene's, refusing them past
    // maxTriangles_, and returns true (the caller returns before building the shape).
    bool Counted(long long triangles, const std::string& path, bool countOnly) {
        if (!countOnly) return false;
        if (sceneTriangles_ + triangles > maxTriangles_) {
            Fail(path, GroupedCount(triangles) + " triangles would bring the scene to " +
                           GroupedCount(sceneTriangles_ + triangles) + ", over its limit of " +
                           GroupedCount(maxTriangles_));
        }
        sceneTriangles_ += triangles;
        return true;
    }

    fs::path file_, base_;
    // The built-in shapes' triangles (all counted before any object is built), then the mesh
    // files' as they are read.
    long long sceneTriangles_ = 0;
    long long maxTriangles_ = kMaxSceneTriangles;  // SceneReadOptions::maxTriangles
    int version_ = 1;
    // "defaults" (version 5).
    std::optional<OccluderMode> defaultOccluder_;
    std::optional<int> defaultSpheres_;
    // What the imports bring beside their objects: their lights, the first one's camera.
    std::vector<PunctualLight> importLights_;
    std::vector<RolePath> inputs_;  // Scene::inputs: MTL files, textures, imports' buffers
    std::optional<Camera> importCamera_;
    bool ownCamera_ = false;  // the scene file has a "camera"
    std::map<std::string, std::shared_ptr<const TriangleMesh>> objectMeshes_;
    std::map<std::string, std::pair<TriangleMesh, MeshSurface>> loadedFiles_;  // LoadMeshOnce
    std::map<std::string, int> meshUses_;  // objects still to load each file (LoadMeshOnce)
};

// "[json.exception.parse_error.101] parse error at line 3, column 14: syntax error ..." ->
// "syntax error ..." (the line and column go into `where`).
std::string ParseErrorText(const std::string& what) {
    std::string s = what;
    size_t col = s.find("column ");
    if (col != std::string::npos) {
        size_t colon = s.find(": ", col);
        if (colon != std::string::npos) s = s.substr(colon + 2);
    } else if (s.rfind("[json.exception.", 0) == 0) {
        size_t close = s.find("] ");
        if (close != std::string::npos) s = s.substr(close + 2);
    }
    std::replace(s.begin(), s.end(), '\n', ' ');
    return ShortenJsonError(s);
}

}  // namespace

Result<Scene> ParseScene(std::string_view text, const fs::path& file) {
    return ParseScene(text, file, SceneReadOptions{});
}

Result<Scene> ParseScene(std::string_view text, const fs::path& file,
                         const SceneReadOptions& options) {
    const std::string where = file.empty() ? std::string("(scene)") : file.string();
    if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) {
        return MakeError(where, "file is empty, expected a JSON scene description");
    }
    json root;
    try {
        JsonParseWatcher watcher(kMaxSceneJsonDepth);
        root = json::parse(text.begin(), text.end(), std::ref(watcher));
    } catch (const FieldError& e) {
        return MakeError(where, e.path.empty() ? e.what : e.path + ": " + e.what);
    } catch (const json::parse_error& e) {
        // Line and column of the byte where parsing stopped.
        size_t line = 1, column = 1;
        size_t end = std::min<size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
        for (size_t i = 0; i < end; ++i) {
            if (text[i] == '\n') {
                ++line;
                column = 1;
            } else {
                ++column;
            }
        }
        return MakeError(where + ":" + std::to_string(line) + ":" + std::to_string(column),
                         "malformed JSON: " + ParseErrorText(e.what()));
    } catch (const json::exception& e) {
        return MakeError(where, "malformed JSON: " + ParseErrorText(e.what()));
    }
    try {
        SceneReader reader(file, std::min(options.maxTriangles, kMaxSceneTriangles));
        Scene scene = reader.Read(root);
        SPHOCC_TRY_STATUS(ValidateSceneSettings(scene, where));
        return scene;
    } catch (const FieldError& e) {
        return MakeError(where, e.path.empty() ? e.what : e.path + ": " + e.what);
    } catch (const json::exception& e) {
        return MakeError(where, ParseErrorText(e.what()));
    }
}

Result<Scene> LoadScene(const fs::path& file) {
    if (IsGltfPath(file)) return LoadGltfScene(file);  // docs/gltf.md
    SPHOCC_TRY(std::string text, ReadFile(file, kMaxSceneFileBytes));
    return ParseScene(text, file);
}

std::vector<RolePath> SceneInputFiles(const Scene& scene) {
    std::vector<RolePath> files;
    if (!scene.file.empty()) files.push_back({"the scene", scene.file});
    for (const SceneObject& o : scene.objects) {
        if (!o.source.empty() && o.source.rfind("builtin:", 0) != 0) {
            files.push_back({"the mesh of object '" + o.name + "'", o.source});
        }
        if (!o.spheresFile.empty()) {
            files.push_back({"the sphere file of object '" + o.name + "'", o.spheresFile});
        }
    }
    files.insert(files.end(), scene.inputs.begin(), scene.inputs.end());
    return files;
}

Status ValidateSceneSettings(const Scene& scene, const std::string& where) {
    const Camera& c = scene.camera;
    Status size = CheckImageSize(c.width, c.height, "");
    if (!size) return MakeError(where, "camera: " + size.error().what);
    const RenderSettings& r = scene.render;
    auto range = [&](const char* field, long long v, long long lo, long long hi) -> Status {
        if (v < lo || v > hi) {
            return MakeError(where, std::string("render.") + field + ": " + std::to_string(v) +
                                        " is outside the allowed range [" + std::to_string(lo) +
                                        ", " + std::to_string(hi) + "]");
        }
        return {};
    };
    SPHOCC_TRY_STATUS(range("photons", r.photons, 0, kMaxPhotons));
    SPHOCC_TRY_STATUS(range("light_samples", r.lightSamples, 0, kMaxLightSamples));
    SPHOCC_TRY_STATUS(range("spp", r.spp, 1, kMaxSpp));
    SPHOCC_TRY_STATUS(range("max_bounces", r.maxBounces, 1, kMaxBouncesLimit));
    if (std::isnan(r.clamp) || r.clamp < 0) {
        return MakeError(where, "render.clamp: expected a number >= 0 or \"none\"");
    }
    if (r.photons == 0 && r.lightSamples == 0) {
        return MakeError(where,
                         "render: photons and light_samples are both 0, nothing would be lit");
    }
    return {};
}

}  // namespace sphocc
