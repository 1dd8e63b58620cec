// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Mesh import through assimp (OBJ, PLY, OFF, STL, glTF, ...) and a plain OFF writer.
#include <algorithm>
#include <assimp/DefaultIOStream.h>
#include <assimp/DefaultIOSystem.h>
#include <assimp/DefaultLogger.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string_view>
#include <sys/stat.h>
#include <system_error>
#include <unistd.h>
#include <vector>

#include <sphocc/core/file.h>
#include <sphocc/core/log.h>
#include <sphocc/mesh/mesh_surface.h>
#include <sphocc/mesh/triangle_mesh.h>

namespace sphocc {
namespace fs = std::filesystem;
namespace {

// Every node's meshes, with the node transforms, into `out`; with `surface`, also each
// triangle's material and its corners' first texture coordinates and (with colours) vertex
// colours, their absence filled with (0, 0) and white while another mesh of the file has them.
// One triangle's surface data (the n-th triangle of the mesh being collected).
void AddSurface(const aiMesh& mesh, const aiFace& face, bool colours, size_t n,
                MeshSurface& surface) {
    surface.material.push_back(mesh.mMaterialIndex);
    const aiVector3D* uv = mesh.mTextureCoords[0];
    if (uv && surface.uv.empty()) surface.uv.resize(n - 1, {});
    if (uv || !surface.uv.empty()) {
        std::array<Vec2f, 3> c{};
        for (int k = 0; uv && k < 3; ++k) {
            c[size_t(k)] = Vec2f(uv[face.mIndices[k]].x, uv[face.mIndices[k]].y);
        }
        surface.uv.push_back(c);
    }
    const aiColor4D* col = colours ? mesh.mColors[0] : nullptr;
    if (col && surface.colour.empty()) {
        surface.colour.resize(n - 1, {Vec3f(1.0f), Vec3f(1.0f), Vec3f(1.0f)});
    }
    if (col || !surface.colour.empty()) {
        std::array<Vec3f, 3> c{Vec3f(1.0f), Vec3f(1.0f), Vec3f(1.0f)};
        for (int k = 0; col && k < 3; ++k) {
            const aiColor4D& v = col[face.mIndices[k]];
            c[size_t(k)] = Vec3f(v.r, v.g, v.b);
        }
        surface.colour.push_back(c);
    }
}

void Collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, TriangleMesh& out,
             size_t* nNonTriangles, int depth, MeshSurface* surface = nullptr,
             bool colours = false) {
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
            if (surface) AddSurface(*mesh, face, colours, out.triangles.size(), *surface);
        }
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) {
        Collect(scene, node->mChildren[c], m, out, nNonTriangles, depth + 1, surface, colours);
    }
}

// The triangles Collect() would copy out of the node tree below `node`: every node's meshes
// count once per node that uses them (instancing: a small file can name one mesh from many
// nodes). Saturates at `cap` + 1, so that no sum overflows.
uint64_t CountTriangles(const aiScene* scene, const aiNode* node, uint64_t cap, int depth) {
    if (depth > 256) return 0;
    uint64_t n = 0;
    for (unsigned k = 0; k < node->mNumMeshes && n <= cap; ++k) {
        if (node->mMeshes[k] >= scene->mNumMeshes) continue;
        const aiMesh* mesh = scene->mMeshes[node->mMeshes[k]];
        for (unsigned f = 0; f < mesh->mNumFaces; ++f) n += mesh->mFaces[f].mNumIndices == 3;
    }
    for (unsigned c = 0; c < node->mNumChildren && n <= cap; ++c) {
        n += CountTriangles(scene, node->mChildren[c], cap, depth + 1);
    }
    return std::min(n, cap + 1);
}

Status TriangleLimit(uint64_t n, size_t maxTriangles, const std::string& where,
                     const std::string& what) {
    if (n <= maxTriangles) return {};
    return MakeError(where, what + GroupedCount(n) + " triangles, over the limit of " +
                                GroupedCount(maxTriangles));
}

// The surface data of the triangles kept (their indices before, in order).
void KeepSurface(MeshSurface& surface, const std::vector<uint32_t>& kept) {
    auto keep = [&](auto& v) {
        if (v.empty()) return;
        for (size_t i = 0; i < kept.size(); ++i) v[i] = v[kept[i]];
        v.resize(kept.size());
    };
    keep(surface.material);
    keep(surface.uv);
    keep(surface.colour);
}

