// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Tests for glTF imports and "defaults" in scene files (version 5, docs/scene-format.md): an
// import with overrides gives the objects of the same scene written out, defaults apply to the
// objects that give no value of their own, and bad imports name the field in one line.
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <gtest/gtest.h>
#include <string>
#include <vector>

#include <sphocc/core/log.h>
#include <sphocc/scene/scene_json.h>

namespace sphocc {
namespace {
namespace fs = std::filesystem;

// boxes.gltf (floor, red_box, light; cameras main and top; lights lamp and torch) and its
// neighbours; a scene parsed "in" this folder imports them by a relative path.
const fs::path kGltf = fs::path(SPHOCC_SOURCE_DIR) / "tests" / "scene" / "gltf";

Result<Scene> Parse(const std::string& text) { return ParseScene(text, kGltf / "in.json"); }

// A version 5 scene with `objects` and `extra` top-level members, without a camera unless
// `extra` gives one.
std::string V5(const std::string& objects, const std::string& extra = "") {
    return R"({"version": 5, "objects": )" + objects + extra + "}";
}
const std::string kCamera = R"(, "camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]})";

const SceneObject& Named(const Scene& s, const std::string& name) {
    for (const SceneObject& o : s.objects) {
        if (o.name == name) return o;
    }
    ADD_FAILURE() << "no object " << name;
    static const SceneObject kNone;
    return kNone;
}

// The same triangles with the same corners, bit for bit (the vertex arrays may differ: an OBJ
// file's reader does not share vertices between faces as a glTF file's indices do).
bool SameBits(const TriangleMesh& a, const TriangleMesh& b) {
    if (a.triangles.size() != b.triangles.size()) return false;
    for (size_t t = 0; t < a.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
            const Vec3f &p = a.positions[a.triangles[t][k]], &q = b.positions[b.triangles[t][k]];
            if (std::memcmp(&p, &q, sizeof(Vec3f)) != 0) return false;
        }
    }
    return true;
}

TEST(SceneImport, OverridesAndDefaultsGiveTheSceneWrittenOut) {
    // import_boxes.json imports boxes.gltf with overrides and defaults and adds a sphere;
    // import_boxes_written.json is the same scene with every value written out (version 4).
    SetLogLevel(LogLevel::Quiet);
    auto imported = LoadScene(kGltf / "import_boxes.json");
    auto written = LoadScene(kGltf / "import_boxes_written.json");
    ASSERT_TRUE(imported) << imported.error().Message();
    ASSERT_TRUE(written) << written.error().Message();
    ASSERT_EQ(imported->objects.size(), written->objects.size());
    for (size_t i = 0; i < written->objects.size(); ++i) {
        const SceneObject &a = imported->objects[i], &b = written->objects[i];
        SCOPED_TRACE(b.name);
        EXPECT_EQ(a.name, b.name);
        EXPECT_TRUE(SameBits(a.mesh, b.mesh));
        EXPECT_EQ(a.albedo, b.albedo);
        EXPECT_EQ(a.emission, b.emission);
        EXPECT_EQ(a.occluder, b.occluder);
        EXPECT_EQ(a.nSpheres, b.nSpheres);
        EXPECT_EQ(a.matrix.has_value(), b.matrix.has_value());
        if (a.matrix && b.matrix) EXPECT_EQ(a.matrix->m, b.matrix->m);
        EXPECT_EQ(a.surfaceAlbedo == nullptr, b.surfaceAlbedo == nullptr);
    }
    // The glTF camera (the scene gives none) and its lights.
    const Camera &ca = imported->camera, &cb = written->camera;
    EXPECT_EQ(ca.position, cb.position);
    EXPECT_EQ(ca.lookAt, cb.lookAt);
    EXPECT_EQ(ca.up, cb.up);
    EXPECT_EQ(ca.fovYDeg, cb.fovYDeg);
    EXPECT_EQ(ca.width, cb.width);
    EXPECT_EQ(ca.height, cb.height);
    ASSERT_EQ(imported->lights.size(), 2u);
    ASSERT_EQ(written->lights.size(), 2u);
    for (size_t i = 0; i < 2; ++i) {
        EXPECT_EQ(imported->lights[i].name, written->lights[i].name);
        EXPECT_EQ(imported->lights[i].position, written->lights[i].position);
        EXPECT_EQ(imported->lights[i].intensity, written->lights[i].intensity);
    }
    // The files an output must not overwrite include the glTF file.
    bool listed = false;
    for (const RolePath& f : SceneInputFiles(*imported)) listed |= f.path == kGltf / "boxes.gltf";
    EXPECT_TRUE(listed);
}

