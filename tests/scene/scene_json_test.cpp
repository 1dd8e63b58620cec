// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Tests for scene_json.h: the example scenes, defaults, transforms, and a table of bad scenes.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <string>
#include <unistd.h>
#include <vector>

#include <sphocc/core/file.h>
#include <sphocc/core/log.h>
#include <sphocc/scene/builtin_scenes.h>
#include <sphocc/scene/scene_json.h>

#include "../gltf_triangle.h"

namespace sphocc {
namespace {
using test::GltfTriangle;
namespace fs = std::filesystem;

const fs::path kScenes = fs::path(SPHOCC_SOURCE_DIR) / "data" / "scenes";

// A minimal valid scene with `objects` spliced in.
std::string WithObjects(const std::string& objects, const std::string& extra = "") {
    return R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "objects": )" + objects +
           extra + "}";
}
const std::string kLight = R"({"builtin": "quad", "emission": 1})";

std::string ManyLights(int n) {
    std::string s = "[";
    for (int i = 0; i < n; ++i) {
        if (i) s += ", ";
        s += kLight;
    }
    s += "]";
    return s;
}

Result<Scene> Parse(const std::string& text) { return ParseScene(text, "dir/bad.json"); }

const SceneObject* Find(const Scene& s, const std::string& name) {
    for (const auto& o : s.objects) {
        if (o.name == name) return &o;
    }
    return nullptr;
}

TEST(SceneJson, CornellBoxExampleHasThePublishedParts) {
    auto s = LoadScene(kScenes / "cornell_box.json");
    ASSERT_TRUE(s) << s.error().Message();
    EXPECT_EQ(s->objects.size(), 8u);
    int emitters = 0;
    for (const auto& o : s->objects) emitters += o.IsEmitter();
    EXPECT_EQ(emitters, 1);
    const SceneObject* red = Find(*s, "box/left_wall");
    ASSERT_TRUE(red);
    EXPECT_GT(red->albedo.x, 3 * red->albedo.y);
    EXPECT_EQ(Find(*s, "box/light")->emission, Vec3f(17, 12, 4));
    EXPECT_EQ(s->camera.position, Vec3f(278, 273, -800));
    EXPECT_FLOAT_EQ(s->camera.fovYDeg, 39.3f);
    EXPECT_EQ(s->render.maxBounces, 8);
    EXPECT_EQ(s->file, kScenes / "cornell_box.json");
}

TEST(SceneJson, MeshScenesResolvePathsRelativeToTheSceneFile) {
    auto s = LoadScene(kScenes / "rock_on_floor.json");
    ASSERT_TRUE(s) << s.error().Message();
    const SceneObject* rock = Find(*s, "rock");
    ASSERT_TRUE(rock);
    EXPECT_EQ(rock->mesh.NumTriangles(), 80u);
    EXPECT_EQ(rock->occluder, OccluderMode::Spheres);
    ASSERT_TRUE(rock->nSpheres);
    EXPECT_EQ(*rock->nSpheres, 50);
    EXPECT_EQ(fs::path(rock->source).filename(), "rock.obj");
    EXPECT_TRUE(fs::exists(rock->source));
    // Rock is closed and wound outward: positive signed volume.
    double volume = 0;
    for (const auto& t : rock->mesh.triangles) {
        Vec3d a(rock->mesh.positions[t[0]]), b(rock->mesh.positions[t[1]]),
            c(rock->mesh.positions[t[2]]);
        volume += Dot(a - Vec3d(0, 0.65, 0), Cross(b - a, c - a)) / 6.0;
    }
    EXPECT_GT(volume, 0.5);
    EXPECT_EQ(Find(*s, "light")->occluder, OccluderMode::None);
    EXPECT_LT(Find(*s, "light")->mesh.GeometricNormal(0).y, 0.0f);
}

TEST(SceneJson, DefaultsApplyWithoutFormatAndVersion) {
    auto s = Parse(WithObjects("[" + kLight + "]"));
    ASSERT_TRUE(s) << s.error().Message();
    EXPECT_EQ(s->camera.width, 256);
    EXPECT_EQ(s->camera.height, 256);
    EXPECT_EQ(s->camera.up, Vec3f(0, 1, 0));
    EXPECT_EQ(s->render.photons, 500);
    EXPECT_EQ(s->render.lightSamples, 100);
    EXPECT_EQ(s->render.spp, 1);
    EXPECT_EQ(s->render.seed, 1u);
    EXPECT_EQ(s->objects[0].name, "quad#0");
    EXPECT_EQ(s->objects[0].albedo, Vec3f(0.8f));
    EXPECT_EQ(s->objects[0].emission, Vec3f(1.0f));
    EXPECT_EQ(s->objects[0].occluder, OccluderMode::Exact);
}

TEST(SceneJson, TransformScalesRotatesThenTranslates) {
    auto s = Parse(WithObjects(
        R"([{"builtin": "cube", "emission": [1, 2, 3], "transform": {"scale": [2, 4, 6],
            "rotate_deg": [0, 90, 0], "translate": [10, 20, 30]}}])"));
    ASSERT_TRUE(s) << s.error().Message();
    Bounds3f b = s->objects[0].mesh.Bounds();
    // Scale to 2 x 4 x 6, a quarter turn about y swaps the x and z extents, then translate.
    EXPECT_NEAR(b.lower.x, 10 - 3, 1e-4);
    EXPECT_NEAR(b.upper.x, 10 + 3, 1e-4);
    EXPECT_NEAR(b.lower.y, 20 - 2, 1e-4);
    EXPECT_NEAR(b.upper.z, 30 + 1, 1e-4);
    EXPECT_EQ(s->objects[0].transform.scale, Vec3f(2, 4, 6));
    EXPECT_EQ(s->objects[0].emission, Vec3f(1, 2, 3));
}