// Vertices at the same position (exactly: +0 and -0 alike) become one, the first of them; the
// positions keep their order of first use. Assimp's JoinIdenticalVertices is not used: it joins
// vertices closer than an absolute 1e-5, which collapsed the triangles of a mesh smaller than
// about 1e-5 into "zero-area" ones (docs/robustness.md, Coordinates), and it keeps vertices
// apart that differ only in their normals or texture coordinates. Positions must be finite.
void WeldIdenticalPositions(TriangleMesh& mesh) {
    const std::vector<Vec3f>& p = mesh.positions;
    std::vector<uint32_t> order(p.size());
    for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    auto less = [&](uint32_t a, uint32_t b) {
        if (p[a].x != p[b].x) return p[a].x < p[b].x;
        if (p[a].y != p[b].y) return p[a].y < p[b].y;
        if (p[a].z != p[b].z) return p[a].z < p[b].z;
        return a < b;
    };
    std::sort(order.begin(), order.end(), less);
    std::vector<uint32_t> first(p.size());  // the first vertex at each one's position
    for (size_t k = 0; k < order.size(); ++k) {
        const bool same = k > 0 && p[order[k]] == p[order[k - 1]];
        first[order[k]] = same ? first[order[k - 1]] : order[k];
    }
    constexpr uint32_t kUnused = 0xffffffffu;
    std::vector<uint32_t> index(p.size(), kUnused);
    std::vector<Vec3f> kept;
    for (auto& t : mesh.triangles) {
        for (uint32_t& v : t) {
            uint32_t& slot = index[first[v]];
            if (slot == kUnused) {
                slot = uint32_t(kept.size());
                kept.push_back(p[first[v]]);
            }
            v = slot;
        }
    }
    mesh.positions = std::move(kept);
}

// Structure checks of ASCII OFF and PLY files before assimp sees them. Assimp 5.2's readers trust
// the header counts and the face indices (all found by fuzz/fuzz_mesh and the bad-input corpus,
// tests/corpus/mesh): an OFF header declaring more faces than the file holds aborts the process
// (an internal assertion; counts_too_many_faces.off) or spins for many seconds
// (header_claims_60M_faces.off); an out-of-range PLY index crashes (index_out_of_range.ply); an
// out-of-range OFF index and a truncated ASCII PLY are accepted silently (index_out_of_range.off,
// counts_mismatch.ply); "nan" in an OFF file is read as 0 (nan_coord.off); a PLY header without
// end_header makes the reader scan for many seconds (ply_no_end_header.ply). Only what these
// functions understand is checked; anything else (binary files, unusual headers) is left to
// assimp.

// Non-empty lines of a text without their '#' comments, split into tokens.
class TokenLines {
  public:
    explicit TokenLines(const std::string& text) : text_(text) {}
    bool Next() {
        while (pos_ < text_.size()) {
            size_t end = text_.find('\n', pos_);
            if (end == std::string::npos) end = text_.size();
            std::string_view line(text_.data() + pos_, end - pos_);
            pos_ = end + 1;
            ++line_;
            if (size_t hash = line.find('#'); hash != std::string_view::npos) {
                line = line.substr(0, hash);
            }
            tokens.clear();
            size_t i = 0;
            while (i < line.size()) {
                while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
                size_t j = i;
                while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
                if (j > i) tokens.push_back(line.substr(i, j - i));
                i = j;
            }
            if (!tokens.empty()) return true;
        }
        return false;
    }
    std::vector<std::string_view> tokens;
    size_t Line() const { return line_; }  // 1-based line number of `tokens`

  private:
    const std::string& text_;
    size_t pos_ = 0, line_ = 0;
};

bool ParseCount(std::string_view t, size_t* n) {
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), *n);
    return ec == std::errc() && p == t.data() + t.size();
}

// A decimal number as mesh files write them ("nan", "inf" and garbage are not).
bool IsFiniteNumber(std::string_view t) {
    if (!t.empty() && t[0] == '+') t.remove_prefix(1);
    double x = 0;
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
    return ec == std::errc() && p == t.data() + t.size() && std::isfinite(x);
}

