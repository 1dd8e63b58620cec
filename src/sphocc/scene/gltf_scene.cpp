// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The glTF scene reader behind gltf_scene.h. The document (the .gltf text or a .glb's JSON chunk)
// is read and checked here: the node hierarchy and its transforms, materials, cameras and what is
// not supported. Assimp decodes the geometry (buffers, accessors, primitive modes): read without
// post-processing, it makes one mesh per primitive in the document's order, which is how its
// meshes are matched to the document's.
#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include <sphocc/core/file.h>
#include <sphocc/core/json_strict.h>
#include <sphocc/core/log.h>
#include <sphocc/scene/gltf_lights.h>
#include <sphocc/scene/gltf_scene.h>
#include <sphocc/scene/gltf_textures.h>
#include <sphocc/scene/limits.h>
#include <sphocc/scene/scene_json.h>

namespace sphocc {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The entries of a world transform, like those of a scene file's "matrix".
constexpr double kMaxMatrixEntry = 1e9;

// glTF documents nest deeper than scene files (extras, extensions).
constexpr int kMaxGltfJsonDepth = 64;

std::string At(const std::string& path, size_t i) { return JsonPathIndex(path, i); }
std::string Key(const std::string& path, const char* key) { return JsonPathJoin(path, key); }

const json& Object(const json& v, const std::string& path) {
    if (!v.is_object()) JsonFail(path, "expected an object");
    return v;
}

const json& Array(const json& v, const std::string& path) {
    if (!v.is_array()) JsonFail(path, "expected an array");
    return v;
}

// An array member of `obj` (empty when absent).
const json& ArrayOf(const json& obj, const char* key, const std::string& path) {
    static const json kEmpty = json::array();
    const json* v = JsonFind(obj, key);
    return v ? Array(*v, Key(path, key)) : kEmpty;
}

double Number(const json& v, const std::string& path) {
    if (!v.is_number()) JsonFail(path, "expected a finite number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) JsonFail(path, "expected a finite number");
    return x;
}

// An index into an array of `n` elements.
size_t Index(const json& v, const std::string& path, size_t n, const char* what) {
    if (!v.is_number_integer() && !v.is_number_unsigned()) JsonFail(path, "expected an index");
    const long long i = v.get<long long>();
    if (i < 0 || size_t(i) >= n) {
        JsonFail(path, "index " + std::to_string(i) + " is not in [0, " + std::to_string(n) +
                           ") (" + what + ")");
    }
    return size_t(i);
}

template <size_t N>
std::array<double, N> Numbers(const json& v, const std::string& path) {
    if (!v.is_array() || v.size() != N) {
        JsonFail(path, "expected an array of " + std::to_string(N) + " numbers");
    }
    std::array<double, N> out;
    for (size_t i = 0; i < N; ++i) out[i] = Number(v[i], At(path, i));
    return out;
}

std::string Name(const json& obj) {
    const json* n = JsonFind(obj, "name");
    return n && n->is_string() ? EscapeControl(n->get<std::string>()) : std::string();
}

// A 4x4 matrix, row-major in memory: m[4 * row + col].
using Mat4 = std::array<double, 16>;
constexpr Mat4 kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

Mat4 Multiply(const Mat4& a, const Mat4& b) {
    Mat4 c{};
    for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += a[4 * i + k] * b[4 * k + j];
            c[4 * i + j] = s;
        }
    }
    return c;
}

// A node's local transform: its "matrix" (column-major, as glTF writes it) or T * R * S.
Mat4 NodeMatrix(const json& node, const std::string& path) {
    if (const json* m = JsonFind(node, "matrix")) {
        for (const char* k : {"translation", "rotation", "scale"}) {
            if (JsonFind(node, k)) JsonFail(Key(path, k), "not allowed with \"matrix\"");
        }
        const auto v = Numbers<16>(*m, Key(path, "matrix"));
        Mat4 out;
        for (int c = 0; c < 4; ++c) {
            for (int r = 0; r < 4; ++r) out[4 * r + c] = v[4 * c + r];
        }
        if (out[12] != 0 || out[13] != 0 || out[14] != 0 || out[15] != 1) {
            JsonFail(Key(path, "matrix"), "must be affine (its last row [0, 0, 0, 1])");
        }
        return out;
    }
    std::array<double, 3> t{0, 0, 0}, s{1, 1, 1};
    std::array<double, 4> q{0, 0, 0, 1};  // x, y, z, w
    if (const json* v = JsonFind(node, "translation")) t = Numbers<3>(*v, Key(path, "translation"));
    if (const json* v = JsonFind(node, "scale")) s = Numbers<3>(*v, Key(path, "scale"));
    if (const json* v = JsonFind(node, "rotation")) {
        q = Numbers<4>(*v, Key(path, "rotation"));
        const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (!(n > 1e-6)) JsonFail(Key(path, "rotation"), "is not a unit quaternion (length 0)");
        for (double& c : q) c /= n;
    }
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
                         2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                         2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
    Mat4 out = kIdentity;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) out[4 * i + j] = r[3 * i + j] * s[size_t(j)];
        out[4 * i + 3] = t[size_t(i)];
    }
    return out;
}

double Determinant3(const Mat4& m) {
    return m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
           m[2] * (m[4] * m[9] - m[5] * m[8]);
}

Vec3d Linear(const Mat4& m, const Vec3d& v) {
    return {m[0] * v.x + m[1] * v.y + m[2] * v.z, m[4] * v.x + m[5] * v.y + m[6] * v.z,
            m[8] * v.x + m[9] * v.y + m[10] * v.z};
}

// A .glb's JSON chunk: the 12-byte header ("glTF", version 2, length), then the first chunk,
// which must be JSON.
std::string GlbJson(const std::string& bytes) {
    auto u32 = [&](size_t at) {
        uint32_t v = 0;
        for (int i = 3; i >= 0; --i) v = (v << 8) | uint8_t(bytes[at + size_t(i)]);
        return v;
    };
    if (bytes.size() < 20)
        JsonFail("", "a GLB file of " + std::to_string(bytes.size()) +
                         " bytes is too short for its headers");
    if (bytes.compare(0, 4, "glTF") != 0)
        JsonFail("", "not a GLB file (it does not start with \"glTF\")");
    if (u32(4) != 2) JsonFail("", "GLB version " + std::to_string(u32(4)) + " (only 2 is read)");
    if (u32(8) != bytes.size()) {
        JsonFail("", "GLB header gives a length of " + std::to_string(u32(8)) +
                         " bytes but the file has " + std::to_string(bytes.size()));
    }
    if (u32(16) != 0x4E4F534Au) JsonFail("", "the GLB file's first chunk is not JSON");
    if (u32(12) > bytes.size() - 20) JsonFail("", "the GLB file's JSON chunk runs past its end");
    return bytes.substr(20, u32(12));
}

