// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The file-handling rules of docs/robustness.md through the sphocc CLI, one test per case: outputs
// replace only regular files (a symlink is written through, a replaced file keeps its mode), inputs
// must be regular files (a FIFO or a device is refused without blocking or reading it), no output
// may be an input or another output, integer flags are plain decimal, sphere files refuse duplicate
// keys, messages quote a file's bytes only as a short printable excerpt, and a command that fails
// while writing leaves none of its outputs (all or nothing). Every case checks the
// exit status, a single error line naming the file or flag, no signal, and the work folder
// byte for byte and mode for mode afterwards: a refusal changes nothing and leaves nothing; a
// success changes only its outputs and leaves no temporary.
#include <filesystem>
#include <fstream>
#include <functional>
#include <gtest/gtest.h>
#include <map>
#include <string>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>
#include <vector>

#include "../../skip_or_fail.h"
#include "../cli_runner.h"

namespace sphocc::test {
namespace {
namespace fs = std::filesystem;

const fs::path kData = fs::path(SPHOCC_SOURCE_DIR) / "data";
const fs::path kCorpus = fs::path(SPHOCC_SOURCE_DIR) / "tests" / "corpus";
const fs::path kWork = fs::path(SPHOCC_BINARY_DIR) / "test-work" / "hardening";

// What a path in the work folder is: its type and mode bits, and its bytes (regular files) or
// target (symlinks). FIFOs and devices are never opened.
struct Entry {
    mode_t mode = 0;
    std::string content;
    bool operator==(const Entry&) const = default;
};
using Snapshot = std::map<std::string, Entry>;

Snapshot Take(const fs::path& dir) {
    Snapshot s;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        struct stat st {};
        if (lstat(e.path().c_str(), &st) != 0) continue;
        Entry entry{st.st_mode, {}};
        if (S_ISREG(st.st_mode)) entry.content = SlurpFile(e.path());
        if (S_ISLNK(st.st_mode)) entry.content = fs::read_symlink(e.path()).string();
        s[e.path().lexically_relative(dir).string()] = entry;
    }
    return s;
}

void Write(const fs::path& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
}
void Fifo(const fs::path& p) { ASSERT_EQ(mkfifo(p.c_str(), 0600), 0) << p; }
void Copy(const fs::path& from, const fs::path& to) { fs::copy_file(from, to); }

// The scene the render cases use: the rock (m.obj in the work folder) on a floor under a light,
// with the rock's sphere set read from s.json.
void SceneWithMesh(const fs::path& w) {
    Copy(kData / "meshes" / "rock.obj", w / "m.obj");
    Copy(kCorpus / "spheres" / "good.json", w / "s.json");
    Write(w / "scene.json", R"({"format": "sphocc-scene", "version": 1,
  "camera": {"position": [0, 2.2, 4.5], "look_at": [0, 0.5, 0], "width": 16, "height": 16},
  "objects": [
    {"name": "floor", "builtin": "quad", "transform": {"scale": [8, 1, 8]}},
    {"name": "rock", "mesh": "m.obj", "occluder": "spheres", "spheres_file": "s.json"},
    {"name": "light", "builtin": "quad", "emission": [6, 6, 6], "occluder": "none",
     "transform": {"scale": [1.5, 1, 1.5], "rotate_deg": [180, 0, 0], "translate": [0, 3, 0]}}],
  "render": {"photons": 10, "light_samples": 2}})");
}
// SceneWithMesh with a tetrahedron for the rock, textured through an MTL file (map_Kd tex.png).
void SceneWithTexturedMesh(const fs::path& w) {
    SceneWithMesh(w);
    Write(w / "m.obj",
          "mtllib lib.mtl\nusemtl stone\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\n"
          "vt 0 1\nvt 1 1\nf 1/1 3/3 2/2\nf 1/1 2/2 4/4\nf 1/1 4/4 3/3\nf 2/2 3/3 4/4\n");
    Write(w / "lib.mtl", "newmtl stone\nKd 1 1 1\nmap_Kd tex.png\n");
    Copy(kCorpus / "image" / "good_8x8.png", w / "tex.png");
}
// A glTF triangle whose buffer is the file tri.bin.
void GltfWithBufferFile(const fs::path& w) {
    const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    Write(w / "tri.bin", std::string(reinterpret_cast<const char*>(v), sizeof v));
    std::string g = SlurpFile(kCorpus / "gltf" / "good_triangle.gltf");
    const std::string data = "data:application/octet-stream;base64,";
    const size_t at = g.find(data), end = g.find('"', at);
    g.replace(at, end - at, "tri.bin");
    Write(w / "t.gltf", g);
}
void Mesh(const fs::path& w) { Copy(kData / "meshes" / "rock.obj", w / "m.obj"); }
void MeshOff(const fs::path& w) {
    Write(w / "m.off",
          "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
}
void Images(const fs::path& w) {
    Copy(kCorpus / "image" / "good_8x8.png", w / "a.png");
    Copy(kCorpus / "image" / "good_8x8_b.png", w / "b.png");
}

struct Case {
    std::string name;
    std::function<void(const fs::path& w)> setup;
    std::vector<std::string> args;          // "{w}" is the work folder, "{data}" data/
    int exit;                               // 0, 1 (bad input) or 2 (usage)
    std::vector<std::string> mention = {};  // in the error line; on success, never in stderr
    std::vector<std::string> outputs = {};  // work-folder paths a success may create or change
    bool rootOnly = false;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::vector<std::string> Spheres(std::vector<std::string> extra) {
    std::vector<std::string> a = {"spheres",   "{w}/m.obj", "-n",      "8",
                                  "--samples", "2000",      "--lines", "2000"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
}
std::vector<std::string> Render(std::vector<std::string> extra) {
    std::vector<std::string> a = {"render", "{w}/scene.json", "--threads", "2"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
}
const auto kNothing = [](const fs::path&) {};

std::vector<Case> Cases() {
    return {
        // 1. Outputs replace only regular files (or nothing). ------------------------------------
        {"output_dev_null_refused",
         Mesh,
         Spheres({"-o", "/dev/null"}),
         1,
         {"/dev/null", "character device"}},
        // Several counts name their files after -o (out.8.json): -o /dev/null is still refused,
        // not turned into /dev/null.8.json (found by the CLI property test).
        {"several_counts_output_dev_null_refused",
         Mesh,
         {"spheres", "{w}/m.obj", "-n", "8,4", "-o", "/dev/null", "--samples", "2000", "--lines",
          "2000"},
         1,
         {"/dev/null", "character device"}},
        {"several_counts_output_fifo_refused",
         [](const fs::path& w) { Mesh(w), Fifo(w / "out.json"); },
         {"spheres", "{w}/m.obj", "-n", "8,4", "-o", "{w}/out.json", "--samples", "2000", "--lines",
          "2000"},
         1,
         {"out.json", "FIFO"}},
        {"stats_dev_null_refused",
         SceneWithMesh,
         Render({"-o", "{w}/x.png", "--stats", "/dev/null"}),
         1,
         {"/dev/null", "character device"}},
        {"output_fifo_refused",
         [](const fs::path& w) { Mesh(w), Fifo(w / "out.json"); },
         Spheres({"-o", "{w}/out.json"}),
         1,
         {"out.json", "FIFO"}},
        {"output_symlink_to_fifo_refused",
         [](const fs::path& w) {
             Mesh(w), Fifo(w / "fifo"), fs::create_symlink("fifo", w / "out.json");
         },
         Spheres({"-o", "{w}/out.json"}),
         1,
         {"out.json", "FIFO"}},
        {"stats_fifo_refused",
         [](const fs::path& w) { Mesh(w), Fifo(w / "stats.json"); },
         Spheres({"-o", "{w}/s.json", "--stats", "{w}/stats.json"}),
         1,
         {"stats.json", "FIFO"}},
        {"diff_fifo_refused",
         [](const fs::path& w) { Images(w), Fifo(w / "d.png"); },
         {"compare", "{w}/a.png", "{w}/b.png", "--diff", "{w}/d.png"},
         1,
         {"d.png", "FIFO"}},
        {"view_output_fifo_refused",
         [](const fs::path& w) { Mesh(w), Fifo(w / "v.png"); },
         {"view", "{w}/m.obj", "-o", "{w}/v.png", "--width", "16", "--height", "16"},
         1,
         {"v.png", "FIFO"}},
        {"demo_output_fifo_refused",
         [](const fs::path& w) {
             fs::create_directories(w / "demo"), Fifo(w / "demo" / "summary.json");
         },
         {"demo", "--out", "{w}/demo", "--width", "8", "--height", "8"},
         1,
         {"summary.json", "FIFO"}},
        {"output_private_char_device_refused",
         [](const fs::path& w) {
             Mesh(w);
             ASSERT_EQ(mknod((w / "null").c_str(), S_IFCHR | 0666, makedev(1, 3)), 0);
         },
         Spheres({"-o", "{w}/null"}),
         1,
         {"null", "character device"},
         {},
         true},
        {"output_symlink_written_through",
         [](const fs::path& w) {
             Mesh(w), fs::create_directories(w / "real"), fs::create_directories(w / "links");
             fs::create_symlink("../real/s.json", w / "links" / "s.json");
         },
         Spheres({"-o", "{w}/links/s.json"}),
         0,
         {},
         {"real/s.json"}},
        {"replaced_output_keeps_its_mode",
         [](const fs::path& w) {
             Mesh(w), Write(w / "s.json", "old"), chmod((w / "s.json").c_str(), 0600);
             Write(w / "stats.json", "old"), chmod((w / "stats.json").c_str(), 0640);
         },
         Spheres({"-o", "{w}/s.json", "--stats", "{w}/stats.json"}),
         0,
         {},
         {"s.json", "stats.json"}},

        // 2. Inputs must be regular files. --------------------------------------------------------
        {"scene_dev_zero",
         kNothing,
         {"render", "/dev/zero", "-o", "{w}/x.png"},
         1,
         {"/dev/zero", "character device"}},
        {"scene_fifo",
         [](const fs::path& w) { Fifo(w / "scene.json"); },
         Render({"-o", "{w}/x.png"}),
         1,
         {"scene.json", "FIFO"}},
        {"mesh_dev_zero",
         kNothing,
         {"spheres", "/dev/zero", "-n", "8", "-o", "{w}/s.json"},
         1,
         {"/dev/zero", "character device"}},
        {"mesh_dev_urandom",
         kNothing,
         {"gssa", "/dev/urandom", "--lines", "100"},
         1,
         {"/dev/urandom", "character device"}},
        {"mesh_fifo_off",
         [](const fs::path& w) { Fifo(w / "m.off"); },
         {"spheres", "{w}/m.off", "-n", "8", "-o", "{w}/s.json"},
         1,
         {"m.off", "FIFO"}},
        {"mesh_fifo_glb",
         [](const fs::path& w) { Fifo(w / "m.glb"); },
         {"view", "{w}/m.glb", "-o", "{w}/v.png"},
         1,
         {"m.glb", "FIFO"}},
        {"mesh_in_scene_fifo",
         [](const fs::path& w) { SceneWithMesh(w), fs::remove(w / "m.obj"), Fifo(w / "m.obj"); },
         Render({"-o", "{w}/x.png"}),
         1,
         {"m.obj", "FIFO"}},
        {"obj_material_library_fifo_ignored",
         [](const fs::path& w) {
             Write(w / "m.obj", "mtllib lib.mtl\n" + SlurpFile(kData / "meshes" / "rock.obj"));
             Fifo(w / "lib.mtl");
         },
         Spheres({"-o", "{w}/s.json"}),
         0,
         {},
         {"s.json"}},
        {"spheres_file_dev_zero",
         Mesh,
         {"gssa", "{w}/m.obj", "/dev/zero", "--lines", "100"},
         1,
         {"/dev/zero", "character device"}},
        {"spheres_file_fifo",
         [](const fs::path& w) { Mesh(w), Fifo(w / "s.json"); },
         {"view", "{w}/m.obj", "{w}/s.json", "-o", "{w}/v.png"},
         1,
         {"s.json", "FIFO"}},
        {"image_dev_zero",
         Images,
         {"compare", "/dev/zero", "{w}/b.png"},
         1,
         {"/dev/zero", "character device"}},
        {"image_fifo",
         [](const fs::path& w) { Images(w), Fifo(w / "c.png"); },
         {"compare", "{w}/a.png", "{w}/c.png"},
         1,
         {"c.png", "FIFO"}},

        // 3. No output is an input or another output. ---------------------------------------------
        {"stats_overwrites_scene",
         SceneWithMesh,
         Render({"-o", "{w}/x.png", "--stats", "{w}/scene.json"}),
         1,
         {"--stats is the same file as the scene", "scene.json"}},
        {"stats_overwrites_image",
         SceneWithMesh,
         Render({"-o", "{w}/x.png", "--stats", "{w}/./x.png"}),
         1,
         {"--stats is the same file as -o", "x.png"}},
        {"stats_overwrites_scene_mesh",
         SceneWithMesh,
         Render({"-o", "{w}/x.png", "--stats", "{w}/m.obj"}),
         1,
         {"the mesh of object 'rock'", "m.obj"}},
        {"stats_overwrites_scene_sphere_file",
         SceneWithMesh,
         Render({"-o", "{w}/x.png", "--stats", "{w}/s.json"}),
         1,
         {"the sphere file of object 'rock'", "s.json"}},
        {"stats_symlink_to_scene",
         [](const fs::path& w) {
             SceneWithMesh(w), fs::create_symlink("scene.json", w / "st.json");
         },
         Render({"-o", "{w}/x.png", "--stats", "{w}/st.json"}),
         1,
         {"st.json", "the scene"}},
        {"render_output_is_texture",
         SceneWithTexturedMesh,
         Render({"-o", "{w}/tex.png"}),
         1,
         {"-o is the same file as a material file of object 'rock'", "tex.png"}},
        {"stats_overwrites_material_library",
         SceneWithTexturedMesh,
         Render({"-o", "{w}/x.png", "--stats", "{w}/lib.mtl"}),
         1,
         {"--stats is the same file as a material file of object 'rock'", "lib.mtl"}},
        {"stats_overwrites_gltf_buffer",
         GltfWithBufferFile,
         {"render", "{w}/t.gltf", "-o", "{w}/x.png", "--stats", "{w}/tri.bin"},
         1,
         {"--stats is the same file as a buffer of", "tri.bin"}},
        {"spheres_output_is_mesh",
         MeshOff,
         {"spheres", "{w}/m.off", "-n", "8", "-o", "{w}/m.off"},
         1,
         {"-o is the same file as the mesh", "m.off"}},
        {"spheres_stats_is_mesh",
         MeshOff,
         {"spheres", "{w}/m.off", "-n", "8", "-o", "{w}/s.json", "--stats", "{w}/sub/../m.off"},
         1,
         {"--stats is the same file as the mesh", "m.off"}},
        {"spheres_output_hard_link_to_mesh",
         [](const fs::path& w) { MeshOff(w), fs::create_hard_link(w / "m.off", w / "h.json"); },
         {"spheres", "{w}/m.off", "-n", "8", "-o", "{w}/h.json"},
         1,
         {"h.json", "m.off"}},
        {"spheres_count_expansion_hits_mesh",
         [](const fs::path& w) { MeshOff(w), fs::rename(w / "m.off", w / "m.10.off"); },
         {"spheres", "{w}/m.10.off", "-n", "20,10", "-o", "{w}/m.off"},
         1,
         {"-o (count 10) is the same file as the mesh", "m.10.off"}},
        {"spheres_stats_is_output",
         Mesh,
         Spheres({"-o", "{w}/s.json", "--stats", "{w}/s.json"}),
         1,
         {"--stats is the same file as -o"}},
        {"spheres_repeated_count",
         Mesh,
         {"spheres", "{w}/m.obj", "-n", "8,8", "--samples", "2000", "-o", "{w}/s.json"},
         1,
         {"s.8.json", "-o (count 8) is the same file as -o (count 8)"}},
        {"compare_diff_is_image_a",
         Images,
         {"compare", "{w}/a.png", "{w}/b.png", "--diff", "{w}/a.png"},
         1,
         {"--diff is the same file as image A", "a.png"}},
        {"compare_diff_is_image_b",
         Images,
         {"compare", "{w}/a.png", "{w}/b.png", "--diff", "{w}/b.png"},
         1,
         {"--diff is the same file as image B"}},
        {"view_output_symlink_to_mesh",
         [](const fs::path& w) { Mesh(w), fs::create_symlink("m.obj", w / "v.png"); },
         {"view", "{w}/m.obj", "-o", "{w}/v.png"},
         1,
         {"v.png", "the mesh"}},

        // 2. The view refuses angles it cannot frame and draws any finite geometry (Embree
        // asserts on ray components past about 1.8e18: the view normalises the geometry first).
        {"view_azimuth_nan",
         Mesh,
         {"view", "{w}/m.obj", "-o", "{w}/v.png", "--azimuth", "nan"},
         2,
         {"--azimuth"}},
        {"view_azimuth_inf",
         Mesh,
         {"view", "{w}/m.obj", "-o", "{w}/v.png", "--azimuth", "inf"},
         2,
         {"--azimuth"}},
        {"view_azimuth_1e39",
         Mesh,
         {"view", "{w}/m.obj", "-o", "{w}/v.png", "--azimuth", "1e39"},
         2,
         {"--azimuth"}},
        {"view_elevation_nan",
         Mesh,
         {"view", "{w}/m.obj", "-o", "{w}/v.png", "--elevation", "nan"},
         2,
         {"--elevation"}},
        {"view_elevation_pole",
         Mesh,
         {"view", "{w}/m.obj", "-o", "{w}/v.png", "--elevation", "90"},
         2,
         {"--elevation"}},
        {"view_sphere_centre_1e19",
         [](const fs::path& w) {
             Mesh(w);
             Write(w / "far.json", R"({"format": "sphocc-spheres", "version": 1,
  "spheres": [[1e19, 0, 0, 1], [0, 0, 0, 0.5]]})");
         },
         {"view", "{w}/m.obj", "{w}/far.json", "-o", "{w}/v.png", "--side-by-side", "--width", "16",
          "--height", "16"},
         0,
         {},
         {"v.png"}},
        {"view_sphere_radius_1e18",
         [](const fs::path& w) {
             Mesh(w);
             Write(w / "big.json", R"({"format": "sphocc-spheres", "version": 1,
  "spheres": [[0, 0, 0, 1e18], [0, 0, 0, 0.5]]})");
         },
         {"view", "{w}/m.obj", "{w}/big.json", "-o", "{w}/v.png", "--side-by-side", "--width", "16",
          "--height", "16"},
         0,
         {},
         {"v.png"}},
        {"view_sphere_at_float_max",
         [](const fs::path& w) {
             Mesh(w);
             Write(w / "huge.json", R"({"format": "sphocc-spheres", "version": 1,
  "spheres": [[3e38, -3e38, 0, 3e38]]})");
         },
         {"view", "{w}/m.obj", "{w}/huge.json", "-o", "{w}/v.png", "--width", "16", "--height",
          "16"},
         0,
         {},
         {"v.png"}},

        // 4. Integer flags are plain decimal numbers in range.
        // -------------------------------------
        {"seed_negative", Mesh, {"gssa", "{w}/m.obj", "--seed", "-1"}, 2, {"--seed", "-1"}},
        {"seed_hex", Mesh, {"gssa", "{w}/m.obj", "--seed", "0x10"}, 2, {"--seed", "0x10"}},
        {"seed_overflow",
         Mesh,
         {"gssa", "{w}/m.obj", "--seed", "18446744073709551616"},
         2,
         {"--seed", "out of range"}},
        {"seed_plus_sign", Mesh, Spheres({"-o", "{w}/s.json", "--seed", "+5"}), 2, {"--seed"}},
        {"render_seed_negative",
         SceneWithMesh,
         Render({"-o", "{w}/x.png", "--seed", "-3"}),
         2,
         {"--seed"}},
        {"lines_hex", Mesh, {"gssa", "{w}/m.obj", "--lines", "0x100"}, 2, {"--lines"}},
        {"samples_hex_upper_case",
         Mesh,
         Spheres({"-o", "{w}/s.json", "--samples", "0X100"}),
         2,
         {"--samples"}},
        {"threads_hex",
         SceneWithMesh,
         Render({"-o", "{w}/x.png", "--threads", "0x2"}),
         2,
         {"--threads"}},
        {"width_leading_space",
         SceneWithMesh,
         Render({"-o", "{w}/x.png", "--width", " 8"}),
         2,
         {"--width"}},
        {"photons_negative",
         SceneWithMesh,
         Render({"-o", "{w}/x.png", "--photons", "-1"}),
         2,
         {"--photons"}},
        {"view_width_overflow",
         Mesh,
         {"view", "{w}/m.obj", "-o", "{w}/v.png", "--width", "99999999999999999999"},
         2,
         {"--width"}},
        {"demo_threads_hex",
         kNothing,
         {"demo", "--out", "{w}/demo", "--threads", "0x1"},
         2,
         {"--threads"}},
        {"seed_leading_zero_is_decimal",
         Mesh,
         {"gssa", "{w}/m.obj", "--lines", "100", "--seed", "010", "--json"},
         0,
         {},
         {}},
        // More threads than the machine runs: capped, and no raw oneTBB warning reaches stderr.
        {"threads_beyond_hardware",
         SceneWithMesh,
         {"render", "{w}/scene.json", "-o", "{w}/x.png", "--threads", "1024"},
         0,
         {"TBB", "Warning"},
         {"x.png"}},

        // 6. Messages quote at most a short printable excerpt of a file. ------------------------
        {"off_first_line_is_not_echoed",
         [](const fs::path& w) {
             Write(w / "passwd.off", "root:x:0:0:root:/root:/bin/bash-secret-tail\n3 1 0\n");
         },
         {"spheres", "{w}/passwd.off", "-n", "8", "-o", "{w}/s.json"},
         1,
         {"passwd.off", "OFF file starts with 'root:x:0:0:root:/root:/bin/bash-...'"}},
        {"off_binary_first_token_escaped",
         [](const fs::path& w) { Write(w / "bin.off", std::string("\x01\xfe\x7f rest\n", 8)); },
         {"spheres", "{w}/bin.off", "-n", "8", "-o", "{w}/s.json"},
         1,
         {"bin.off", "starts with '\\x01\\xfe\\x7f'"}},
        {"scene_long_token_cut",
         [](const fs::path& w) {
             Write(w / "scene.json", "{\"camera\": \"" + std::string(4000, 'x') + "\x01\"}");
         },
         Render({"-o", "{w}/x.png"}),
         1,
         {"scene.json", "last read: '\"xxxx", "...'"}},
        {"ply_long_keyword_cut",
         [](const fs::path& w) {
             Write(w / "k.ply",
                   "ply\nformat ascii 1.0\n" + std::string(5000, 'k') + "\nend_header\n");
         },
         {"spheres", "{w}/k.ply", "-n", "8", "-o", "{w}/s.json"},
         1,
         {"k.ply", "unknown keyword"}},
        // 9. A command's outputs are all or nothing. ---------------------------------------------
        // The failing output is a symlink to a name longer than a file name may be: it passes
        // the check before the work (the folder exists and is writable, nothing is there yet),
        // and its write fails. Every output written before it must go too, and an output that
        // existed keeps its old bytes (the refusal's snapshot check).
        {"render_failed_stats_leaves_no_image",
         [](const fs::path& w) {
             SceneWithMesh(w);
             Write(w / "x.png", "old image");
             fs::create_symlink(std::string(300, 'n'), w / "st.json");
         },
         Render({"-o", "{w}/x.png", "--stats", "{w}/st.json"}),
         1,
         {"st.json", "File name too long"}},
        {"spheres_failed_second_count_leaves_none",
         [](const fs::path& w) {
             Mesh(w);
             Write(w / "out.4.json", "old spheres");
             fs::create_symlink(std::string(300, 'n'), w / "out.8.json");
         },
         {"spheres", "{w}/m.obj", "-n", "4,8,2", "--samples", "2000", "--lines", "2000", "-o",
          "{w}/out.json", "--stats", "{w}/st.json"},
         1,
         {"out.8.json", "File name too long"}},
        {"spheres_failed_stats_leaves_no_sphere_files",
         [](const fs::path& w) {
             Mesh(w);
             fs::create_symlink(std::string(300, 'n'), w / "st.json");
         },
         {"spheres", "{w}/m.obj", "-n", "4,8", "--samples", "2000", "--lines", "2000", "-o",
          "{w}/out.json", "--stats", "{w}/st.json"},
         1,
         {"st.json", "File name too long"}},
        {"demo_failed_summary_leaves_no_images",
         [](const fs::path& w) {
             fs::create_directories(w / "demo");
             fs::create_symlink(std::string(300, 'n'), w / "demo" / "summary.json");
         },
         {"demo", "--out", "{w}/demo", "--width", "8", "--height", "8", "--photons", "10"},
         1,
         {"summary.json", "File name too long"}},
    };
}

class Hardening : public testing::TestWithParam<Case> {};

TEST_P(Hardening, ExitsCleanlyAndTouchesOnlyItsOutputs) {
    const Case& c = GetParam();
    if (c.rootOnly && geteuid() != 0) {
        SPHOCC_SKIP_OR_FAIL() << "needs root (mknod of a character device)";
    }
    const fs::path w = kWork / c.name;
    fs::remove_all(w);
    fs::create_directories(w / "sub");
    c.setup(w);
    if (HasFatalFailure()) return;
    std::vector<std::string> args;
    for (std::string a : c.args) {
        for (auto [key, value] :
             {std::pair<std::string, std::string>{"{w}", w.string()}, {"{data}", kData.string()}}) {
            for (size_t p; (p = a.find(key)) != std::string::npos;) a.replace(p, key.size(), value);
        }
        args.push_back(a);
    }
    const Snapshot before = Take(w);
    CliRun r = RunCli(SPHOCC_EXE, args, kWork / "logs" / c.name, 60);
    ASSERT_FALSE(r.timedOut) << Describe(r);
    ASSERT_FALSE(r.signaled) << Describe(r);
    EXPECT_EQ(r.exitCode, c.exit) << Describe(r);
    struct stat null {};
    EXPECT_TRUE(stat("/dev/null", &null) == 0 && S_ISCHR(null.st_mode)) << "/dev/null changed";
    const Snapshot after = Take(w);
    if (c.exit != 0) {
        ASSERT_TRUE(IsOneErrorLine(r.err)) << Describe(r);
        const std::string line = r.err.substr(r.err.rfind('\n', r.err.size() - 2) + 1);
        EXPECT_LT(line.size(), 400u) << line;
        for (char ch : line) EXPECT_TRUE(ch == '\n' || (ch >= 0x20 && ch < 0x7f)) << line;
        for (const std::string& m : c.mention)
            EXPECT_NE(line.find(m), std::string::npos) << m << "\n" << line;
        // A refusal changes nothing: the same files, bytes and modes, and no temporary.
        EXPECT_TRUE(before == after) << Describe(r);
        return;
    }
    EXPECT_EQ(r.err.find("error"), std::string::npos) << Describe(r);
    for (const std::string& m : c.mention)
        EXPECT_EQ(r.err.find(m), std::string::npos) << Describe(r);
    for (const auto& [path, entry] : after) {
        EXPECT_EQ(path.find(".tmp-"), std::string::npos) << "temporary left: " << path;
        const bool isOutput =
            std::find(c.outputs.begin(), c.outputs.end(), path) != c.outputs.end();
        if (isOutput) {
            // Written whole, as a regular file, keeping the mode of the file it replaced.
            EXPECT_TRUE(S_ISREG(entry.mode)) << path;
            EXPECT_FALSE(entry.content.empty()) << path;
            auto old = before.find(path);
            if (old != before.end()) {
                EXPECT_EQ(entry.mode, old->second.mode) << path;
            }
        } else if (path.rfind(".sphocc-cache", 0) != 0) {
            auto old = before.find(path);
            ASSERT_NE(old, before.end()) << "unexpected file " << path;
            EXPECT_TRUE(old->second == entry) << "changed: " << path;
        }
    }
    for (const auto& [path, entry] : before) EXPECT_TRUE(after.count(path)) << "removed: " << path;
}

INSTANTIATE_TEST_SUITE_P(Files, Hardening, testing::ValuesIn(Cases()),
                         [](const testing::TestParamInfo<Case>& info) { return info.param.name; });

// A sphere cache entry that is a FIFO is neither read (the render would block) nor replaced: the
// render warns, regenerates the spheres and gives the same image.
TEST(HardeningCache, FifoCacheEntryIsSkippedNotReplaced) {
    const fs::path w = kWork / "cache_fifo";
    fs::remove_all(w);
    fs::create_directories(w);
    SceneWithMesh(w);
    // The object's sphere set from a count, so that it goes through the cache.
    std::string scene = SlurpFile(w / "scene.json");
    scene.replace(scene.find("\"spheres_file\": \"s.json\""), 24, "\"spheres\": 20");
    Write(w / "scene.json", scene);
    const std::vector<std::string> args = {"render",       (w / "scene.json").string(),
                                           "-o",           (w / "a.exr").string(),
                                           "--visibility", "spheres"};
    CliRun first = RunCli(SPHOCC_EXE, args, kWork / "logs" / "cache_fifo_1", 120);
    ASSERT_EQ(first.exitCode, 0) << Describe(first);
    std::vector<fs::path> entries;
    for (const auto& e : fs::recursive_directory_iterator(w / ".sphocc-cache")) {
        if (e.is_regular_file()) entries.push_back(e.path());
    }
    ASSERT_FALSE(entries.empty());
    for (const fs::path& e : entries) {
        fs::remove(e);
        Fifo(e);
    }
    std::vector<std::string> again = args;
    again[3] = (w / "b.exr").string();
    CliRun second = RunCli(SPHOCC_EXE, again, kWork / "logs" / "cache_fifo_2", 120);
    ASSERT_FALSE(second.timedOut) << Describe(second);
    ASSERT_EQ(second.exitCode, 0) << Describe(second);
    EXPECT_NE(second.err.find("FIFO"), std::string::npos) << Describe(second);
    for (const fs::path& e : entries) {
        struct stat st {};
        EXPECT_TRUE(lstat(e.c_str(), &st) == 0 && S_ISFIFO(st.st_mode)) << e;
    }
    EXPECT_EQ(SlurpFile(w / "a.exr"), SlurpFile(w / "b.exr"));
    for (const auto& e : fs::recursive_directory_iterator(w)) {
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
    }
}

}  // namespace
}  // namespace sphocc::test