// Bounds on the polygons a file may hand to assimp's triangulation (aiProcess_Triangulate), whose
// ear clipping takes time quadratic in a polygon's vertex count: one OBJ face of 100,000
// vertices kept it busy for minutes (regression case obj_huge_polygon.obj, made at test time).
// A face may have at most kMaxPolygonVertices vertices, and the faces of more than
// kLargePolygonVertices hold at most kMaxLargePolygonVertices vertices in all, so the
// triangulation's work stays within a small multiple of the file's size (the faces of up to
// kLargePolygonVertices vertices cost at most that many times their vertex count) plus about
// kMaxLargePolygonVertices x kMaxPolygonVertices steps (a second or two).
constexpr size_t kMaxPolygonVertices = 1024;
constexpr size_t kLargePolygonVertices = 32;
constexpr size_t kMaxLargePolygonVertices = 65536;

class PolygonBudget {
  public:
    // A face of n vertices; `face` names it in the message ("OFF face 3", "line 12: face").
    Status Add(size_t n, const std::string& where, const std::string& face) {
        if (n > kMaxPolygonVertices) {
            return MakeError(where, face + " has " + std::to_string(n) + " vertices, more than " +
                                        std::to_string(kMaxPolygonVertices) +
                                        ", the limit for one polygon");
        }
        if (n > kLargePolygonVertices) {
            large_ += n;
            if (large_ > kMaxLargePolygonVertices) {
                return MakeError(where, face + ": the faces of more than " +
                                            std::to_string(kLargePolygonVertices) +
                                            " vertices hold more than " +
                                            std::to_string(kMaxLargePolygonVertices) +
                                            " vertices in all, the limit");
            }
        }
        return {};
    }

  private:
    size_t large_ = 0;
};

// A text format must not hold NUL bytes in its first `n` bytes: assimp 5.2's text readers stop
// at a NUL and then trip their own assertions on the half-read mesh (fuzz_mesh; regression case
// off_nul_byte.off).
Status CheckText(std::string_view text, size_t n, const std::string& where) {
    const size_t nul = text.substr(0, n).find('\0');
    if (nul == std::string_view::npos) return {};
    return MakeError(where, "NUL byte at offset " + std::to_string(nul) + " in a text mesh file");
}

Status CheckOffStructure(const std::string& text, const std::string& where, size_t maxTriangles) {
    TokenLines lines(text);
    if (!lines.Next()) return {};
    std::string_view magic = lines.tokens[0];
    // assimp 5.2 takes the first line of a .off file as the header whatever it holds (a file
    // without the keyword loses its counts line and can crash the reader: fuzz_mesh; regression
    // case off_no_keyword.off), so the keyword is required.
    if (magic != "OFF" && magic != "COFF" && magic != "NOFF" && magic != "CNOFF" &&
        magic != "STOFF") {
        return MakeError(
            where, "OFF file starts with '" + Excerpt(magic) + "', not an OFF header keyword");
    }
    size_t first = 1;
    if (lines.tokens.size() > 1 && lines.tokens[1] == "BINARY") return {};
    if (lines.tokens.size() == 1) {
        if (!lines.Next()) return MakeError(where, "OFF file ends after its header keyword");
        first = 0;
    }
    const auto& tk = lines.tokens;
    size_t nVertices = 0, nFaces = 0;
    if (tk.size() < first + 2 || !ParseCount(tk[first], &nVertices) ||
        !ParseCount(tk[first + 1], &nFaces)) {
        return MakeError(where, "OFF header must give the vertex and face counts");
    }
    // Each face gives at least one triangle: a header past the limit is refused before the
    // faces are read or assimp allocates them.
    SPHOCC_TRY_STATUS(TriangleLimit(nFaces, maxTriangles, where, "OFF header declares at least "));
    for (size_t i = 0; i < nVertices; ++i) {
        if (!lines.Next()) {
            return MakeError(where, "OFF header declares " + std::to_string(nVertices) +
                                        " vertices but the file ends after " + std::to_string(i));
        }
        if (tk.size() < 3) {
            return MakeError(where,
                             "OFF vertex " + std::to_string(i) + " has fewer than 3 coordinates");
        }
        for (int k = 0; k < 3; ++k) {
            if (!IsFiniteNumber(tk[k])) {
                return MakeError(where, "OFF vertex " + std::to_string(i) + " coordinate '" +
                                            Excerpt(tk[k]) + "' is not a finite number");
            }
        }
    }
    PolygonBudget polygons;
    for (size_t f = 0; f < nFaces; ++f) {
        if (!lines.Next()) {
            return MakeError(where, "OFF header declares " + std::to_string(nFaces) +
                                        " faces but the file ends after " + std::to_string(f));
        }
        size_t k = 0;
        if (!ParseCount(tk[0], &k)) {
            return MakeError(
                where, "OFF face " + std::to_string(f) + " does not start with a vertex count");
        }
        // assimp 5.2 skips a face of no vertices but still counts it, and then reads past its
        // face array when more lines follow (fuzz_mesh; regression case off_face_no_vertices.off).
        if (k == 0) return MakeError(where, "OFF face " + std::to_string(f) + " has no vertices");
        SPHOCC_TRY_STATUS(polygons.Add(k, where, "OFF face " + std::to_string(f)));
        if (tk.size() < k + 1) {
            return MakeError(where, "OFF face " + std::to_string(f) + " declares " +
                                        std::to_string(k) + " vertices but lists " +
                                        std::to_string(tk.size() - 1));
        }
        for (size_t j = 1; j <= k; ++j) {
            size_t index = 0;
            if (!ParseCount(tk[j], &index) || index >= nVertices) {
                return MakeError(where, "OFF face " + std::to_string(f) + " has vertex index '" +
                                            Excerpt(tk[j]) + "', not in [0, " +
                                            std::to_string(nVertices) + ")");
            }
        }
    }
    return {};
}