TEST(SceneImport, WithoutOverridesTheObjectsAreTheGltfScenes) {
    SetLogLevel(LogLevel::Quiet);
    auto gltf = LoadScene(kGltf / "boxes.gltf");
    auto s = Parse(V5(R"([{"import": "boxes.gltf"}])"));
    ASSERT_TRUE(gltf) << gltf.error().Message();
    ASSERT_TRUE(s) << s.error().Message();
    ASSERT_EQ(s->objects.size(), gltf->objects.size());
    for (size_t i = 0; i < s->objects.size(); ++i) {
        const SceneObject &a = s->objects[i], &b = gltf->objects[i];
        EXPECT_EQ(a.name, b.name);
        EXPECT_TRUE(SameBits(a.mesh, b.mesh));
        EXPECT_EQ(a.occluder, b.occluder);  // the reader's: spheres for the box, exact else
        EXPECT_EQ(a.nSpheres, b.nSpheres);
        EXPECT_EQ(a.albedo, b.albedo);
    }
    EXPECT_EQ(s->camera.position, gltf->camera.position);
    EXPECT_EQ(s->lights.size(), 2u);
}

TEST(SceneImport, TheScenesCameraWinsAndLightsCanBeLeftOut) {
    SetLogLevel(LogLevel::Quiet);
    auto s = Parse(V5(R"([{"import": "boxes.gltf", "lights": false}])", kCamera +
                                                                            R"(, "lights": [
        {"name": "bulb", "type": "point", "position": [0, 3, 0], "intensity": 1}])"));
    ASSERT_TRUE(s) << s.error().Message();
    EXPECT_EQ(s->camera.position, Vec3f(0, 0, 5));
    EXPECT_EQ(s->camera.width, 256);
    ASSERT_EQ(s->lights.size(), 1u);
    EXPECT_EQ(s->lights[0].name, "bulb");
    // With its lights, the imports' come after the scene's own.
    auto t = Parse(V5(R"([{"import": "boxes.gltf"}])", kCamera + R"(, "lights": [
        {"name": "bulb", "type": "point", "position": [0, 3, 0], "intensity": 1}])"));
    ASSERT_TRUE(t) << t.error().Message();
    ASSERT_EQ(t->lights.size(), 3u);
    EXPECT_EQ(t->lights[0].name, "bulb");
    EXPECT_EQ(t->lights[1].name, "lamp");
}