// A .glb's BIN chunk, the one after its JSON chunk (of jsonLength bytes), when it has one.
std::string GlbBin(const std::string& bytes, size_t jsonLength) {
    const size_t at = 20 + jsonLength;
    if (at + 8 > bytes.size()) return {};
    uint32_t length = 0, type = 0;
    for (int i = 3; i >= 0; --i) {
        length = (length << 8) | uint8_t(bytes[at + size_t(i)]);
        type = (type << 8) | uint8_t(bytes[at + 4 + size_t(i)]);
    }
    if (type != 0x004E4942u) return {};  // "BIN\0"
    if (length > bytes.size() - at - 8) JsonFail("", "the GLB file's BIN chunk runs past its end");
    return bytes.substr(at + 8, length);
}

// The extensions sphocc reads: no warning when used, and allowed in extensionsRequired.
constexpr const char* kSupportedExtensions[] = {
    "KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_texture_transform"};

bool Supported(const json& extension) {
    return std::any_of(std::begin(kSupportedExtensions), std::end(kSupportedExtensions),
                       [&](const char* e) { return extension == e; });
}

// The largest offset and scale of a KHR_texture_transform, like a world transform's entries.
constexpr double kMaxTextureTransform = 1e9;

// A texture a material names (docs/gltf.md, "Textures"): null without one; the TEXCOORD_n set
// it is looked up with and its KHR_texture_transform.
struct TextureRef {
    std::shared_ptr<const Texture> texture;
    size_t texCoord = 0;
    std::string path;           // "materials[k].pbrMetallicRoughness.baseColorTexture"
    std::string texCoordPath;   // the field that chose texCoord
    std::string transformPath;  // its KHR_texture_transform; empty without one
    // The transform (s, t) -> (m[0] s + m[1] t + m[2], m[3] s + m[4] t + m[5]).
    std::array<double, 6> m{1, 0, 0, 0, 1, 0};
};

// A textureInfo: its index, texCoord and KHR_texture_transform (offset, rotation, scale and a
// texCoord that overrides the textureInfo's), T x R x S applied to (s, t).
TextureRef ReadTextureRef(const json& t, const std::string& path, GltfTextures& textures) {
    TextureRef out;
    out.path = path;
    const json* index = JsonFind(Object(t, path), "index");
    if (!index) JsonFail(Key(path, "index"), "missing");
    out.texture = textures.Get(*index, Key(path, "index"));
    // Assimp reads TEXCOORD_0 .. TEXCOORD_7.
    auto texCoord = [&](const json& v, const std::string& p) {
        out.texCoord = Index(v, p, AI_MAX_NUMBER_OF_TEXTURECOORDS, "texture coordinate sets");
        out.texCoordPath = p;
    };
    out.texCoordPath = Key(path, "texCoord");
    if (const json* tc = JsonFind(t, "texCoord")) texCoord(*tc, out.texCoordPath);
    const json* ext = JsonFind(t, "extensions");
    const json* x =
        ext ? JsonFind(Object(*ext, Key(path, "extensions")), "KHR_texture_transform") : nullptr;
    if (!x) return out;
    const std::string xp = Key(Key(path, "extensions"), "KHR_texture_transform");
    out.transformPath = xp;
    Object(*x, xp);
    std::array<double, 2> offset{0, 0}, scale{1, 1};
    double rotation = 0;
    auto bounded = [&](double v, const std::string& p) {
        if (!(std::abs(v) <= kMaxTextureTransform)) {
            JsonFail(p, JsonNumber(v) + " is beyond +-1e+09");
        }
    };
    if (const json* v = JsonFind(*x, "offset")) {
        offset = Numbers<2>(*v, Key(xp, "offset"));
        for (size_t i = 0; i < 2; ++i) bounded(offset[i], At(Key(xp, "offset"), i));
    }
    if (const json* v = JsonFind(*x, "scale")) {
        scale = Numbers<2>(*v, Key(xp, "scale"));
        for (size_t i = 0; i < 2; ++i) bounded(scale[i], At(Key(xp, "scale"), i));
    }
    if (const json* v = JsonFind(*x, "rotation")) {
        rotation = Number(*v, Key(xp, "rotation"));
        bounded(rotation, Key(xp, "rotation"));
    }
    if (const json* tc = JsonFind(*x, "texCoord")) texCoord(*tc, Key(xp, "texCoord"));
    // The rotation turns (1, 0) towards (0, -1) for a positive angle, as the extension's
    // example (offset [0, 1], rotation pi / 2, scale 0.5: the image's lower left quadrant) and
    // its implementations have it (the matrix of its GLSL listing has the other sign).
    const double c = std::cos(rotation), sn = std::sin(rotation);
    out.m = {c * scale[0], sn * scale[1], offset[0], -sn * scale[0], c * scale[1], offset[1]};
    return out;
}

// What a material gives an object, and what of it is not supported.
struct Material {
    std::string name;
    Vec3f albedo{0.8f}, emission{0.0f};
    bool baseColorFactor = false;  // given (else albedo is the default)
    TextureRef baseTexture;        // pbrMetallicRoughness.baseColorTexture
    TextureRef emissiveTexture;
    bool clamped = false, textures = false, metallic = false, normalMap = false, alpha = false;
};

Material ReadMaterial(const json& m, const std::string& path, GltfTextures& textures) {
    Object(m, path);
    Material out;
    out.name = Name(m);
    if (const json* pbr = JsonFind(m, "pbrMetallicRoughness")) {
        const std::string pp = Key(path, "pbrMetallicRoughness");
        Object(*pbr, pp);
        if (const json* f = JsonFind(*pbr, "baseColorFactor")) {
            const auto c = Numbers<4>(*f, Key(pp, "baseColorFactor"));
            for (int k = 0; k < 3; ++k) {
                out.clamped = out.clamped || c[size_t(k)] < 0 || c[size_t(k)] > 1;
                out.albedo[k] = float(std::clamp(c[size_t(k)], 0.0, 1.0));
            }
            out.alpha = out.alpha || c[3] < 1;
            out.baseColorFactor = true;
        }
        if (const json* t = JsonFind(*pbr, "baseColorTexture")) {
            out.baseTexture = ReadTextureRef(*t, Key(pp, "baseColorTexture"), textures);
            // The texture times glTF's default factor, white, when none is given: the texture
            // is the albedo.
            if (!out.baseColorFactor) out.albedo = Vec3f(1.0f);
        }
        out.textures = JsonFind(*pbr, "metallicRoughnessTexture") != nullptr;
        if (const json* f = JsonFind(*pbr, "metallicFactor")) {
            out.metallic = Number(*f, Key(pp, "metallicFactor")) > 0;
        }
        out.metallic = out.metallic || JsonFind(*pbr, "metallicRoughnessTexture");
    }
    if (const json* e = JsonFind(m, "emissiveFactor")) {
        const auto c = Numbers<3>(*e, Key(path, "emissiveFactor"));
        for (int k = 0; k < 3; ++k) {
            out.clamped = out.clamped || c[size_t(k)] < 0 || c[size_t(k)] > 1;
            out.emission[k] = float(std::clamp(c[size_t(k)], 0.0, 1.0));
        }
    }
    if (const json* ext = JsonFind(m, "extensions")) {
        if (const json* s = JsonFind(*ext, "KHR_materials_emissive_strength")) {
            const std::string sp =
                Key(Key(Key(path, "extensions"), "KHR_materials_emissive_strength"),
                    "emissiveStrength");
            if (const json* v = JsonFind(*s, "emissiveStrength")) {
                const double k = Number(*v, sp);
                if (k < 0) JsonFail(sp, JsonNumber(k) + " is negative");
                if (k > 1e9) JsonFail(sp, JsonNumber(k) + " exceeds the limit of 1e+09");
                out.emission = Vec3f(Vec3d(out.emission) * k);
            }
        }
    }
    if (const json* t = JsonFind(m, "emissiveTexture")) {
        out.emissiveTexture = ReadTextureRef(*t, Key(path, "emissiveTexture"), textures);
    }
    out.textures = out.textures || JsonFind(m, "occlusionTexture");
    out.normalMap = JsonFind(m, "normalTexture") != nullptr;
    if (const json* a = JsonFind(m, "alphaMode"); a && a->is_string() && *a != "OPAQUE")
        out.alpha = true;
    return out;
}

