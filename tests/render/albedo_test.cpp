// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Albedo from materials through the renderer: a glTF quad with a base colour texture under a
// light renders its texture's colours in the right places (UV orientation), in the ratios of
// its texels' linear values, whether the image is a data URI, a file beside the .gltf or a
// bufferView of a GLB's BIN chunk; and an object's per-face albedo reaches the photons.
#include <cstring>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <string>
#include <unistd.h>

#include <sphocc/core/file.h>
#include <sphocc/image/image_io.h>
#include <sphocc/render/exact_visibility.h>
#include <sphocc/render/photons.h>
#include <sphocc/render/render.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/scene/gltf_scene.h>

#include "test_scenes.h"

namespace sphocc {
namespace {
namespace fs = std::filesystem;

template <typename T>
void Put(std::string& blob, const std::vector<T>& values) {
    blob.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

// The sRGB bytes of the texture's four quadrants: top-left, top-right, bottom-left, bottom-right
// of the image (each 2 x 2 texels of a 4 x 4 texture, so that bilinear filtering is constant
// around a quadrant's centre).
constexpr int kQuadrant[4] = {255, 128, 64, 200};

// A 2 x 2 quad in the z = 0 plane facing +z, its texture's top-left corner (texture coordinates
// (0, 0)) at the quad's (-1, 1) corner; a 6 x 6 light of radiance 2 at z = 4.5 facing -z,
// behind the camera at z = 4 (which does not see it), black so that no light comes back.
// image: "uri" (a data URI), "file" (checker.png beside the file) or "glb".
fs::path WriteTexturedQuad(const fs::path& dir, const std::string& image) {
    fs::create_directories(dir);
    Image tex(4, 4);
    for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 4; ++x) tex.Set(x, y, Vec3f(kQuadrant[(y / 2) * 2 + x / 2] / 255.0f));
    }
    PngWriteOptions raw;
    raw.encodeSrgb = false;
    EXPECT_TRUE(WritePng(dir / "checker.png", tex, raw));
    const std::string png = *ReadFile(dir / "checker.png");
    std::string blob;
    Put(blob, std::vector<float>{-1, -1, 0,   1,  -1, 0,   1, 1, 0,   -1, 1,  0,      // quad
                                 -3, -3, 4.5, -3, 3,  4.5, 3, 3, 4.5, 3,  -3, 4.5});  // light
    Put(blob, std::vector<float>{0, 1, 1, 1, 1, 0, 0, 0});                            // quad UVs
    Put(blob, std::vector<uint16_t>{0, 1, 2, 0, 2, 3, 0, 1, 2, 0, 2, 3});
    const size_t pngOffset = blob.size();
    if (image == "glb") blob += png;
    while (blob.size() % 4) blob += '\0';
    std::string imageJson = image == "uri"
                                ? R"({"uri": "data:image/png;base64,)" + test::Base64(png) + "\"}"
                            : image == "file" ? R"({"uri": "checker.png"})"
                                              : R"({"bufferView": 4, "mimeType": "image/png"})";
    std::string buffer = image == "glb" ? "{\"byteLength\": " + std::to_string(blob.size()) + "}"
                                        : "{\"byteLength\": " + std::to_string(blob.size()) +
                                              R"(, "uri": "data:application/octet-stream;base64,)" +
                                              test::Base64(blob) + "\"}";
    const std::string doc =
        R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1, 2]}],
  "nodes": [{"name": "quad", "mesh": 0}, {"name": "light", "mesh": 1},
            {"name": "cam", "camera": 0, "translation": [0, 0, 4]}],
  "cameras": [{"type": "perspective", "perspective": {"yfov": 0.5236, "aspectRatio": 1, "znear": 0.1}}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]},
             {"primitives": [{"attributes": {"POSITION": 1}, "indices": 4, "material": 1}]}],
  "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0}},
                {"pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0},
                 "emissiveFactor": [1, 1, 1],
                 "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2}}}],
  "extensionsUsed": ["KHR_materials_emissive_strength"],
  "textures": [{"source": 0, "sampler": 0}],
  "samplers": [{"wrapS": 33071, "wrapT": 33071}],
  "images": [)" +
        imageJson + R"(],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0]},
                {"bufferView": 0, "byteOffset": 48, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-3, -3, 4.5], "max": [3, 3, 4.5]},
                {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
                {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"},
                {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}],
  "bufferViews": [{"buffer": 0, "byteLength": 96}, {"buffer": 0, "byteOffset": 96, "byteLength": 32},
                  {"buffer": 0, "byteOffset": 128, "byteLength": 12}, {"buffer": 0, "byteOffset": 140, "byteLength": 12},
                  {"buffer": 0, "byteOffset": )" +
        std::to_string(pngOffset) + R"(, "byteLength": )" + std::to_string(png.size()) + R"(}],
  "buffers": [)" +
        buffer + "]}";
    if (image != "glb") {
        const fs::path file = dir / ("quad_" + image + ".gltf");
        std::ofstream(file) << doc;
        return file;
    }
    std::string json = doc;
    while (json.size() % 4) json += ' ';
    auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
    const std::string body = u32(uint32_t(json.size())) + "JSON" + json +
                             u32(uint32_t(blob.size())) + std::string("BIN\0", 4) + blob;
    const fs::path file = dir / "quad.glb";
    std::ofstream(file, std::ios::binary)
        << "glTF" + u32(2) + u32(uint32_t(12 + body.size())) + body;
    return file;
}

// The mean of a block of pixels.
double Block(const Image& image, int x0, int y0, int n) {
    double sum = 0;
    for (int y = y0; y < y0 + n; ++y) {
        for (int x = x0; x < x0 + n; ++x) {
            const Vec3f c = image.At(x, y);
            sum += (c.x + c.y + c.z) / 3;
        }
    }
    return sum / (n * n);
}

TEST(AlbedoRender, TexturedQuadShowsItsTextureInPlaceAndInRatio) {
    const fs::path dir =
        fs::temp_directory_path() / ("sphocc-albedo-render-" + std::to_string(getpid()));
    size_t vpls = 0;
    const Image image = test::RenderGltfFile(WriteTexturedQuad(dir, "uri"), 64, &vpls);
    EXPECT_GT(vpls, 0u);  // the photons' bounces on the quad
    // The quad spans pixels ~2..62 (a 30-degree view at distance 4 of a side of 2); the quadrant
    // centres, (+-0.5, +-0.5) on the quad, are at pixels ~17 and ~46, in mirrored 6 x 6 blocks
    // that the light, centred on the view axis, lights alike.
    const int lo = 14, hi = 64 - 14 - 6;
    const double tl = Block(image, lo, lo, 6), tr = Block(image, hi, lo, 6);
    const double bl = Block(image, lo, hi, 6), br = Block(image, hi, hi, 6);
    auto lin = [](int byte) { return double(SrgbToLinear(float(byte) / 255.0f)); };
    ASSERT_GT(tl, 0);
    EXPECT_NEAR(tr / tl, lin(kQuadrant[1]) / lin(kQuadrant[0]), 0.02 * tr / tl);
    EXPECT_NEAR(bl / tl, lin(kQuadrant[2]) / lin(kQuadrant[0]), 0.02 * bl / tl);
    EXPECT_NEAR(br / tl, lin(kQuadrant[3]) / lin(kQuadrant[0]), 0.02 * br / tl);
    // The same scene with its image beside the file, and in a GLB's BIN chunk: the same image.
    for (const char* how : {"file", "glb"}) {
        const Image other = test::RenderGltfFile(WriteTexturedQuad(dir, how));
        EXPECT_EQ(other.rgb, image.rgb) << how;
    }
    fs::remove_all(dir);
}

// Per-face albedo in the photon pass: a VPL's power is the incoming flux times the albedo of the
// triangle it lies on.
TEST(AlbedoRender, PhotonsTakeTheAlbedoOfTheTriangleTheyHit) {
    Scene scene;
    TriangleMesh floor = Quad();
    Transform t;
    t.scale = Vec3f(4.0f);
    ApplyTransform(floor, t);
    SceneObject f = test::MakeObject("floor", floor, Vec3f(0.8f), Vec3f(0.0f));
    auto surface = std::make_shared<SurfaceAlbedo>();
    surface->materials = {{Vec3f(0.2f, 0.4f, 0.6f), nullptr}, {Vec3f(0.9f, 0.1f, 0.5f), nullptr}};
    surface->material = {0, 1};
    f.surfaceAlbedo = surface;
    scene.objects.push_back(f);
    TriangleMesh light = Quad();
    Transform tl;
    tl.rotateDeg = Vec3f(180, 0, 0);
    tl.translate = Vec3f(0, 1, 0);
    ApplyTransform(light, tl);
    scene.objects.push_back(test::MakeObject("light", light, Vec3f(0.0f), Vec3f(1.0f)));
    auto rs = PrepareScene(scene);
    ASSERT_TRUE(rs) << rs.error().Message();
    const std::vector<Vpl> vpls = TracePhotons(**rs, 200, 1, 7);
    ASSERT_FALSE(vpls.empty());
    int seen[2] = {0, 0};
    for (const Vpl& v : vpls) {
        ASSERT_EQ(v.object, 0u);
        // Which triangle: the quad's diagonal; the ratio of the power's channels says which albedo.
        const Vec3f& a = v.power;
        const bool second = a.x > a.z;
        const Vec3f want = second ? Vec3f(0.9f, 0.1f, 0.5f) : Vec3f(0.2f, 0.4f, 0.6f);
        EXPECT_NEAR(a.y / a.z, want.y / want.z, 1e-4f);
        EXPECT_NEAR(a.x / a.z, want.x / want.z, 1e-4f);
        ++seen[second];
    }
    EXPECT_GT(seen[0], 0);
    EXPECT_GT(seen[1], 0);
}

}  // namespace
}  // namespace sphocc
