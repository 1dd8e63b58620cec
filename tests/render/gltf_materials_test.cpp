// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// glTF materials through the renderer (docs/gltf.md): COLOR_0 vertex colours multiply the base
// colour, KHR_texture_transform moves a texture's quadrants where the extension says, and an
// emissive texture with a bright half lights the floor under that half more.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>
#include <vector>

#include <sphocc/core/file.h>
#include <sphocc/image/image_io.h>
#include <sphocc/render/exact_visibility.h>
#include <sphocc/render/render.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/scene/gltf_scene.h>

#include "test_scenes.h"

namespace sphocc {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

fs::path WorkDir() {
    const fs::path d =
        fs::temp_directory_path() / ("sphocc-gltf-materials-" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
}

// A glTF document being written: its buffer views and accessors share one embedded buffer.
struct Doc {
    json d = json::parse(R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": []}],
        "nodes": [], "meshes": [], "materials": [], "accessors": [], "bufferViews": []})");
    std::string blob;

    template <typename T>
    size_t Accessor(const std::vector<T>& values, int componentType, size_t count, const char* type,
                    bool normalized = false, size_t stride = 0) {
        while (blob.size() % 4) blob += '\0';
        json view = {
            {"buffer", 0}, {"byteOffset", blob.size()}, {"byteLength", values.size() * sizeof(T)}};
        if (stride) view["byteStride"] = stride;
        blob.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
        d["bufferViews"].push_back(view);
        json a = {{"bufferView", d["bufferViews"].size() - 1},
                  {"componentType", componentType},
                  {"count", count},
                  {"type", type}};
        if (normalized) a["normalized"] = true;
        if (std::string(type) == "VEC3" && componentType == 5126 && stride == 0) {
            // POSITION needs min and max; harmless elsewhere.
            std::vector<float> lo(3, 1e30f), hi(3, -1e30f);
            const float* f = reinterpret_cast<const float*>(values.data());
            for (size_t i = 0; i < count; ++i) {
                for (size_t k = 0; k < 3; ++k) {
                    lo[k] = std::min(lo[k], f[3 * i + k]);
                    hi[k] = std::max(hi[k], f[3 * i + k]);
                }
            }
            a["min"] = lo;
            a["max"] = hi;
        }
        d["accessors"].push_back(a);
        return d["accessors"].size() - 1;
    }
    size_t Indices(const std::vector<uint16_t>& i) { return Accessor(i, 5123, i.size(), "SCALAR"); }
    // A mesh node of one primitive.
    void Node(const std::string& name, json attributes, size_t indices, size_t material,
              json node = json::object()) {
        d["meshes"].push_back(
            {{"primitives",
              {{{"attributes", attributes}, {"indices", indices}, {"material", material}}}}});
        node["name"] = name;
        node["mesh"] = d["meshes"].size() - 1;
        AddNode(node);
    }
    void AddNode(const json& node) {
        d["nodes"].push_back(node);
        d["scenes"][0]["nodes"].push_back(d["nodes"].size() - 1);
    }
    size_t Material(json m) {
        d["materials"].push_back(m);
        return d["materials"].size() - 1;
    }
    // A PNG texture of w x h sRGB bytes (rows top first), with a sampler's wrap modes.
    size_t Texture(int w, int h, const std::vector<Vec3f>& texels, int wrap = 10497) {
        Image tex(w, h);
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) tex.Set(x, y, texels[size_t(y * w + x)]);
        }
        const fs::path png = WorkDir() / "texture.png";
        PngWriteOptions raw;
        raw.encodeSrgb = false;
        EXPECT_TRUE(WritePng(png, tex, raw));
        d["images"].push_back({{"uri", "data:image/png;base64," + test::Base64(*ReadFile(png))}});
        d["samplers"].push_back({{"wrapS", wrap}, {"wrapT", wrap}});
        d["textures"].push_back(
            {{"source", d["images"].size() - 1}, {"sampler", d["samplers"].size() - 1}});
        return d["textures"].size() - 1;
    }
    fs::path Write(const std::string& name) {
        d["buffers"] = {{{"byteLength", blob.size()},
                         {"uri", "data:application/octet-stream;base64," + test::Base64(blob)}}};
        const fs::path file = WorkDir() / (name + ".gltf");
        std::ofstream(file) << d.dump();
        return file;
    }
};