TEST(SceneJson, TransformedObjectsKeepTheirMeshInObjectCoordinatesSharedByInstances) {
    auto s = Parse(WithObjects(
        R"([{"name": "a", "builtin": "cube", "transform": {"scale": 2, "translate": [1, 0, 0]}},
            {"name": "b", "builtin": "cube", "matrix": [[0, -1, 0, 0], [1, 0, 0, 0],
                                                        [0, 0, 1, 3], [0, 0, 0, 1]]},
            {"name": "c", "builtin": "cube", "params": {"subdivisions": 2},
             "transform": {"scale": 2}},
            {"name": "still", "builtin": "cube"},
            {"builtin": "quad", "emission": 1}])",
        R"(, "format": "sphocc-scene", "version": 2)"));
    ASSERT_TRUE(s) << s.error().Message();
    const SceneObject &a = *Find(*s, "a"), &b = *Find(*s, "b"), &c = *Find(*s, "c");
    ASSERT_TRUE(a.objectMesh && b.objectMesh && c.objectMesh);
    // The cube's own vertices, before the transform, one copy for both instances.
    EXPECT_EQ(a.objectMesh.get(), b.objectMesh.get());
    EXPECT_EQ(a.objectMesh->positions, Cube().positions);
    EXPECT_EQ(a.objectMesh->triangles, Cube().triangles);
    EXPECT_NE(a.objectMesh->positions, a.mesh.positions);
    // Another shape (other params) has its own; an object without a transform keeps none.
    EXPECT_EQ(c.objectMesh->positions, Cube(2).positions);
    EXPECT_EQ(Find(*s, "still")->objectMesh, nullptr);
}

TEST(SceneJson, MatrixIsRowMajorAndMatchesTheSameTransform) {
    // scale (2, 4, 6), a quarter turn about y, translate (10, 20, 30), as TRS and as the matrix
    // T R S written row by row: x' = 6 z + 10, y' = 4 y + 20, z' = -2 x + 30.
    auto trs = Parse(WithObjects(
        R"([{"builtin": "torus_knot", "emission": 1, "transform": {"scale": [2, 4, 6],
            "rotate_deg": [0, 90, 0], "translate": [10, 20, 30]}}])"));
    auto mat = Parse(WithObjects(
        R"([{"builtin": "torus_knot", "emission": 1, "matrix": [[0, 0, 6, 10], [0, 4, 0, 20],
            [-2, 0, 0, 30], [0, 0, 0, 1]]}])",
        R"(, "format": "sphocc-scene", "version": 2)"));
    ASSERT_TRUE(trs) << trs.error().Message();
    ASSERT_TRUE(mat) << mat.error().Message();
    const TriangleMesh &a = trs->objects[0].mesh, &b = mat->objects[0].mesh;
    ASSERT_EQ(a.positions.size(), b.positions.size());
    EXPECT_EQ(a.triangles, b.triangles);
    for (size_t i = 0; i < a.positions.size(); ++i) {
        EXPECT_NEAR(a.positions[i].x, b.positions[i].x, 1e-5) << i;
        EXPECT_NEAR(a.positions[i].y, b.positions[i].y, 1e-5) << i;
        EXPECT_NEAR(a.positions[i].z, b.positions[i].z, 1e-5) << i;
    }
    ASSERT_TRUE(mat->objects[0].matrix);
    EXPECT_EQ(mat->objects[0].matrix->m[2], 6.0);
    EXPECT_EQ(mat->objects[0].matrix->m[11], 30.0);
    EXPECT_FALSE(trs->objects[0].matrix);
    // Neither scales uniformly; a rotation with one factor does.
    EXPECT_FALSE(trs->objects[0].UniformScale());
    EXPECT_FALSE(mat->objects[0].UniformScale());
    auto rot = Parse(WithObjects(
        R"([{"builtin": "cube", "emission": 1, "matrix": [[0, 0, 3, 1], [0, 3, 0, 2],
            [-3, 0, 0, 3], [0, 0, 0, 1]]}])"));
    ASSERT_TRUE(rot) << rot.error().Message();
    ASSERT_TRUE(rot->objects[0].UniformScale());
    EXPECT_DOUBLE_EQ(*rot->objects[0].UniformScale(), 3.0);
}

TEST(SceneJson, BuiltinParamsAreApplied) {
    auto s = Parse(WithObjects(
        R"([{"builtin": "torus_knot", "params": {"segments": 20, "sides": 5, "p": 3, "q": 2}},
            {"builtin": "sphere", "params": {"stacks": 4, "slices": 6}},
            {"builtin": "cube", "params": {"subdivisions": 3}}, )" +
        kLight + "]"));
    ASSERT_TRUE(s) << s.error().Message();
    EXPECT_EQ(s->objects[0].mesh.NumTriangles(), 200u);
    EXPECT_EQ(s->objects[1].mesh.NumTriangles(), 2u * 4 * 6 - 2 * 6);
    EXPECT_EQ(s->objects[2].mesh.NumTriangles(), 6u * 2 * 9);
    EXPECT_NE(s->objects[0].source.find("segments"), std::string::npos);
}

