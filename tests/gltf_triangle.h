// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The minimal glTF file of the glTF tutorials (one triangle, its buffer as a data URI), for tests
// of mesh import and of mesh-file materials.
#pragma once

#include <string>

namespace sphocc::test {

// `head` holds the file's first members: its scene, scenes, nodes, meshes (and materials), each
// followed by a comma; the triangle's buffer, views and accessors follow.
inline std::string GltfTriangle(const std::string& head) {
    return "{" + head + R"(
  "buffers": [{"uri": "data:application/octet-stream;base64,AAABAAIAAAAAAAAAAAAAAAAAAAAAAIA/AAAAAAAAAAAAAAAAAACAPwAAAAA=",
               "byteLength": 44}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 6, "target": 34963},
                  {"buffer": 0, "byteOffset": 8, "byteLength": 36, "target": 34962}],
  "accessors": [{"bufferView": 0, "byteOffset": 0, "componentType": 5123, "count": 3,
                 "type": "SCALAR", "max": [2], "min": [0]},
                {"bufferView": 1, "byteOffset": 0, "componentType": 5126, "count": 3,
                 "type": "VEC3", "max": [1, 1, 0], "min": [0, 0, 0]}],
  "asset": {"version": "2.0"}})";
}

}  // namespace sphocc::test
