// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Mesh import through assimp (OBJ, PLY, OFF, STL, glTF, ...) and a plain OFF writer.
#include <assimp/DefaultLogger.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <system_error>

#include "core/file.h"
#include "core/log.h"
#include "mesh/triangle_mesh.h"

namespace sphocc {
namespace fs = std::filesystem;
namespace {

void Collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, TriangleMesh& out,
             size_t* nNonTriangles, int depth) {
    if (depth > 256) return;  // malformed node graphs cannot recurse without bound
    aiMatrix4x4 m = parent * node->mTransformation;
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
        if (node->mMeshes[k] >= scene->mNumMeshes) continue;
        const aiMesh* mesh = scene->mMeshes[node->mMeshes[k]];
        uint32_t base = static_cast<uint32_t>(out.positions.size());
        for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
            aiVector3D p = m * mesh->mVertices[v];
            out.positions.push_back({p.x, p.y, p.z});
        }
        for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
            const aiFace& face = mesh->mFaces[f];
            if (face.mNumIndices != 3) {
                ++*nNonTriangles;
                continue;
            }
            out.triangles.push_back(
                {base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
        }
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) {
        Collect(scene, node->mChildren[c], m, out, nNonTriangles, depth + 1);
    }
}

}  // namespace

Result<TriangleMesh> LoadMesh(const fs::path& file) {
    std::error_code ec;
    const std::string where = file.string();
    if (!fs::exists(file, ec)) return MakeError(where, "no such file");
    if (fs::is_directory(file, ec)) return MakeError(where, "is a directory, not a mesh file");
    {
        std::ifstream probe(file, std::ios::binary);
        if (!probe) return MakeError(where, "cannot open for reading");
    }
    if (fs::file_size(file, ec) == 0) return MakeError(where, "empty file");

    Assimp::Importer importer;
    // Triangulate polygons, merge identical vertices, and drop points and lines.
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                           aiProcess_SortByPType | aiProcess_FindDegenerates;
    const aiScene* scene = importer.ReadFile(file.string(), flags);
    if (!scene || !scene->mRootNode) {
        std::string msg = importer.GetErrorString();
        for (char& c : msg) {
            if (c == '\n' || c == '\r') c = ' ';
        }
        return MakeError(where, "cannot read mesh: " + (msg.empty() ? std::string("unknown format") : msg));
    }
    TriangleMesh mesh;
    mesh.name = file.stem().string();
    size_t nNonTriangles = 0;
    Collect(scene, scene->mRootNode, aiMatrix4x4(), mesh, &nNonTriangles, 0);
    if (nNonTriangles > 0) {
        LogWarning("%s: ignored %zu points or lines", where.c_str(), nNonTriangles);
    }
    size_t nDropped = 0;
    SPHOCC_TRY_STATUS(ValidateMesh(mesh, where, &nDropped));
    if (nDropped > 0) LogWarning("%s: dropped %zu zero-area triangles", where.c_str(), nDropped);
    return mesh;
}

Status SaveOff(const TriangleMesh& mesh, const fs::path& file) {
    std::ostringstream out;
    out.precision(9);
    out << "OFF\n" << mesh.positions.size() << " " << mesh.triangles.size() << " 0\n";
    for (const auto& p : mesh.positions) out << p.x << " " << p.y << " " << p.z << "\n";
    for (const auto& t : mesh.triangles) out << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
    return WriteFileAtomic(file, out.str());
}

}  // namespace sphocc