TEST(SceneJson, RenderSettingsAreRead) {
    auto s = Parse(WithObjects("[" + kLight + "]",
                               R"(, "render": {"photons": 0, "light_samples": 16, "spp": 4,
                                  "seed": 18446744073709551615, "clamp": 0.5, "max_bounces": 3})"));
    ASSERT_TRUE(s) << s.error().Message();
    EXPECT_EQ(s->render.photons, 0);
    EXPECT_EQ(s->render.lightSamples, 16);
    EXPECT_EQ(s->render.spp, 4);
    EXPECT_EQ(s->render.seed, 18446744073709551615ull);
    EXPECT_FLOAT_EQ(s->render.clamp, 0.5f);
    EXPECT_EQ(s->render.maxBounces, 3);
    auto none =
        Parse(WithObjects("[" + kLight + "]", R"(, "render": {"clamp": "none", "photons": 1e3})"));
    ASSERT_TRUE(none) << none.error().Message();
    EXPECT_TRUE(std::isinf(none->render.clamp));
    EXPECT_EQ(none->render.photons, 1000);
}

TEST(SceneJson, ValidateSceneSettingsChecksOverrides) {
    Scene s = DemoScene();
    EXPECT_TRUE(ValidateSceneSettings(s, "demo"));
    s.camera.width = 0;
    auto e = ValidateSceneSettings(s, "demo");
    ASSERT_FALSE(e);
    EXPECT_NE(e.error().Message().find("camera"), std::string::npos);
    s = DemoScene();
    s.render.photons = kMaxPhotons + 1;
    e = ValidateSceneSettings(s, "demo");
    ASSERT_FALSE(e);
    EXPECT_NE(e.error().Message().find("render.photons"), std::string::npos);
}

TEST(SceneJson, FilesThatCannotBeReadNameTheFile) {
    auto missing = LoadScene("/nonexistent/dir/scene.json");
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().Message().find("/nonexistent/dir/scene.json"), std::string::npos);
    EXPECT_NE(missing.error().Message().find("no such file"), std::string::npos);
    auto dir = LoadScene(kScenes);
    ASSERT_FALSE(dir);
    EXPECT_NE(dir.error().Message().find("directory"), std::string::npos);
}

// Every bad scene gives a one-line error naming the file and the field (or line) and the problem.
struct BadCase {
    const char* label;
    std::string text;
    std::string expect;  // substring of the message after "dir/bad.json"
};

