// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Tests for gltf_scene.h: the test scenes of tests/scene/gltf against their JSON equivalents, the
// mapping of materials and cameras, the default view, and a file written by assimp's exporter.
#include <algorithm>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>

#include <sphocc/core/file.h>
#include <sphocc/core/log.h>
#include <sphocc/image/image_io.h>
#include <sphocc/scene/gltf_scene.h>
#include <sphocc/scene/scene_json.h>

namespace sphocc {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kDir = fs::path(SPHOCC_SOURCE_DIR) / "tests" / "scene" / "gltf";

fs::path WorkDir(const std::string& name) {
    fs::path d = fs::path(SPHOCC_BINARY_DIR) / "test-work" / "gltf_scene" / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

const SceneObject* Find(const Scene& s, const std::string& name) {
    for (const auto& o : s.objects) {
        if (o.name == name) return &o;
    }
    return nullptr;
}

// A copy of boxes.gltf changed by `edit`, written to a work folder.
fs::path Edited(const std::string& name, void (*edit)(json&)) {
    json doc = json::parse(std::ifstream(kDir / "boxes.gltf"));
    edit(doc);
    fs::path out = WorkDir(name) / (name + ".gltf");
    std::ofstream(out) << doc.dump();
    return out;
}

TEST(GltfScene, BoxesMapsObjectsMaterialsAndTheFirstCamera) {
    EXPECT_TRUE(IsGltfPath("a/b.GLB"));
    EXPECT_TRUE(IsGltfPath("b.gltf"));
    EXPECT_FALSE(IsGltfPath("b.json"));
    auto s = LoadScene(kDir / "boxes.gltf");  // LoadScene dispatches on the extension
    ASSERT_TRUE(s) << s.error().Message();
    ASSERT_EQ(s->objects.size(), 3u);
    const SceneObject* red = Find(*s, "red_box");
    const SceneObject* light = Find(*s, "light");
    ASSERT_TRUE(red && light && Find(*s, "floor"));
    EXPECT_EQ(red->albedo, Vec3f(0.8f, 0.05f, 0.05f));
    EXPECT_FALSE(red->IsEmitter());
    EXPECT_EQ(red->occluder, OccluderMode::Spheres);
    EXPECT_EQ(light->emission, Vec3f(8.0f));  // emissiveFactor 1 x emissiveStrength 8
    EXPECT_EQ(light->occluder, OccluderMode::Exact);
    EXPECT_EQ(Find(*s, "floor")->occluder, OccluderMode::Exact);  // flat
    EXPECT_EQ(s->camera.position, Vec3f(0, 1, 6));
    EXPECT_EQ(s->camera.lookAt, Vec3f(0, 1, -2));
    EXPECT_EQ(s->camera.up, Vec3f(0, 1, 0));
    EXPECT_FLOAT_EQ(s->camera.fovYDeg, float(0.7 * 180 / M_PI));
    EXPECT_EQ(s->camera.width, kGltfDefaultWidth);
    EXPECT_EQ(s->camera.height, 341);  // 512 / aspectRatio 1.5
    ASSERT_TRUE(s->frames);
    EXPECT_EQ(s->frames->end, 0);
    EXPECT_EQ(s->file, kDir / "boxes.gltf");
}

// KHR_lights_punctual: boxes.gltf's point light on a node with a translation and its spot light on
// a node whose matrix turns -Z down are exactly the lights of boxes.json (the same scene written as
// a sphocc scene file); the e2e test renders both to the same image.
TEST(GltfScene, PunctualLightsMatchTheJsonScene) {
    auto g = LoadScene(kDir / "boxes.gltf");
    auto j = LoadScene(kDir / "boxes.json");
    ASSERT_TRUE(g) << g.error().Message();
    ASSERT_TRUE(j) << j.error().Message();
    ASSERT_EQ(g->lights.size(), 2u);
    ASSERT_EQ(j->lights.size(), 2u);
    for (size_t i = 0; i < 2; ++i) {
        const PunctualLight &a = g->lights[i], &b = j->lights[i];
        EXPECT_EQ(a.name, b.name);
        EXPECT_EQ(a.kind, b.kind);
        EXPECT_EQ(a.position, b.position);
        EXPECT_EQ(a.intensity, b.intensity);
        if (a.kind == PunctualKind::Spot) {
            EXPECT_EQ(a.direction, b.direction);
            EXPECT_EQ(a.innerConeRad, b.innerConeRad);
            EXPECT_EQ(a.outerConeRad, b.outerConeRad);
        }
    }
    EXPECT_EQ(g->lights[0].intensity, Vec3f(10, 10, 5));  // colour x intensity
    EXPECT_EQ(g->lights[1].kind, PunctualKind::Spot);
    EXPECT_EQ(g->lights[1].direction, Vec3f(0, -1, 0));  // the node's -Z, turned down
    EXPECT_EQ(g->lights[1].position, Vec3f(-1.5f, 2, 0.5f));
    // A scene lit only by a point light loads (no emissive material needed).
    fs::path f =
        Edited("only_punctual", [](json& d) { d["materials"][2].erase("emissiveFactor"); });
    auto only = LoadScene(f);
    ASSERT_TRUE(only) << only.error().Message();
    EXPECT_EQ(only->lights.size(), 2u);
}

TEST(GltfScene, CameraByNameAndUnknownNames) {
    auto top = LoadGltfScene(kDir / "boxes.gltf", {"top"});
    ASSERT_TRUE(top) << top.error().Message();
    EXPECT_EQ(top->camera.position, Vec3f(0, 8, 0));
    const Vec3f down = top->camera.lookAt - top->camera.position;
    EXPECT_NEAR(down.x, 0, 1e-5);
    EXPECT_LT(down.y, 0);
    EXPECT_NEAR(down.z, 0, 1e-5);
    EXPECT_EQ(top->camera.height, top->camera.width);               // no aspectRatio: square
    auto byNode = LoadGltfScene(kDir / "boxes.gltf", {"top_cam"});  // its node's name
    ASSERT_TRUE(byNode);
    EXPECT_EQ(byNode->camera.position, top->camera.position);
    auto unknown = LoadGltfScene(kDir / "boxes.gltf", {"side"});
    ASSERT_FALSE(unknown);
    EXPECT_NE(
        unknown.error().Message().find("--camera \"side\": no such camera (cameras: main, top)"),
        std::string::npos)
        << unknown.error().Message();
}

// The glTF scene and its JSON equivalent put every vertex at the same float position.
void ExpectSameGeometry(const std::string& name) {
    auto g = LoadScene(kDir / (name + ".gltf"));
    auto j = LoadScene(kDir / (name + ".json"));
    ASSERT_TRUE(g) << g.error().Message();
    ASSERT_TRUE(j) << j.error().Message();
    ASSERT_EQ(g->objects.size(), j->objects.size());
    for (size_t i = 0; i < g->objects.size(); ++i) {
        const SceneObject &a = g->objects[i], &b = j->objects[i];
        SCOPED_TRACE(a.name);
        EXPECT_EQ(a.name, b.name);
        EXPECT_EQ(a.albedo, b.albedo);
        EXPECT_EQ(a.emission, b.emission);
        EXPECT_EQ(a.occluder, b.occluder);
        ASSERT_EQ(a.mesh.triangles.size(), b.mesh.triangles.size());
        for (size_t t = 0; t < a.mesh.triangles.size(); ++t) {
            for (int k = 0; k < 3; ++k) {
                EXPECT_EQ(a.mesh.positions[a.mesh.triangles[t][k]],
                          b.mesh.positions[b.mesh.triangles[t][k]]);
            }
        }
    }
    EXPECT_EQ(g->camera.position, j->camera.position);
    EXPECT_EQ(g->camera.lookAt, j->camera.lookAt);
    EXPECT_EQ(g->camera.fovYDeg, j->camera.fovYDeg);
    EXPECT_EQ(g->camera.width, j->camera.width);
    EXPECT_EQ(g->camera.height, j->camera.height);
}

TEST(GltfScene, BoxesMatchesItsJsonScene) { ExpectSameGeometry("boxes"); }

TEST(GltfScene, MatrixAndTrsHierarchyMatchesItsJsonScene) {
    ExpectSameGeometry("hierarchy");
    auto g = LoadScene(kDir / "hierarchy.gltf");
    ASSERT_TRUE(g);
    // Two nodes named "box": the second is made unique; the grandchild keeps its material.
    ASSERT_TRUE(Find(*g, "box") && Find(*g, "box#2"));
    EXPECT_EQ(Find(*g, "box")->albedo, Vec3f(0.8f));  // no material: 0.8
    EXPECT_EQ(Find(*g, "box#2")->albedo, Vec3f(0.8f, 0.05f, 0.05f));
    // A non-uniform scale: no similarity, so sphere sets come from the world-space mesh.
    EXPECT_FALSE(Find(*g, "box")->UniformScale());
    EXPECT_TRUE(Find(*g, "floor")->UniformScale());
}

TEST(GltfScene, WithoutACameraTheDefaultViewFramesTheScene) {
    auto s = LoadScene(kDir / "no_camera.gltf");
    ASSERT_TRUE(s) << s.error().Message();
    // The floor (6 x 6 at y = 0) and the light (1 x 1 at y = 2.5): centre (0, 1.25, 0).
    EXPECT_EQ(s->camera.lookAt, Vec3f(0, 1.25f, 0));
    const double radius = 0.5 * std::sqrt(6 * 6 + 2.5 * 2.5 + 6 * 6);
    EXPECT_NEAR(s->camera.position.z, radius / std::sin(39.3 * M_PI / 360), 1e-4);
    EXPECT_EQ(s->camera.position.x, 0);
    EXPECT_EQ(s->camera.width, 512);
    EXPECT_EQ(s->camera.height, 512);
}

// A file without an emitter or a point or spot light is refused as a scene of its own, and read
// with requireLight off (a JSON scene's import, whose scene lights it); the note about a default
// view is given only while the file's camera is used.
TEST(GltfScene, OptionsForImportsLeaveOutTheLightCheckAndTheDefaultViewNote) {
    const fs::path dark = Edited("dark", [](json& d) {
        d["materials"][2].erase("emissiveFactor");
        d["nodes"][5].erase("extensions");  // lamp
        d["nodes"][6].erase("extensions");  // torch_node
    });
    const LogLevel oldLevel = GetLogLevel();
    SetLogLevel(LogLevel::Quiet);
    auto refused = LoadGltfScene(dark);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.error().Message().find("no object emits light"), std::string::npos)
        << refused.error().Message();
    GltfSceneOptions unlit;
    unlit.requireLight = false;
    auto read = LoadGltfScene(dark, unlit);
    ASSERT_TRUE(read) << read.error().Message();
    EXPECT_TRUE(read->lights.empty());
    EXPECT_EQ(read->objects.size(), 3u);

    SetLogLevel(LogLevel::Info);
    std::vector<std::string> infos;
    SetLogSink([&](LogLevel level, const char* m) {
        if (level == LogLevel::Info) infos.push_back(m);
    });
    auto note = [&](const GltfSceneOptions& options) {
        infos.clear();
        EXPECT_TRUE(LoadGltfScene(kDir / "no_camera.gltf", options));
        return std::count_if(infos.begin(), infos.end(), [](const std::string& m) {
            return m.find("no perspective camera: a default view") != std::string::npos;
        });
    };
    EXPECT_EQ(note({}), 1);
    GltfSceneOptions unused;
    unused.cameraUsed = false;
    EXPECT_EQ(note(unused), 0);
    SetLogSink(nullptr);
    SetLogLevel(oldLevel);
}

TEST(GltfScene, OneObjectPerMaterialOfAMeshNode) {
    // The box's mesh gets a second primitive (the same triangles, moved by nothing) in white, and
    // a third without a material: three objects, named after the node and their materials.
    fs::path f = Edited("materials", [](json& d) {
        json& prims = d["meshes"][d["nodes"][1]["mesh"].get<size_t>()]["primitives"];
        json white = prims[0], none = prims[0];
        white["material"] = 0;
        none.erase("material");
        prims.push_back(white);
        prims.push_back(none);
    });
    auto s = LoadScene(f);
    ASSERT_TRUE(s) << s.error().Message();
    ASSERT_TRUE(Find(*s, "red_box/red") && Find(*s, "red_box/white") &&
                Find(*s, "red_box/default"));
    EXPECT_EQ(Find(*s, "red_box/white")->albedo, Vec3f(0.8f));
    EXPECT_EQ(Find(*s, "red_box/red")->mesh.triangles.size(), 12u);
}

TEST(GltfScene, MirroringNodeKeepsTheEmittingSide) {
    // scale (-1, 1, 1) on the light: glTF reverses the winding, so it still emits downwards.
    fs::path f = Edited("mirrored", [](json& d) { d["nodes"][2]["scale"] = {-1, 1, 1}; });
    auto s = LoadScene(f);
    ASSERT_TRUE(s) << s.error().Message();
    const TriangleMesh& m = Find(*s, "light")->mesh;
    const auto& t = m.triangles[0];
    const Vec3f n =
        Cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
    EXPECT_LT(n.y, 0);
}

TEST(GltfScene, UnsupportedFeaturesAreLeftOutOrSimplifiedWithOneWarningEach) {
    fs::path f = Edited("unsupported", [](json& d) {
        d["images"] = {{{"uri", "texture.png"}}};
        d["textures"] = {{{"source", 0}}};
        d["materials"][1]["alphaMode"] = "BLEND";
        d["materials"][1]["normalTexture"] = {{"index", 0}};
        d["materials"][1]["pbrMetallicRoughness"]["metallicFactor"] = 1;
        d["materials"][1]["occlusionTexture"] = {{"index", 0}};  // not read
        d["materials"][2]["emissiveFactor"] = {2, 1, 1};
        d["nodes"][0]["scale"] = {0, 0, 0};  // hidden
        d["nodes"][1]["skin"] = 0;
        d["animations"] = json::array({json::object()});
        d["extensionsUsed"].push_back("KHR_materials_clearcoat");
        d["extensions"]["KHR_lights_punctual"]["lights"][0]["range"] = 5;
        d["extensions"]["KHR_lights_punctual"]["lights"].push_back(
            {{"name", "sun"}, {"type", "directional"}});
        d["nodes"].push_back({{"extensions", {{"KHR_lights_punctual", {{"light", 2}}}}}});
        d["scenes"][0]["nodes"].push_back(d["nodes"].size() - 1);
    });
    std::vector<std::string> warnings;
    SetLogSink([&](LogLevel level, const char* m) {
        if (level == LogLevel::Warning) warnings.push_back(m);
    });
    auto s = LoadScene(f);
    SetLogSink(nullptr);
    ASSERT_TRUE(s) << s.error().Message();
    EXPECT_FALSE(Find(*s, "floor"));  // scaled to nothing: left out
    EXPECT_EQ(Find(*s, "red_box")->albedo, Vec3f(0.8f, 0.05f, 0.05f));  // rendered diffuse
    EXPECT_EQ(Find(*s, "light")->emission, Vec3f(8.0f));                // clamped to 1, x 8
    std::string all;
    for (const std::string& w : warnings) all += w + "\n";
    for (const char* expected :
         {"1 directional light ignored (sun)", "range ignored on 1 light (lamp)",
          "textures ignored on 1 object (red_box)",
          "metallic-roughness ignored on 1 object (red_box): rendered diffuse",
          "normal maps ignored on 1 object (red_box)", "alpha ignored on 1 object (red_box)",
          "clamped on 1 object (light)", "skins ignored on 1 object (red_box)",
          "left out on 1 object (floor)", "1 animation ignored",
          "extensions ignored: KHR_materials_clearcoat"}) {
        EXPECT_NE(all.find(expected), std::string::npos) << expected << " not in:\n" << all;
    }
    EXPECT_EQ(warnings.size(), 11u) << all;  // one per kind
    EXPECT_EQ(s->lights.size(), 2u);         // the directional light left out
}

TEST(GltfScene, BadFilesNameTheField) {
    struct Bad {
        void (*edit)(json&);
        const char* message;
    };
    const Bad bad[] = {
        {[](json& d) { d["cameras"][0]["perspective"]["yfov"] = 0; },
         "cameras[0].perspective.yfov"},
        {[](json& d) {
             d["nodes"][1]["rotation"] = {0, 0, 0, 0};
         },
         "nodes[1].rotation"},
        {[](json& d) {
             d["nodes"][1]["translation"] = {0, 1};
         },
         "nodes[1].translation"},
        {[](json& d) {
             d["nodes"][1].erase("translation");
             d["nodes"][1]["matrix"] = json::array();
         },
         "nodes[1].matrix"},
        {[](json& d) { d["nodes"][0]["children"] = {0}; }, "nodes[0]: is its own child"},
        {[](json& d) {
             d["scenes"][0]["nodes"] = {0, 0};
         },
         "nodes[0]: is reached twice"},
        {[](json& d) { d["scene"] = 3; }, "scene: index 3"},
        {[](json& d) {
             d["materials"][2]["extensions"]["KHR_materials_emissive_strength"]
              ["emissiveStrength"] = -1;
         },
         "materials[2].extensions.KHR_materials_emissive_strength.emissiveStrength"},
        {[](json& d) { d["meshes"][0]["primitives"][0]["material"] = 9; },
         "meshes[0].primitives[0].material"},
        {[](json& d) { d["nodes"][5]["extensions"]["KHR_lights_punctual"]["light"] = 3; },
         "nodes[5].extensions.KHR_lights_punctual.light: index 3 is not in [0, 2)"},
        {[](json& d) { d["extensions"]["KHR_lights_punctual"]["lights"][1]["type"] = "area"; },
         "extensions.KHR_lights_punctual.lights[1].type"},
        {[](json& d) {
             d["extensions"]["KHR_lights_punctual"]["lights"][1]["spot"]["innerConeAngle"] = 0.9;
         },
         "extensions.KHR_lights_punctual.lights[1].spot.innerConeAngle: 0.9 must be less"},
        {[](json& d) {
             d["extensions"]["KHR_lights_punctual"]["lights"][1]["spot"]["outerConeAngle"] = 2;
         },
         "extensions.KHR_lights_punctual.lights[1].spot.outerConeAngle"},
        {[](json& d) { d["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = -1; },
         "extensions.KHR_lights_punctual.lights[0].intensity"},
        {[](json& d) {
             d["extensions"]["KHR_lights_punctual"]["lights"][0]["color"] = {1, 2, 1};
         },
         "extensions.KHR_lights_punctual.lights[0].color[1]"},
        {[](json& d) { d["extensions"]["KHR_lights_punctual"]["lights"][1].erase("spot"); },
         "extensions.KHR_lights_punctual.lights[1].spot: missing"},
        // COLOR_0 as glTF 2.0 allows it, and only the extensions sphocc reads as required.
        {[](json& d) { d["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = 99; },
         "meshes[0].primitives[0].attributes.COLOR_0: index 99 is not in [0, 4) (accessors)"},
        {[](json& d) { d["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = 1; },
         "meshes[0].primitives[0].attributes.COLOR_0: accessors[1].type \"SCALAR\": a colour "
         "is a VEC3 or a VEC4"},
        {[](json& d) {
             d["accessors"].push_back(d["accessors"][0]);
             d["accessors"][4]["componentType"] = 5120;
             d["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = 4;
         },
         "meshes[0].primitives[0].attributes.COLOR_0: accessors[4].componentType 5120: a colour "
         "is 5126 (FLOAT), or 5121 (UNSIGNED_BYTE) or 5123 (UNSIGNED_SHORT) normalized"},
        {[](json& d) {
             d["accessors"].push_back(d["accessors"][0]);
             d["accessors"][4]["componentType"] = 5121;
             d["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = 4;
         },
         "meshes[0].primitives[0].attributes.COLOR_0: accessors[4].componentType 5121 not "
         "normalized"},
        {[](json& d) { d["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = 2; },
         "meshes[0].primitives[0].attributes.COLOR_0: accessors[2].count 8: expected one colour "
         "per vertex (4, POSITION's count)"},
        {[](json& d) { d["extensionsRequired"] = {"KHR_draco_mesh_compression"}; },
         "extensionsRequired[0]: \"KHR_draco_mesh_compression\" is not supported"},
    };
    for (const Bad& b : bad) {
        fs::path f = Edited("bad", b.edit);
        auto s = LoadScene(f);
        ASSERT_FALSE(s) << b.message;
        EXPECT_NE(s.error().Message().find(f.string() + ": " + b.message), std::string::npos)
            << s.error().Message();
    }
    auto missing = LoadScene("/nonexistent/scene.glb");
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().Message().find("/nonexistent/scene.glb"), std::string::npos);
}

// A GLB written by assimp's glTF 2.0 exporter (not by this project's tests), from an OBJ with
// its MTL: a red box (Kd) on a floor under an emitting quad (Ke).
TEST(GltfScene, ReadsAFileWrittenByAssimpsExporter) {
    fs::path dir = WorkDir("assimp_export");
    std::ofstream(dir / "scene.mtl") << "newmtl white\nKd 0.8 0.8 0.8\n"
                                        "newmtl red\nKd 0.7 0.1 0.1\n"
                                        "newmtl lamp\nKd 0.5 0.5 0.5\nKe 1 1 1\n";
    std::ofstream(dir / "scene.obj")
        << "mtllib scene.mtl\n"
           "v -3 0 -3\nv 3 0 -3\nv 3 0 3\nv -3 0 3\n"
           "v -0.5 2.5 -0.5\nv 0.5 2.5 -0.5\nv 0.5 2.5 0.5\nv -0.5 2.5 0.5\n"
           "v -0.5 0 -0.5\nv 0.5 0 -0.5\nv 0.5 0 0.5\nv -0.5 0 0.5\n"
           "v -0.5 1 -0.5\nv 0.5 1 -0.5\nv 0.5 1 0.5\nv -0.5 1 0.5\n"
           "o floor\nusemtl white\nf 1 4 3\nf 1 3 2\n"
           "o lamp\nusemtl lamp\nf 5 6 7\nf 5 7 8\n"
           "o box\nusemtl red\nf 13 16 15\nf 13 15 14\nf 9 10 14\nf 9 14 13\n"
           "f 10 11 15\nf 10 15 14\nf 11 12 16\nf 11 16 15\nf 12 9 13\nf 12 13 16\n";
    Assimp::Importer importer;
    const aiScene* in = importer.ReadFile((dir / "scene.obj").string(), 0);
    ASSERT_TRUE(in) << importer.GetErrorString();
    Assimp::Exporter exporter;
    const fs::path glb = dir / "exported.glb";
    ASSERT_EQ(exporter.Export(in, "glb2", glb.string()), AI_SUCCESS) << exporter.GetErrorString();

    auto s = LoadScene(glb);
    ASSERT_TRUE(s) << s.error().Message();
    ASSERT_EQ(s->objects.size(), 3u);
    int emitters = 0;
    bool red = false;
    for (const SceneObject& o : s->objects) {
        emitters += o.IsEmitter();
        red = red || (o.albedo == Vec3f(0.7f, 0.1f, 0.1f) && o.mesh.triangles.size() == 10);
    }
    EXPECT_EQ(emitters, 1);
    EXPECT_TRUE(red);
    EXPECT_EQ(s->camera.width, 512);  // no camera: the default view
}

// Vertex colours and an emissive texture in GLBs written by assimp's glTF 2.0 exporter: a PLY
// with per-vertex colours (COLOR_0), and an OBJ whose lamp has Ke and map_Ke (emissiveFactor and
// emissiveTexture).
TEST(GltfScene, ReadsColoursAndEmissiveTexturesWrittenByAssimpsExporter) {
    fs::path dir = WorkDir("assimp_export_materials");
    std::ofstream(dir / "lamp.ply")
        << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
           "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
           "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
           "0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n0 1 0 255 255 255\n3 0 1 2\n3 0 2 3\n";
    Image half(2, 1);
    half.Set(0, 0, Vec3f(1.0f));
    half.Set(1, 0, Vec3f(0.0f));
    PngWriteOptions raw;
    raw.encodeSrgb = false;
    ASSERT_TRUE(WritePng(dir / "half.png", half, raw));
    std::ofstream(dir / "lamp.mtl") << "newmtl lamp\nKd 0 0 0\nKe 1 1 1\nmap_Ke half.png\n";
    std::ofstream(dir / "lamp.obj") << "mtllib lamp.mtl\nv -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\n"
                                       "vt 0 1\nvt 1 1\nvt 1 0\nvt 0 0\nusemtl lamp\n"
                                       "f 1/1 4/4 3/3\nf 1/1 3/3 2/2\n";
    for (const char* name : {"lamp.ply", "lamp.obj"}) {
        SCOPED_TRACE(name);
        Assimp::Importer importer;
        const aiScene* in = importer.ReadFile((dir / name).string(), 0);
        ASSERT_TRUE(in) << importer.GetErrorString();
        Assimp::Exporter exporter;
        const bool ply = std::string(name) == "lamp.ply";
        const fs::path glb = dir / (std::string(name) + (ply ? ".gltf" : ".glb"));
        ASSERT_EQ(exporter.Export(in, ply ? "gltf2" : "glb2", glb.string()), AI_SUCCESS)
            << exporter.GetErrorString();
        if (ply) {
            // Lit by a point light added to the document (the exporter writes none).
            json doc = json::parse(std::ifstream(glb));
            ASSERT_TRUE(doc["meshes"][0]["primitives"][0]["attributes"].contains("COLOR_0"));
            doc["extensions"]["KHR_lights_punctual"]["lights"] = {
                {{"type", "point"}, {"intensity", 5}}};
            doc["nodes"].push_back({{"translation", {0.5, 0.5, 2}},
                                    {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
            doc["scenes"][0]["nodes"].push_back(doc["nodes"].size() - 1);
            std::ofstream(glb) << doc.dump();
            auto s = LoadScene(glb);
            ASSERT_TRUE(s) << s.error().Message();
            ASSERT_EQ(s->objects.size(), 1u);
            const auto& surface = s->objects[0].surfaceAlbedo;
            ASSERT_TRUE(surface);
            ASSERT_EQ(surface->colour.size(), 2u);
            // Each corner has its vertex's colour: the PLY's bytes / 255, linear as glTF's are.
            const SceneObject& o = s->objects[0];
            for (size_t t = 0; t < 2; ++t) {
                for (size_t k = 0; k < 3; ++k) {
                    const Vec3f p = o.mesh.positions[o.mesh.triangles[t][k]];
                    const Vec3f expect = p.x == 0 && p.y == 0   ? Vec3f(1, 0, 0)
                                         : p.x == 1 && p.y == 0 ? Vec3f(0, 1, 0)
                                         : p.x == 1             ? Vec3f(0, 0, 1)
                                                                : Vec3f(1, 1, 1);
                    EXPECT_EQ(surface->colour[t][k], expect) << t << " " << k;
                }
            }
            continue;
        }
        auto s = LoadScene(glb);
        ASSERT_TRUE(s) << s.error().Message();
        ASSERT_EQ(s->objects.size(), 1u);
        const SceneObject& lamp = s->objects[0];
        ASSERT_TRUE(lamp.IsEmitter());
        ASSERT_TRUE(lamp.triangleEmission);
        ASSERT_EQ(lamp.triangleEmission->size(), 2u);
        // The 2 x 1 texture under the exporter's default sampler (REPEAT) is a triangle wave in
        // s, white at s = 1/4 and black at 3/4: its means over the triangle with corners at
        // x = -1, -1, 1 and over the other are 5/8 and 3/8 (Texture.MeanOverATriangle).
        EXPECT_NEAR((*lamp.triangleEmission)[0].x, 0.625f, 0.005f);
        EXPECT_NEAR((*lamp.triangleEmission)[1].x, 0.375f, 0.005f);
    }
}

}  // namespace
}  // namespace sphocc