// PLY header declarations, for the structure checks.
struct PlyScalar {
    int size = 0;  // bytes
    bool isFloat = false, isSigned = false;
};
struct PlyProperty {
    bool list = false;
    PlyScalar count, item;  // a scalar's type is `item`
};
struct PlyElement {
    std::string name;
    size_t count = 0;
    std::vector<PlyProperty> properties;
    int indexList = -1;  // the vertex_indices / vertex_index list property
};

bool PlyType(std::string_view t, PlyScalar* type) {
    static const struct {
        const char* name;
        PlyScalar type;
    } kTypes[] = {
        {"char", {1, false, true}},    {"int8", {1, false, true}},    {"uchar", {1, false, false}},
        {"uint8", {1, false, false}},  {"short", {2, false, true}},   {"int16", {2, false, true}},
        {"ushort", {2, false, false}}, {"uint16", {2, false, false}}, {"int", {4, false, true}},
        {"int32", {4, false, true}},   {"uint", {4, false, false}},   {"uint32", {4, false, false}},
        {"float", {4, true, true}},    {"float32", {4, true, true}},  {"double", {8, true, true}},
        {"float64", {8, true, true}}};
    for (const auto& k : kTypes) {
        if (t == k.name) {
            *type = k.type;
            return true;
        }
    }
    return false;
}

// An integer of the given PLY type at body[at] (false for floating-point types and negative
// values).
bool ReadPlyCount(std::string_view body, size_t at, const PlyScalar& type, bool bigEndian,
                  uint64_t* value) {
    if (type.isFloat) return false;
    uint64_t v = 0;
    for (int b = 0; b < type.size; ++b) {
        const int k = bigEndian ? b : type.size - 1 - b;
        v = v << 8 | static_cast<unsigned char>(body[at + size_t(k)]);
    }
    if (type.isSigned && (v >> (8 * type.size - 1)) != 0) return false;
    *value = v;
    return true;
}