TEST(SceneJson, BadScenesNameTheFieldAndTheProblem) {
    const std::string L = kLight;
    // A lit cube with the given "matrix".
    auto Matrix = [](const std::string& rows) {
        return WithObjects(R"([{"builtin": "cube", "emission": 1, "matrix": )" + rows + "}]");
    };
    const std::vector<BadCase> cases = {
        {"empty", "", "file is empty"},
        {"whitespace", "  \n ", "file is empty"},
        {"garbage", "\x01\x02garbage", ":1:1: malformed JSON"},
        {"truncated", R"({"camera": {"position": [0, 0)", "malformed JSON"},
        {"trailing comma", "{\"camera\": {},\n}", ":2:1: malformed JSON"},
        {"NaN literal", WithObjects("[{\"builtin\": \"quad\", \"emission\": NaN}]"),
         "malformed JSON"},
        {"top level array", "[1, 2]", "expected an object, got an array"},
        {"unknown top key", WithObjects("[" + L + "]", R"(, "lamps": [])"), "lamps: unknown key"},
        {"duplicate key", R"({"camera": {"position": [0,0,1], "position": [0,0,2]}})",
         "camera.position: duplicate key"},
        {"deep nesting", "{\"description\": " + std::string(100, '[') + std::string(100, ']') + "}",
         "nested deeper than the limit of 32"},
        {"wrong format", WithObjects("[" + L + "]", R"(, "format": "mitsuba")"),
         "format: expected \"sphocc-scene\""},
        {"future version", WithObjects("[" + L + "]", R"(, "version": 6)"),
         "version: version 6 is newer than this sphocc reads (up to 5)"},
        {"version zero", WithObjects("[" + L + "]", R"(, "version": 0)"), "version: 0 is below"},
        {"no camera", R"({"objects": [{"builtin": "quad", "emission": 1}]})", "camera: missing"},
        {"no objects", R"({"camera": {"position": [0,0,5], "look_at": [0,0,0]}})",
         "objects: missing"},
        {"empty objects", WithObjects("[]"), "objects: must contain at least one object"},
        {"objects not array", WithObjects("{}"), "objects: expected an array"},
        {"camera position short", R"({"camera": {"position": [0, 0], "look_at": [0,0,0]},
             "objects": [{"builtin": "quad", "emission": 1}]})",
         "camera.position: expected an array of 3 numbers, got an array of 2"},
        {"camera position string", R"({"camera": {"position": [0, "a", 0], "look_at": [0,0,0]},
             "objects": [{"builtin": "quad", "emission": 1}]})",
         "camera.position[1]: expected a number, got a string"},
        {"camera same point", R"({"camera": {"position": [1, 2, 3], "look_at": [1, 2, 3]},
             "objects": [{"builtin": "quad", "emission": 1}]})",
         "camera.look_at: is the same point as position"},
        {"camera up parallel", R"({"camera": {"position": [0, 5, 0], "look_at": [0, 0, 0]},
             "objects": [{"builtin": "quad", "emission": 1}]})",
         "camera.up: is parallel"},
        {"width zero", R"({"camera": {"position": [0,0,5], "look_at": [0,0,0], "width": 0},
             "objects": [{"builtin": "quad", "emission": 1}]})",
         "camera.width: 0 is below the minimum of 1"},
        {"width negative", R"({"camera": {"position": [0,0,5], "look_at": [0,0,0], "width": -5},
             "objects": [{"builtin": "quad", "emission": 1}]})",
         "camera.width: -5 is below"},
        {"width absurd", R"({"camera": {"position": [0,0,5], "look_at": [0,0,0], "width": 1e9},
             "objects": [{"builtin": "quad", "emission": 1}]})",
         "camera.width: 1e+09 exceeds the limit of 16384"},
        {"too many pixels", R"({"camera": {"position": [0,0,5], "look_at": [0,0,0],
             "width": 16384, "height": 16384}, "objects": [{"builtin": "quad", "emission": 1}]})",
         "camera: image size 16384 x 16384 exceeds the limit"},
        {"width fractional", R"({"camera": {"position": [0,0,5], "look_at": [0,0,0], "width": 2.5},
             "objects": [{"builtin": "quad", "emission": 1}]})",
         "camera.width: expected an integer, got 2.5"},
        {"fov zero", R"({"camera": {"position": [0,0,5], "look_at": [0,0,0], "fov_y_deg": 0},
             "objects": [{"builtin": "quad", "emission": 1}]})",
         "camera.fov_y_deg: 0 is outside the allowed range"},
        {"huge coordinate", R"({"camera": {"position": [0,0,1e400], "look_at": [0,0,0]},
             "objects": [{"builtin": "quad", "emission": 1}]})",
         "malformed JSON: number overflow parsing '1e400'"},
        {"1e38 coordinate", R"({"camera": {"position": [0,0,1e38], "look_at": [0,0,0]},
             "objects": [{"builtin": "quad", "emission": 1}]})",
         "camera.position[2]: 1e+38 is outside the allowed range"},
        {"unknown camera key", R"({"camera": {"position": [0,0,5], "look_at": [0,0,0], "fov": 3},
             "objects": [{"builtin": "quad", "emission": 1}]})",
         "camera.fov: unknown key (expected one of: position, look_at"},
        {"object not object", WithObjects("[" + L + ", 3]"),
         "objects[1]: expected an object, got an integer"},
        {"mesh and builtin", WithObjects(R"([{"mesh": "a.obj", "builtin": "quad"}])"),
         "objects[0]: give either"},
        {"neither mesh nor builtin", WithObjects(R"([{"albedo": 0.5}])"),
         "objects[0]: needs a \"mesh\""},
        {"missing mesh file", WithObjects("[" + L + R"(, {"mesh": "nothere.obj"}])"),
         "objects[1].mesh: dir/nothere.obj: no such file"},
        {"unknown builtin", WithObjects(R"([{"builtin": "teapot"}])"),
         "objects[0].builtin: unknown built-in shape \"teapot\""},
        {"params on mesh", WithObjects(R"([{"mesh": "a.obj", "params": {}}])"),
         "objects[0].params: is only for built-in shapes"},
        {"unknown param", WithObjects(R"([{"builtin": "torus_knot", "params": {"turns": 3}}])"),
         "objects[0].params.turns: unknown key"},
        {"param wrong type",
         WithObjects(R"([{"builtin": "sphere", "params": {"stacks": "many"}}])"),
         "objects[0].params.stacks: expected an integer, got a string"},
        {"param absurd", WithObjects(R"([{"builtin": "torus_knot",
             "params": {"segments": 100000, "sides": 1000}}])"),
         "objects[0].params: segments x sides x 2 = 200000000 triangles exceeds the limit"},
        // Geometry is counted before any is built (limits.h): one built-in shape, then the
        // scene's total, over its objects in order.
        {"cube subdivisions over the triangle limit",
         WithObjects("[" + L + R"(, {"builtin": "cube", "params": {"subdivisions": 1000}}])"),
         "objects[1].params.subdivisions: 1000 gives 12,000,000 triangles, over the limit of "
         "10,000,000"},
        {"scene over its triangle limit",
         WithObjects("[" +
                     [] {
                         std::string o;
                         for (int i = 0; i < 6; ++i) {
                             o += std::string(i ? ", " : "") +
                                  R"({"builtin": "cube", "params": {"subdivisions": 900}})";
                         }
                         return o;
                     }() +
                     "]"),
         "objects[5].params.subdivisions: 9,720,000 triangles would bring the scene to "
         "58,320,000, over its limit of 50,000,000"},
        {"cube subdivisions zero",
         WithObjects(R"([{"builtin": "cube", "params": {"subdivisions": 0}}])"),
         "objects[0].params.subdivisions: 0 is below the minimum of 1"},
        {"scale wrong type", WithObjects("[" + L + R"(, {"builtin": "cube",
             "transform": {"scale": "big"}}])"),
         "objects[1].transform.scale: expected a number or an array of 3 numbers, got a string"},
        {"scale 2 elements", WithObjects("[" + L + ", " + L + ", " + R"({"builtin": "cube",
             "transform": {"scale": [1, 2]}}])"),
         "objects[2].transform.scale: expected a number or an array of 3 numbers, got an array of "
         "2"},
        {"scale negative", WithObjects(R"([{"builtin": "cube", "transform": {"scale": -1}}])"),
         "objects[0].transform.scale: each scale factor must lie in"},
        {"scale zero", WithObjects(R"([{"builtin": "cube", "transform": {"scale": [1, 0, 1]}}])"),
         "objects[0].transform.scale: each scale factor"},
        {"rotate wrong", WithObjects(R"([{"builtin": "cube", "transform": {"rotate_deg": 90}}])"),
         "objects[0].transform.rotate_deg: expected an array of 3 numbers, got an integer"},
        {"unknown transform key",
         WithObjects(R"([{"builtin": "cube", "transform": {"translate": [0,0,0], "shear": 1}}])"),
         "objects[0].transform.shear: unknown key"},
        {"albedo above one", WithObjects(R"([{"builtin": "cube", "albedo": [0.5, 1.5, 0.5]}])"),
         "objects[0].albedo[1]: 1.5 is outside the allowed range [0, 1]"},
        {"emission negative", WithObjects(R"([{"builtin": "cube", "emission": -1}])"),
         "objects[0].emission: -1 is outside the allowed range"},
        {"emission null", WithObjects(R"([{"builtin": "cube", "emission": null}])"),
         "objects[0].emission: expected a number or an array of 3 numbers, got null"},
        {"albedo on cornell box", WithObjects(R"([{"builtin": "cornell_box", "albedo": 0.5}])"),
         "objects[0].albedo: not allowed for cornell_box"},
        {"no light", WithObjects(R"([{"builtin": "cube"}])"), "objects: no object emits light"},
        {"cornell box without light",
         WithObjects(R"([{"builtin": "cornell_box", "params": {"light": false}}])"),
         "objects: no object emits light"},
        {"duplicate name", WithObjects(R"([{"name": "a", "builtin": "cube", "emission": 1},
             {"name": "a", "builtin": "quad"}])"),
         "objects[1].name: \"a\" is already used by objects[0]"},
        {"empty name", WithObjects(R"([{"name": "", "builtin": "cube", "emission": 1}])"),
         "objects[0].name: must not be empty"},
        {"bad occluder",
         WithObjects(R"([{"builtin": "cube", "emission": 1, "occluder": "approx"}])"),
         "objects[0].occluder: \"approx\" is not one of: exact, spheres, none"},
        {"spheres zero", WithObjects(R"([{"builtin": "cube", "emission": 1, "spheres": 0}])"),
         "objects[0].spheres: 0 is below the minimum of 1"},
        {"spheres absurd", WithObjects(R"([{"builtin": "cube", "emission": 1, "spheres": 1e12}])"),
         "objects[0].spheres: 1e+12 exceeds the limit"},
        {"missing spheres file",
         WithObjects(R"([{"builtin": "cube", "emission": 1, "spheres_file": "k.spheres"}])"),
         "objects[0].spheres_file: dir/k.spheres: no such file"},
        {"matrix and transform",
         WithObjects(R"([{"builtin": "cube", "emission": 1, "transform": {"scale": 2},
             "matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}])"),
         "objects[0].matrix: give either \"transform\" or \"matrix\", not both"},
        {"matrix flat 16", WithObjects(R"([{"builtin": "cube", "emission": 1,
             "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}])"),
         "objects[0].matrix: expected 4 rows of 4 numbers (row-major), got an array of 16"},
        {"matrix flat 4",
         WithObjects(R"([{"builtin": "cube", "emission": 1, "matrix": [1,0,0,0]}])"),
         "objects[0].matrix[0]: expected a row of 4 numbers, got an integer"},
        {"matrix short row", Matrix("[[1,0,0,0],[0,1,0],[0,0,1,0],[0,0,0,1]]"),
         "objects[0].matrix[1]: expected a row of 4 numbers, got an array of 3"},
        {"matrix string", Matrix(R"([[1,0,0,0],[0,1,0,0],[0,0,1,"x"],[0,0,0,1]])"),
         "objects[0].matrix[2][3]: expected a number, got a string"},
        {"matrix huge", Matrix("[[1e300,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]"),
         "objects[0].matrix[0][0]: 1e+300 is outside the allowed range"},
        {"matrix projective", Matrix("[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0.5,1]]"),
         "objects[0].matrix[3]: must be [0, 0, 0, 1] (only affine transforms are allowed)"},
        {"matrix singular", Matrix("[[1,1,0,0],[1,1,0,0],[0,0,1,0],[0,0,0,1]]"),
         "objects[0].matrix: is singular or nearly so"},
        {"matrix zero column", Matrix("[[1,0,0,0],[0,0,0,0],[0,0,0,0],[0,0,0,1]]"),
         "objects[0].matrix: column 1 of the linear part scales by 0, outside the allowed range"},
        {"matrix mirror", Matrix("[[-1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]"),
         "objects[0].matrix: mirrors (negative determinant)"},
        {"render not object", WithObjects("[" + L + "]", R"(, "render": 5)"),
         "render: expected an object, got an integer"},
        {"photons negative", WithObjects("[" + L + "]", R"(, "render": {"photons": -5})"),
         "render.photons: -5 is below the minimum of 0"},
        {"photons absurd", WithObjects("[" + L + "]", R"(, "render": {"photons": 1000000000})"),
         "render.photons: 1000000000 exceeds the limit of 10000000"},
        {"spp zero", WithObjects("[" + L + "]", R"(, "render": {"spp": 0})"),
         "render.spp: 0 is below the minimum of 1"},
        {"light samples absurd",
         WithObjects("[" + L + "]", R"(, "render": {"light_samples": 99999999999999999999})"),
         "render.light_samples"},
        {"seed negative", WithObjects("[" + L + "]", R"(, "render": {"seed": -1})"),
         "render.seed: expected a non-negative integer"},
        {"clamp negative", WithObjects("[" + L + "]", R"(, "render": {"clamp": -1})"),
         "render.clamp: -1 is outside the allowed range"},
        {"clamp word", WithObjects("[" + L + "]", R"(, "render": {"clamp": "off"})"),
         "render.clamp: expected a number or \"none\""},
        {"nothing lit",
         WithObjects("[" + L + "]", R"(, "render": {"photons": 0, "light_samples": 0})"),
         "photons and light_samples are both 0"},
        {"unknown render key", WithObjects("[" + L + "]", R"(, "render": {"samples": 4})"),
         "render.samples: unknown key"},
        {"bounces zero", WithObjects("[" + L + "]", R"(, "render": {"max_bounces": 0})"),
         "render.max_bounces: 0 is below the minimum of 1"},
        {"too many objects", WithObjects(ManyLights(kMaxSceneObjects + 1)),
         "objects: 10001 objects exceed the limit of 10000"},
        // A key with a newline and a control byte is echoed escaped, on one line (fuzz_scene).
        {"key with a newline", WithObjects("[" + L + "]", R"(, "render": {"s\npp\u0001": 1})"),
         "render.s\\npp\\x01: unknown key"},
    };
    for (const BadCase& c : cases) {
        SCOPED_TRACE(c.label);
        auto r = Parse(c.text);
        ASSERT_FALSE(r) << c.label;
        const std::string m = r.error().Message();
        EXPECT_EQ(m.rfind("dir/bad.json", 0), 0u) << m;
        EXPECT_NE(m.find(c.expect), std::string::npos) << "got: " << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
    EXPECT_GE(cases.size(), 60u);
}