struct GltfCamera {
    std::string name;  // the camera's name, else its node's
    std::string node;  // the node's name
    bool perspective = false;
    double yfov = 0, aspect = 0;  // aspect 0: not given
    Mat4 world = kIdentity;
};

// Objects and warnings collected while reading.
class GltfReader {
  public:
    GltfReader(const fs::path& file, const GltfSceneOptions& options, std::string bin)
        : file_(file), options_(options), bin_(std::move(bin)) {}

    void Read(const json& root) {
        Object(root, "(top level)");
        const json* asset = JsonFind(root, "asset");
        if (!asset) JsonFail("asset", "missing (every glTF file has one)");
        const json* version = JsonFind(Object(*asset, "asset"), "version");
        if (!version || !version->is_string()) JsonFail("asset.version", "missing or not a string");
        const std::string v = version->get<std::string>();
        if (v.empty() || v[0] != '2') {
            JsonFail("asset.version", "\"" + EscapeControl(v) + "\": only glTF 2.0 is read");
        }
        root_ = &root;
        CheckRequired(root);
        ReadMaterials(root);
        ReadMeshes(root);
        const json& cameras = ArrayOf(root, "cameras", "");
        const json& nodes = ArrayOf(root, "nodes", "");
        nodes_ = &nodes;
        CheckGraph(nodes);
        const json& scenes = ArrayOf(root, "scenes", "");
        if (scenes.empty())
            JsonFail("scenes", "missing or empty: the file holds no scene to render");
        size_t s = 0;
        if (const json* sc = JsonFind(root, "scene"))
            s = Index(*sc, "scene", scenes.size(), "scenes");
        const std::string sp = At("scenes", s);
        for (const json& n : ArrayOf(Object(scenes[s], sp), "nodes", sp)) {
            const size_t i = Index(n, Key(sp, "nodes"), nodes.size(), "nodes");
            Visit(i, kIdentity, 0, cameras);
        }
        // A scene graph must be checked whole before assimp walks it (a cycle would not end).
        for (size_t i = 0; i < scenes.size(); ++i) {
            if (i == s) continue;
            const std::string p = At("scenes", i);
            for (const json& n : ArrayOf(Object(scenes[i], p), "nodes", p)) {
                Index(n, Key(p, "nodes"), nodes.size(), "nodes");
            }
        }
        animations_ = ArrayOf(root, "animations", "").size();
        for (const json& e : ArrayOf(root, "extensionsUsed", "")) {
            if (e.is_string() && !Supported(e)) {
                extensions_.push_back(EscapeControl(e.get<std::string>()));
            }
        }
    }

    // An extension the file requires must be one sphocc reads (glTF 2.0: a loader that does not
    // support a required extension fails to load the file).
    static void CheckRequired(const json& root) {
        const json& required = ArrayOf(root, "extensionsRequired", "");
        for (size_t i = 0; i < required.size(); ++i) {
            const json& e = required[i];
            if (!e.is_string()) JsonFail(At("extensionsRequired", i), "expected a string");
            if (!Supported(e)) {
                JsonFail(At("extensionsRequired", i),
                         "\"" + EscapeControl(e.get<std::string>()) +
                             "\" is not supported (sphocc reads KHR_lights_punctual, "
                             "KHR_materials_emissive_strength and KHR_texture_transform)");
            }
        }
    }

    // The geometry, from assimp's import of the same file.
    void TakeGeometry(const aiScene& ai) {
        if (ai.mNumMeshes != primitives_.size()) {
            JsonFail("meshes", "the importer made " + std::to_string(ai.mNumMeshes) +
                                   " meshes of the file's " + std::to_string(primitives_.size()) +
                                   " primitives");
        }
        geometry_ = &ai;
    }

  private:
    struct Primitive {
        size_t material = SIZE_MAX;  // SIZE_MAX: none (the default material)
        bool triangles = true;       // mode 4, 5 or 6 (else points or lines)
        size_t vertices = 0;         // the POSITION accessor's count
        uint8_t texCoords = 0;       // bit n: it has TEXCOORD_n
        bool colour = false;         // it has COLOR_0
    };
    struct MeshNode {
        size_t node = 0, mesh = 0;
        Mat4 world;
    };

    void ReadMaterials(const json& root) {
        const json& mats = ArrayOf(root, "materials", "");
        GltfTextures textures(root, file_.parent_path(), bin_);
        for (size_t i = 0; i < mats.size(); ++i)
            materials_.push_back(ReadMaterial(mats[i], At("materials", i), textures));
    }