// Binary PLY: the body must hold every element the header declares, list counts must be
// non-negative integers, and face indices must name existing vertices.
Status CheckPlyBinaryBody(std::string_view body, const std::vector<PlyElement>& elements,
                          bool bigEndian, const std::string& where) {
    size_t nVertices = 0;
    for (const PlyElement& e : elements) {
        if (e.name == "vertex") nVertices = e.count;
    }
    size_t at = 0;
    PolygonBudget polygons;
    auto tooShort = [&](const PlyElement& e, size_t i) {
        return MakeError(where,
                         "PLY header declares " + std::to_string(e.count) + " " + Excerpt(e.name) +
                             " elements but the binary body ends in element " + std::to_string(i));
    };
    for (const PlyElement& e : elements) {
        // Elements of scalars only: one size check for all of them.
        bool scalars = true;
        size_t stride = 0;
        for (const PlyProperty& p : e.properties) {
            scalars = scalars && !p.list;
            stride += size_t(p.item.size);
        }
        if (scalars) {
            if (stride > 0 && e.count > (body.size() - at) / stride) {
                return tooShort(e, (body.size() - at) / stride);
            }
            at += e.count * stride;
            continue;
        }
        for (size_t i = 0; i < e.count; ++i) {
            for (size_t p = 0; p < e.properties.size(); ++p) {
                const PlyProperty& prop = e.properties[p];
                if (!prop.list) {
                    if (body.size() - at < size_t(prop.item.size)) return tooShort(e, i);
                    at += size_t(prop.item.size);
                    continue;
                }
                uint64_t n = 0;
                if (body.size() - at < size_t(prop.count.size)) return tooShort(e, i);
                if (!ReadPlyCount(body, at, prop.count, bigEndian, &n)) {
                    return MakeError(where, "PLY " + Excerpt(e.name) + " " + std::to_string(i) +
                                                " has a negative or non-integer list count");
                }
                at += size_t(prop.count.size);
                if (n > (body.size() - at) / size_t(prop.item.size)) return tooShort(e, i);
                if (int(p) == e.indexList && e.name == "face" && n == 0) {
                    return MakeError(where, "PLY face " + std::to_string(i) + " has no vertices");
                }
                if (int(p) == e.indexList && e.name == "face") {
                    SPHOCC_TRY_STATUS(
                        polygons.Add(size_t(n), where, "PLY face " + std::to_string(i)));
                    for (uint64_t j = 0; j < n; ++j) {
                        uint64_t index = 0;
                        if (!ReadPlyCount(body, at + j * size_t(prop.item.size), prop.item,
                                          bigEndian, &index) ||
                            index >= nVertices) {
                            return MakeError(where, "PLY face " + std::to_string(i) +
                                                        " has a vertex index not in [0, " +
                                                        std::to_string(nVertices) + ")");
                        }
                    }
                }
                at += size_t(n) * size_t(prop.item.size);
            }
        }
    }
    return {};
}