// One triangle (tests/gltf_triangle.h) with a material whose baseColorFactor is given.
const std::string kGltfTriangle = GltfTriangle(R"(
  "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 1}, "indices": 0, "material": 0}]}],
  "materials": [{"pbrMetallicRoughness": {"baseColorFactor": BASE}}],)");

// "lights" (version 4): point and spot lights, which light a scene without emitting objects.
TEST(SceneJson, PointAndSpotLightsAreRead) {
    auto s = Parse(WithObjects(R"([{"builtin": "cube"}])", R"(, "version": 4, "lights": [
        {"type": "point", "position": [1, 2, 3], "intensity": 5},
        {"name": "torch", "type": "spot", "position": [0, 4, 0], "direction": [0, -2, 0],
         "intensity": [1, 2, 3], "inner_cone_deg": 10, "outer_cone_deg": 30},
        {"type": "spot", "position": [0, 4, 0], "direction": [3, 0, 4], "intensity": 1}])"));
    ASSERT_TRUE(s) << s.error().Message();
    ASSERT_EQ(s->lights.size(), 3u);
    const PunctualLight &p = s->lights[0], &t = s->lights[1], &d = s->lights[2];
    EXPECT_EQ(p.name, "point#0");
    EXPECT_EQ(p.kind, PunctualKind::Point);
    EXPECT_EQ(p.position, Vec3f(1, 2, 3));
    EXPECT_EQ(p.intensity, Vec3f(5.0f));
    EXPECT_EQ(t.name, "torch");
    EXPECT_EQ(t.kind, PunctualKind::Spot);
    EXPECT_EQ(t.direction, Vec3f(0, -1, 0));  // normalised
    EXPECT_EQ(t.intensity, Vec3f(1, 2, 3));
    EXPECT_FLOAT_EQ(t.innerConeRad, float(10 * M_PI / 180));
    EXPECT_FLOAT_EQ(t.outerConeRad, float(30 * M_PI / 180));
    EXPECT_EQ(d.innerConeRad, 0.0f);  // glTF's defaults: 0 and 45 degrees
    EXPECT_FLOAT_EQ(d.outerConeRad, float(M_PI / 4));
    EXPECT_FLOAT_EQ(d.direction.x, 0.6f);

    const std::string v4 = R"(, "version": 4, "lights": )";
    const std::string cube = R"([{"builtin": "cube"}])";
    const std::vector<BadCase> cases = {
        {"not an array", WithObjects(cube, v4 + "{}"), "lights: expected an array"},
        {"no type", WithObjects(cube, v4 + R"([{"position": [0, 1, 0], "intensity": 1}])"),
         "lights[0].type: missing"},
        {"no position", WithObjects(cube, v4 + R"([{"type": "point", "intensity": 1}])"),
         "lights[0].position: missing"},
        {"no intensity", WithObjects(cube, v4 + R"([{"type": "point", "position": [0, 1, 0]}])"),
         "lights[0].intensity: missing"},
        {"zero direction",
         WithObjects(cube, v4 + R"([{"type": "spot", "position": [0, 1, 0], "intensity": 1,
                                     "direction": [0, 0, 0]}])"),
         "lights[0].direction: must not be the zero vector"},
        {"outer past 90",
         WithObjects(cube, v4 + R"([{"type": "spot", "position": [0, 1, 0], "intensity": 1,
                                     "direction": [0, -1, 0], "outer_cone_deg": 100}])"),
         "lights[0].outer_cone_deg: 100 is outside the allowed range [0, 90]"},
        {"equal cones",
         WithObjects(cube, v4 + R"([{"type": "spot", "position": [0, 1, 0], "intensity": 1,
                                     "direction": [0, -1, 0], "inner_cone_deg": 45}])"),
         "lights[0].inner_cone_deg: the inner cone (45 degrees) must be narrower"},
        {"unknown key",
         WithObjects(cube, v4 + R"([{"type": "point", "position": [0, 1, 0], "intensity": 1,
                                     "range": 4}])"),
         "lights[0].range: unknown key"},
        {"duplicate name",
         WithObjects(cube, v4 + R"([{"name": "a", "type": "point", "position": [0, 1, 0],
                                     "intensity": 1}, {"name": "a", "type": "point",
                                     "position": [0, 1, 0], "intensity": 1}])"),
         "lights[1].name: \"a\" is already used by lights[0]"},
        {"no light at all", WithObjects(cube, v4 + "[]"), "objects: no object emits light"},
    };
    for (const BadCase& c : cases) {
        SCOPED_TRACE(c.label);
        auto r = Parse(c.text);
        ASSERT_FALSE(r);
        const std::string m = r.error().Message();
        EXPECT_NE(m.find("dir/bad.json: " + c.expect), std::string::npos) << "got: " << m;
    }
}

