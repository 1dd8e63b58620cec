#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Regenerates the bad-input corpus (tests/corpus/*/): small hostile meshes, scenes, sphere files and
# images that tests/e2e/bad_input feeds to the sphocc CLI. Deterministic; run from anywhere.
# Large cases (a million copies of one point, a 17 MB scene) are made at test time instead.
import math
import os
import random
import struct
import zlib

ROOT = os.path.dirname(os.path.abspath(__file__))


def put(sub, name, data):
    os.makedirs(os.path.join(ROOT, sub), exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(os.path.join(ROOT, sub, name), mode) as f:
        f.write(data)


def off(verts, faces, header=None):
    h = header if header is not None else f"{len(verts)} {len(faces)} 0"
    lines = ["OFF", h]
    lines += [" ".join(str(c) for c in v) for v in verts]
    lines += [" ".join([str(len(f))] + [str(i) for i in f]) for f in faces]
    return "\n".join(lines) + "\n"


TET_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TET_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
rng = random.Random(5)

# Meshes ------------------------------------------------------------------------------------------
put("mesh", "empty.off", "")
put("mesh", "truncated.off", "OFF\n8 12 0\n0 0 0\n1 0 0\n0 1")
put("mesh", "wrong_magic.off", "FFO\n4 4 0\n" + off(TET_V, TET_F).split("\n", 2)[2])
put("mesh", "counts_too_many_faces.off", off(TET_V, TET_F, header="4 40 0"))
put("mesh", "counts_too_few_vertices.off",
    "OFF\n2 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
put("mesh", "index_out_of_range.off", off(TET_V, TET_F[:3] + [(1, 2, 99)]))
put("mesh", "index_out_of_range.obj",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 99\n")
put("mesh", "negative_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -10\n")
put("mesh", "nan_coord.off", off([(0, 0, 0), ("nan", 0, 0), (0, 1, 0), (0, 0, 1)], TET_F))
put("mesh", "inf_coord.obj",
    "v 0 0 0\nv inf 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
put("mesh", "coord_1e38.off", off([(0, 0, 0), (1e38, 0, 0), (0, 1, 0), (0, 0, 1)], TET_F))
put("mesh", "polygon_1_vertex.off", off(TET_V, [(0,), (1,), (2,)]))
put("mesh", "polygon_2_vertices.off", off(TET_V, [(0, 1), (1, 2), (2, 3)]))
# A cone: a 100-gon base and a fan of 100 triangles to the apex (valid, closed).
ring = [(math.cos(2 * math.pi * k / 100), 0.0, math.sin(2 * math.pi * k / 100)) for k in range(100)]
cone_v = [(round(x, 6), y, round(z, 6)) for x, y, z in ring] + [(0, 1.5, 0)]
cone_f = [tuple(range(100))] + [(k, 100, (k + 1) % 100) for k in range(100)]
put("mesh", "polygon_100_vertices.off", off(cone_v, cone_f))
put("mesh", "zero_area.off",
    off([(0, 0, 0), (1, 0, 0), (2, 0, 0), (0, 0, 0)], [(0, 1, 2), (0, 3, 1), (1, 1, 2)]))
put("mesh", "collinear.obj",
    "".join(f"v {k} {2 * k} {3 * k}\n" for k in range(6)) + "f 1 2 3\nf 2 3 4\nf 4 5 6\n")
put("mesh", "duplicate_triangles.off", off(TET_V, TET_F + TET_F + TET_F))
put("mesh", "one_triangle.off", off([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2)]))
grid_v = [(x, 0, z) for z in range(5) for x in range(5)]
grid_f = []
for z in range(4):
    for x in range(4):
        a = z * 5 + x
        grid_f += [(a, a + 5, a + 1), (a + 1, a + 5, a + 6)]
put("mesh", "coplanar_grid.off", off(grid_v, grid_f))
put("mesh", "only_vertices.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n")
put("mesh", "garbage.off", bytes(rng.getrandbits(8) for _ in range(4096)))
put("mesh", "garbage.stl", b"\x00" * 80 + struct.pack("<I", 0xFFFFFFF0) +
    bytes(rng.getrandbits(8) for _ in range(500)))
stl_tri = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0)
put("mesh", "truncated_binary.stl", b"binary stl" + b" " * 70 + struct.pack("<I", 1000) + stl_tri * 2)
put("mesh", "nan_ascii.stl",
    "solid bad\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\nvertex 0 1 0\n"
    "endloop\nendfacet\nendsolid bad\n")
put("mesh", "counts_mismatch.ply",
    "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n0 1 0\n3 0 2 1\n")
put("mesh", "index_out_of_range.ply",
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 4000000\n")
put("mesh", "wrong_magic.ply", "plx\nformat ascii 1.0\nelement vertex 0\nend_header\n")
put("mesh", "binary_ply_truncated.ply",
    b"ply\nformat binary_little_endian 1.0\nelement vertex 100000\nproperty float x\n"
    b"property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
    b"end_header\n" + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0))
put("mesh", "unknown_format.xyz", "0 0 0\n1 0 0\n0 1 0\n")
put("mesh", "header_claims_60M_faces.off", "OFF\n3 60000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")

# Scenes ------------------------------------------------------------------------------------------
CAM = '"camera": {"position": [0, 1, 4], "look_at": [0, 0.5, 0], "width": 16, "height": 12}'
LIGHT = ('{"name": "light", "builtin": "quad", "transform": {"rotate_deg": [180, 0, 0], '
         '"translate": [0, 2, 0]}, "albedo": 0, "emission": [5, 5, 5]}')
FLOOR = '{"name": "floor", "builtin": "quad", "transform": {"scale": [4, 1, 4]}}'
RENDER = '"render": {"photons": 20, "light_samples": 4, "spp": 1, "seed": 3}'


def scene(objects=None, camera=CAM, render=RENDER, extra=""):
    objs = objects if objects is not None else [FLOOR, LIGHT]
    parts = [p for p in [camera, '"objects": [' + ", ".join(objs) + "]", render, extra] if p]
    return "{" + ", ".join(parts) + "}\n"


def mesh_obj(path, extra=""):
    return '{"name": "m", "mesh": "' + path + '"' + extra + "}"


put("scene", "good_small.json", scene())
put("scene", "empty.json", "")
put("scene", "truncated.json", scene()[:70])
put("scene", "not_an_object.json", "[1, 2, 3]\n")
put("scene", "width_string.json", scene(camera=CAM.replace('"width": 16', '"width": "big"')))
put("scene", "width_zero.json", scene(camera=CAM.replace('"width": 16', '"width": 0')))
put("scene", "unknown_key.json", scene(extra='"camra": {}'))
put("scene", "deeply_nested.json", scene(extra='"description": ' + "[" * 5000 + "]" * 5000))
put("scene", "photons_1e9.json", scene(render=RENDER.replace('"photons": 20', '"photons": 1000000000')))
put("scene", "spp_negative.json", scene(render=RENDER.replace('"spp": 1', '"spp": -4')))
put("scene", "light_samples_over_limit.json",
    scene(render=RENDER.replace('"light_samples": 4', '"light_samples": 65537')))
put("scene", "bounces_over_limit.json",
    scene(render=RENDER.replace('"seed": 3', '"seed": 3, "max_bounces": 1000')))
put("scene", "image_over_limit.json",
    scene(camera=CAM.replace('"width": 16, "height": 12', '"width": 16384, "height": 16384')))
put("scene", "image_side_over_limit.json",
    scene(camera=CAM.replace('"width": 16', '"width": 20000')))
put("scene", "missing_mesh_file.json", scene([FLOOR, LIGHT, mesh_obj("no_such_mesh.obj")]))
put("scene", "bad_mesh_nan.json", scene([FLOOR, LIGHT, mesh_obj("../mesh/nan_coord.off")]))
put("scene", "nan_literal.json", scene(camera=CAM.replace("[0, 1, 4]", "[0, NaN, 4]")))
put("scene", "number_overflow.json", scene(camera=CAM.replace("[0, 1, 4]", "[0, 1e999, 4]")))
put("scene", "coordinate_over_limit.json", scene(camera=CAM.replace("[0, 1, 4]", "[0, 1e30, 4]")))
put("scene", "wrong_format.json", scene(extra='"format": "pbrt-scene"'))
put("scene", "future_version.json", scene(extra='"format": "sphocc-scene", "version": 99'))
put("scene", "no_objects.json", "{" + CAM + ", " + RENDER + "}\n")
put("scene", "objects_not_array.json", "{" + CAM + ', "objects": {"a": 1}}\n')
put("scene", "unknown_builtin.json", scene([FLOOR, LIGHT, '{"builtin": "teapot"}']))
put("scene", "builtin_over_limit.json",
    scene([FLOOR, LIGHT, '{"builtin": "torus_knot", "params": {"segments": 100000, "sides": 1000}}']))
put("scene", "cube_subdivisions_over_limit.json",
    scene([FLOOR, LIGHT, '{"builtin": "cube", "params": {"subdivisions": 1000}}']))
CUBE900 = '{"builtin": "cube", "params": {"subdivisions": 900}}'
put("scene", "triangles_over_scene_limit.json", scene([FLOOR, LIGHT] + [CUBE900] * 6))
put("scene", "mesh_over_triangles_left.json",
    scene([mesh_obj("../mesh/header_claims_60M_faces.off"), FLOOR, LIGHT, CUBE900]))
put("scene", "duplicate_name.json", scene([FLOOR, LIGHT, FLOOR]))
V4 = '"format": "sphocc-scene", "version": 4'
POINT = '{"name": "bulb", "type": "point", "position": [0, 1, 0], "intensity": 3}'
put("scene", "lights_need_version_4.json", scene(extra='"lights": [' + POINT + "]"))
put("scene", "light_unknown_type.json",
    scene(extra=V4 + ', "lights": [' + POINT.replace('"point"', '"sun"') + "]"))
put("scene", "light_spot_no_direction.json",
    scene(extra=V4 + ', "lights": [' + POINT.replace('"point"', '"spot"') + "]"))
put("scene", "light_spot_cones_reversed.json",
    scene(extra=V4 + ', "lights": [{"type": "spot", "position": [0, 1, 0], "intensity": 1, '
          '"direction": [0, -1, 0], "inner_cone_deg": 40, "outer_cone_deg": 30}]'))
put("scene", "light_negative_intensity.json",
    scene(extra=V4 + ', "lights": [' + POINT.replace('"intensity": 3', '"intensity": [1, -1, 1]') + "]"))
put("scene", "light_direction_on_point.json",
    scene(extra=V4 + ', "lights": [' + POINT.replace("}", ', "direction": [0, -1, 0]}') + "]"))
put("scene", "garbage.json", bytes(rng.getrandbits(8) for _ in range(2048)))
put("scene", "spheres_file_missing.json",
    scene([FLOOR, LIGHT, '{"name": "rock", "mesh": "../../../data/meshes/rock.obj", '
           '"occluder": "spheres", "spheres_file": "no_such_spheres.json"}']))
put("scene", "spheres_file_bad.json",
    scene([FLOOR, LIGHT, '{"name": "rock", "mesh": "../../../data/meshes/rock.obj", '
           '"transform": {"translate": [0, 0.6, 0], "scale": 0.5}, '
           '"occluder": "spheres", "spheres_file": "../spheres/negative_radius.json"}']))
put("scene", "one_triangle_mesh.json",
    scene([FLOOR, LIGHT, mesh_obj("../mesh/one_triangle.off",
                                  ', "transform": {"translate": [0, 0.5, 0]}')]))
put("scene", "duplicate_triangles_mesh.json",
    scene([FLOOR, LIGHT, mesh_obj("../mesh/duplicate_triangles.off",
                                  ', "transform": {"translate": [0, 0.2, 0], "scale": 0.5}')]))

# glTF imports and defaults (version 5): the corpus' glTF triangle, whose node is "tri".
V5 = '"format": "sphocc-scene", "version": 5'
TRI = '{"import": "../gltf/good_triangle.gltf"'


def imported(rest="}", extra=V5):
    return scene([FLOOR, LIGHT, TRI + rest], extra=extra)


put("scene", "import_good.json",
    imported(', "overrides": {"tri": {"occluder": "none"}}}',
             V5 + ', "defaults": {"occluder": "spheres", "spheres": 8}'))
put("scene", "import_missing_file.json",
    scene([FLOOR, LIGHT, '{"import": "no_such_scene.glb"}'], extra=V5))
put("scene", "import_not_gltf.json",
    scene([FLOOR, LIGHT, '{"import": "../mesh/polygon_100_vertices.off"}'], extra=V5))
put("scene", "import_malformed_gltf.json",
    scene([FLOOR, LIGHT, '{"import": "../gltf/malformed.gltf"}'], extra=V5))
put("scene", "import_unknown_object.json", imported(', "overrides": {"triangle": {}}}'))
put("scene", "import_override_wrong_type.json",
    imported(', "overrides": {"tri": {"spheres": "many"}}}'))
put("scene", "import_needs_version_5.json", imported(extra=V4))
put("scene", "defaults_need_version_5.json", scene(extra=V4 + ', "defaults": {"spheres": 8}'))
put("scene", "defaults_wrong_type.json", scene(extra=V5 + ', "defaults": {"occluder": 1}'))

# Sphere files ------------------------------------------------------------------------------------
HDR = '"format": "sphocc-spheres", "version": 1, "mesh": "rock"'


def spheres(rows, header=HDR):
    return "{" + header + ', "spheres": [' + ", ".join(rows) + "]}\n"


put("spheres", "good.json", spheres(["[0, 0, 0, 0.5]", "[0.2, 0.1, 0, 0.3]"]))
put("spheres", "empty.json", "")
put("spheres", "malformed.json", spheres(["[0, 0, 0, 0.5]"])[:-4])
put("spheres", "negative_radius.json", spheres(["[0, 0, 0, 0.5]", "[0, 0, 0, -0.25]"]))
put("spheres", "zero_radius.json", spheres(["[0, 0, 0, 0]"]))
put("spheres", "nan_radius.json", spheres(["[0, 0, 0, NaN]"]))
put("spheres", "radius_overflows_float.json", spheres(["[0, 0, 0, 1e39]"]))
put("spheres", "radius_string.json", spheres(['[0, 0, 0, "big"]']))
put("spheres", "three_numbers.json", spheres(["[0, 0, 0]"]))
put("spheres", "wrong_version.json",
    spheres(["[0, 0, 0, 0.5]"], header='"format": "sphocc-spheres", "version": 7'))
put("spheres", "wrong_format.json", spheres(["[0, 0, 0, 0.5]"], header='"format": "spheres"'))
put("spheres", "no_spheres.json", spheres([]))
# Duplicate keys are refused, as in scenes (nlohmann alone keeps the last one).
put("spheres", "duplicate_key.json",
    spheres(["[0, 0, 0, 0.5]"])[:-2] + ', "spheres": [[0, 0, 0, 0.25]]}\n')
put("spheres", "duplicate_nested_key.json",
    spheres(["[0, 0, 0, 0.5]"], header=HDR + ', "parameters": {"seed": 1, "seed": 2}'))
put("spheres", "garbage.json", bytes(rng.getrandbits(8) for _ in range(1024)))

# spheretree .sph trees (docs/sphere-format.md): a good tree as spheretree writes one (3 levels of
# degree 2, one unused node), a flat set, and bad ones.
SPH_TREE = ["0.000000 0.000000 0.000000 2.000000 1.000000",
            "-1.000000 0.000000 0.000000 1.100000 1.000000",
            "1.000000 0.000000 0.000000 1.100000 1.000000",
            "-1.500000 0.000000 0.000000 0.600000 1.000000",
            "-0.500000 0.000000 0.000000 0.600000 1.000000",
            "1.000000 0.000000 0.000000 1.000000 1.000000",
            "0.000000 0.000000 0.000000 -1.000000 1.000000"]
put("spheres", "good.sph", "3 2\n" + "\n".join(SPH_TREE) + "\n")
put("spheres", "flat.sph", "2 2\n0 0 0 1\n0 0.1 0 0.3\n0.2 0 0 0.25\n")
put("spheres", "empty.sph", "")
put("spheres", "bad_header.sph", "3\n" + "\n".join(SPH_TREE) + "\n")
put("spheres", "truncated.sph", "3 2\n" + "\n".join(SPH_TREE[:5]) + "\n")
put("spheres", "extra_line.sph", "3 2\n" + "\n".join(SPH_TREE + ["0 0 0 1 1"]) + "\n")
put("spheres", "nan_radius.sph", "2 1\n0 0 0 1\n0 0 0 nan\n")
put("spheres", "three_numbers.sph", "2 1\n0 0 0 1\n0 0 1\n")
put("spheres", "too_many_nodes.sph", "30 9\n0 0 0 1\n")
put("spheres", "all_unused.sph", "2 2\n0 0 0 -1\n0 0 0 -1\n0 0 0 0\n")
put("spheres", "garbage.sph", bytes(random.Random(17).getrandbits(8) for _ in range(1024)))


# Images (PNG written here; EXR cases are made at test time with the image module) ----------------
def png(w, h, rgb=(128, 64, 32), ihdr_override=None):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    raw = b"".join(b"\x00" + bytes(rgb) * w for _ in range(h))
    ihdr = ihdr_override or struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) +
            chunk(b"IEND", b""))