// ASCII PLY: element counts against the body, and face indices against the vertex count.
Status CheckPlyStructure(const std::string& text, const std::string& where) {
    TokenLines lines(text);
    const auto& tk = lines.tokens;
    // assimp takes a .ply file (or one that starts with "ply") as PLY whatever follows the magic,
    // so the checks below must not be skipped for a garbled first line (fuzz_mesh; regression
    // case ply_garbled_magic.ply).
    if (!lines.Next() || tk.size() != 1 || tk[0] != "ply") {
        return MakeError(where, "PLY file does not start with a line 'ply'");
    }
    std::vector<PlyElement> elements;
    bool ascii = false, bigEndian = false, ended = false, badType = false, hasFormat = false;
    std::string typeName;
    // The header is read strictly: assimp 5.2 reads a garbled format name or an unknown header
    // line its own way, and a body checked under another reading than assimp's is no check
    // (fuzz_mesh; regression case ply_garbled_format.ply).
    size_t headerLine = 1;
    while (lines.Next()) {
        ++headerLine;
        if (tk[0] == "format") {
            if (tk.size() != 3 || (tk[1] != "ascii" && tk[1] != "binary_little_endian" &&
                                   tk[1] != "binary_big_endian")) {
                return MakeError(where, "PLY header line " + std::to_string(headerLine) +
                                            ": format must be ascii, binary_little_endian or "
                                            "binary_big_endian with a version");
            }
            hasFormat = true;
            ascii = tk[1] == "ascii";
            bigEndian = tk[1] == "binary_big_endian";
        } else if (tk[0] == "comment" || tk[0] == "obj_info") {
            continue;
        } else if (tk[0] != "element" && tk[0] != "property" && tk[0] != "end_header") {
            return MakeError(where, "PLY header line " + std::to_string(headerLine) +
                                        ": unknown keyword '" + Excerpt(tk[0]) + "'");
        } else if (tk[0] == "element" && tk.size() != 3) {
            return MakeError(where, "PLY header line " + std::to_string(headerLine) +
                                        ": an element needs a name and a count");
        } else if (tk[0] == "property" && elements.empty()) {
            return MakeError(where, "PLY header line " + std::to_string(headerLine) +
                                        ": a property before any element");
        } else if (tk[0] == "element") {
            PlyElement e;
            e.name = std::string(tk[1]);
            // assimp reads a malformed count by its leading digits and then crashes
            // (fuzz_mesh; regression case ply_malformed_vertex_count.ply).
            if (!ParseCount(tk[2], &e.count)) {
                return MakeError(where, "PLY element '" + Excerpt(e.name) +
                                            "' has a malformed count '" + Excerpt(tk[2]) + "'");
            }
            elements.push_back(e);
        } else if (tk[0] == "property") {
            PlyElement& e = elements.back();
            PlyProperty prop;
            prop.list = tk.size() > 1 && tk[1] == "list";
            if (tk.size() != (prop.list ? 5u : 3u)) {
                return MakeError(where, "PLY header line " + std::to_string(headerLine) +
                                            ": a property needs a type and a name (a list: two "
                                            "types and a name)");
            }
            if (prop.list && tk.size() >= 5 &&
                (tk[4] == "vertex_indices" || tk[4] == "vertex_index")) {
                e.indexList = int(e.properties.size());
            }
            // The binary layout: sizes of the scalar, or of the list's count and items.
            if (!badType) {
                const bool ok = prop.list ? tk.size() >= 4 && PlyType(tk[2], &prop.count) &&
                                                PlyType(tk[3], &prop.item)
                                          : tk.size() >= 2 && PlyType(tk[1], &prop.item);
                if (!ok) {
                    badType = true;
                    typeName = std::string(tk.size() >= 2 ? tk[prop.list && tk.size() >= 4 ? 3 : 1]
                                                          : std::string_view());
                }
            }
            e.properties.push_back(prop);
        } else if (tk[0] == "end_header") {
            ended = true;
            break;
        }
    }
    // Without end_header assimp 5.2 scans on for a very long time (fuzz_mesh; regression case
    // tests/corpus/mesh/ply_no_end_header.ply).
    if (!ended) return MakeError(where, "PLY header has no end_header line");
    if (!hasFormat) return MakeError(where, "PLY header has no format line");
    {
        const size_t headerEnd = text.find("end_header");
        SPHOCC_TRY_STATUS(CheckText(text, ascii ? text.size() : headerEnd, where));
    }
    if (!ascii) {
        // Assimp 5.2 reads a binary body as the header describes it, past the end of a short
        // file (fuzz_mesh; regression case binary_ply_garbled_property.ply).
        if (badType)
            return MakeError(where, "PLY property type '" + Excerpt(typeName) + "' is unknown");
        size_t body = text.find("end_header");
        body = body == std::string::npos ? text.size() : text.find('\n', body);
        body = body == std::string::npos ? text.size() : body + 1;
        return CheckPlyBinaryBody(std::string_view(text).substr(body), elements, bigEndian, where);
    }
    size_t nVertices = 0;
    for (const PlyElement& e : elements) {
        if (e.name == "vertex") nVertices = e.count;
    }
    PolygonBudget polygons;
    for (const PlyElement& e : elements) {
        for (size_t i = 0; i < e.count; ++i) {
            if (!lines.Next()) {
                return MakeError(where, "PLY header declares " + std::to_string(e.count) + " " +
                                            Excerpt(e.name) + " elements but the file ends after " +
                                            std::to_string(i));
            }
            // Walk the properties: scalars take one token, lists a count and that many.
            size_t t = 0;
            for (size_t p = 0; p < e.properties.size(); ++p) {
                if (t >= tk.size()) {
                    return MakeError(where, "PLY " + Excerpt(e.name) + " " + std::to_string(i) +
                                                " has fewer values than its properties");
                }
                if (!e.properties[p].list) {
                    ++t;
                    continue;
                }
                size_t n = 0;
                if (!ParseCount(tk[t], &n) || t + 1 + n > tk.size()) {
                    return MakeError(where, "PLY " + Excerpt(e.name) + " " + std::to_string(i) +
                                                " has a list shorter than its count");
                }
                if (int(p) == e.indexList && e.name == "face" && n == 0) {
                    return MakeError(where, "PLY face " + std::to_string(i) + " has no vertices");
                }
                if (int(p) == e.indexList && e.name == "face") {
                    SPHOCC_TRY_STATUS(polygons.Add(n, where, "PLY face " + std::to_string(i)));
                    for (size_t j = t + 1; j <= t + n; ++j) {
                        size_t index = 0;
                        if (!ParseCount(tk[j], &index) || index >= nVertices) {
                            return MakeError(where, "PLY face " + std::to_string(i) +
                                                        " has vertex index '" + Excerpt(tk[j]) +
                                                        "', not in [0, " +
                                                        std::to_string(nVertices) + ")");
                        }
                    }
                }
                t += 1 + n;
            }
        }
    }
    return {};
}

