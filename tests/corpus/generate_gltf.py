#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Regenerates the glTF part of the bad-input corpus (tests/corpus/gltf/): small hostile glTF
# scenes that tests/e2e/bad_input renders (docs/gltf.md). Deterministic; run from anywhere.
import base64
import copy
import json
import os
import struct

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "gltf")

# One triangle facing +z, lit by itself (emissive): the smallest scene that renders.
V = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
BLOB = b"".join(struct.pack("<3f", *p) for p in V)
GOOD = {
    "asset": {"version": "2.0"},
    "scene": 0,
    "scenes": [{"nodes": [0, 1]}],
    "nodes": [{"name": "tri", "mesh": 0}, {"name": "cam", "camera": 0, "translation": [0.3, 0.3, 3]}],
    "cameras": [{"name": "main", "type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
    "materials": [{"emissiveFactor": [1, 1, 1]}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                   "min": [0, 0, 0], "max": [1, 1, 0]}],
    "bufferViews": [{"buffer": 0, "byteLength": len(BLOB)}],
    "buffers": [{"byteLength": len(BLOB),
                 "uri": "data:application/octet-stream;base64," + base64.b64encode(BLOB).decode()}],
}


def put(name, data):
    os.makedirs(ROOT, exist_ok=True)
    with open(os.path.join(ROOT, name), "wb" if isinstance(data, bytes) else "w") as f:
        f.write(data)


def variant(name, change):
    doc = copy.deepcopy(GOOD)
    change(doc)
    put(name, json.dumps(doc) + "\n")


def glb(doc, length=None):
    """A GLB file: the document as its JSON chunk, the buffer as its BIN chunk."""
    doc = copy.deepcopy(doc)
    del doc["buffers"][0]["uri"]
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    blob = BLOB + b"\0" * (-len(BLOB) % 4)
    body = (struct.pack("<II", len(text), 0x4E4F534A) + text +
            struct.pack("<II", len(blob), 0x004E4942) + blob)
    return struct.pack("<4sII", b"glTF", 2, length if length is not None else 12 + len(body)) + body


put("good_triangle.gltf", json.dumps(GOOD) + "\n")
put("malformed.gltf", json.dumps(GOOD)[:200])
variant("zero_yfov.gltf", lambda d: d["cameras"][0]["perspective"].update(yfov=0))
# JSON has no NaN: a number too large for a double is read as infinity.
put("inf_translation.gltf",
    json.dumps(GOOD).replace('"translation": [0.3, 0.3, 3]', '"translation": [1e999, 0.3, 3]'))
put("nan_literal.gltf", json.dumps(GOOD).replace("[0.3, 0.3, 3]", "[NaN, 0.3, 3]"))


def matrix_overflow(d):  # each matrix finite, their product not
    big = [1e300, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
    d["nodes"][1] = {"name": "cam", "camera": 0, "matrix": big}
    d["nodes"][0].update(matrix=big, children=[1])
    d["scenes"][0]["nodes"] = [0]


def node_cycle(d):
    d["nodes"][0]["children"] = [1]
    d["nodes"][1]["children"] = [0]


def with_light(d, light, index=0):
    d["nodes"].append({"name": "lamp", "translation": [0, 1, 0],
                       "extensions": {"KHR_lights_punctual": {"light": index}}})
    d["scenes"][0]["nodes"].append(len(d["nodes"]) - 1)
    d["extensions"] = {"KHR_lights_punctual": {"lights": [light]}}


def no_emitter(d):  # only a directional light, which is not supported
    del d["materials"][0]["emissiveFactor"]
    with_light(d, {"type": "directional"})


variant("matrix_overflow.gltf", matrix_overflow)
variant("node_cycle.gltf", node_cycle)
variant("mesh_index_out_of_range.gltf", lambda d: d["nodes"][0].update(mesh=5))
variant("camera_scale_zero.gltf", lambda d: d["nodes"][1].update(scale=[0, 0, 0]))
variant("no_emitter.gltf", no_emitter)
variant("light_index_out_of_range.gltf", lambda d: with_light(d, {"type": "point"}, index=4))
variant("light_spot_cones_reversed.gltf", lambda d: with_light(
    d, {"type": "spot", "spot": {"innerConeAngle": 0.8, "outerConeAngle": 0.5}}))
variant("light_negative_intensity.gltf",
        lambda d: with_light(d, {"type": "point", "intensity": -3}))
variant("light_unknown_type.gltf", lambda d: with_light(d, {"type": "area"}))
variant("version_1.gltf", lambda d: d["asset"].update(version="1.0"))
variant("missing_buffer.gltf", lambda d: d["buffers"][0].update(uri="missing.bin"))
variant("accessor_past_buffer.gltf", lambda d: d["accessors"][0].update(count=3000))
put("length_mismatch.glb", glb(GOOD, length=999))
put("good_triangle.glb", glb(GOOD))


# Textures (docs/gltf.md, "Textures"): the triangle with texture coordinates and a 2 x 2 PNG.
def png(width, height, rgb=(200, 50, 20)):
    """An 8-bit RGB PNG, every texel `rgb`."""
    import zlib

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data +
                struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    raw = b"".join(b"\0" + bytes(rgb) * width for _ in range(height))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def data_uri(data, kind="image/png"):
    return "data:" + kind + ";base64," + base64.b64encode(data).decode()


UV = [(0, 0), (1, 0), (0, 1)]


def textured(d, image=None, uv=UV):
    blob = BLOB + b"".join(struct.pack("<2f", *t) for t in uv)
    d["buffers"][0] = {"byteLength": len(blob), "uri": data_uri(blob, "application/octet-stream")}
    d["bufferViews"] = [{"buffer": 0, "byteLength": len(BLOB)},
                        {"buffer": 0, "byteOffset": len(BLOB), "byteLength": 8 * len(uv)}]
    d["accessors"].append({"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"})
    d["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = 1
    d["materials"][0]["pbrMetallicRoughness"] = {"baseColorTexture": {"index": 0}}
    d["textures"] = [{"source": 0, "sampler": 0}]
    d["samplers"] = [{"wrapS": 33071, "wrapT": 33648}]
    d["images"] = [{"uri": data_uri(image if image is not None else png(2, 2))}]


variant("good_textured.gltf", textured)
variant("texture_missing_file.gltf",
        lambda d: (textured(d), d["images"][0].update(uri="missing.png")))
variant("texture_corrupt_png.gltf", lambda d: textured(d, image=png(2, 2)[:40]))
variant("texture_over_limit.gltf", lambda d: textured(d, image=png(8193, 1)))
variant("texture_texcoord_out_of_range.gltf",
        lambda d: (textured(d),
                   d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"].update(texCoord=1)))
variant("texture_index_out_of_range.gltf",
        lambda d: (textured(d),
                   d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"].update(index=3)))
variant("texture_nan_uv.gltf", lambda d: textured(d, uv=[(0, 0), (float("nan"), 0), (0, 1)]))
variant("texture_bad_wrap.gltf", lambda d: (textured(d), d["samplers"][0].update(wrapS=1234)))


# Vertex colours, texture transforms and emissive textures (docs/gltf.md).
def coloured(d, colours=((1, 0, 0), (0, 1, 0), (0, 0, 1)), component="<3f", **accessor):
    blob = BLOB + b"".join(struct.pack(component, *c) for c in colours)
    d["buffers"][0] = {"byteLength": len(blob), "uri": data_uri(blob, "application/octet-stream")}
    d["bufferViews"] = [{"buffer": 0, "byteLength": len(BLOB)},
                        {"buffer": 0, "byteOffset": len(BLOB), "byteLength": len(blob) - len(BLOB)}]
    d["accessors"].append(dict({"bufferView": 1, "componentType": 5126, "count": 3,
                                "type": "VEC3"}, **accessor))
    d["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = 1


def transformed(d, **transform):
    textured(d)
    d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"] = {
        "KHR_texture_transform": transform}
    d["extensionsUsed"] = ["KHR_texture_transform"]


variant("good_coloured.gltf", coloured)
variant("colour_byte_component.gltf",
        lambda d: coloured(d, ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0)), "<4b",
                           componentType=5120, normalized=True, type="VEC4"))
variant("colour_not_normalized.gltf",
        lambda d: coloured(d, ((255, 0, 0, 0), (0, 255, 0, 0), (0, 0, 255, 0)), "<4B",
                           componentType=5121, type="VEC4"))
variant("colour_index_out_of_range.gltf",
        lambda d: (coloured(d), d["meshes"][0]["primitives"][0]["attributes"].update(COLOR_0=7)))
variant("colour_nan.gltf", lambda d: coloured(d, ((1, 0, 0), (float("nan"), 0, 0), (0, 0, 1))))
variant("good_texture_transform.gltf",
        lambda d: transformed(d, offset=[0, 1], rotation=1.5707963, scale=[0.5, 0.5]))
variant("texture_transform_offset_over_limit.gltf",
        lambda d: transformed(d, offset=[1e10, 0]))
variant("texture_transform_rotation_string.gltf", lambda d: transformed(d, rotation="x"))
variant("extension_required_unsupported.gltf",
        lambda d: d.update(extensionsUsed=["KHR_draco_mesh_compression"],
                           extensionsRequired=["KHR_draco_mesh_compression"]))


def emissive_textured(d):
    textured(d)
    d["materials"][0]["emissiveTexture"] = {"index": 0}


variant("good_emissive_texture.gltf", emissive_textured)