    void ReadMeshes(const json& root) {
        const json& meshes = ArrayOf(root, "meshes", "");
        const json& accessors = ArrayOf(root, "accessors", "");
        for (size_t m = 0; m < meshes.size(); ++m) {
            const std::string mp = At("meshes", m);
            meshOffsets_.push_back(primitives_.size());
            meshNames_.push_back(Name(Object(meshes[m], mp)));
            const json& prims = ArrayOf(meshes[m], "primitives", mp);
            if (prims.empty()) JsonFail(Key(mp, "primitives"), "missing or empty");
            for (size_t p = 0; p < prims.size(); ++p) {
                const std::string pp = At(Key(mp, "primitives"), p);
                const json& prim = Object(prims[p], pp);
                Primitive out;
                if (const json* mat = JsonFind(prim, "material")) {
                    out.material = Index(*mat, Key(pp, "material"), materials_.size(), "materials");
                }
                if (const json* mode = JsonFind(prim, "mode")) {
                    const size_t k = Index(*mode, Key(pp, "mode"), 7, "primitive modes");
                    out.triangles = k >= 4;
                }
                const json* attrs = JsonFind(prim, "attributes");
                const json* pos = attrs ? JsonFind(*attrs, "POSITION") : nullptr;
                if (!pos) JsonFail(Key(pp, "attributes"), "has no POSITION");
                const size_t a = Index(*pos, Key(Key(pp, "attributes"), "POSITION"),
                                       accessors.size(), "accessors");
                const json* count = JsonFind(Object(accessors[a], At("accessors", a)), "count");
                if (count && count->is_number_unsigned()) out.vertices = count->get<size_t>();
                if (const json* c = JsonFind(*attrs, "COLOR_0")) {
                    CheckColourAccessor(*c, Key(Key(pp, "attributes"), "COLOR_0"), accessors,
                                        out.vertices);
                    out.colour = true;
                }
                for (unsigned n = 0; n < AI_MAX_NUMBER_OF_TEXTURECOORDS; ++n) {
                    if (JsonFind(*attrs, ("TEXCOORD_" + std::to_string(n)).c_str())) {
                        out.texCoords = uint8_t(out.texCoords | (1u << n));
                    }
                }
                if (JsonFind(prim, "targets")) morphed_.insert(m);
                primitives_.push_back(out);
            }
        }
        meshOffsets_.push_back(primitives_.size());
    }

    // COLOR_0's accessor, as glTF 2.0 allows it: VEC3 or VEC4 (alpha is ignored) of FLOAT, or
    // of UNSIGNED_BYTE or UNSIGNED_SHORT normalized, one per vertex.
    static void CheckColourAccessor(const json& index, const std::string& path,
                                    const json& accessors, size_t vertices) {
        const size_t a = Index(index, path, accessors.size(), "accessors");
        const std::string ap = At("accessors", a);
        const json& acc = Object(accessors[a], ap);
        const json* type = JsonFind(acc, "type");
        if (!type || (*type != "VEC3" && *type != "VEC4")) {
            JsonFail(path, ap + ".type " + (type ? Excerpt(type->dump(), 40) : "missing") +
                               ": a colour is a VEC3 or a VEC4");
        }
        const json* ct = JsonFind(acc, "componentType");
        const long long k = ct && ct->is_number_integer() ? ct->get<long long>() : -1;
        const json* normalized = JsonFind(acc, "normalized");
        const bool norm = normalized && normalized->is_boolean() && normalized->get<bool>();
        if (!(k == 5126 || ((k == 5121 || k == 5123) && norm))) {
            JsonFail(path, ap + ".componentType " + (ct ? Excerpt(ct->dump(), 40) : "missing") +
                               (k == 5121 || k == 5123 ? " not normalized" : "") +
                               ": a colour is 5126 (FLOAT), or 5121 (UNSIGNED_BYTE) or 5123 "
                               "(UNSIGNED_SHORT) normalized");
        }
        const json* count = JsonFind(acc, "count");
        if (!count || !count->is_number_unsigned() || count->get<size_t>() != vertices) {
            JsonFail(path, ap + ".count " + (count ? Excerpt(count->dump(), 40) : "missing") +
                               ": expected one colour per vertex (" + std::to_string(vertices) +
                               ", POSITION's count)");
        }
    }

    // Depth-first through the scene's nodes: world transforms, mesh nodes, cameras, lights.
    void Visit(size_t i, const Mat4& parent, int depth, const json& cameras) {
        const std::string path = At("nodes", i);
        if (depth > 256) JsonFail(path, "the node hierarchy is more than 256 levels deep");
        if (!visited_.insert(i).second) {
            JsonFail(path, "is reached twice from the scene (a cycle, or a node with two parents)");
        }
        const json& node = Object((*nodes_)[i], path);
        const Mat4 world = Multiply(parent, NodeMatrix(node, path));
        for (double x : world) {
            if (!(std::abs(x) <= kMaxMatrixEntry)) {
                JsonFail(path, "the world transform (its ancestors' and its own) has an entry " +
                                   JsonNumber(x) + ", beyond +-1e+09");
            }
        }
        const std::string name = Name(node).empty() ? path : Name(node);
        if (const json* m = JsonFind(node, "mesh")) {
            const size_t mesh = Index(*m, Key(path, "mesh"), meshNames_.size(), "meshes");
            meshNodes_.push_back({i, mesh, world});
            if (JsonFind(node, "skin")) skinned_.push_back(name);
            if (morphed_.count(mesh) || JsonFind(node, "weights")) morphNodes_.push_back(name);
        }
        if (const json* c = JsonFind(node, "camera")) {
            const std::string cp =
                At("cameras", Index(*c, Key(path, "camera"), cameras.size(), "cameras"));
            const json& cam = Object(cameras[c->get<size_t>()], cp);
            GltfCamera out;
            out.node = name;
            out.name = Name(cam).empty() ? name : Name(cam);
            out.world = world;
            const json* type = JsonFind(cam, "type");
            out.perspective = type && *type == "perspective";
            if (out.perspective) {
                const std::string pp = Key(cp, "perspective");
                const json* p = JsonFind(cam, "perspective");
                if (!p) JsonFail(pp, "missing");
                Object(*p, pp);
                const json* yfov = JsonFind(*p, "yfov");
                if (!yfov) JsonFail(Key(pp, "yfov"), "missing");
                out.yfov = Number(*yfov, Key(pp, "yfov"));
                const double deg = out.yfov * 180 / M_PI;
                if (!(deg >= 0.001 && deg <= 179)) {
                    JsonFail(Key(pp, "yfov"),
                             JsonNumber(out.yfov) + " radians is outside (0, 179] degrees");
                }
                if (const json* a = JsonFind(*p, "aspectRatio")) {
                    out.aspect = Number(*a, Key(pp, "aspectRatio"));
                    if (!(out.aspect >= 1e-3 && out.aspect <= 1e3)) {
                        JsonFail(Key(pp, "aspectRatio"),
                                 JsonNumber(out.aspect) + " is outside [0.001, 1000]");
                    }
                }
            }
            cameras_.push_back(out);
        }
        if (const json* ext = JsonFind(node, "extensions");
            ext && JsonFind(*ext, "KHR_lights_punctual")) {
            GltfLight l =
                ReadGltfLight(*root_, *JsonFind(*ext, "KHR_lights_punctual"), world, path, name);
            if (l.light) {
                punctual_.push_back(*l.light);
            } else {
                directional_.push_back(l.name);
            }
            if (l.range) ranged_.push_back(l.name);
        }
        for (const json& c : ArrayOf(node, "children", path)) {
            Visit(Index(c, Key(path, "children"), nodes_->size(), "nodes"), world, depth + 1,
                  cameras);
        }
    }