// OBJ: the polygons (PolygonBudget), and the number of o, g and usemtl statements together: each
// starts another mesh in assimp 5.2's reader, which looks objects up one by one, so 200,000 `o`
// lines took it minutes (regression case obj_many_objects.obj, made at test time).
constexpr size_t kMaxObjParts = 10000;

Status CheckObjStructure(const std::string& text, const std::string& where) {
    TokenLines lines(text);
    const auto& tk = lines.tokens;
    PolygonBudget polygons;
    size_t parts = 0;
    while (lines.Next()) {
        const std::string line = "line " + std::to_string(lines.Line());
        if (tk[0] == "f") {
            SPHOCC_TRY_STATUS(polygons.Add(tk.size() - 1, where, line + ": face"));
        } else if (tk[0] == "vt") {
            // Assimp reads "nan" there as a number; a texture lookup needs finite ones.
            for (size_t k = 1; k < tk.size(); ++k) {
                if (!IsFiniteNumber(tk[k])) {
                    return MakeError(
                        where, line + ": vt: " + std::string(tk[k]) + " is not a finite number");
                }
            }
        } else if (tk[0] == "o" || tk[0] == "g" || tk[0] == "usemtl") {
            if (++parts > kMaxObjParts) {
                return MakeError(where, line + ": more than " + std::to_string(kMaxObjParts) +
                                            " o, g and usemtl statements, the limit");
            }
        }
    }
    return {};
}

// STL: assimp 5.2 takes a file as binary exactly when its size is 84 + 50 x (the triangle count at
// byte 80), and as ASCII otherwise; an ASCII body goes through its text reader, which must not
// meet a NUL byte (CheckText). A file that starts like a binary STL (not with "solid") but whose
// size does not match its triangle count is refused with both numbers.
Status CheckStlStructure(const std::string& text, const std::string& where) {
    const size_t size = text.size();
    if (size >= 84) {
        uint32_t count = 0;
        std::memcpy(&count, text.data() + 80, 4);
        if (uint64_t(count) * 50 + 84 == size) return {};  // binary, sized as declared
    }
    size_t start = text.find_first_not_of(" \t\r\n");
    const bool ascii = start != std::string::npos && text.compare(start, 5, "solid") == 0;
    if (!ascii) {
        if (size < 84) {
            return MakeError(where, "STL file of " + std::to_string(size) +
                                        " bytes: too short for a binary STL (84-byte header)");
        }
        uint32_t count = 0;
        std::memcpy(&count, text.data() + 80, 4);
        return MakeError(where, "binary STL header declares " + std::to_string(count) +
                                    " triangles (" + std::to_string(uint64_t(count) * 50 + 84) +
                                    " bytes) but the file has " + std::to_string(size) + " bytes");
    }
    return CheckText(text, size, where);
}

std::string LowerExtension(const fs::path& file) {
    std::string ext = file.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

// Assimp opens the mesh, and the files it names (an OBJ's .mtl, a glTF's buffers), by path through
// this: only regular files are opened (OpenRegularFile), so a FIFO or a device named there is
// refused like the mesh itself, never read without end.
class RegularFileStream : public Assimp::DefaultIOStream {
  public:
    RegularFileStream(FILE* file, const std::string& name) : DefaultIOStream(file, name) {}
};

class RegularFilesOnly : public Assimp::DefaultIOSystem {
  public:
    // (Assimp's own Exists opens the file with fopen, which blocks on a FIFO.)
    bool Exists(const char* file) const override {
        struct stat st;
        return stat(file, &st) == 0 && S_ISREG(st.st_mode);
    }
    Assimp::IOStream* Open(const char* file, const char* mode) override {
        if (std::strpbrk(mode, "wa+") != nullptr) return nullptr;  // an importer never writes
        Result<FileDescriptor> fd = OpenRegularFile(file);
        if (!fd) return nullptr;
        FILE* f = fdopen(fd->Get(), "rb");
        if (!f) return nullptr;
        fd->Release();
        return new RegularFileStream(f, file);
    }
};

bool StartsWithWord(const std::string& head, const char* word) {
    size_t i = head.find_first_not_of(" \t\r\n");
    return i != std::string::npos && head.compare(i, std::strlen(word), word) == 0;
}

}  // namespace

std::string GroupedCount(unsigned long long n) {
    std::string digits = std::to_string(n), out;
    for (size_t i = 0; i < digits.size(); ++i) {
        if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
        out += digits[i];
    }
    return out;
}