// albedo_test's layout: a 2 x 2 quad in the z = 0 plane facing +z, its texture coordinates
// (0, 0) at its (-1, 1) corner; a black 6 x 6 light of radiance 2 at z = 4.5 facing -z, behind
// the camera at z = 4. Only direct light reaches the camera: the light is black and the quad
// flat. The quad's positions are accessor 0, its UVs accessor 1 and its indices accessor 2; the
// caller adds its node.
Doc QuadScene(const json& quadMaterial) {
    Doc doc;
    doc.Accessor(std::vector<float>{-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0}, 5126, 4, "VEC3");
    doc.Accessor(std::vector<float>{0, 1, 1, 1, 1, 0, 0, 0}, 5126, 4, "VEC2");
    doc.Indices({0, 1, 2, 0, 2, 3});
    doc.Material(quadMaterial);
    const size_t lightPos = doc.Accessor(
        std::vector<float>{-3, -3, 4.5, -3, 3, 4.5, 3, 3, 4.5, 3, -3, 4.5}, 5126, 4, "VEC3");
    const size_t lightMat = doc.Material(json::parse(
        R"({"pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0},
            "emissiveFactor": [1, 1, 1],
            "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2}}})"));
    doc.Node("light", {{"POSITION", lightPos}}, doc.Indices({0, 1, 2, 0, 2, 3}), lightMat);
    doc.d["cameras"] = json::parse(
        R"([{"type": "perspective", "perspective": {"yfov": 0.5236, "aspectRatio": 1, "znear": 0.1}}])");
    doc.AddNode({{"name", "cam"}, {"camera", 0}, {"translation", {0, 0, 4}}});
    doc.d["extensionsUsed"] = {"KHR_materials_emissive_strength", "KHR_texture_transform"};
    return doc;
}

// The mean colour of an n x n block of pixels.
Vec3d Block(const Image& image, int x0, int y0, int n) {
    Vec3d sum(0.0);
    for (int y = y0; y < y0 + n; ++y) {
        for (int x = x0; x < x0 + n; ++x) sum += Vec3d(image.At(x, y));
    }
    return sum / double(n * n);
}

// The blocks around the quad's quadrant centres ((+-0.5, +-0.5) on the quad) in a 64 x 64
// image: top-left, top-right, bottom-left, bottom-right.
std::array<Vec3d, 4> Quadrants(const Image& image) {
    const int lo = 14, hi = 64 - 14 - 6;
    return {Block(image, lo, lo, 6), Block(image, hi, lo, 6), Block(image, lo, hi, 6),
            Block(image, hi, hi, 6)};
}