    // Every node, also those outside the rendered scene, has children in range and at most one
    // parent, and no node is its own ancestor (assimp's reader would not end on a cycle).
    void CheckGraph(const json& nodes) {
        constexpr size_t kRoot = SIZE_MAX;
        std::vector<size_t> parent(nodes.size(), kRoot);
        for (size_t i = 0; i < nodes.size(); ++i) {
            const std::string path = At("nodes", i);
            for (const json& c : ArrayOf(Object(nodes[i], path), "children", path)) {
                const size_t k = Index(c, Key(path, "children"), nodes.size(), "nodes");
                if (parent[k] != kRoot || k == i) {
                    JsonFail(At("nodes", k), k == i ? "is its own child" : "has two parents");
                }
                parent[k] = i;
            }
        }
        for (size_t i = 0; i < nodes.size(); ++i) {
            size_t steps = 0;
            for (size_t k = parent[i]; k != kRoot; k = parent[k]) {
                if (++steps > nodes.size())
                    JsonFail(At("nodes", i), "is its own ancestor (a cycle)");
            }
        }
    }

  public:
    // The scene, once the geometry is in; then Warn() says what was left out or simplified.
    Scene Finish();
    void Warn();

  private:
    void AddObjects(Scene& scene);
    // The mesh of one material's primitives; for a textured material or vertex colours, its
    // surface albedo; for an emissive texture, its triangles' emission.
    struct Local {
        std::shared_ptr<const TriangleMesh> mesh;
        std::shared_ptr<const SurfaceAlbedo> surface;
        std::shared_ptr<const std::vector<Vec3f>> emission;
        bool clamped = false;  // a vertex colour was clamped to [0, 1]
    };
    Local LocalMesh(size_t mesh, const std::vector<size_t>& prims, size_t material,
                    const std::string& name);
    void ChooseCamera(Scene& scene);
    std::vector<Vec2f> TexCoords(const aiMesh& m, size_t p, const TextureRef& texture,
                                 const std::string& pp) const;
    std::vector<Vec3f> Colours(const aiMesh& m, const std::string& pp, bool* clamped) const;

    fs::path file_;
    GltfSceneOptions options_;
    std::string bin_;  // a GLB's BIN chunk
    const json* nodes_ = nullptr;
    const json* root_ = nullptr;
    std::vector<Material> materials_;
    std::vector<std::string> meshNames_;
    std::vector<size_t> meshOffsets_;
    std::vector<Primitive> primitives_;
    std::set<size_t> morphed_, visited_;
    std::vector<MeshNode> meshNodes_;
    std::vector<GltfCamera> cameras_;
    std::vector<PunctualLight> punctual_;
    std::vector<std::string> directional_, ranged_, skinned_, morphNodes_;
    std::vector<std::string> extensions_, textured_, metallic_, normalMapped_, alpha_, clamped_,
        pointsLines_, hidden_, orthographic_;
    size_t animations_ = 0;
    bool defaultView_ = false;
    const aiScene* geometry_ = nullptr;
};

}  // namespace
namespace {

// The parts of one mesh node that use one material become one object (one object, one albedo).
Scene GltfReader::Finish() {
    Scene scene;
    scene.file = file_;
    scene.frames = FrameRange{0, 0};  // a glTF scene renders as it stands: frame 0 only
    AddObjects(scene);
    if (scene.objects.empty()) JsonFail("", "the scene has no mesh node with triangles to render");
    if (punctual_.size() > size_t(kMaxSceneLights)) {
        JsonFail("nodes", "more than " + std::to_string(kMaxSceneLights) +
                              " point and spot lights, the limit of a scene");
    }
    scene.lights = punctual_;
    if (options_.requireLight && scene.lights.empty() &&
        std::none_of(scene.objects.begin(), scene.objects.end(),
                     [](const SceneObject& o) { return o.IsEmitter(); })) {
        JsonFail(
            "",
            "no object emits light: sphocc lights a glTF scene by its emissive materials "
            "(emissiveFactor, KHR_materials_emissive_strength) and its point and spot lights "
            "(KHR_lights_punctual)" +
                (directional_.empty() ? std::string()
                                      : "; its " + std::to_string(directional_.size()) +
                                            " directional punctual light(s) are not supported"));
    }
    ChooseCamera(scene);
    return scene;
}

void GltfReader::AddObjects(Scene& scene) {
    std::set<std::string> names;
    std::map<std::pair<size_t, size_t>, Local> objectMeshes;
    for (const MeshNode& mn : meshNodes_) {
        const std::string path = At("nodes", mn.node);
        std::string base = Name((*nodes_)[mn.node]);
        if (base.empty()) base = meshNames_[mn.mesh].empty() ? path : meshNames_[mn.mesh];
        // Its triangle primitives, grouped by material in order of first use.
        std::vector<std::pair<size_t, std::vector<size_t>>> groups;
        bool lines = false;
        for (size_t p = meshOffsets_[mn.mesh]; p < meshOffsets_[mn.mesh + 1]; ++p) {
            if (!primitives_[p].triangles) {
                lines = true;
                continue;
            }
            auto g = std::find_if(groups.begin(), groups.end(), [&](const auto& x) {
                return x.first == primitives_[p].material;
            });
            if (g == groups.end()) {
                groups.push_back({primitives_[p].material, {p}});
            } else {
                g->second.push_back(p);
            }
        }
        if (lines) pointsLines_.push_back(base);
        // The world transform as a matrix; a scale of zero (a hidden node) leaves the node out.
        AffineMatrix matrix;
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 4; ++c) matrix.m[size_t(4 * r + c)] = mn.world[size_t(4 * r + c)];
        }
        const double scale =
            matrix.ColumnLength(0) * matrix.ColumnLength(1) * matrix.ColumnLength(2);
        const double det = Determinant3(mn.world);
        if (!groups.empty() && !(scale > 0 && std::abs(det) >= 1e-6 * scale)) {
            hidden_.push_back(base);
            continue;
        }
        for (const auto& [material, prims] : groups) {
            const Material mat = material < materials_.size() ? materials_[material] : Material{};
            std::string name = base;
            if (groups.size() > 1) {
                name +=
                    "/" + (mat.name.empty() ? (material < materials_.size()
                                                   ? "materials[" + std::to_string(material) + "]"
                                                   : std::string("default"))
                                            : mat.name);
            }
            for (int k = 2; !names.insert(name).second; ++k) {
                name = base + (groups.size() > 1 ? name.substr(base.size()) : "") + "#" +
                       std::to_string(k);
            }
            Local& local = objectMeshes[{mn.mesh, material}];
            if (!local.mesh) local = LocalMesh(mn.mesh, prims, material, name);
            SceneObject o;
            o.name = name;
            o.mesh = *local.mesh;
            for (Vec3f& p : o.mesh.positions) p = matrix.Apply(p);
            if (det < 0) {  // a mirroring transform reverses the winding (glTF 2.0, 3.7.4)
                for (auto& t : o.mesh.triangles) std::swap(t[1], t[2]);
            }
            std::vector<uint32_t> kept;
            Status valid = ValidateMesh(o.mesh, name, nullptr, &kept);
            if (!valid) JsonFail(path, "after the node's transform: " + valid.error().Message());
            o.matrix = matrix;
            o.objectMesh = local.mesh;
            o.surfaceAlbedo = local.surface;
            if (o.surfaceAlbedo && det < 0) {
                o.surfaceAlbedo = std::make_shared<const SurfaceAlbedo>(local.surface->Mirrored());
            }
            const bool dropped = kept.size() != local.mesh->triangles.size();
            if (o.surfaceAlbedo && dropped) {
                o.surfaceAlbedo =
                    std::make_shared<const SurfaceAlbedo>(o.surfaceAlbedo->Kept(kept));
            }
            o.source = file_.string();
            o.albedo = mat.albedo;
            o.emission = mat.emission;
            o.triangleEmission = local.emission;
            if (o.triangleEmission && dropped) {
                auto e = std::make_shared<std::vector<Vec3f>>();
                for (uint32_t t : kept) e->push_back((*local.emission)[t]);
                o.triangleEmission = std::move(e);
            }
            // An emissive texture black on every triangle: not a light.
            if (o.triangleEmission &&
                std::all_of(o.triangleEmission->begin(), o.triangleEmission->end(),
                            [](const Vec3f& e) { return e == Vec3f(0.0f); })) {
                o.emission = Vec3f(0.0f);
                o.triangleEmission = nullptr;
            }
            // Emitters and flat objects (a floor, a wall: no volume for spheres to fill) block
            // light exactly; every other object is a sphere occluder, so that --visibility
            // spheres|hybrid applies to the scene's solid objects (docs/gltf.md).
            o.occluder =
                o.IsEmitter() || IsPlanarMesh(o.mesh) ? OccluderMode::Exact : OccluderMode::Spheres;
            if (mat.textures) textured_.push_back(name);
            if (mat.metallic) metallic_.push_back(name);
            if (mat.normalMap) normalMapped_.push_back(name);
            if (mat.alpha) alpha_.push_back(name);
            if (mat.clamped || local.clamped) clamped_.push_back(name);
            scene.objects.push_back(std::move(o));
            if (scene.objects.size() > size_t(kMaxSceneObjects)) {
                JsonFail("nodes", "more than " + std::to_string(kMaxSceneObjects) +
                                      " objects, the limit of a scene");
            }
        }
    }
}