put("image", "good_8x8.png", png(8, 8))
put("image", "good_8x8_b.png", png(8, 8, (120, 70, 30)))
put("image", "good_9x8.png", png(9, 8))
put("image", "truncated.png", png(8, 8)[:60])
put("image", "empty.png", b"")
put("image", "garbage.png", bytes(rng.getrandbits(8) for _ in range(512)))
put("image", "wrong_magic.png", b"\x89PNX" + png(8, 8)[4:])
put("image", "huge_header.png", png(1, 1, ihdr_override=struct.pack(">IIBBBBB", 100000, 100000,
                                                                     8, 2, 0, 0, 0)))
put("image", "bad_crc.png", png(8, 8)[:-20] + b"\x00\x00\x00\x00" + png(8, 8)[-16:])
put("image", "garbage.exr", b"\x76\x2f\x31\x01" + bytes(rng.getrandbits(8) for _ in range(300)))

# The render's memory estimate (cli/render_job.cpp CheckRenderMemory): 10^7 photons x 64 bounces.
put("scene", "memory_estimate_over_limit.json",
    scene(render=RENDER.replace('"photons": 20', '"photons": 10000000').replace(
        '"seed": 3', '"seed": 3, "max_bounces": 64')))

# Found by fuzz/fuzz_mesh: a binary PLY whose header never ends made assimp scan for > 10 s.
put("mesh", "ply_no_end_header.ply",
    b"ply\nformat binary_little_endian 1.0\nelement vertex 100000\nproperty float x\n"
    b"property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
    b"d_eedhaner\n" + b"\x00" * 14 + b"\x80?" + b"\x00" * 14 + b"\x80?" + b"\x00" * 4)