TEST(SceneJson, MeshFileMaterialsGiveTheObjectsAlbedo) {
    fs::path dir = fs::temp_directory_path() / ("sphocc-scene-mtl-" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "m");
    const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    auto gltf = [&](const std::string& base) {
        std::string t = kGltfTriangle;
        t.replace(t.find("BASE"), 4, base);
        return t;
    };
    {
        std::ofstream(dir / "m" / "red.mtl") << "# from an exporter\nnewmtl other\nKd 0 0 1\n\n"
                                                "newmtl Red\nNs 10\nKd 0.8 0.1 0.05\nKs 0 0 0\n";
        std::ofstream(dir / "m" / "grey.mtl") << "newmtl g\nKd 0.25\n";
        std::ofstream(dir / "m" / "bad.mtl") << "newmtl Red\nKd 1.5 0 0\n";
        std::ofstream(dir / "m" / "red.obj") << "mtllib red.mtl\n" + tri + "usemtl Red\nf 1 2 3\n";
        std::ofstream(dir / "m" / "grey.obj") << "mtllib grey.mtl\n" + tri + "usemtl g\nf 1 2 3\n";
        std::ofstream(dir / "m" / "two.obj")
            << "mtllib red.mtl\n" + tri + "v 0 0 1\nusemtl Red\nf 1 2 3\nusemtl other\nf 1 2 4\n";
        std::ofstream(dir / "m" / "lost.obj") << "mtllib none.mtl\n" + tri + "usemtl x\nf 1 2 3\n";
        std::ofstream(dir / "m" / "bad.obj") << "mtllib bad.mtl\n" + tri + "usemtl Red\nf 1 2 3\n";
        std::ofstream(dir / "m" / "red.gltf") << gltf("[0.9, 0.2, 0.1, 1]");
        std::ofstream(dir / "m" / "badbase.gltf") << gltf("[0.9, 2, 0.1, 1]");
        std::string lamp = gltf("[0.9, 0.2, 0.1, 1]");
        lamp.replace(lamp.find("\"materials\": [{"), 15,
                     "\"materials\": [{\"emissiveFactor\": [1, 0.5, 0.5], ");
        std::ofstream(dir / "m" / "lamp.gltf") << lamp;
    }
    auto load = [&](const std::string& mesh, const std::string& extra = "") {
        std::ofstream(dir / "s.json") << WithObjects(
            "[" + kLight + R"(, {"name": "it", "mesh": "m/)" + mesh + "\"" + extra + "}]");
        return LoadScene(dir / "s.json");
    };
    auto albedo = [&](const std::string& mesh, const std::string& extra = "") {
        auto s = load(mesh, extra);
        EXPECT_TRUE(s) << mesh << ": " << s.error().Message();
        return s ? s->objects[1].albedo : Vec3f(-1.0f);
    };
    EXPECT_EQ(albedo("red.obj"), Vec3f(0.8f, 0.1f, 0.05f));
    EXPECT_EQ(albedo("grey.obj"), Vec3f(0.25f));
    EXPECT_EQ(albedo("red.gltf"), Vec3f(0.9f, 0.2f, 0.1f));
    // A glTF "mesh" gives its geometry and base colour factor only: what else its material has
    // is named in one warning that points to an import (emission only without the object's own).
    {
        const LogLevel oldLevel = GetLogLevel();
        SetLogLevel(LogLevel::Warning);
        std::vector<std::string> warnings;
        SetLogSink([&](LogLevel level, const char* m) {
            if (level == LogLevel::Warning) warnings.push_back(m);
        });
        EXPECT_EQ(albedo("red.gltf"), Vec3f(0.9f, 0.2f, 0.1f));
        EXPECT_TRUE(warnings.empty());
        auto s = load("lamp.gltf");
        ASSERT_TRUE(s) << s.error().Message();
        EXPECT_EQ(s->objects[1].albedo, Vec3f(0.9f, 0.2f, 0.1f));
        EXPECT_EQ(s->objects[1].emission, Vec3f(0.0f));
        ASSERT_EQ(warnings.size(), 1u);
        EXPECT_NE(warnings[0].find("lamp.gltf: object \"it\": a glTF \"mesh\" gives the object "
                                   "its geometry and base colour factor only, not its emission "
                                   "(an \"import\" of the file renders them)"),
                  std::string::npos)
            << warnings[0];
        warnings.clear();
        EXPECT_EQ(albedo("lamp.gltf", R"(, "emission": 2)"), Vec3f(0.9f, 0.2f, 0.1f));
        EXPECT_TRUE(warnings.empty()) << warnings[0];
        SetLogSink(nullptr);
        SetLogLevel(oldLevel);
    }
    // "albedo" wins, and the file's material is then not read at all.
    EXPECT_EQ(albedo("red.obj", R"(, "albedo": 0.5)"), Vec3f(0.5f));
    EXPECT_EQ(albedo("bad.obj", R"(, "albedo": 0.5)"), Vec3f(0.5f));
    // A material that is not found: the default, with a warning.
    {
        const int before = WarningCount();
        EXPECT_EQ(albedo("lost.obj"), Vec3f(0.8f));
        EXPECT_EQ(WarningCount(), before + 1);
    }
    // Several materials: one albedo per face (tests/scene/materials_test.cpp has more).
    {
        auto two = load("two.obj");
        ASSERT_TRUE(two) << two.error().Message();
        const auto& surface = two->objects[1].surfaceAlbedo;
        ASSERT_TRUE(surface);
        EXPECT_EQ(surface->At(0, 0.25f, 0.25f), Vec3f(0.8f, 0.1f, 0.05f));
        EXPECT_EQ(surface->At(1, 0.25f, 0.25f), Vec3f(0, 0, 1));
    }
    // Out of range: an error naming the scene, the field, the material file and line.
    auto bad = load("bad.obj");
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().Message().find("objects[1].mesh: "), std::string::npos);
    EXPECT_NE(bad.error().Message().find("bad.mtl:2: Kd 1.5 is outside [0, 1]"), std::string::npos)
        << bad.error().Message();
    auto badBase = load("badbase.gltf");
    ASSERT_FALSE(badBase);
    EXPECT_NE(badBase.error().Message().find(
                  "objects[1].mesh: badbase.gltf: materials[0].pbrMetallicRoughness."
                  "baseColorFactor[1]: 2 is outside the allowed range [0, 1]"),
              std::string::npos)
        << badBase.error().Message();
    fs::remove_all(dir);
}

