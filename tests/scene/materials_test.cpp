// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Materials of mesh files (docs/scene-format.md, "Materials of mesh files"): an OBJ + MTL with
// two materials gives two albedos, per face; map_Kd textures an OBJ by its vt; Ke makes it a
// light; PLY vertex colours (uchar and float, sRGB) interpolate across a triangle. The files are
// hand-written (tests/scene/materials/) or written by assimp's exporters.
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <string>
#include <unistd.h>

#include <sphocc/core/log.h>
#include <sphocc/image/image_io.h>
#include <sphocc/scene/gltf_scene.h>
#include <sphocc/scene/scene_json.h>

namespace sphocc {
namespace {
namespace fs = std::filesystem;

const fs::path kMaterials = fs::path(SPHOCC_SOURCE_DIR) / "tests" / "scene" / "materials";

fs::path WorkDir(const std::string& name) {
    fs::path dir =
        fs::temp_directory_path() / ("sphocc-materials-" + name + "-" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

// A scene of a light and the mesh file (its path absolute, or relative to dir).
Result<Scene> LoadWith(const fs::path& dir, const std::string& mesh,
                       const std::string& extra = "") {
    std::ofstream(dir / "s.json") << R"({"camera": {"position": [0, 3, 3], "look_at": [0, 0, 0]},
      "objects": [{"name": "light", "builtin": "quad", "transform": {"rotate_deg": [180, 0, 0],
                   "translate": [0, 2, 0]}, "emission": 1},
                  {"name": "it", "mesh": ")" +
                                         mesh + "\"" + extra + "}]}";
    return LoadScene(dir / "s.json");
}

void ExpectNear(const Vec3f& a, const Vec3f& b, float tolerance = 1e-6f) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], tolerance) << k;
}

float Lin(int byte) { return SrgbToLinear(float(byte) / 255.0f); }

TEST(MeshMaterials, ObjWithTwoMaterialsGivesTwoAlbedosPerFace) {
    const fs::path dir = WorkDir("two");
    auto s = LoadWith(dir, (kMaterials / "two_materials.obj").string());
    ASSERT_TRUE(s) << s.error().Message();
    const SceneObject& o = s->objects[1];
    ASSERT_TRUE(o.surfaceAlbedo);
    ASSERT_EQ(o.mesh.triangles.size(), 2u);
    EXPECT_EQ(o.surfaceAlbedo->materials.size(), 2u);
    EXPECT_EQ(o.surfaceAlbedo->At(0, 0.2f, 0.3f), Vec3f(0.6f, 0.2f, 0.1f));
    EXPECT_EQ(o.surfaceAlbedo->At(1, 0.2f, 0.3f), Vec3f(0.1f, 0.2f, 0.4f));
    // "albedo" wins over the file's materials.
    auto given = LoadWith(dir, (kMaterials / "two_materials.obj").string(), R"(, "albedo": 0.5)");
    ASSERT_TRUE(given);
    EXPECT_FALSE(given->objects[1].surfaceAlbedo);
    EXPECT_EQ(given->objects[1].albedo, Vec3f(0.5f));

    // The same geometry written by assimp's OBJ exporter (its own .obj and .mtl).
    Assimp::Importer importer;
    const aiScene* in = importer.ReadFile((kMaterials / "two_materials.obj").string(), 0);
    ASSERT_TRUE(in) << importer.GetErrorString();
    Assimp::Exporter exporter;
    ASSERT_EQ(exporter.Export(in, "obj", (dir / "exported.obj").string()), AI_SUCCESS)
        << exporter.GetErrorString();
    auto e = LoadWith(dir, "exported.obj");
    ASSERT_TRUE(e) << e.error().Message();
    const SceneObject& x = e->objects[1];
    ASSERT_TRUE(x.surfaceAlbedo);
    ASSERT_EQ(x.mesh.triangles.size(), 2u);
    std::vector<Vec3f> albedos = {x.surfaceAlbedo->At(0, 0.3f, 0.3f),
                                  x.surfaceAlbedo->At(1, 0.3f, 0.3f)};
    std::sort(albedos.begin(), albedos.end(),
              [](const Vec3f& a, const Vec3f& b) { return a.x < b.x; });
    ExpectNear(albedos[0], Vec3f(0.1f, 0.2f, 0.4f));
    ExpectNear(albedos[1], Vec3f(0.6f, 0.2f, 0.1f));
    fs::remove_all(dir);
}

// A 2 x 2 texture: top row red, green; bottom row blue, white.
void WriteTexture(const fs::path& file) {
    Image img(2, 2);
    img.Set(0, 0, Vec3f(1, 0, 0));
    img.Set(1, 0, Vec3f(0, 1, 0));
    img.Set(0, 1, Vec3f(0, 0, 1));
    img.Set(1, 1, Vec3f(1, 1, 1));
    PngWriteOptions raw;
    raw.encodeSrgb = false;
    ASSERT_TRUE(WritePng(file, img, raw));
}

// Triangle 0's corners all at the top-left texel's centre (OBJ's v runs up: v = 0.75 is the top
// row), triangle 1's at the bottom-right's.
const char* kTexturedSquare =
    "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nvt 0.25 0.75\nvt 0.75 0.25\n"
    "usemtl t\nf 1/1 3/1 2/1\nf 1/2 4/2 3/2\n";

TEST(MeshMaterials, MapKdTexturesAnObjTimesKd) {
    const fs::path dir = WorkDir("map_kd");
    fs::create_directories(dir / "tex");
    WriteTexture(dir / "tex" / "rgbw.png");
    std::ofstream(dir / "t.mtl") << "newmtl t\nKd 0.5 0.5 0.5\nmap_Kd -s 1 1 1 tex/rgbw.png\n";
    std::ofstream(dir / "t.obj") << std::string("mtllib t.mtl\n") + kTexturedSquare;
    auto s = LoadWith(dir, "t.obj");
    ASSERT_TRUE(s) << s.error().Message();
    const SceneObject& o = s->objects[1];
    ASSERT_TRUE(o.surfaceAlbedo);
    ExpectNear(o.surfaceAlbedo->At(0, 0.3f, 0.3f), Vec3f(0.5f, 0, 0));
    ExpectNear(o.surfaceAlbedo->At(1, 0.3f, 0.3f), Vec3f(0.5f, 0.5f, 0.5f));
    // Without vt there is nothing to look the texture up by.
    std::ofstream(dir / "novt.obj")
        << "mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 1 0 1\nusemtl t\nf 1 3 2\n";
    auto bad = LoadWith(dir, "novt.obj");
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().Message().find("objects[1].mesh: "), std::string::npos);
    EXPECT_NE(bad.error().Message().find("map_Kd needs texture coordinates"), std::string::npos)
        << bad.error().Message();
    fs::remove_all(dir);
}

TEST(MeshMaterials, KeMakesAnObjALight) {
    const fs::path dir = WorkDir("ke");
    std::ofstream(dir / "l.mtl") << "newmtl lamp\nKd 0.5 0.5 0.5\nKe 4 3 2\n";
    std::ofstream(dir / "l.obj")
        << "mtllib l.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl lamp\nf 1 2 3\n";
    auto s = LoadWith(dir, "l.obj");
    ASSERT_TRUE(s) << s.error().Message();
    EXPECT_EQ(s->objects[1].emission, Vec3f(4, 3, 2));
    EXPECT_EQ(s->objects[1].albedo, Vec3f(0.5f));
    auto given = LoadWith(dir, "l.obj", R"(, "emission": 1)");
    ASSERT_TRUE(given);
    EXPECT_EQ(given->objects[1].emission, Vec3f(1.0f));
    fs::remove_all(dir);
}

TEST(MeshMaterials, PlyVertexColoursInterpolateInLinearSpace) {
    const fs::path dir = WorkDir("ply");
    auto s = LoadWith(dir, (kMaterials / "colours.ply").string());
    ASSERT_TRUE(s) << s.error().Message();
    const SceneObject& o = s->objects[1];
    ASSERT_TRUE(o.surfaceAlbedo);
    // The corners' colours, decoded from sRGB; the centre is their mean.
    const Vec3f c0(Lin(255), Lin(128), Lin(0)), c1(Lin(0), Lin(255), Lin(64)),
        c2(Lin(32), Lin(0), Lin(255));
    ExpectNear(o.surfaceAlbedo->At(0, 0, 0), c0);
    ExpectNear(o.surfaceAlbedo->At(0, 1, 0), c1);
    ExpectNear(o.surfaceAlbedo->At(0, 0, 1), c2);
    ExpectNear(o.surfaceAlbedo->At(0, 1.0f / 3, 1.0f / 3), (c0 + c1 + c2) * (1.0f / 3));

    // The same file written by assimp's PLY exporter, which writes the colours as floats.
    Assimp::Importer importer;
    const aiScene* in = importer.ReadFile((kMaterials / "colours.ply").string(), 0);
    ASSERT_TRUE(in) << importer.GetErrorString();
    Assimp::Exporter exporter;
    ASSERT_EQ(exporter.Export(in, "ply", (dir / "exported.ply").string()), AI_SUCCESS)
        << exporter.GetErrorString();
    auto e = LoadWith(dir, "exported.ply");
    ASSERT_TRUE(e) << e.error().Message();
    ASSERT_TRUE(e->objects[1].surfaceAlbedo);
    ExpectNear(e->objects[1].surfaceAlbedo->At(0, 1.0f / 3, 1.0f / 3), (c0 + c1 + c2) * (1.0f / 3),
               1e-5f);
    fs::remove_all(dir);
}

// A textured glTF written by assimp's glTF 2.0 exporter from an OBJ with map_Kd: its image a
// file beside it, its texture coordinates assimp's.
TEST(MeshMaterials, GltfTextureWrittenByAssimpsExporter) {
    const fs::path dir = WorkDir("gltf_export");
    WriteTexture(dir / "rgbw.png");
    std::ofstream(dir / "q.mtl") << "newmtl t\nKd 1 1 1\nmap_Kd rgbw.png\n"
                                    "newmtl lamp\nKd 0 0 0\nKe 1 1 1\n";
    std::ofstream(dir / "q.obj") << std::string("mtllib q.mtl\no quad\n") + kTexturedSquare +
                                        "v 0 2 0\nv 0 2 1\nv 1 2 1\no lamp\nusemtl lamp\nf 5 6 7\n";
    Assimp::Importer importer;
    const aiScene* in = importer.ReadFile((dir / "q.obj").string(), 0);
    ASSERT_TRUE(in) << importer.GetErrorString();
    Assimp::Exporter exporter;
    ASSERT_EQ(exporter.Export(in, "gltf2", (dir / "q.gltf").string()), AI_SUCCESS)
        << exporter.GetErrorString();
    auto s = LoadGltfScene(dir / "q.gltf");
    ASSERT_TRUE(s) << s.error().Message();
    const SceneObject* quad = nullptr;
    for (const SceneObject& o : s->objects) {
        if (o.surfaceAlbedo) quad = &o;
    }
    ASSERT_TRUE(quad);
    ASSERT_EQ(quad->mesh.triangles.size(), 2u);
    ExpectNear(quad->surfaceAlbedo->At(0, 0.3f, 0.3f), Vec3f(1, 0, 0), 1e-5f);
    ExpectNear(quad->surfaceAlbedo->At(1, 0.3f, 0.3f), Vec3f(1, 1, 1), 1e-5f);
    fs::remove_all(dir);
}

}  // namespace
}  // namespace sphocc