TEST(GltfMaterials, VertexColoursMultiplyTheBaseColour) {
    // Red on the quad's left edge, blue on its right, in each accessor form glTF allows.
    const std::vector<Vec3f> corner = {{1, 0, 0}, {0, 0, 1}, {0, 0, 1}, {1, 0, 0}};
    std::vector<float> f3, f4;
    std::vector<uint8_t> u8;
    std::vector<uint16_t> u16;
    for (const Vec3f& c : corner) {
        for (int k = 0; k < 3; ++k) {
            f3.push_back(c[k]);
            f4.push_back(c[k]);
            u8.push_back(uint8_t(255 * c[k]));
            u16.push_back(uint16_t(65535 * c[k]));
        }
        f4.push_back(0.5f);  // alpha, ignored
        u8.push_back(7);
        u16.push_back(0);  // VEC3 of 6 bytes, strided to 8
    }
    auto file = [&](const std::string& form, const json& material) {
        Doc doc = QuadScene(material);
        size_t c = 0;
        if (form == "float3") c = doc.Accessor(f3, 5126, 4, "VEC3", false, 12);
        if (form == "float4") c = doc.Accessor(f4, 5126, 4, "VEC4");
        if (form == "ubyte4") c = doc.Accessor(u8, 5121, 4, "VEC4", true);
        if (form == "ushort3") c = doc.Accessor(u16, 5123, 4, "VEC3", true, 8);
        doc.Node("quad", {{"POSITION", 0}, {"COLOR_0", c}}, 2, 0);
        return doc.Write("colour_" + form);
    };
    const Image image = test::RenderGltfFile(file("float3", json::object()));
    const auto q = Quadrants(image);
    // At x = -0.5 the colour is 3/4 red and 1/4 blue; never any green.
    for (const Vec3d& b : q) EXPECT_EQ(b.y, 0.0);
    ASSERT_GT(q[0].x, 0);
    EXPECT_NEAR(q[0].x / q[0].z, 3.0, 0.15);
    EXPECT_NEAR(q[1].z / q[1].x, 3.0, 0.15);
    EXPECT_NEAR(q[2].x / q[2].z, 3.0, 0.15);
    for (const char* form : {"float4", "ubyte4", "ushort3"}) {
        EXPECT_EQ(test::RenderGltfFile(file(form, json::object())).rgb, image.rgb) << form;
    }
    // Times baseColorFactor.
    const Image half = test::RenderGltfFile(file(
        "float3", json::parse(R"({"pbrMetallicRoughness": {"baseColorFactor": [0.5, 1, 1, 1]}})")));
    const auto h = Quadrants(half);
    EXPECT_NEAR(h[0].x / q[0].x, 0.5, 0.01);
    EXPECT_NEAR(h[0].z / q[0].z, 1.0, 0.01);
    // A quad whose COLOR_0 is red renders red.
    Doc red = QuadScene(json::object());
    const size_t c = red.Accessor(std::vector<float>{1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0}, 5126, 4,
                                  "VEC3", false, 12);
    red.Node("quad", {{"POSITION", 0}, {"COLOR_0", c}}, 2, 0);
    for (const Vec3d& b : Quadrants(test::RenderGltfFile(red.Write("red")))) {
        EXPECT_GT(b.x, 0.05);
        EXPECT_EQ(b.y, 0.0);
        EXPECT_EQ(b.z, 0.0);
    }
}

// The texture's quadrants: red top left, green top right, blue bottom left, yellow bottom right,
// each 4 x 4 texels of an 8 x 8 texture (so that bilinear filtering is constant around the
// centres of the quadrants of each quadrant).
enum Colour { kRed, kGreen, kBlue, kYellow, kOther };
const Vec3f kColours[4] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}};

Colour Classify(const Vec3d& c) {
    const double m = std::max({c.x, c.y, c.z});
    if (!(m > 0)) return kOther;
    const bool r = c.x > 0.01 * m, g = c.y > 0.01 * m, b = c.z > 0.01 * m;
    if (r && !g && !b) return kRed;
    if (!r && g && !b) return kGreen;
    if (!r && !g && b) return kBlue;
    if (r && g && !b) return kYellow;
    return kOther;
}