GltfReader::Local GltfReader::LocalMesh(size_t mesh, const std::vector<size_t>& prims,
                                        size_t material, const std::string& name) {
    TriangleMesh out;
    out.name = name;
    const Material mat = material < materials_.size() ? materials_[material] : Material{};
    const bool textured = mat.baseTexture.texture != nullptr;
    const bool emissive = mat.emissiveTexture.texture && MaxComponent(mat.emission) > 0;
    const bool coloured =
        std::any_of(prims.begin(), prims.end(), [&](size_t p) { return primitives_[p].colour; });
    // Without a baseColorFactor, COLOR_0 is multiplied by glTF's default white, and the
    // primitives without it keep the default albedo.
    const Vec3f factor = coloured && !textured && !mat.baseColorFactor ? Vec3f(1.0f) : mat.albedo;
    const Vec3f plain = coloured && !textured && !mat.baseColorFactor ? mat.albedo : Vec3f(1.0f);
    std::vector<std::array<Vec2f, 3>> uv;
    std::vector<std::array<Vec3f, 3>> colour;
    std::vector<Vec3f> emission;
    bool clamped = false;
    for (size_t p : prims) {
        const aiMesh& m = *geometry_->mMeshes[p];
        const std::string pp = At(Key(At("meshes", mesh), "primitives"), p - meshOffsets_[mesh]);
        if (primitives_[p].vertices != 0 && m.mNumVertices != primitives_[p].vertices) {
            JsonFail(pp, "the importer read " + std::to_string(m.mNumVertices) +
                             " vertices of its POSITION accessor's " +
                             std::to_string(primitives_[p].vertices));
        }
        const uint32_t first = uint32_t(out.positions.size());
        for (unsigned v = 0; v < m.mNumVertices; ++v) {
            out.positions.push_back({m.mVertices[v].x, m.mVertices[v].y, m.mVertices[v].z});
        }
        const std::vector<Vec2f> tc =
            textured ? TexCoords(m, p, mat.baseTexture, pp) : std::vector<Vec2f>();
        const std::vector<Vec2f> etc =
            emissive ? TexCoords(m, p, mat.emissiveTexture, pp) : std::vector<Vec2f>();
        const std::vector<Vec3f> vc =
            primitives_[p].colour ? Colours(m, pp, &clamped) : std::vector<Vec3f>();
        for (unsigned f = 0; f < m.mNumFaces; ++f) {
            const aiFace& face = m.mFaces[f];
            if (face.mNumIndices != 3) continue;
            const std::array<uint32_t, 3> corner = {face.mIndices[0], face.mIndices[1],
                                                    face.mIndices[2]};
            out.triangles.push_back({first + corner[0], first + corner[1], first + corner[2]});
            if (textured) uv.push_back({tc[corner[0]], tc[corner[1]], tc[corner[2]]});
            if (coloured) {
                colour.push_back(
                    vc.empty() ? std::array<Vec3f, 3>{plain, plain, plain}
                               : std::array<Vec3f, 3>{vc[corner[0]], vc[corner[1]], vc[corner[2]]});
            }
            if (emissive) {
                const Vec3f mean = mat.emissiveTexture.texture->MeanOverTriangle(
                    {etc[corner[0]], etc[corner[1]], etc[corner[2]]});
                emission.push_back(mat.emission * mean);
            }
        }
        if (out.triangles.size() > kMaxMeshTriangles) {
            JsonFail(At("meshes", mesh), "more than " + std::to_string(kMaxMeshTriangles) +
                                             " triangles, the limit of a mesh");
        }
    }
    std::vector<uint32_t> kept;
    Status valid = ValidateMesh(out, name, nullptr, &kept);
    if (!valid) JsonFail(At("meshes", mesh), valid.error().Message());
    Local local{std::make_shared<const TriangleMesh>(std::move(out)), nullptr, nullptr, clamped};
    if (textured || coloured) {
        SurfaceAlbedo surface;
        surface.materials.push_back({factor, mat.baseTexture.texture});
        surface.uv = std::move(uv);
        surface.colour = std::move(colour);
        local.surface = std::make_shared<const SurfaceAlbedo>(surface.Kept(kept));
    }
    if (emissive) {
        auto e = std::make_shared<std::vector<Vec3f>>();
        for (uint32_t t : kept) e->push_back(emission[t]);
        local.emission = std::move(e);
    }
    return local;
}

