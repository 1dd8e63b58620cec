#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Writes the small glTF scenes of tests/scene and tests/e2e (docs/gltf.md) and, beside each, the
# same scene written as a sphocc scene file with OBJ meshes, for image comparisons. Transforms are
# chosen so that every world matrix is exact in binary: both readers then place every vertex at
# the same float position. Deterministic; run from anywhere.
import base64
import json
import math
import os
import struct

ROOT = os.path.dirname(os.path.abspath(__file__))

# Unit shapes, with the winding glTF and sphocc share (counter-clockwise seen from the front).
QUAD_V = [(-0.5, 0, -0.5), (0.5, 0, -0.5), (0.5, 0, 0.5), (-0.5, 0, 0.5)]  # faces +y
QUAD_T = [(0, 3, 2), (0, 2, 1)]
CUBE_V = [(x, y, z) for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]
CUBE_T = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
          (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
SHAPES = {"quad": (QUAD_V, QUAD_T), "cube": (CUBE_V, CUBE_T)}


def write(name, text):
    with open(os.path.join(ROOT, name), "w") as f:
        f.write(text)


def obj(shape):
    v, t = SHAPES[shape]
    lines = ["v %r %r %r" % p for p in v] + ["f %d %d %d" % (a + 1, b + 1, c + 1) for a, b, c in t]
    return "\n".join(lines) + "\n"


def gltf(nodes, roots, materials, cameras=(), extra=None):
    """nodes: dicts with an optional "shape" (quad or cube) for their mesh."""
    blob, views, accessors, meshes = b"", [], [], []
    for shape in ("quad", "cube"):
        v, t = SHAPES[shape]
        for data, kind, target in ((b"".join(struct.pack("<3f", *p) for p in v), "VEC3", 34962),
                                   (b"".join(struct.pack("<3H", *f) for f in t), "SCALAR", 34963)):
            views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data),
                          "target": target})
            blob += data + b"\0" * (-len(data) % 4)
        accessors.append({"bufferView": len(views) - 2, "componentType": 5126,
                          "count": len(v), "type": "VEC3",
                          "min": [min(p[k] for p in v) for k in range(3)],
                          "max": [max(p[k] for p in v) for k in range(3)]})
        accessors.append({"bufferView": len(views) - 1, "componentType": 5123,
                          "count": 3 * len(t), "type": "SCALAR"})
    mesh_of = {}
    out_nodes = []
    for n in nodes:
        n = dict(n)
        shape, material = n.pop("shape", None), n.pop("material", None)
        if shape is not None:
            key = (shape, material)
            if key not in mesh_of:
                k = ("quad", "cube").index(shape)
                prim = {"attributes": {"POSITION": 2 * k}, "indices": 2 * k + 1}
                if material is not None:
                    prim["material"] = material
                mesh_of[key] = len(meshes)
                meshes.append({"name": shape, "primitives": [prim]})
            n["mesh"] = mesh_of[key]
        out_nodes.append(n)
    doc = {"asset": {"version": "2.0", "generator": "tests/scene/gltf/generate.py"},
           "scene": 0, "scenes": [{"nodes": roots}], "nodes": out_nodes, "meshes": meshes,
           "materials": materials, "accessors": accessors, "bufferViews": views,
           "buffers": [{"byteLength": len(blob),
                        "uri": "data:application/octet-stream;base64," +
                               base64.b64encode(blob).decode()}]}
    if cameras:
        doc["cameras"] = list(cameras)
    doc.update(extra or {})
    return json.dumps(doc, indent=1) + "\n"


def rows(m):
    """A 4x4 row-major matrix from a glTF column-major list."""
    return [[m[4 * c + r] for c in range(4)] for r in range(4)]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def trs(t=(0, 0, 0), q=(0, 0, 0, 1), s=(1, 1, 1)):
    x, y, z, w = q
    r = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    return [[r[i][j] * s[j] for j in range(3)] + [t[i]] for i in range(3)] + [[0, 0, 0, 1]]


MATERIALS = [
    {"name": "white", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1],
                                               "metallicFactor": 0}},
    {"name": "red", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.05, 0.05, 1],
                                             "metallicFactor": 0}},
    {"name": "lamp", "emissiveFactor": [1, 1, 1],
     "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 8}},
     "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0}},
]
ALBEDO = [[0.8, 0.8, 0.8], [0.8, 0.05, 0.05], [0.5, 0.5, 0.5]]
EMISSION = [0, 0, 8]
FLOOR = {"name": "floor", "shape": "quad", "material": 0, "scale": [6, 6, 6]}
LIGHT = {"name": "light", "shape": "quad", "material": 2, "rotation": [1, 0, 0, 0],
         "translation": [0, 2.5, 0]}
YFOV = 0.7
MAIN = {"name": "main", "type": "perspective",
        "perspective": {"yfov": YFOV, "aspectRatio": 1.5, "znear": 0.1}}
TOP = {"name": "top", "type": "perspective", "perspective": {"yfov": 0.9, "znear": 0.1}}
S45 = math.sqrt(0.5)