# Found by fuzz/fuzz_mesh: a malformed element count ("10nary_l0000") crashed assimp (SEGV).
put("mesh", "ply_malformed_vertex_count.ply",
    b"ply\nformat binary_little_endian 1.0\nelement vertex 10nary_l0000\nproperty float x\n"
    b"property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
    b"end_header\n" + b"\x00" * 64)

# Found by fuzz/fuzz_spheres: a number too large for a double threw nlohmann's out_of_range,
# which escaped ParseSphereFile (only parse_error was caught).
put("spheres", "number_overflow.json", spheres(["[0, 0, 0, 11111111111111e111222222]"]))

# Materials of mesh files (docs/scene-format.md, "Materials of mesh files"), through scenes.
def png(width, height, rgb=(200, 50, 20)):
    """An 8-bit RGB PNG, every texel `rgb`."""
    import zlib

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data +
                struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    raw = b"".join(b"\0" + bytes(rgb) * width for _ in range(height))
    return (b"\x89PNG\r\n\x1a\n" +
            chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


UV_TRI = "v -1 0 -1\nv 1 0 -1\nv 0 0 1\nvt 0 0\nvt 1 0\nvt VT 1\nf 1/1 2/2 3/3\n"
put("mesh", "texel.png", png(2, 2))
put("mesh", "corrupt.png", png(2, 2)[:40])
put("mesh", "huge.png", png(8193, 1))
for name, image in [("missing", "none.png"), ("corrupt", "corrupt.png"), ("huge", "huge.png")]:
    put("mesh", "mtl_texture_" + name + ".mtl", "newmtl t\nKd 1 1 1\nmap_Kd " + image + "\n")
    put("mesh", "mtl_texture_" + name + ".obj",
        "mtllib mtl_texture_" + name + ".mtl\nusemtl t\n" + UV_TRI.replace("VT", "0"))
    put("scene", "mtl_texture_" + name + ".json",
        scene([FLOOR, LIGHT, mesh_obj("../mesh/mtl_texture_" + name + ".obj")]))
put("mesh", "mtl_nan_uv.mtl", "newmtl t\nmap_Kd texel.png\n")
put("mesh", "mtl_nan_uv.obj", "mtllib mtl_nan_uv.mtl\nusemtl t\n" + UV_TRI.replace("VT", "nan"))
put("scene", "mtl_nan_uv.json", scene([FLOOR, LIGHT, mesh_obj("../mesh/mtl_nan_uv.obj")]))
put("mesh", "mtl_kd_out_of_range.mtl", "newmtl t\nKd 0.5 1.5 0\n")
put("mesh", "mtl_kd_out_of_range.obj",
    "mtllib mtl_kd_out_of_range.mtl\nusemtl t\n" + UV_TRI.replace("VT", "0"))
put("scene", "mtl_kd_out_of_range.json",
    scene([FLOOR, LIGHT, mesh_obj("../mesh/mtl_kd_out_of_range.obj")]))
put("mesh", "ply_colour_out_of_range.ply",
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "property float red\nproperty float green\nproperty float blue\nelement face 1\n"
    "property list uchar int vertex_indices\nend_header\n"
    "-1 0 -1 0.5 0.5 0.5\n1 0 -1 2.5 0 0\n0 0 1 0 0 1\n3 0 1 2\n")
put("scene", "ply_colour_out_of_range.json",
    scene([FLOOR, LIGHT, mesh_obj("../mesh/ply_colour_out_of_range.ply")]))