TEST(SceneJson, AFileNamedByManyObjectsIsReadOnceAndEachGetsItsOwnTransform) {
    // Three objects of one OFF file (with a zero-area triangle, dropped with a warning): each
    // object has the file's triangles under its own transform, one mesh in object coordinates is
    // shared, the file's warning comes once (also for another spelling of its path), and the
    // scene's triangle count covers every copy.
    fs::path dir = fs::temp_directory_path() / ("sphocc-scene-once-" + std::to_string(getpid()));
    fs::create_directories(dir);
    std::ofstream(dir / "t.off") << "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n2 0 0\n"
                                    "3 0 1 2\n3 0 2 3\n3 0 1 4\n";
    std::ofstream(dir / "s.json") << WithObjects("[" + kLight +
                                                 R"(, {"name": "a", "mesh": "t.off"},
             {"name": "b", "mesh": "t.off", "transform": {"translate": [5, 0, 0]}},
             {"name": "c", "mesh": "t.off", "transform": {"scale": 2}},
             {"name": "d", "mesh": "./t.off"}])");
    const LogLevel oldLevel = GetLogLevel();
    SetLogLevel(LogLevel::Warning);
    std::vector<std::string> warnings;
    SetLogSink([&](LogLevel level, const char* m) {
        if (level == LogLevel::Warning) warnings.push_back(m);
    });
    auto s = LoadScene(dir / "s.json");
    SetLogSink(nullptr);
    SetLogLevel(oldLevel);
    ASSERT_TRUE(s) << s.error().Message();
    ASSERT_EQ(warnings.size(), 1u) << warnings[0];
    EXPECT_NE(warnings[0].find("dropped 1 zero-area triangles"), std::string::npos) << warnings[0];
    const SceneObject &a = *Find(*s, "a"), &b = *Find(*s, "b"), &c = *Find(*s, "c");
    ASSERT_EQ(a.mesh.NumTriangles(), 2u);
    EXPECT_EQ(b.mesh.triangles, a.mesh.triangles);
    EXPECT_EQ(c.mesh.triangles, a.mesh.triangles);
    ASSERT_EQ(b.mesh.positions.size(), a.mesh.positions.size());
    for (size_t i = 0; i < a.mesh.positions.size(); ++i) {
        EXPECT_EQ(b.mesh.positions[i], a.mesh.positions[i] + Vec3f(5.0f, 0.0f, 0.0f)) << i;
        EXPECT_EQ(c.mesh.positions[i], a.mesh.positions[i] * 2.0f) << i;
    }
    ASSERT_TRUE(b.objectMesh && c.objectMesh);
    EXPECT_EQ(b.objectMesh.get(), c.objectMesh.get());
    EXPECT_EQ(b.objectMesh->positions, a.mesh.positions);
    EXPECT_EQ(Find(*s, "d")->mesh.positions, a.mesh.positions);  // "./t.off": the same file
    fs::remove_all(dir);
}