// The texture coordinates of primitive p that `texture` is looked up with: its TEXCOORD_n in
// glTF's convention (t down from the image's top), through the texture's KHR_texture_transform,
// each finite.
std::vector<Vec2f> GltfReader::TexCoords(const aiMesh& m, size_t p, const TextureRef& texture,
                                         const std::string& pp) const {
    const size_t n = texture.texCoord;
    const std::string attr = "TEXCOORD_" + std::to_string(n);
    if (!(primitives_[p].texCoords >> n & 1u) || !m.mTextureCoords[n]) {
        JsonFail(Key(pp, "attributes"), "has no " + attr + ", which its material's " +
                                            texture.texCoordPath + " (" + std::to_string(n) +
                                            ") names");
    }
    const aiVector3D* tc = m.mTextureCoords[n];
    std::vector<Vec2f> out(m.mNumVertices);
    for (unsigned v = 0; v < m.mNumVertices; ++v) {
        if (!std::isfinite(tc[v].x) || !std::isfinite(tc[v].y)) {
            JsonFail(
                Key(Key(pp, "attributes"), attr.c_str()),
                "vertex " + std::to_string(v) + " has a texture coordinate that is not finite");
        }
        // Assimp turns glTF's t (down from the image's top) into 1 - t; turned back here.
        out[v] = Vec2f(tc[v].x, 1.0f - tc[v].y);
        if (texture.transformPath.empty()) continue;
        const std::array<double, 6>& a = texture.m;
        const double s = out[v].x, t = out[v].y;
        out[v] = Vec2f(float(a[0] * s + a[1] * t + a[2]), float(a[3] * s + a[4] * t + a[5]));
        if (!std::isfinite(out[v].x) || !std::isfinite(out[v].y)) {
            JsonFail(texture.transformPath, "turns vertex " + std::to_string(v) + "'s " + attr +
                                                " of " + pp +
                                                " into a texture coordinate that is not finite");
        }
    }
    return out;
}

// A primitive's COLOR_0 (checked by CheckColourAccessor; the importer has normalized integer
// components to [0, 1]), linear RGB, each finite and clamped to [0, 1].
std::vector<Vec3f> GltfReader::Colours(const aiMesh& m, const std::string& pp,
                                       bool* clamped) const {
    const std::string path = Key(Key(pp, "attributes"), "COLOR_0");
    if (!m.mColors[0]) JsonFail(path, "the importer read no colours");
    std::vector<Vec3f> out(m.mNumVertices);
    for (unsigned v = 0; v < m.mNumVertices; ++v) {
        const aiColor4D& c = m.mColors[0][v];
        for (int k = 0; k < 3; ++k) {
            const float x = k == 0 ? c.r : k == 1 ? c.g : c.b;
            if (!std::isfinite(x)) {
                JsonFail(path, "vertex " + std::to_string(v) + " has a colour that is not finite");
            }
            *clamped = *clamped || x < 0 || x > 1;
            out[v][k] = std::clamp(x, 0.0f, 1.0f);
        }
    }
    return out;
}

void GltfReader::ChooseCamera(Scene& scene) {
    const GltfCamera* cam = nullptr;
    std::vector<std::string> names, orthographic;
    for (const GltfCamera& c : cameras_) {
        names.push_back(c.name);
        if (!c.perspective) orthographic.push_back(c.name);
    }
    if (!options_.camera.empty()) {
        for (const GltfCamera& c : cameras_) {
            if (c.name == options_.camera || c.node == options_.camera) {
                cam = &c;
                break;
            }
        }
        const std::string flag = "--camera \"" + EscapeControl(options_.camera) + "\"";
        if (!cam) {
            JsonFail("", flag + ": no such camera (" +
                             (names.empty() ? std::string("the file has none")
                                            : "cameras: " + NameList(names)) +
                             ")");
        }
        if (!cam->perspective)
            JsonFail("", flag + ": an orthographic camera (only perspective ones are supported)");
    } else {
        for (const GltfCamera& c : cameras_) {
            if (c.perspective) {
                cam = &c;
                break;
            }
        }
        if (!orthographic.empty()) orthographic_ = orthographic;
    }
    Camera& out = scene.camera;
    out.width = kGltfDefaultWidth;
    out.height = kGltfDefaultWidth;
    if (cam) {
        // glTF cameras look down their node's -Z with +Y up.
        const Mat4& w = cam->world;
        const Vec3d position(w[3], w[7], w[11]);
        const Vec3d forward = Linear(w, {0, 0, -1}), up = Linear(w, {0, 1, 0});
        if (!(Length(forward) > 0) || !(Length(up) > 0) ||
            Length(Cross(Normalize(forward), Normalize(up))) < 1e-6) {
            JsonFail("", "camera \"" + cam->name + "\": its node's transform is singular");
        }
        // The look-at point a power of two along the view axis, far enough for float precision.
        const double along = std::ldexp(1.0, std::ilogb(std::max(1.0, Length(position))) + 1);
        out.position = Vec3f(position);
        out.lookAt = Vec3f(position + Normalize(forward) * along);
        out.up = Vec3f(Normalize(up));
        out.fovYDeg = float(cam->yfov * 180 / M_PI);
        if (cam->aspect > 0) {
            out.height = int(
                std::clamp<long>(std::lround(kGltfDefaultWidth / cam->aspect), 1, kMaxImageSide));
        }
        return;
    }
    // No camera: look down -Z at the centre of the scene's bounding box from where its bounding
    // sphere just fills the vertical field of view.
    Vec3d lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    for (const SceneObject& o : scene.objects) {
        for (const Vec3f& p : o.mesh.positions) {
            for (int k = 0; k < 3; ++k) {
                lo[k] = std::min(lo[k], double(p[k]));
                hi[k] = std::max(hi[k], double(p[k]));
            }
        }
    }
    const Vec3d centre = (lo + hi) * 0.5;
    const double radius = Length(hi - lo) * 0.5;
    const double distance = radius / std::sin(out.fovYDeg * M_PI / 360);
    out.position = Vec3f(centre + Vec3d(0, 0, distance));
    out.lookAt = Vec3f(centre);
    out.up = Vec3f(0, 1, 0);
    defaultView_ = true;
}