// A file without emitters or point and spot lights (no_emitter.gltf: a triangle, a camera and a
// directional light, which sphocc does not render) can be dropped into a lit scene; a scene lit
// by nothing is refused with one error, the scene's.
TEST(SceneImport, AnUnlitFileJoinsALitScene) {
    SetLogLevel(LogLevel::Quiet);
    const std::string dark = R"({"import": "../../corpus/gltf/no_emitter.gltf"})";
    auto lit =
        Parse(V5("[" + dark + R"(, {"name": "lamp", "builtin": "quad", "emission": 1}])", kCamera));
    ASSERT_TRUE(lit) << lit.error().Message();
    EXPECT_EQ(lit->objects.size(), 2u);
    EXPECT_EQ(lit->objects[0].name, "tri");
    // Lit by a point light of the scene's own, and looking through the file's camera.
    auto bulb = Parse(V5("[" + dark + "]", R"(, "lights": [
        {"name": "bulb", "type": "point", "position": [0, 3, 0], "intensity": 1}])"));
    ASSERT_TRUE(bulb) << bulb.error().Message();
    EXPECT_EQ(bulb->camera.position, Vec3f(0.3f, 0.3f, 3));
    // Nothing lights the scene: the scene's error, which says what the imports lack.
    auto none = Parse(V5("[" + dark + "]", kCamera));
    ASSERT_FALSE(none);
    EXPECT_NE(none.error().Message().find(
                  "in.json: objects: no object emits light (give one an \"emission\"; the "
                  "imported files have no emissive material, and no point or spot light joins "
                  "the scene)"),
              std::string::npos)
        << none.error().Message();
    // A scene without imports keeps its message as it was.
    auto plain = Parse(V5(R"([{"builtin": "cube"}])", kCamera));
    ASSERT_FALSE(plain);
    EXPECT_NE(
        plain.error().Message().find("objects: no object emits light (give one an \"emission\")"),
        std::string::npos)
        << plain.error().Message();
}

// The glTF reader's note that it made a default view is given only when the scene looks through
// the import's camera: not under the scene's own camera, and once for two imports.
TEST(SceneImport, TheDefaultViewNoteOnlyForTheCameraUsed) {
    const LogLevel oldLevel = GetLogLevel();
    SetLogLevel(LogLevel::Info);
    std::vector<std::string> infos;
    SetLogSink([&](LogLevel level, const char* m) {
        if (level == LogLevel::Info) infos.push_back(m);
    });
    auto notes = [&](const std::string& text) {
        infos.clear();
        auto s = Parse(text);
        EXPECT_TRUE(s) << s.error().Message();
        return std::count_if(infos.begin(), infos.end(), [](const std::string& m) {
            return m.find("no perspective camera: a default view") != std::string::npos;
        });
    };
    EXPECT_EQ(notes(V5(R"([{"import": "no_camera.gltf"}])", kCamera)), 0);
    EXPECT_EQ(notes(V5(R"([{"import": "no_camera.gltf"}])")), 1);
    EXPECT_EQ(notes(V5(R"([{"import": "no_camera.gltf", "name": "a"},
                            {"import": "no_camera.gltf", "name": "b"}])")),
              1);
    // The note names the file, as for a glTF scene of its own.
    notes(V5(R"([{"import": "no_camera.gltf"}])"));
    ASSERT_FALSE(infos.empty());
    EXPECT_NE(infos[0].find("no_camera.gltf: no perspective camera"), std::string::npos)
        << infos[0];
    SetLogSink(nullptr);
    SetLogLevel(oldLevel);
}

TEST(SceneImport, DefaultsApplyToObjectsWithoutTheirOwn) {
    SetLogLevel(LogLevel::Quiet);
    auto s = Parse(V5(R"([
        {"name": "knot", "builtin": "torus_knot"},
        {"name": "own", "builtin": "cube", "occluder": "none", "spheres": 7},
        {"name": "floor", "builtin": "quad"},
        {"name": "lamp", "builtin": "cube", "emission": 1},
        {"import": "boxes.gltf", "name": "g", "overrides": {"red_box": {"spheres": 30},
                                                           "floor": {"occluder": "none"}}}])",
                      kCamera + R"(, "defaults": {"occluder": "spheres", "spheres": 50})"));
    ASSERT_TRUE(s) << s.error().Message();
    EXPECT_EQ(Named(*s, "knot").occluder, OccluderMode::Spheres);
    EXPECT_EQ(Named(*s, "knot").nSpheres, 50);
    EXPECT_EQ(Named(*s, "own").occluder, OccluderMode::None);
    EXPECT_EQ(Named(*s, "own").nSpheres, 7);
    // A default of spheres leaves flat objects and emitters exact: no volume to fill.
    EXPECT_EQ(Named(*s, "floor").occluder, OccluderMode::Exact);
    EXPECT_EQ(Named(*s, "lamp").occluder, OccluderMode::Exact);
    // Imported objects, named with the import's prefix; overrides win over the defaults.
    EXPECT_EQ(Named(*s, "g/red_box").occluder, OccluderMode::Spheres);
    EXPECT_EQ(Named(*s, "g/red_box").nSpheres, 30);
    EXPECT_EQ(Named(*s, "g/floor").occluder, OccluderMode::None);
    EXPECT_EQ(Named(*s, "g/floor").nSpheres, 50);
    EXPECT_EQ(Named(*s, "g/light").occluder, OccluderMode::Exact);

    // A default of exact or none applies to every object without its own, imported or not.
    auto e = Parse(V5(R"([{"name": "knot", "builtin": "torus_knot"}, {"import": "boxes.gltf"}])",
                      kCamera + R"(, "defaults": {"occluder": "none"})"));
    ASSERT_TRUE(e) << e.error().Message();
    for (const SceneObject& o : e->objects) EXPECT_EQ(o.occluder, OccluderMode::None) << o.name;
    for (const SceneObject& o : e->objects) EXPECT_FALSE(o.nSpheres) << o.name;
}