TEST(SceneJson, ASmallerTriangleBudgetRefusesBeforeBuilding) {
    // 12 x 300^2 = 1,080,000 triangles: within kMaxSceneTriangles, past a budget of a million
    // (refused from the params, naming the field and the budget).
    const std::string text =
        WithObjects("[" + kLight + R"(, {"builtin": "cube", "params": {"subdivisions": 300}}])");
    ASSERT_TRUE(ParseScene(text, "s.json"));
    SceneReadOptions small;
    small.maxTriangles = 1'000'000;
    auto r = ParseScene(text, "s.json", small);
    ASSERT_FALSE(r);
    const std::string m = r.error().Message();
    EXPECT_NE(m.find("objects[1].params.subdivisions"), std::string::npos) << m;
    EXPECT_NE(m.find("over its limit of 1,000,000"), std::string::npos) << m;
}

TEST(SceneJson, MeshesWithNoTrianglesAreRejectedNamingBothFiles) {
    fs::path dir = fs::temp_directory_path() / ("sphocc-scene-test-" + std::to_string(getpid()));
    fs::create_directories(dir);
    {
        std::ofstream(dir / "empty.off") << "OFF\n0 0 0\n";
        std::ofstream(dir / "nan.obj") << "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n";
        std::ofstream(dir / "s.json") << WithObjects("[" + kLight + R"(, {"mesh": "empty.off"}])");
        std::ofstream(dir / "n.json") << WithObjects("[" + kLight + R"(, {"mesh": "nan.obj"}])");
    }
    for (const char* scene : {"s.json", "n.json"}) {
        auto r = LoadScene(dir / scene);
        ASSERT_FALSE(r) << scene;
        const std::string m = r.error().Message();
        EXPECT_NE(m.find(scene), std::string::npos) << m;
        EXPECT_NE(m.find("objects[1].mesh"), std::string::npos) << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
    fs::remove_all(dir);
}

}  // namespace
}  // namespace sphocc