void GltfReader::Warn() {
    const std::string f = file_.string();
    auto warn = [&](const std::vector<std::string>& names, const char* what, const char* why) {
        if (names.empty()) return;
        LogWarning("%s: %s on %zu object%s (%s): %s", f.c_str(), what, names.size(),
                   names.size() == 1 ? "" : "s", NameList(names).c_str(), why);
    };
    if (!directional_.empty()) {
        LogWarning(
            "%s: %zu directional light%s ignored (%s): not supported; point and spot "
            "lights and emissive materials light the scene",
            f.c_str(), directional_.size(), directional_.size() == 1 ? "" : "s",
            NameList(directional_).c_str());
    }
    if (!ranged_.empty()) {
        LogWarning(
            "%s: range ignored on %zu light%s (%s): light falls off as 1 / d^2 at every "
            "distance",
            f.c_str(), ranged_.size(), ranged_.size() == 1 ? "" : "s", NameList(ranged_).c_str());
    }
    warn(textured_, "textures ignored",
         "occlusion and metallic-roughness textures are not supported");
    warn(metallic_, "metallic-roughness ignored", "rendered diffuse");
    warn(normalMapped_, "normal maps ignored", "not supported");
    warn(alpha_, "alpha ignored", "rendered opaque");
    warn(clamped_, "colour factors outside [0, 1] clamped", "glTF's factors lie in [0, 1]");
    warn(skinned_, "skins ignored", "rendered unskinned, as the mesh is stored");
    warn(morphNodes_, "morph targets ignored", "rendered with the base mesh");
    warn(pointsLines_, "points and lines left out", "only triangles are rendered");
    warn(hidden_, "left out", "the node's transform scales it to nothing");
    if (!orthographic_.empty()) {
        LogWarning("%s: %zu orthographic camera%s ignored (%s): not supported", f.c_str(),
                   orthographic_.size(), orthographic_.size() == 1 ? "" : "s",
                   NameList(orthographic_).c_str());
    }
    if (animations_ > 0) {
        LogWarning("%s: %zu animation%s ignored: the scene renders as it stands", f.c_str(),
                   animations_, animations_ == 1 ? "" : "s");
    }
    if (!extensions_.empty()) {
        LogWarning("%s: extensions ignored: %s", f.c_str(), NameList(extensions_).c_str());
    }
    if (defaultView_ && options_.cameraUsed) {
        LogInfo("%s: no perspective camera: a default view looking down -Z at the whole scene",
                f.c_str());
    }
}

// Every buffer a .gltf names by path must be a regular file (never a FIFO or a device).
void CheckBuffers(const json& root, const fs::path& folder) {
    const json& buffers = ArrayOf(root, "buffers", "");
    for (size_t i = 0; i < buffers.size(); ++i) {
        const json* uri = JsonFind(buffers[i], "uri");
        if (!uri || !uri->is_string()) continue;
        const std::string u = uri->get<std::string>();
        if (u.rfind("data:", 0) == 0) continue;
        const fs::path p = folder.empty() ? fs::path(u) : folder / u;
        Result<FileDescriptor> fd = OpenRegularFile(p, "buffer file");
        if (!fd) JsonFail(Key(At("buffers", i), "uri"), fd.error().Message());
    }
}

// The files a .gltf names by path (buffers and images), for SceneInputFiles.
std::vector<RolePath> ExternalFiles(const json& root, const fs::path& file) {
    std::vector<RolePath> out;
    const fs::path folder = file.parent_path();
    for (const char* key : {"buffers", "images"}) {
        const json* list = JsonFind(root, key);
        if (!list || !list->is_array()) continue;
        for (size_t i = 0; i < list->size(); ++i) {
            const json* uri = JsonFind((*list)[i], "uri");
            if (!uri || !uri->is_string()) continue;
            const std::string u = uri->get<std::string>();
            if (u.rfind("data:", 0) == 0) continue;
            // As they are read: buffers by the URI as written (CheckBuffers, assimp), images
            // percent-decoded (GltfTextures).
            const std::string name = std::string(key) == "images" ? PercentDecode(u) : u;
            const fs::path p = folder.empty() ? fs::path(name) : folder / name;
            std::error_code ec;
            if (!fs::exists(p, ec)) continue;  // an image no texture uses may be missing
            out.push_back({std::string(key == std::string("buffers") ? "a buffer" : "an image") +
                               " of " + file.string(),
                           p});
        }
    }
    return out;
}

}  // namespace

bool IsGltfPath(const fs::path& file) {
    std::string ext = file.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".gltf" || ext == ".glb";
}

Result<Scene> LoadGltfScene(const fs::path& file, const GltfSceneOptions& options) {
    const std::string where = file.string();
    SPHOCC_TRY(std::string bytes, ReadFile(file));
    if (bytes.empty()) return MakeError(where, "empty file");
    try {
        const bool glb = bytes.compare(0, 4, "glTF") == 0;
        const std::string text = glb ? GlbJson(bytes) : std::move(bytes);
        const std::string bin = glb ? GlbBin(bytes, text.size()) : std::string();
        json root;
        try {
            JsonParseWatcher watcher(kMaxGltfJsonDepth);
            root = json::parse(text.begin(), text.end(), std::ref(watcher));
        } catch (const json::parse_error& e) {
            // "[json.exception.parse_error.101] parse error at line 3, column 14: what": the
            // line and column go into the file name, like a scene file's.
            std::string what = e.what();
            if (size_t c = what.find("column "); c != std::string::npos) {
                if (size_t colon = what.find(": ", c); colon != std::string::npos) {
                    what = what.substr(colon + 2);
                }
            }
            size_t line = 1, column = 1;
            for (size_t i = 0; i + 1 < std::min<size_t>(e.byte, text.size() + 1); ++i) {
                column = text[i] == '\n' ? 1 : column + 1;
                line += text[i] == '\n';
            }
            return MakeError(where + ":" + std::to_string(line) + ":" + std::to_string(column),
                             "malformed JSON: " + ShortenJsonError(what));
        } catch (const json::exception& e) {
            std::string what = e.what();  // "[json.exception.out_of_range.406] what"
            if (size_t close = what.find("] "); close != std::string::npos) {
                what = what.substr(close + 2);
            }
            JsonFail("", "malformed JSON: " + ShortenJsonError(what));
        }
        GltfReader reader(file, options, bin);
        reader.Read(root);
        CheckBuffers(root, file.parent_path());
        // The geometry: assimp, without post-processing (one mesh per primitive, in order).
        Assimp::Importer importer;
        const aiScene* ai = importer.ReadFile(file.string(), 0);
        if (!ai) {
            std::string msg = importer.GetErrorString();
            std::replace(msg.begin(), msg.end(), '\n', ' ');
            std::replace(msg.begin(), msg.end(), '\r', ' ');
            return MakeError(where,
                             "cannot read the glTF geometry: " +
                                 (msg.empty() ? std::string("unknown error") : Excerpt(msg, 200)));
        }
        reader.TakeGeometry(*ai);
        Scene scene = reader.Finish();
        scene.inputs = ExternalFiles(root, file);
        SPHOCC_TRY_STATUS(ValidateSceneSettings(scene, where));
        reader.Warn();
        return scene;
    } catch (const JsonFieldError& e) {
        return MakeError(where, e.path.empty() ? e.what : e.path + ": " + e.what);
    }
}

}  // namespace sphocc