TEST(SceneImport, OverridesSetAlbedoSpheresFileAndMatrix) {
    SetLogLevel(LogLevel::Quiet);
    auto s = Parse(V5(R"([{"import": "boxes.gltf", "overrides": {"red_box": {
        "albedo": 0.25, "spheres_file": "boxes.json", "occluder": "exact",
        "matrix": [[2, 0, 0, 0], [0, 2, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]]}}}])"));
    ASSERT_TRUE(s) << s.error().Message();
    const SceneObject& box = Named(*s, "red_box");
    EXPECT_EQ(box.albedo, Vec3f(0.25f));
    EXPECT_EQ(box.occluder, OccluderMode::Exact);
    EXPECT_EQ(box.spheresFile, kGltf / "boxes.json");
    // On top of the node's translation (0, 0.5, 0): the unit cube twice as large, moved 1 up.
    ASSERT_TRUE(box.matrix);
    EXPECT_EQ(box.matrix->m[7], 1.0);
    const Bounds3f b = box.mesh.Bounds();
    EXPECT_EQ(b.lower, Vec3f(-1, 0, -1));
    EXPECT_EQ(b.upper, Vec3f(1, 2, 1));
    EXPECT_EQ(box.UniformScale(), 2.0);
}

TEST(SceneImport, BadImportsNameTheFieldOnOneLine) {
    SetLogLevel(LogLevel::Quiet);
    struct BadCase {
        const char* label;
        std::string text;
        std::string expect;
    };
    const std::string box = R"([{"import": "boxes.gltf", "overrides": {"red_box": )";
    const std::vector<BadCase> cases = {
        {"missing file", V5(R"([{"import": "nothing.glb"}])"),
         "objects[0].import: " + (kGltf / "nothing.glb").string() + ": no such file"},
        {"not glTF", V5(R"([{"import": "cube.obj"}])"),
         "objects[0].import: " + (kGltf / "cube.obj").string() +
             ": not a glTF file (expected .gltf or .glb"},
        {"glTF reader's error", V5(R"([{"import": "../../corpus/gltf/malformed.gltf"}])"),
         "objects[0].import: " + (kGltf / "../../corpus/gltf/malformed.gltf").string() +
             ":1:201: malformed JSON"},
        {"unknown object", V5(R"([{"import": "boxes.gltf", "overrides": {"tabel": {}}}])"),
         "objects[0].overrides.tabel: no object of that name in " +
             (kGltf / "boxes.gltf").string() +
             " (its objects: floor, "
             "red_box, light)"},
        {"import not a string", V5(R"([{"import": 3}])"),
         "objects[0].import: expected a string, got an integer"},
        {"overrides not an object", V5(R"([{"import": "boxes.gltf", "overrides": []}])"),
         "objects[0].overrides: expected an object, got an array"},
        {"override not an object", V5(box + "3}}]"),
         "objects[0].overrides.red_box: expected an object, got an integer"},
        {"override spheres a string", V5(box + R"({"spheres": "many"}}}])"),
         "objects[0].overrides.red_box.spheres: expected an integer, got a string"},
        {"override occluder unknown", V5(box + R"({"occluder": "rays"}}}])"),
         "objects[0].overrides.red_box.occluder: \"rays\" is not one of: exact, spheres, none"},
        {"override unknown key", V5(box + R"({"emission": 1}}}])"),
         "objects[0].overrides.red_box.emission: unknown key"},
        {"override transform", V5(box + R"({"transform": {}}}}])"),
         "objects[0].overrides.red_box.transform: unknown key"},
        {"override albedo out of range", V5(box + R"({"albedo": 2}}}])"),
         "objects[0].overrides.red_box.albedo: 2 is outside the allowed range [0, 1]"},
        {"override matrix mirrors",
         V5(box + R"({"matrix": [[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}}}])"),
         "objects[0].overrides.red_box.matrix: mirrors"},
        {"override spheres_file missing", V5(box + R"({"spheres_file": "no.json"}}}])"),
         "objects[0].overrides.red_box.spheres_file: " + (kGltf / "no.json").string() +
             ": no such file"},
        {"lights not a boolean", V5(R"([{"import": "boxes.gltf", "lights": 1}])"),
         "objects[0].lights: expected true or false, got an integer"},
        {"mesh beside import", V5(R"([{"import": "boxes.gltf", "mesh": "cube.obj"}])"),
         "objects[0].mesh: unknown key (expected one of: import, name, overrides, lights)"},
        {"name used twice", V5(R"([{"import": "boxes.gltf"}, {"import": "boxes.gltf"}])"),
         "objects[1]: \"floor\", an object of " + (kGltf / "boxes.gltf").string() +
             ", is already used by objects[0]"},
        {"name of a later object", V5(R"([{"import": "boxes.gltf"}, {"name": "light",
             "builtin": "quad"}])"),
         "objects[1].name: \"light\" is already used by objects[0]"},
        {"version 4", R"({"version": 4, "objects": [{"import": "boxes.gltf"}]})",
         "objects[0].import: needs \"version\": 5 (import is a version 5 feature)"},
        {"no version", R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]},
             "objects": [{"import": "boxes.gltf"}]})",
         "objects[0].import: needs \"version\": 5"},
        {"defaults in version 4",
         R"({"version": 4, "defaults": {}, "camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]},
             "objects": [{"builtin": "quad", "emission": 1}]})",
         "defaults: needs \"version\": 5 (defaults are a version 5 feature)"},
        {"defaults unknown key",
         V5(R"([{"import": "boxes.gltf"}])", R"(, "defaults": {"albedo": 1})"),
         "defaults.albedo: unknown key (expected one of: occluder, spheres)"},
        {"defaults spheres zero",
         V5(R"([{"import": "boxes.gltf"}])", R"(, "defaults": {"spheres": 0})"),
         "defaults.spheres: 0 is below the minimum of 1"},
        {"defaults not an object", V5(R"([{"import": "boxes.gltf"}])", R"(, "defaults": 1)"),
         "defaults: expected an object, got an integer"},
        {"no camera and no import", R"({"version": 5, "objects": [{"builtin": "quad",
             "emission": 1}]})",
         "camera: missing (every scene needs a camera)"},
    };
    for (const BadCase& c : cases) {
        SCOPED_TRACE(c.label);
        auto r = Parse(c.text);
        ASSERT_FALSE(r) << c.label;
        const std::string m = r.error().Message();
        EXPECT_EQ(m.rfind((kGltf / "in.json").string() + ": ", 0), 0u) << m;
        EXPECT_NE(m.find(c.expect), std::string::npos) << "got: " << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
}

}  // namespace
}  // namespace sphocc