TEST(GltfMaterials, TextureTransformMovesTheQuadrants) {
    std::vector<Vec3f> texels(64);
    for (int y = 0; y < 8; ++y) {
        for (int x = 0; x < 8; ++x) texels[size_t(8 * y + x)] = kColours[(y / 4) * 2 + x / 4];
    }
    // TEXCOORD_1: every vertex at the texture's yellow quadrant.
    auto file = [&](const std::string& name, const json& info, bool second = false) {
        Doc doc = QuadScene(json::object());
        const size_t t = doc.Texture(8, 8, texels);
        json textureInfo = info;
        textureInfo["index"] = t;
        doc.d["materials"][0] = {{"pbrMetallicRoughness", {{"baseColorTexture", textureInfo}}}};
        json attributes = {{"POSITION", 0}, {"TEXCOORD_0", 1}};
        if (second) {
            attributes["TEXCOORD_0"] = doc.Accessor(
                std::vector<float>{0.875f, 0.875f, 0.875f, 0.875f, 0.875f, 0.875f, 0.875f, 0.875f},
                5126, 4, "VEC2");
            attributes["TEXCOORD_1"] = 1;
        }
        doc.Node("quad", attributes, 2, 0);
        return doc.Write(name);
    };
    auto seen = [&](const fs::path& f) {
        std::array<Colour, 4> out;
        const auto q = Quadrants(test::RenderGltfFile(f));
        for (size_t i = 0; i < 4; ++i) out[i] = Classify(q[i]);
        return out;
    };
    using Q = std::array<Colour, 4>;  // top left, top right, bottom left, bottom right
    EXPECT_EQ(seen(file("plain", json::object())), (Q{kRed, kGreen, kBlue, kYellow}));
    auto transform = [](const char* t) {
        return json{{"extensions", {{"KHR_texture_transform", json::parse(t)}}}};
    };
    // Half a texture to the right: each half shows the other's colours.
    EXPECT_EQ(seen(file("offset", transform(R"({"offset": [0.5, 0]})"))),
              (Q{kGreen, kRed, kYellow, kBlue}));
    // A quarter turn, (s, t) -> (t, 1 - s) with the offset: the image turned clockwise on the
    // quad, so its bottom-left quadrant comes to the top left (the GLSL listing's sign would
    // bring the top-right one).
    EXPECT_EQ(
        seen(file("rotation", transform(R"({"offset": [0, 1], "rotation": 1.5707963267948966})"))),
        (Q{kBlue, kRed, kYellow, kGreen}));
    // The extension's example: only the lower-left quadrant of the image.
    EXPECT_EQ(seen(file("example", transform(R"({"offset": [0, 1], "rotation": 1.57079632679,
                                                 "scale": [0.5, 0.5]})"))),
              (Q{kBlue, kBlue, kBlue, kBlue}));
    // Its texCoord overrides the textureInfo's.
    EXPECT_EQ(seen(file("texcoord0", json::object(), true)),
              (Q{kYellow, kYellow, kYellow, kYellow}));
    EXPECT_EQ(seen(file("texcoord1", transform(R"({"texCoord": 1})"), true)),
              (Q{kRed, kGreen, kBlue, kYellow}));
}

// A 4 x 2 emitter facing down at y = 2 over a 10 x 10 floor, made of two 2 x 2 quads; its
// emissive texture is white on the left half (x < 0), black on the right. The camera at
// y = 1.5 looks straight down at the floor, +x to the right of the image.
TEST(GltfMaterials, EmissiveTextureLightsTheFloorUnderItsBrightHalf) {
    Doc doc;
    const size_t floorPos =
        doc.Accessor(std::vector<float>{-5, 0, -5, -5, 0, 5, 5, 0, 5, 5, 0, -5}, 5126, 4, "VEC3");
    doc.Material(
        json::parse(R"({"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1]}})"));
    doc.Node("floor", {{"POSITION", floorPos}}, doc.Indices({0, 1, 2, 0, 2, 3}), 0);
    std::vector<float> pos, uv;
    for (float x : {-2.0f, 0.0f, 2.0f}) {
        for (float z : {-1.0f, 1.0f}) {
            pos.insert(pos.end(), {x, 2, z});
            uv.insert(uv.end(), {(x + 2) / 4, (z + 1) / 2});
        }
    }
    const size_t lightPos = doc.Accessor(pos, 5126, 6, "VEC3");
    const size_t lightUv = doc.Accessor(uv, 5126, 6, "VEC2");
    // Facing -y: (v1 - v0) x (v2 - v0) points down.
    const size_t lightIdx = doc.Indices({0, 2, 3, 0, 3, 1, 2, 4, 5, 2, 5, 3});
    const size_t t = doc.Texture(4, 1, {Vec3f(1), Vec3f(1), Vec3f(0), Vec3f(0)}, 33071);
    doc.Material(
        {{"pbrMetallicRoughness", {{"baseColorFactor", {0, 0, 0, 1}}}},
         {"emissiveFactor", {1, 1, 1}},
         {"emissiveTexture", {{"index", t}}},
         {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 5}}}}}});
    doc.Node("light", {{"POSITION", lightPos}, {"TEXCOORD_0", lightUv}}, lightIdx, 1);
    doc.d["cameras"] = json::parse(
        R"([{"type": "perspective", "perspective": {"yfov": 1.5, "aspectRatio": 1, "znear": 0.1}}])");
    doc.AddNode({{"name", "cam"},
                 {"camera", 0},
                 {"translation", {0, 1.5, 0}},
                 {"rotation", {-std::sqrt(0.5), 0, 0, std::sqrt(0.5)}}});
    const fs::path file = doc.Write("emissive");

    Result<Scene> scene = LoadGltfScene(file);
    ASSERT_TRUE(scene) << scene.error().Message();
    const SceneObject& light = scene->objects[1];
    ASSERT_TRUE(light.IsEmitter());
    ASSERT_TRUE(light.triangleEmission);
    ASSERT_EQ(light.triangleEmission->size(), 4u);
    // The texture is 1 up to s = 3/8, then falls linearly to 0 at s = 5/8 (bilinear between
    // texel centres): a mean of 15/16 over the left half and 1/16 over the right, x 5.
    // The texture is 1 up to s = 3/8, then falls linearly to 0 at s = 5/8 (bilinear between
    // texel centres): over the left quad's triangles a mean of 85/96 and 95/96 (the first has
    // more of its area near s = 1/2), over the right one's 1/96 and 11/96; x 5.
    const double mean[4] = {85 / 96.0, 95 / 96.0, 1 / 96.0, 11 / 96.0};
    for (size_t i = 0; i < 4; ++i) {
        EXPECT_NEAR((*light.triangleEmission)[i].x, 5 * mean[i], 0.02) << i;
        EXPECT_EQ((*light.triangleEmission)[i].x, (*light.triangleEmission)[i].z);
    }
    auto rs = PrepareScene(*scene);
    ASSERT_TRUE(rs) << rs.error().Message();
    ASSERT_EQ((*rs)->Emitters().size(), 4u);
    Vec3d power(0.0);
    for (const EmitterTriangle& e : (*rs)->Emitters()) {
        EXPECT_EQ(e.radiance, (*light.triangleEmission)[e.triangle]);
        power += Vec3d(e.radiance) * (double(e.area) * kPiD);
    }
    EXPECT_NEAR((*rs)->EmittedPower().x, power.x, 1e-9 * power.x);
    // A camera ray that hits the emitter sees its triangle's radiance.
    SurfaceHit hit;
    ASSERT_TRUE((*rs)->Trace(Vec3f(1, 0.5f, 0.3f), Vec3f(0, 1, 0), &hit));
    EXPECT_EQ(hit.object, 1u);
    EXPECT_EQ((*rs)->EmissionAt(hit), (*light.triangleEmission)[hit.prim]);
    EXPECT_LT((*rs)->EmissionAt(hit).x, 1.0f);  // the dark half

    const Image image = test::RenderGltfFile(file);
    const double left = Block(image, 8, 26, 12).x, right = Block(image, 44, 26, 12).x;
    EXPECT_GT(left, 2 * right) << left << " " << right;

    // An emissive texture black everywhere: not a light (the scene then has none).
    doc.d["materials"][1]["emissiveTexture"]["extensions"]["KHR_texture_transform"] = {
        {"offset", {0.75, 0}}, {"scale", {0, 1}}};  // the texture at s = 0.75 (black) only
    auto dark = LoadGltfScene(doc.Write("dark"));
    ASSERT_FALSE(dark);
    EXPECT_NE(dark.error().Message().find("no object emits light"), std::string::npos)
        << dark.error().Message();
    fs::remove_all(WorkDir());
}

}  // namespace
}  // namespace sphocc