def sphocc_scene(objects, camera, note, lights=None):
    """objects: (name, shape, material, world matrix rows); lights: the scene file's "lights"."""
    out = []
    for name, shape, material, m in objects:
        # The glTF reader's occluders: exact for emitters and flat objects, else spheres.
        o = {"name": name, "mesh": shape + ".obj", "matrix": m, "albedo": ALBEDO[material],
             "occluder": "exact" if EMISSION[material] or shape == "quad" else "spheres"}
        if EMISSION[material]:
            o["emission"] = EMISSION[material]
        out.append(o)
    scene = {"format": "sphocc-scene", "version": 4 if lights else 2, "description": note,
             "camera": camera, "objects": out}
    if lights:
        scene["lights"] = lights
    return json.dumps(scene, indent=1) + "\n"


def main_camera():
    # Node translation (0, 1, 6), no rotation: looking down -z; look_at a power of two (8) along.
    return {"position": [0, 1, 6], "look_at": [0, 1, -2], "up": [0, 1, 0],
            "fov_y_deg": YFOV * 180 / math.pi, "width": 512, "height": round(512 / 1.5)}


def main():
    for shape in SHAPES:
        write(shape + ".obj", obj(shape))
    # boxes.gltf: a red box on a white floor under an emissive quad; two cameras, a point light
    # and a spot light on a node whose matrix turns its -Z down (a quarter turn about x).
    nodes = [FLOOR, {"name": "red_box", "shape": "cube", "material": 1,
                     "translation": [0, 0.5, 0]}, LIGHT,
             {"name": "main_cam", "camera": 0, "translation": [0, 1, 6]},
             {"name": "top_cam", "camera": 1, "translation": [0, 8, 0],
              "rotation": [-S45, 0, 0, S45]},
             {"name": "lamp", "translation": [2, 2, 2],
              "extensions": {"KHR_lights_punctual": {"light": 0}}},
             {"name": "torch_node", "matrix": [1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, -1.5, 2, 0.5, 1],
              "extensions": {"KHR_lights_punctual": {"light": 1}}}]
    write("boxes.gltf", gltf(nodes, [0, 1, 2, 3, 4, 5, 6], MATERIALS, [MAIN, TOP], {
        "extensionsUsed": ["KHR_materials_emissive_strength", "KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"name": "lamp", "type": "point", "color": [1, 1, 0.5], "intensity": 10},
            {"name": "torch", "type": "spot", "intensity": 12,
             "spot": {"innerConeAngle": 30 * math.pi / 180,
                      "outerConeAngle": 45 * math.pi / 180}}]}}}))
    flo = trs(s=(6, 6, 6))
    light = trs(t=(0, 2.5, 0), q=(1, 0, 0, 0))
    write("boxes.json", sphocc_scene(
        [("floor", "quad", 0, flo), ("red_box", "cube", 1, trs(t=(0, 0.5, 0))),
         ("light", "quad", 2, light)], main_camera(), "boxes.gltf written as a sphocc scene",
        [{"name": "lamp", "type": "point", "position": [2, 2, 2], "intensity": [10, 10, 5]},
         {"name": "torch", "type": "spot", "position": [-1.5, 2, 0.5], "direction": [0, -1, 0],
          "intensity": 12, "inner_cone_deg": 30, "outer_cone_deg": 45}]))

    # hierarchy.gltf: a group node with a matrix (a quarter turn about y, scale 0.5, moved) whose
    # child box has a TRS (half turn about y, non-uniform scale) and a grandchild box of its own.
    group = [0, 0, -0.5, 0, 0, 0.5, 0, 0, 0.5, 0, 0, 0, -1, 0.25, 0.5, 1]  # column-major
    child = dict(t=(1, 0.5, 0), q=(0, 1, 0, 0), s=(1, 1.5, 2))
    grand = dict(t=(-2, 0, 1))
    nodes = [FLOOR, LIGHT,
             {"name": "group", "matrix": group, "children": [3]},
             {"name": "box", "shape": "cube", "translation": list(child["t"]),
              "rotation": list(child["q"]), "scale": list(child["s"]), "children": [4]},
             {"name": "box", "shape": "cube", "material": 1, "translation": list(grand["t"])},
             {"name": "main_cam", "camera": 0, "translation": [0, 1, 6]}]
    write("hierarchy.gltf", gltf(nodes, [0, 1, 2, 5], MATERIALS, [MAIN], {
        "extensionsUsed": ["KHR_materials_emissive_strength"]}))
    g = rows(group)
    c = mul(g, trs(**child))
    gc = mul(c, trs(**grand))
    write("hierarchy.json", sphocc_scene(
        [("floor", "quad", 0, flo), ("light", "quad", 2, light), ("box", "cube", 0, c),
         ("box#2", "cube", 1, gc)], main_camera(), "hierarchy.gltf written as a sphocc scene"))

    # no_camera.gltf: the floor and the light only; the default view frames them.
    write("no_camera.gltf", gltf([FLOOR, LIGHT], [0, 1], MATERIALS, (), {
        "extensionsUsed": ["KHR_materials_emissive_strength"]}))


main()
