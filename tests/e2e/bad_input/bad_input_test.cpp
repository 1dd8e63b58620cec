// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The bad-input corpus (tests/corpus/) run through the sphocc CLI, one test per case: bad input
// exits 1 and bad usage 2 with a single stderr line naming the file, flag or field; nothing is
// left in the output folder; no signal; at most kTimeoutS seconds. A few degenerate-but-valid
// inputs must succeed instead. A case whose subcommand is not in this build fails (is skipped
// with -DSPHOCC_ALLOW_TEST_SKIPS=ON: tests/skip_or_fail.h).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>
#include <vector>

#include <sphocc/image/image_io.h>

#include "../../skip_or_fail.h"
#include "../cli_runner.h"

namespace sphocc::test {
namespace {
namespace fs = std::filesystem;

constexpr double kTimeoutS = 20;
const fs::path kCorpus = fs::path(SPHOCC_SOURCE_DIR) / "tests" / "corpus";
const fs::path kData = fs::path(SPHOCC_SOURCE_DIR) / "data";
const fs::path kWork = fs::path(SPHOCC_BINARY_DIR) / "test-work" / "bad_input";
const fs::path kInputs = kWork / "inputs-3";  // inputs generated at test time (-3: the set grew)

enum class Expect {
    Fail,     // exit 1, one line naming the input
    Usage,    // exit 2, one line naming the flag
    Succeed,  // exit 0, the listed outputs exist and are sane
    Either,   // degenerate input: succeed with sane output or fail cleanly
};

struct Case {
    std::string name;
    std::vector<std::string> args;  // {corpus}, {data}, {in}, {out} are substituted
    Expect expect;
    std::vector<std::string> mention;  // substrings stderr must contain when the run fails
    std::vector<std::string> outputs;  // files under {out} a success must leave
};

// Shorthands for the commands the cases use.
std::vector<std::string> Spheres(const std::string& mesh) {
    return {"spheres", mesh, "-n", "8", "--samples", "2000", "-o", "{out}/s.json"};
}
std::vector<std::string> Render(const std::string& scene) {
    return {"render", scene, "-o", "{out}/img.png", "--threads", "2"};
}
std::vector<std::string> Gssa(const std::string& spheres) {
    return {"gssa", "{data}/meshes/rock.obj", spheres, "--lines", "2000"};
}
std::vector<std::string> Compare(const std::string& a, const std::string& b) {
    return {"compare", a, b, "--diff", "{out}/diff.png"};
}

Case MeshFail(const std::string& file, std::vector<std::string> mention = {}) {
    mention.insert(mention.begin(), file);
    return {"mesh_" + file, Spheres("{corpus}/mesh/" + file), Expect::Fail, mention, {}};
}
Case SceneFail(const std::string& file, std::vector<std::string> mention = {}) {
    mention.insert(mention.begin(), file);
    return {"scene_" + file, Render("{corpus}/scene/" + file), Expect::Fail, mention, {}};
}
Case GltfFail(const std::string& file, std::vector<std::string> mention = {}) {
    mention.insert(mention.begin(), file);
    return {"gltf_" + file, Render("{corpus}/gltf/" + file), Expect::Fail, mention, {}};
}
Case SpheresFail(const std::string& file, std::vector<std::string> mention = {}) {
    mention.insert(mention.begin(), file);
    return {"spheres_" + file, Gssa("{corpus}/spheres/" + file), Expect::Fail, mention, {}};
}
Case ImageFail(const std::string& a, const std::string& b, const std::string& named,
               std::vector<std::string> mention = {}) {
    mention.insert(mention.begin(), fs::path(named).filename().string());
    return {
        "image_" + fs::path(named).filename().string(), Compare(a, b), Expect::Fail, mention, {}};
}

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::string CaseName(const std::string& s) {
    std::string n;
    for (char c : s) n += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    return n;
}

std::vector<Case> Cases() {
    const std::string good = "{corpus}/image/good_8x8.png";
    std::vector<Case> c = {
        // Meshes, through `sphocc spheres` (assimp import + ValidateMesh). ----------------------
        MeshFail("empty.off", {"empty"}),
        MeshFail("truncated.off"),
        MeshFail("wrong_magic.off"),
        MeshFail("counts_too_many_faces.off"),
        MeshFail("counts_too_few_vertices.off"),
        MeshFail("index_out_of_range.off"),
        MeshFail("index_out_of_range.obj"),
        MeshFail("negative_index.obj"),
        MeshFail("nan_coord.off"),
        MeshFail("inf_coord.obj"),
        MeshFail("coord_1e38.off", {"1e12"}),
        MeshFail("polygon_1_vertex.off"),
        MeshFail("polygon_2_vertices.off"),
        MeshFail("zero_area.off", {"non-zero area"}),
        MeshFail("collinear.obj", {"non-zero area"}),
        MeshFail("only_vertices.obj"),
        MeshFail("garbage.off"),
        MeshFail("garbage.stl"),
        MeshFail("truncated_binary.stl", {"declares 1000 triangles"}),
        MeshFail("nan_ascii.stl"),
        MeshFail("counts_mismatch.ply"),
        MeshFail("index_out_of_range.ply"),
        MeshFail("wrong_magic.ply", {"start with a line"}),
        MeshFail("binary_ply_truncated.ply"),
        MeshFail("unknown_format.xyz"),
        MeshFail("header_claims_60M_faces.off"),
        // Regression cases found by fuzz/fuzz_mesh, named after what broke.
        MeshFail("ply_no_end_header.ply", {"end_header"}),
        MeshFail("ply_malformed_vertex_count.ply", {"malformed count"}),
        MeshFail("binary_ply_garbled_property.ply", {"unknown keyword"}),
        MeshFail("binary_ply_index_out_of_range.ply", {"vertex index"}),
        MeshFail("off_nul_byte.off", {"NUL byte"}),
        MeshFail("off_face_no_vertices.off", {"no vertices"}),
        MeshFail("ply_garbled_format.ply", {"format must be"}),
        MeshFail("binary_ply_empty_faces.ply", {"face 0 has no vertices"}),
        MeshFail("ply_garbled_magic.ply", {"start with a line"}),
        MeshFail("off_no_keyword.off", {"not an OFF header keyword"}),
        MeshFail("ascii_stl_nul_byte.stl", {"NUL byte"}),
        {"mesh_missing_file",
         Spheres("{corpus}/mesh/no_such_mesh.off"),
         Expect::Fail,
         {"no_such_mesh.off", "no such file"},
         {}},
        {"mesh_is_a_directory", Spheres("{corpus}/mesh"), Expect::Fail, {"mesh", "directory"}, {}},
        {"mesh_million_copies_of_one_point",
         Spheres("{in}/million_copies.off"),
         Expect::Fail,
         {"million_copies.off"},
         {}},
        // Work bounds (too big to commit; made at test time): one OBJ face of 100,000 vertices
        // kept assimp's triangulation busy for minutes, 200,000 `o` lines its OBJ reader.
        {"mesh_obj_huge_polygon",
         Spheres("{in}/obj_huge_polygon.obj"),
         Expect::Fail,
         {"obj_huge_polygon.obj", "line 100002: face has 100000 vertices", "limit"},
         {}},
        {"mesh_off_huge_polygon",
         Spheres("{in}/off_huge_polygon.off"),
         Expect::Fail,
         {"off_huge_polygon.off", "OFF face 0 has 100000 vertices", "limit"},
         {}},
        {"mesh_ply_many_large_polygons",
         Spheres("{in}/ply_many_large_polygons.ply"),
         Expect::Fail,
         {"ply_many_large_polygons.ply", "PLY face 65", "vertices in all"},
         {}},
        {"mesh_obj_many_objects",
         Spheres("{in}/obj_many_objects.obj"),
         Expect::Fail,
         {"obj_many_objects.obj", "line 20005: more than 10000 o, g and usemtl statements"},
         {}},
        {"mesh_obj_many_groups",
         Spheres("{in}/obj_many_groups.obj"),
         Expect::Fail,
         {"obj_many_groups.obj", "more than 10000 o, g and usemtl statements"},
         {}},
        {"mesh_polygon_100_vertices",
         Spheres("{corpus}/mesh/polygon_100_vertices.off"),
         Expect::Succeed,
         {},
         {"s.json"}},
        {"mesh_duplicate_triangles",
         Spheres("{corpus}/mesh/duplicate_triangles.off"),
         Expect::Succeed,
         {},
         {"s.json"}},
        {"mesh_one_triangle",
         Spheres("{corpus}/mesh/one_triangle.off"),
         Expect::Either,
         {"one_triangle"},
         {"s.json"}},
        {"mesh_coplanar_grid",
         Spheres("{corpus}/mesh/coplanar_grid.off"),
         Expect::Either,
         {"coplanar_grid"},
         {"s.json"}},

        // Scenes, through `sphocc render`. -----------------------------------------------------
        SceneFail("empty.json"),
        SceneFail("truncated.json"),
        SceneFail("not_an_object.json"),
        SceneFail("width_string.json", {"camera.width"}),
        SceneFail("width_zero.json", {"camera.width"}),
        SceneFail("unknown_key.json", {"camra"}),
        SceneFail("key_with_newline.json", {"camera.\\neight: unknown key"}),
        SceneFail("deeply_nested.json", {"32"}),
        SceneFail("photons_1e9.json", {"render.photons"}),
        SceneFail("spp_negative.json", {"render.spp"}),
        SceneFail("light_samples_over_limit.json", {"render.light_samples"}),
        SceneFail("bounces_over_limit.json", {"render.max_bounces"}),
        SceneFail("image_over_limit.json"),
        SceneFail("image_side_over_limit.json", {"camera.width"}),
        SceneFail("missing_mesh_file.json", {"no_such_mesh.obj"}),
        SceneFail("bad_mesh_nan.json", {"objects[2]"}),
        SceneFail(
            "mtl_texture_missing.json",
            {"objects[2].mesh", "mtl_texture_missing.mtl:3: map_Kd", "none.png", "no such file"}),
        SceneFail("mtl_texture_corrupt.json",
                  {"objects[2].mesh", "mtl_texture_corrupt.mtl:3: map_Kd", "cannot read PNG"}),
        SceneFail("mtl_texture_huge.json", {"objects[2].mesh", "huge.png", "8193 x 1 texels"}),
        SceneFail("mtl_nan_uv.json", {"objects[2].mesh", "mtl_nan_uv.obj", "vt: nan"}),
        SceneFail("mtl_kd_out_of_range.json", {"mtl_kd_out_of_range.mtl:2: Kd 1.5"}),
        SceneFail("ply_colour_out_of_range.json",
                  {"ply_colour_out_of_range.ply", "vertex colour 2.5"}),
        SceneFail("nan_literal.json"),
        SceneFail("number_overflow.json"),
        SceneFail("coordinate_over_limit.json", {"camera.position"}),
        SceneFail("wrong_format.json", {"format"}),
        SceneFail("future_version.json", {"version"}),
        SceneFail("no_objects.json", {"objects"}),
        SceneFail("objects_not_array.json", {"objects"}),
        SceneFail("unknown_builtin.json", {"teapot"}),
        SceneFail("builtin_over_limit.json", {"limit"}),
        // Geometry counted before it is built (scene/limits.h): one shape, the scene's total (six
        // cubes of 9.7 M, refused at the sixth before the first is built), and a mesh file by its
        // header against what the built-in shapes leave.
        SceneFail("cube_subdivisions_over_limit.json",
                  {"objects[2].params.subdivisions: 1000 gives 12,000,000 triangles, over the "
                   "limit of 10,000,000"}),
        SceneFail("triangles_over_scene_limit.json",
                  {"objects[7].params.subdivisions",
                   "would bring the scene to 58,320,004, over its limit of 50,000,000"}),
        SceneFail(
            "mesh_over_triangles_left.json",
            {"objects[0].mesh", "header_claims_60M_faces.off",
             "at least 60,000,000 triangles, over the limit of 40,279,996", "after the 9,720,004"}),
        SceneFail("duplicate_name.json", {"floor"}),
        // Point and spot lights (version 4).
        SceneFail("lights_need_version_4.json", {"lights: needs \"version\": 4"}),
        SceneFail("light_unknown_type.json", {"lights[0].type", "sun"}),
        SceneFail("light_spot_no_direction.json", {"lights[0].direction: missing"}),
        SceneFail("light_spot_cones_reversed.json", {"lights[0].inner_cone_deg"}),
        SceneFail("light_negative_intensity.json", {"lights[0].intensity[1]"}),
        SceneFail("light_direction_on_point.json",
                  {"lights[0].direction: is only for spot lights"}),
        // glTF imports and defaults (version 5).
        SceneFail("import_missing_file.json",
                  {"objects[2].import", "no_such_scene.glb: no such file"}),
        SceneFail("import_not_gltf.json",
                  {"objects[2].import", "polygon_100_vertices.off: not a glTF file"}),
        SceneFail("import_malformed_gltf.json",
                  {"objects[2].import", "malformed.gltf:1:201: malformed JSON"}),
        SceneFail("import_unknown_object.json",
                  {"objects[2].overrides.triangle: no object of that name", "(its objects: tri)"}),
        SceneFail("import_override_wrong_type.json",
                  {"objects[2].overrides.tri.spheres: expected an integer"}),
        SceneFail("import_needs_version_5.json", {"objects[2].import: needs \"version\": 5"}),
        SceneFail("defaults_need_version_5.json", {"defaults: needs \"version\": 5"}),
        SceneFail("defaults_wrong_type.json", {"defaults.occluder: expected a string"}),
        {"scene_import_good",
         Render("{corpus}/scene/import_good.json"),
         Expect::Succeed,
         {},
         {"img.png"}},
        SceneFail("garbage.json"),
        SceneFail("spheres_file_missing.json", {"no_such_spheres.json"}),
        {"scene_spheres_file_bad",
         {"render", "{corpus}/scene/spheres_file_bad.json", "-o", "{out}/img.png", "--visibility",
          "spheres"},
         Expect::Fail,
         {"negative_radius.json", "radius"},
         {}},
        {"scene_memory_estimate_over_limit",
         {"render", "{corpus}/scene/memory_estimate_over_limit.json", "-o", "{out}/img.png",
          "--threads", "64"},
         Expect::Fail,
         {"memory_estimate_over_limit.json", "GiB"},
         {}},
        {"scene_missing_file",
         Render("{corpus}/scene/no_such_scene.json"),
         Expect::Fail,
         {"no_such_scene.json", "no such file"},
         {}},
        {"scene_over_file_size_limit",
         Render("{in}/huge_scene.json"),
         Expect::Fail,
         {"huge_scene.json", "limit"},
         {}},
        {"scene_over_object_limit",
         Render("{in}/many_objects.json"),
         Expect::Fail,
         {"many_objects.json", "objects"},
         {}},
        {"scene_one_triangle_mesh",
         Render("{corpus}/scene/one_triangle_mesh.json"),
         Expect::Succeed,
         {},
         {"img.png"}},
        {"scene_duplicate_triangles_mesh",
         Render("{corpus}/scene/duplicate_triangles_mesh.json"),
         Expect::Succeed,
         {},
         {"img.png"}},

        // glTF scenes (docs/gltf.md), through `sphocc render`. ----------------------------------
        GltfFail("malformed.gltf", {"malformed.gltf:1:201", "malformed JSON"}),
        GltfFail("nan_literal.gltf", {"malformed JSON"}),
        GltfFail("inf_translation.gltf", {"number overflow"}),
        GltfFail("matrix_overflow.gltf", {"nodes[0]", "world transform"}),
        GltfFail("zero_yfov.gltf", {"cameras[0].perspective.yfov"}),
        GltfFail("camera_scale_zero.gltf", {"camera \"main\"", "singular"}),
        GltfFail("node_cycle.gltf", {"nodes[0]", "cycle"}),
        GltfFail("mesh_index_out_of_range.gltf", {"nodes[0].mesh", "index 5"}),
        GltfFail("no_emitter.gltf", {"no object emits light", "1 directional"}),
        GltfFail("light_index_out_of_range.gltf",
                 {"nodes[2].extensions.KHR_lights_punctual.light", "index 4"}),
        GltfFail("light_spot_cones_reversed.gltf",
                 {"extensions.KHR_lights_punctual.lights[0].spot.innerConeAngle"}),
        GltfFail("light_negative_intensity.gltf",
                 {"extensions.KHR_lights_punctual.lights[0].intensity"}),
        GltfFail("light_unknown_type.gltf", {"extensions.KHR_lights_punctual.lights[0].type"}),
        GltfFail("version_1.gltf", {"asset.version"}),
        GltfFail("missing_buffer.gltf", {"buffers[0].uri", "missing.bin"}),
        GltfFail("accessor_past_buffer.gltf", {"out of range"}),
        GltfFail("length_mismatch.glb", {"length of 999 bytes"}),
        GltfFail("no_such_scene.glb", {"no such file"}),
        GltfFail("texture_missing_file.gltf", {"images[0].uri", "missing.png", "no such file"}),
        GltfFail("texture_corrupt_png.gltf", {"images[0]", "cannot read PNG"}),
        GltfFail("texture_over_limit.gltf", {"images[0]", "8193 x 1 texels", "8192"}),
        GltfFail("texture_texcoord_out_of_range.gltf",
                 {"meshes[0].primitives[0].attributes", "TEXCOORD_1", "baseColorTexture.texCoord"}),
        GltfFail("texture_index_out_of_range.gltf", {"baseColorTexture.index", "index 3"}),
        GltfFail("texture_nan_uv.gltf", {"TEXCOORD_0", "vertex 1", "not finite"}),
        GltfFail("texture_bad_wrap.gltf", {"samplers[0].wrapS"}),
        GltfFail("colour_byte_component.gltf",
                 {"meshes[0].primitives[0].attributes.COLOR_0", "componentType 5120"}),
        GltfFail("colour_not_normalized.gltf", {"COLOR_0", "5121 not normalized"}),
        GltfFail("colour_index_out_of_range.gltf", {"COLOR_0", "index 7"}),
        GltfFail("colour_nan.gltf", {"COLOR_0", "vertex 1", "not finite"}),
        GltfFail("texture_transform_offset_over_limit.gltf",
                 {"KHR_texture_transform.offset[0]", "1e+10"}),
        GltfFail("texture_transform_rotation_string.gltf",
                 {"KHR_texture_transform.rotation", "expected a finite number"}),
        GltfFail("extension_required_unsupported.gltf",
                 {"extensionsRequired[0]", "KHR_draco_mesh_compression", "not supported"}),
        {"gltf_good_textured",
         Render("{corpus}/gltf/good_textured.gltf"),
         Expect::Succeed,
         {},
         {"img.png"}},
        {"gltf_good_coloured",
         Render("{corpus}/gltf/good_coloured.gltf"),
         Expect::Succeed,
         {},
         {"img.png"}},
        {"gltf_good_texture_transform",
         Render("{corpus}/gltf/good_texture_transform.gltf"),
         Expect::Succeed,
         {},
         {"img.png"}},
        {"gltf_good_emissive_texture",
         Render("{corpus}/gltf/good_emissive_texture.gltf"),
         Expect::Succeed,
         {},
         {"img.png"}},
        {"gltf_unknown_camera",
         {"render", "{corpus}/gltf/good_triangle.gltf", "-o", "{out}/img.png", "--camera", "nope"},
         Expect::Fail,
         {"good_triangle.gltf", "--camera \"nope\"", "cameras: main"},
         {}},
        {"gltf_camera_on_a_json_scene",
         {"render", "{corpus}/scene/good_small.json", "-o", "{out}/img.png", "--camera", "main"},
         Expect::Usage,
         {"--camera"},
         {}},
        {"gltf_good_triangle",
         Render("{corpus}/gltf/good_triangle.gltf"),
         Expect::Succeed,
         {},
         {"img.png"}},
        {"gltf_good_triangle_glb",
         Render("{corpus}/gltf/good_triangle.glb"),
         Expect::Succeed,
         {},
         {"img.png"}},

        // Sphere files, through `sphocc gssa MESH SPHERES`. -------------------------------------
        SpheresFail("empty.json"),
        SpheresFail("malformed.json"),
        SpheresFail("negative_radius.json", {"spheres\"[1]", "radius"}),
        SpheresFail("zero_radius.json", {"radius"}),
        SpheresFail("nan_radius.json"),
        SpheresFail("radius_overflows_float.json", {"spheres\"[0]"}),
        SpheresFail("radius_string.json", {"spheres\"[0]"}),
        SpheresFail("three_numbers.json", {"spheres\"[0]"}),
        SpheresFail("wrong_version.json", {"version"}),
        SpheresFail("wrong_format.json", {"format"}),
        SpheresFail("no_spheres.json", {"spheres"}),
        SpheresFail("duplicate_key.json", {"field \"spheres\": duplicate key"}),
        SpheresFail("duplicate_nested_key.json", {"field \"parameters.seed\": duplicate key"}),
        SpheresFail("garbage.json"),
        // Regression case found by fuzz/fuzz_spheres.
        SpheresFail("number_overflow.json", {"number overflow"}),
        {"spheres_good", Gssa("{corpus}/spheres/good.json"), Expect::Succeed, {}, {}},
        // spheretree .sph trees, through the same reader.
        SpheresFail("empty.sph", {"empty file"}),
        SpheresFail("bad_header.sph", {"bad_header.sph:1:", "levels degree"}),
        SpheresFail("truncated.sph", {"ends after 5 of the 7 nodes"}),
        SpheresFail("extra_line.sph", {"extra_line.sph:9:", "after the last"}),
        SpheresFail("nan_radius.sph", {"nan_radius.sph:3:", "field 4 (r)"}),
        SpheresFail("three_numbers.sph", {"three_numbers.sph:3:", "got 3 fields"}),
        SpheresFail("too_many_nodes.sph", {"the limit"}),
        SpheresFail("all_unused.sph", {"no sphere with r > 0"}),
        SpheresFail("garbage.sph"),
        {"spheres_good_sph", Gssa("{corpus}/spheres/good.sph"), Expect::Succeed, {}, {}},
        {"spheres_flat_sph", Gssa("{corpus}/spheres/flat.sph"), Expect::Succeed, {}, {}},
        // `view` draws at most 10,416 spheres (960 triangles each, render/preview.h).
        {"view_too_many_spheres",
         {"view", "{in}/spheres_10417.json", "-o", "{out}/v.png"},
         Expect::Fail,
         {"spheres_10417.json: 10,417 spheres would be drawn as 10,000,320 triangles, over the "
          "limit of 10,000,000"},
         {}},
        {"spheres_missing_file",
         Gssa("{corpus}/spheres/no_such.json"),
         Expect::Fail,
         {"no_such.json", "no such file"},
         {}},

        // Images, through `sphocc compare A B --diff OUT`. --------------------------------------
        ImageFail(good, "{corpus}/image/truncated.png", "truncated.png"),
        ImageFail("{corpus}/image/empty.png", good, "empty.png"),
        ImageFail(good, "{corpus}/image/garbage.png", "garbage.png"),
        ImageFail(good, "{corpus}/image/wrong_magic.png", "wrong_magic.png"),
        ImageFail(good, "{corpus}/image/huge_header.png", "huge_header.png"),
        ImageFail(good, "{corpus}/image/bad_crc.png", "bad_crc.png"),
        ImageFail(good, "{corpus}/image/garbage.exr", "garbage.exr"),
        ImageFail(good, "{in}/truncated.exr", "truncated.exr"),
        ImageFail("{in}/empty.exr", good, "empty.exr"),
        ImageFail(good, "{corpus}/image/no_such.png", "no_such.png", {"no such file"}),
        {"image_size_mismatch",
         Compare(good, "{corpus}/image/good_9x8.png"),
         Expect::Fail,
         {"good_9x8.png", "9"},
         {}},
        {"image_size_mismatch_exr",
         Compare(good, "{in}/good_8x9.exr"),
         Expect::Fail,
         {"good_8x9.exr"},
         {}},
        {"image_compare_good",
         Compare(good, "{corpus}/image/good_8x8_b.png"),
         Expect::Succeed,
         {},
         {"diff.png"}},
        {"image_diff_unwritable",
         {"compare", good, "{corpus}/image/good_8x8_b.png", "--diff", "/nonexistent/dir/d.png"},
         Expect::Fail,
         {"/nonexistent/dir/d.png"},
         {}},

        // Command-line arguments. ----------------------------------------------------------------
        {"cli_no_command", {}, Expect::Usage, {}, {}},
        {"cli_unknown_command", {"frobnicate"}, Expect::Usage, {"frobnicate"}, {}},
        {"cli_unknown_flag",
         {"render", "{corpus}/scene/good_small.json", "-o", "{out}/i.png", "--frobnicate"},
         Expect::Usage,
         {"--frobnicate"},
         {}},
        {"cli_spheres_n_negative",
         {"spheres", "{data}/meshes/rock.obj", "-n", "-5", "-o", "{out}/s.json"},
         Expect::Usage,
         {"-n"},
         {}},
        {"cli_spheres_n_zero",
         {"spheres", "{data}/meshes/rock.obj", "-n", "0", "-o", "{out}/s.json"},
         Expect::Usage,
         {"-n"},
         {}},
        {"cli_spheres_n_not_a_number",
         {"spheres", "{data}/meshes/rock.obj", "-n", "many", "-o", "{out}/s.json"},
         Expect::Usage,
         {"-n"},
         {}},
        {"cli_spheres_n_overflow",
         {"spheres", "{data}/meshes/rock.obj", "-n", "99999999999999", "-o", "{out}/s.json"},
         Expect::Usage,
         {"-n"},
         {}},
        {"cli_spheres_no_output",
         {"spheres", "{data}/meshes/rock.obj", "-n", "8"},
         Expect::Usage,
         {"-o"},
         {}},
        {"cli_render_width_negative",
         {"render", "{corpus}/scene/good_small.json", "-o", "{out}/i.png", "--width", "-1"},
         Expect::Usage,
         {"--width"},
         {}},
        {"cli_render_threads_negative",
         {"render", "{corpus}/scene/good_small.json", "-o", "{out}/i.png", "--threads", "-3"},
         Expect::Usage,
         {"--threads"},
         {}},
        {"cli_render_spp_zero",
         {"render", "{corpus}/scene/good_small.json", "-o", "{out}/i.png", "--spp", "0"},
         Expect::Usage,
         {"--spp"},
         {}},
        {"cli_render_photons_over_limit",
         {"render", "{corpus}/scene/good_small.json", "-o", "{out}/i.png", "--photons",
          "1000000000"},
         Expect::Usage,
         {"--photons"},
         {}},
        {"cli_render_unwritable_output",
         {"render", "{corpus}/scene/good_small.json", "-o", "/nonexistent/dir/out.png"},
         Expect::Fail,
         {"/nonexistent/dir/out.png"},
         {}},
        {"cli_render_output_is_directory",
         {"render", "{corpus}/scene/good_small.json", "-o", "{out}"},
         Expect::Usage,
         {"-o"},
         {}},
        {"cli_render_output_bad_extension",
         {"render", "{corpus}/scene/good_small.json", "-o", "{out}/img.txt"},
         Expect::Usage,
         {"img.txt"},
         {}},
        {"cli_render_stats_unwritable",
         {"render", "{corpus}/scene/good_small.json", "-o", "{out}/i.png", "--stats",
          "/nonexistent/dir/stats.json"},
         Expect::Fail,
         {"/nonexistent/dir/stats.json"},
         {}},
        {"cli_spheres_unwritable_output",
         {"spheres", "{data}/meshes/rock.obj", "-n", "8", "-o", "/nonexistent/dir/s.json"},
         Expect::Fail,
         {"/nonexistent/dir/s.json"},
         {}},
        {"cli_demo_unwritable_dir",
         {"demo", "--out", "/dev/null/dir"},
         Expect::Fail,
         {"/dev/null/dir"},
         {}},
        {"cli_render_good",
         Render("{corpus}/scene/good_small.json"),
         Expect::Succeed,
         {},
         {"img.png"}},
    };
    return c;
}

// Inputs too big to commit, or binary files only the image module writes, made once.
// ctest runs every case in its own process, possibly two at once: the inputs are made once into
// a private folder that is then renamed into place (a lost race just discards its copy).
void MakeGeneratedInputs() {
    static bool done = false;
    if (done || fs::exists(kInputs / "complete")) return;
    done = true;
    const fs::path tmp = kInputs.string() + ".tmp-" + std::to_string(getpid());
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    {
        // A million copies of one point, with triangles that use them.
        std::ofstream f(tmp / "million_copies.off");
        const int n = 1'000'000;
        f << "OFF\n" << n << " " << n / 3 << " 0\n";
        for (int i = 0; i < n; ++i) f << "0.25 0.5 0.75\n";
        for (int i = 0; i + 2 < n; i += 3) f << "3 " << i << " " << i + 1 << " " << i + 2 << "\n";
    }
    {
        // One polygon of 100,000 vertices on a circle (and a triangle that makes it a cone),
        // as OBJ and as OFF.
        const int n = 100'000;
        std::ofstream obj(tmp / "obj_huge_polygon.obj"), off(tmp / "off_huge_polygon.off");
        off << "OFF\n" << n + 1 << " 2 0\n";
        for (int i = 0; i < n; ++i) {
            const double a = 2 * 3.141592653589793 * i / n;
            obj << "v " << std::cos(a) << " " << std::sin(a) << " 0\n";
            off << std::cos(a) << " " << std::sin(a) << " 0\n";
        }
        obj << "v 0 0 1\nf";
        off << "0 0 1\n" << n;
        for (int i = 0; i < n; ++i) obj << " " << i + 1, off << " " << i;
        obj << "\nf 1 2 " << n + 1 << "\n";
        off << "\n3 0 1 " << n << "\n";
    }
    {
        // 70 faces of 1000 vertices each (under the one-polygon limit, over the total).
        const int faces = 70, k = 1000;
        std::ofstream f(tmp / "ply_many_large_polygons.ply");
        f << "ply\nformat ascii 1.0\nelement vertex " << k << "\nproperty float x\nproperty "
          << "float y\nproperty float z\nelement face " << faces
          << "\nproperty list uint int vertex_indices\nend_header\n";
        for (int i = 0; i < k; ++i) {
            const double a = 2 * 3.141592653589793 * i / k;
            f << std::cos(a) << " " << std::sin(a) << " 0\n";
        }
        for (int j = 0; j < faces; ++j) {
            f << k;
            for (int i = 0; i < k; ++i) f << " " << i;
            f << "\n";
        }
    }
    for (const char* statement : {"o", "g"}) {
        // 200,000 objects (groups) of one triangle each.
        std::ofstream f(
            tmp / (std::string("obj_many_") + (*statement == 'o' ? "objects" : "groups") + ".obj"));
        f << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
        for (int i = 0; i < 200'000; ++i) f << statement << " part" << i << "\nf 1 2 3\n";
    }
    {
        // Over the 16 MiB scene-file limit (valid JSON otherwise).
        std::ofstream f(tmp / "huge_scene.json");
        f << R"({"description": ")" << std::string(17 << 20, 'x') << R"("})";
    }
    {
        // 10001 objects, one more than the limit.
        std::ofstream f(tmp / "many_objects.json");
        f << R"({"camera": {"position": [0, 1, 4], "look_at": [0, 0, 0]}, "objects": [)";
        for (int i = 0; i < 10001; ++i) {
            f << (i ? ", " : "") << R"({"builtin": "quad", "emission": 1})";
        }
        f << "]}";
    }
    {
        // One sphere more than `view` draws.
        std::ofstream f(tmp / "spheres_10417.json");
        f << R"({"format": "sphocc-spheres", "version": 1, "mesh": "m", "spheres": [)";
        for (int i = 0; i < 10417; ++i) {
            f << (i ? ", " : "") << "[" << i % 100 << ", " << i / 100 << ", 0, 0.4]";
        }
        f << "]}";
    }
    Image img(8, 8), tall(8, 9);
    for (float& v : img.rgb) v = 0.5f;
    ASSERT_TRUE(WriteExr(tmp / "good_8x8.exr", img));
    ASSERT_TRUE(WriteExr(tmp / "good_8x9.exr", tall));
    std::string exr = SlurpFile(tmp / "good_8x8.exr");
    std::ofstream(tmp / "truncated.exr", std::ios::binary) << exr.substr(0, exr.size() / 2);
    std::ofstream(tmp / "empty.exr", std::ios::binary);
    std::ofstream(tmp / "complete") << "1\n";
    std::error_code ec;
    fs::rename(tmp, kInputs, ec);
    if (ec) fs::remove_all(tmp);
}

std::string Substitute(std::string s, const fs::path& out) {
    auto replace = [&](const std::string& key, const std::string& value) {
        for (size_t p; (p = s.find(key)) != std::string::npos;) s.replace(p, key.size(), value);
    };
    replace("{corpus}", kCorpus.string());
    replace("{data}", kData.string());
    replace("{in}", kInputs.string());
    replace("{out}", out.string());
    return s;
}

// One error line, the last (cli_runner.h IsOneErrorLine).
void ExpectOneErrorLine(const std::string& err) {
    EXPECT_TRUE(IsOneErrorLine(err)) << "not one error line at the end:\n" << err;
}

// A success left sane outputs: images are readable with finite, non-negative pixels; JSON parses.
void ExpectSaneOutputs(const Case& c, const fs::path& out) {
    for (const std::string& name : c.outputs) {
        fs::path p = out / name;
        ASSERT_TRUE(fs::exists(p)) << name << " missing";
        EXPECT_GT(fs::file_size(p), 0u) << name;
        std::string ext = p.extension().string();
        if (ext == ".png" || ext == ".exr") {
            auto img = ReadImage(p);
            ASSERT_TRUE(img) << img.error().Message();
            EXPECT_GT(img->width, 0);
            for (float v : img->rgb) {
                ASSERT_TRUE(std::isfinite(v) && v >= 0) << name << " has pixel value " << v;
            }
        } else if (ext == ".json") {
            auto doc = nlohmann::json::parse(SlurpFile(p), nullptr, false);
            ASSERT_FALSE(doc.is_discarded()) << name << " is not valid JSON";
            if (doc.contains("spheres")) {
                ASSERT_TRUE(doc["spheres"].is_array());
                EXPECT_GT(doc["spheres"].size(), 0u);
                for (const auto& s : doc["spheres"]) {
                    ASSERT_EQ(s.size(), 4u);
                    for (int k = 0; k < 4; ++k) ASSERT_TRUE(std::isfinite(s[k].get<double>()));
                    EXPECT_GT(s[3].get<double>(), 0);
                }
            }
        }
    }
    // Nothing but the expected outputs (no temporaries).
    for (const std::string& f : FilesUnder(out)) {
        EXPECT_NE(std::find(c.outputs.begin(), c.outputs.end(), f), c.outputs.end())
            << "unexpected file left: " << f;
    }
}

class BadInput : public testing::TestWithParam<Case> {};

TEST_P(BadInput, ExitsCleanly) {
    const Case& c = GetParam();
    const std::string exe = SPHOCC_EXE;
    if (!c.args.empty() && c.args[0] != "frobnicate" && !HasCommand(exe, c.args[0], kWork)) {
        SPHOCC_SKIP_OR_FAIL() << "sphocc " << c.args[0] << " is not in this build";
    }
    MakeGeneratedInputs();
    const fs::path out = kWork / "out" / c.name;
    fs::remove_all(out);
    fs::create_directories(out);
    std::vector<std::string> args;
    for (const auto& a : c.args) args.push_back(Substitute(a, out));
    CliRun r = RunCli(exe, args, kWork / "logs" / c.name, kTimeoutS);
    SCOPED_TRACE(Describe(r));
    ASSERT_FALSE(r.timedOut) << "ran past " << kTimeoutS * TimeoutScale() << " s";
    ASSERT_FALSE(r.signaled) << "crashed";

    Expect expect = c.expect;
    if (expect == Expect::Either) expect = r.exitCode == 0 ? Expect::Succeed : Expect::Fail;
    switch (expect) {
        case Expect::Succeed:
            EXPECT_EQ(r.exitCode, 0);
            ExpectSaneOutputs(c, out);
            return;
        case Expect::Fail:
            EXPECT_EQ(r.exitCode, 1);
            break;
        case Expect::Usage:
            EXPECT_EQ(r.exitCode, 2);
            break;
        case Expect::Either:
            break;
    }
    ExpectOneErrorLine(r.err);
    for (const std::string& m : c.mention) {
        EXPECT_NE(r.err.find(Substitute(m, out)), std::string::npos)
            << "the message does not mention '" << m << "'";
    }
    EXPECT_TRUE(FilesUnder(out).empty()) << "output left behind: " << FilesUnder(out)[0];
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, testing::ValuesIn(Cases()),
                         [](const testing::TestParamInfo<Case>& info) {
                             return CaseName(info.param.name);
                         });

// Every file in tests/corpus is used by some case (so the corpus and the table stay in step).
TEST(BadInputCorpus, EveryFileHasACase) {
    std::string all;
    for (const Case& c : Cases()) {
        for (const auto& a : c.args) all += a + "\n";
    }
    // Also referenced from scene files in the corpus.
    for (const auto& e : fs::directory_iterator(kCorpus / "scene")) all += SlurpFile(e.path());
    // And from the OBJ and MTL files there (their materials and textures).
    for (const auto& e : fs::directory_iterator(kCorpus / "mesh")) {
        if (e.path().extension() == ".obj" || e.path().extension() == ".mtl") {
            all += SlurpFile(e.path());
        }
    }
    size_t n = 0;
    for (const auto& e : fs::recursive_directory_iterator(kCorpus)) {
        if (!e.is_regular_file() || e.path().extension() == ".py" ||
            e.path().extension() == ".md") {
            continue;
        }
        ++n;
        std::string name = e.path().filename().string();
        EXPECT_NE(all.find(name), std::string::npos) << name << " is in no case";
    }
    EXPECT_GE(n, 40u);
    EXPECT_GE(Cases().size(), 40u);
}

}  // namespace
}  // namespace sphocc::test