std::string NameList(const std::vector<std::string>& names) {
    constexpr size_t kShown = 8;
    std::string s;
    for (size_t i = 0; i < names.size() && i < kShown; ++i) s += (i ? ", " : "") + names[i];
    if (names.size() > kShown) s += ", and " + std::to_string(names.size() - kShown) + " more";
    return s;
}

Result<TriangleMesh> LoadMesh(const fs::path& file, size_t maxTriangles) {
    return LoadMesh(file, maxTriangles, nullptr);
}

Result<TriangleMesh> LoadMesh(const fs::path& file, size_t maxTriangles, MeshSurface* surface) {
    const std::string where = file.string();
    bool ply = false;  // vertex colours are read from PLY files only
    {
        uint64_t size = 0;
        SPHOCC_TRY(FileDescriptor fd, OpenRegularFile(file, "mesh file", &size));
        if (size == 0) return MakeError(where, "empty file");
        std::string head(64, '\0');
        ssize_t n = pread(fd.Get(), head.data(), head.size(), 0);
        head.resize(n > 0 ? size_t(n) : 0);
        const std::string ext = LowerExtension(file);
        if (ext == ".off" || StartsWithWord(head, "OFF")) {
            SPHOCC_TRY(std::string text, ReadFile(file));
            SPHOCC_TRY_STATUS(CheckText(text, text.size(), where));
            SPHOCC_TRY_STATUS(CheckOffStructure(text, where, maxTriangles));
        } else if (ext == ".ply" || StartsWithWord(head, "ply")) {
            ply = true;
            SPHOCC_TRY(std::string text, ReadFile(file));
            SPHOCC_TRY_STATUS(CheckPlyStructure(text, where));
        } else if (ext == ".stl") {
            SPHOCC_TRY(std::string text, ReadFile(file));
            SPHOCC_TRY_STATUS(CheckStlStructure(text, where));
        } else if (ext == ".obj") {
            SPHOCC_TRY(std::string text, ReadFile(file));
            SPHOCC_TRY_STATUS(CheckText(text, text.size(), where));
            SPHOCC_TRY_STATUS(CheckObjStructure(text, where));
        }
    }

    Assimp::Importer importer;
    importer.SetIOHandler(new RegularFilesOnly);  // the importer owns it
    // Triangulate polygons and drop points and lines (identical positions are merged below).
    // Degenerate triangles are left to ValidateMesh, which drops every zero-area triangle with
    // a warning: assimp's aiProcess_FindDegenerates found none of them that ValidateMesh misses
    // and took 8 ms of a 75k-triangle mesh's 34 ms load (its pow calls).
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                                aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    const unsigned flags = aiProcess_Triangulate | aiProcess_SortByPType;
    const aiScene* scene = importer.ReadFile(file.string(), flags);
    if (!scene || !scene->mRootNode) {
        std::string msg = importer.GetErrorString();
        for (char& c : msg) {
            if (c == '\n' || c == '\r') c = ' ';
        }
        // Assimp's reasons may quote the file; at most a short excerpt of them is passed on.
        return MakeError(where, "cannot read mesh: " + (msg.empty() ? std::string("unknown format")
                                                                    : Excerpt(msg, 200)));
    }
    SPHOCC_TRY_STATUS(TriangleLimit(CountTriangles(scene, scene->mRootNode, maxTriangles, 0),
                                    maxTriangles, where, ""));
    TriangleMesh mesh;
    mesh.name = file.stem().string();
    size_t nNonTriangles = 0;
    if (surface) {
        *surface = {};
        for (unsigned i = 0; i < scene->mNumMaterials; ++i) {
            aiString name;
            scene->mMaterials[i]->Get(AI_MATKEY_NAME, name);
            surface->materials.push_back(name.C_Str());
        }
    }
    Collect(scene, scene->mRootNode, aiMatrix4x4(), mesh, &nNonTriangles, 0, surface, ply);
    if (nNonTriangles > 0) {
        LogWarning("%s: ignored %zu points or lines", where.c_str(), nNonTriangles);
    }
    size_t nDropped = 0;
    std::vector<uint32_t> kept;
    SPHOCC_TRY_STATUS(ValidateMesh(mesh, where, &nDropped, surface ? &kept : nullptr));
    if (surface) KeepSurface(*surface, kept);
    if (nDropped > 0) LogWarning("%s: dropped %zu zero-area triangles", where.c_str(), nDropped);
    WeldIdenticalPositions(mesh);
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
