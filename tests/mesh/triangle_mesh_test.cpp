// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Tests of the mesh module: built-in shapes are closed and outward, import round-trips, bad files.
#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <sstream>

#include <sphocc/core/log.h>
#include <sphocc/mesh/surface_sampling.h>
#include <sphocc/mesh/triangle_mesh.h>

#include "../gltf_triangle.h"

namespace sphocc {
namespace {
using test::GltfTriangle;

// Every directed edge appears once and its reverse once: closed and consistently oriented.
bool ClosedAndConsistent(const TriangleMesh& m) {
    std::map<std::pair<uint32_t, uint32_t>, int> directed;
    for (const auto& t : m.triangles) {
        for (int i = 0; i < 3; ++i) directed[{t[i], t[(i + 1) % 3]}]++;
    }
    for (const auto& [e, count] : directed) {
        if (count != 1) return false;
        auto it = directed.find({e.second, e.first});
        if (it == directed.end() || it->second != 1) return false;
    }
    return true;
}

std::filesystem::path TempPath(const std::string& name) {
    return std::filesystem::temp_directory_path() / ("sphocc_mesh_test_" + name);
}

TEST(TorusKnot, HasPaperTriangleCountAndIsClosedOutward) {
    TriangleMesh m = TorusKnot();
    EXPECT_EQ(m.NumTriangles(), 2880u);
    EXPECT_TRUE(ClosedAndConsistent(m));
    // Tube volume ~ pi r^2 * curve length; only the sign and rough size are checked here.
    EXPECT_GT(SignedVolume(m), 0.0);
}

TEST(UvSphere, AreaAndVolumeApproachTheSphere) {
    TriangleMesh m = UvSphere(64, 128);
    EXPECT_TRUE(ClosedAndConsistent(m));
    EXPECT_NEAR(m.Area(), 4.0 * kPiD, 0.01 * 4.0 * kPiD);
    EXPECT_NEAR(SignedVolume(m), 4.0 / 3.0 * kPiD, 0.01 * 4.0 / 3.0 * kPiD);
}

TEST(Cube, SubdividedCubeHasUnitVolumeAndArea) {
    for (int n : {1, 4}) {
        TriangleMesh m = Cube(n);
        EXPECT_EQ(m.NumTriangles(), size_t(12 * n * n));
        EXPECT_NEAR(SignedVolume(m), 1.0, 1e-5);
        EXPECT_NEAR(m.Area(), 6.0, 1e-5);
    }
}

TEST(Quad, FacesUp) {
    TriangleMesh m = Quad();
    EXPECT_NEAR(m.Area(), 1.0, 1e-6);
    for (size_t i = 0; i < m.NumTriangles(); ++i) EXPECT_GT(m.GeometricNormal(i).y, 0.0f);
}

TEST(CornellBox, PartsFaceIntoTheBoxAndLightFacesDown) {
    CornellBox b = CornellBoxGeometry();
    Vec3f centre(278.0f, 274.4f, 279.6f);
    for (const TriangleMesh* part :
         {&b.floor, &b.ceiling, &b.backWall, &b.leftWall, &b.rightWall}) {
        for (size_t i = 0; i < part->NumTriangles(); ++i) {
            Vec3f p = part->positions[part->triangles[i][0]];
            EXPECT_GT(Dot(part->GeometricNormal(i), centre - p), 0.0f) << part->name;
        }
    }
    for (size_t i = 0; i < b.light.NumTriangles(); ++i)
        EXPECT_LT(b.light.GeometricNormal(i).y, 0.0f);
    EXPECT_NEAR(b.light.Area(), 130.0 * 105.0, 1.0);
    EXPECT_GT(SignedVolume(b.tallBlock), 0.0);  // blocks are closed boxes facing out
    EXPECT_GT(SignedVolume(b.shortBlock), 0.0);
    EXPECT_TRUE(ClosedAndConsistent(b.tallBlock));
}

TEST(Transform, ScalesRotatesTranslatesInOrder) {
    Transform t;
    t.scale = Vec3f(2.0f);
    t.rotateDeg = {0, 0, 90};
    t.translate = {1, 0, 0};
    Vec3f p = t.Apply({1, 0, 0});  // scaled to (2,0,0), rotated to (0,2,0), moved to (1,2,0)
    EXPECT_NEAR(p.x, 1.0f, 1e-5);
    EXPECT_NEAR(p.y, 2.0f, 1e-5);
    EXPECT_NEAR(p.z, 0.0f, 1e-5);
}

TEST(Transform, MirrorKeepsOutwardOrientation) {
    TriangleMesh m = Cube(1);
    Transform t;
    t.scale = {-1.0f, 1.0f, 1.0f};
    ApplyTransform(m, t);
    EXPECT_GT(SignedVolume(m), 0.0);
}

TEST(LoadMesh, OffRoundTripThroughAssimp) {
    TriangleMesh knot = TorusKnot();
    auto path = TempPath("knot.off");
    ASSERT_TRUE(SaveOff(knot, path).ok());
    auto loaded = LoadMesh(path);
    ASSERT_TRUE(loaded.ok()) << loaded.error().Message();
    EXPECT_EQ(loaded->NumTriangles(), knot.NumTriangles());
    EXPECT_NEAR(loaded->Area(), knot.Area(), 1e-4 * knot.Area());
    EXPECT_NEAR(SignedVolume(*loaded), SignedVolume(knot), 1e-3 * SignedVolume(knot));
    std::filesystem::remove(path);
}

// LoadMesh's triangle limit counts every instance of a mesh that several nodes name (a glTF of
// one triangle used by 8 nodes gives 8), and an OFF file by its header, before the triangles are
// copied out; the message gives both figures with their thousands grouped.
TEST(LoadMesh, TriangleLimitCountsInstancesAndOffHeaders) {
    EXPECT_EQ(GroupedCount(0), "0");
    EXPECT_EQ(GroupedCount(999), "999");
    EXPECT_EQ(GroupedCount(12000000), "12,000,000");
    EXPECT_EQ(GroupedCount(1234567), "1,234,567");
    std::string nodes, list;
    for (int i = 0; i < 8; ++i) {
        nodes += std::string(i ? ", " : "") + R"({"mesh": 0, "translation": [)" +
                 std::to_string(2 * i) + ", 0, 0]}";
        list += std::string(i ? ", " : "") + std::to_string(i);
    }
    auto gltf = TempPath("instances.gltf");
    std::ofstream(gltf) << GltfTriangle(R"("scene": 0, "scenes": [{"nodes": [)" + list +
                                        R"(]}], "nodes": [)" + nodes + R"(],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 1}, "indices": 0}]}],)");
    auto all = LoadMesh(gltf, 8);
    ASSERT_TRUE(all.ok()) << all.error().Message();
    EXPECT_EQ(all->NumTriangles(), 8u);
    auto over = LoadMesh(gltf, 7);
    ASSERT_FALSE(over.ok());
    EXPECT_NE(over.error().Message().find("instances.gltf: 8 triangles, over the limit of 7"),
              std::string::npos)
        << over.error().Message();

    auto off = TempPath("claims.off");
    std::ofstream(off) << "OFF\n3 2000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    auto claims = LoadMesh(off, 1000);
    ASSERT_FALSE(claims.ok());
    EXPECT_NE(claims.error().Message().find(
                  "OFF header declares at least 2,000 triangles, over the limit of 1,000"),
              std::string::npos)
        << claims.error().Message();
    std::filesystem::remove(gltf);
    std::filesystem::remove(off);
}

// Degenerate faces, without the importer's degenerate-face pass: a repeated index, two corners
// at one position (the positions are welded), three collinear corners and a quad with a repeated
// corner (triangulated into one proper and one degenerate triangle) are dropped with one warning
// that counts them; the proper triangles stay, in order.
TEST(LoadMesh, DegenerateFacesAreDroppedWithAWarning) {
    auto path = TempPath("degenerate.off");
    std::ofstream(path) << "OFF\n7 6 0\n0 0 0\n1 0 0\n0 1 0\n2 0 0\n1 0 0\n0 0 1\n1 1 0\n"
                           "3 0 1 2\n"    // proper
                           "3 0 0 2\n"    // a repeated index
                           "3 1 4 2\n"    // vertices 1 and 4 at one position
                           "3 0 1 3\n"    // collinear
                           "4 0 1 1 6\n"  // a quad with a repeated corner
                           "3 0 2 5\n";   // proper
    const LogLevel oldLevel = GetLogLevel();
    SetLogLevel(LogLevel::Warning);
    std::vector<std::string> warnings;
    SetLogSink([&](LogLevel level, const char* m) {
        if (level == LogLevel::Warning) warnings.push_back(m);
    });
    auto loaded = LoadMesh(path);
    SetLogSink(nullptr);
    SetLogLevel(oldLevel);
    ASSERT_TRUE(loaded.ok()) << loaded.error().Message();
    // The proper triangles: (0 1 2), the quad's non-degenerate half, (0 2 5).
    EXPECT_EQ(loaded->NumTriangles(), 3u);
    EXPECT_NEAR(loaded->Area(), 0.5 + 0.5 + 0.5, 1e-6);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("degenerate.off"), std::string::npos) << warnings[0];
    EXPECT_NE(warnings[0].find("dropped 4 zero-area triangles"), std::string::npos) << warnings[0];
    std::filesystem::remove(path);
}

TEST(LoadMesh, ObjWithQuadsIsTriangulated) {
    auto path = TempPath("quad.obj");
    std::ofstream(path) << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
    auto loaded = LoadMesh(path);
    ASSERT_TRUE(loaded.ok()) << loaded.error().Message();
    EXPECT_EQ(loaded->NumTriangles(), 2u);
    EXPECT_NEAR(loaded->Area(), 1.0, 1e-6);
    std::filesystem::remove(path);
}

// The work bounds of mesh import (mesh_io.cpp): a polygon of up to 1024 vertices is triangulated,
// one more is refused naming the line; 10000 o, g and usemtl statements are read, one more is
// refused. (The bad-input corpus has the 100,000-vertex face and the 200,000 objects that stalled
// assimp.)
TEST(LoadMesh, PolygonsAndObjPartsAreBounded) {
    auto polygon = [](size_t n) {
        std::ostringstream text;
        for (size_t i = 0; i < n; ++i) {
            const double a = 2 * 3.141592653589793 * double(i) / double(n);
            text << "v " << std::cos(a) << " " << std::sin(a) << " 0\n";
        }
        text << "f";
        for (size_t i = 0; i < n; ++i) text << " " << i + 1;
        text << "\n";
        return text.str();
    };
    auto path = TempPath("polygon.obj");
    auto load = [&](const std::string& text) {
        std::ofstream(path) << text;
        return LoadMesh(path);
    };
    auto expectRefused = [&](const std::string& text, const std::string& words) {
        auto r = load(text);
        ASSERT_FALSE(r.ok()) << words;
        EXPECT_NE(r.error().Message().find(words), std::string::npos) << r.error().Message();
    };
    auto ok = load(polygon(1024));
    ASSERT_TRUE(ok.ok()) << ok.error().Message();
    EXPECT_EQ(ok->NumTriangles(), 1022u);
    expectRefused(polygon(1025), "line 1026: face has 1025 vertices, more than 1024");
    auto parts = [](size_t n) {
        std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        for (size_t i = 0; i < n; ++i) {
            text += std::string(i % 3 == 0   ? "o"
                                : i % 3 == 1 ? "g"
                                             : "usemtl") +
                    " p" + std::to_string(i) + "\nf 1 2 3\n";
        }
        return text;
    };
    auto many = load(parts(10000));
    ASSERT_TRUE(many.ok()) << many.error().Message();
    expectRefused(parts(10001), "line 20004: more than 10000 o, g and usemtl");
    std::filesystem::remove(path);
}

// Binary PLY in both byte orders: the pre-checks of the body (sizes, list counts, indices)
// accept a valid file and name the face of a bad index.
TEST(LoadMesh, BinaryPlyBothByteOrders) {
    const auto dir = std::filesystem::temp_directory_path();
    for (bool big : {false, true}) {
        for (bool badIndex : {false, true}) {
            std::string file = std::string(big ? "big" : "little") + (badIndex ? "_bad" : "");
            const auto path = dir / ("sphocc_tet_" + file + ".ply");
            std::ofstream out(path, std::ios::binary);
            out << "ply\nformat " << (big ? "binary_big_endian" : "binary_little_endian")
                << " 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                   "property float z\nelement face 4\nproperty list uchar int vertex_indices\n"
                   "end_header\n";
            auto put = [&](uint32_t bits, int bytes) {
                for (int b = 0; b < bytes; ++b) {
                    const int shift = 8 * (big ? bytes - 1 - b : b);
                    out.put(char((bits >> shift) & 0xffu));
                }
            };
            const float v[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
            for (const auto& p : v) {
                for (float c : p) put(std::bit_cast<uint32_t>(c), 4);
            }
            const uint32_t f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, badIndex ? 9u : 3u}};
            for (const auto& t : f) {
                put(3, 1);
                for (uint32_t i : t) put(i, 4);
            }
            out.close();
            auto mesh = LoadMesh(path);
            if (badIndex) {
                ASSERT_FALSE(mesh.ok()) << file;
                EXPECT_NE(mesh.error().Message().find("PLY face 3"), std::string::npos)
                    << mesh.error().Message();
            } else {
                ASSERT_TRUE(mesh.ok()) << file << ": " << mesh.error().Message();
                EXPECT_EQ(mesh->triangles.size(), 4u);
                EXPECT_NEAR(SignedVolume(*mesh), 1.0 / 6.0, 1e-6) << file;
            }
            std::filesystem::remove(path);
        }
    }
}

// Binary STL: 80-byte header, triangle count, 50 bytes per triangle (normal, 3 vertices, 2 spare
// bytes). A body that does not match the count is refused before assimp reads it; an ASCII STL
// with a NUL byte too.
TEST(LoadMesh, StlBodiesAreCheckedAgainstTheirHeader) {
    auto binary = [](uint32_t declared, int written) {
        std::string s(80, ' ');
        s.append(reinterpret_cast<const char*>(&declared), 4);
        const float tri[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0};
        for (int i = 0; i < written; ++i) {
            s.append(reinterpret_cast<const char*>(tri), sizeof(tri));
            s.append(2, '\0');
        }
        return s;
    };
    auto good = TempPath("good_binary.stl");
    std::ofstream(good, std::ios::binary) << binary(1, 1);
    auto g = LoadMesh(good);
    ASSERT_TRUE(g.ok()) << g.error().Message();
    EXPECT_EQ(g->NumTriangles(), 1u);

    auto shortBody = TempPath("short_binary.stl");
    std::ofstream(shortBody, std::ios::binary) << binary(100000, 1);
    auto sb = LoadMesh(shortBody);
    ASSERT_FALSE(sb.ok());
    EXPECT_NE(sb.error().Message().find("short_binary.stl"), std::string::npos);
    EXPECT_NE(sb.error().Message().find("declares 100000 triangles"), std::string::npos)
        << sb.error().Message();

    auto ascii = TempPath("good_ascii.stl");
    const std::string text =
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
        "endloop\nendfacet\nendsolid t\n";
    std::ofstream(ascii, std::ios::binary) << text;
    auto a = LoadMesh(ascii);
    ASSERT_TRUE(a.ok()) << a.error().Message();
    EXPECT_EQ(a->NumTriangles(), 1u);

    auto nul = TempPath("nul_ascii.stl");
    std::string withNul = text;
    withNul[text.find("vertex 1")] = '\0';
    std::ofstream(nul, std::ios::binary) << withNul;
    auto n = LoadMesh(nul);
    ASSERT_FALSE(n.ok());
    EXPECT_NE(n.error().Message().find("NUL byte"), std::string::npos) << n.error().Message();
    for (auto& p : {good, shortBody, ascii, nul}) std::filesystem::remove(p);
}

TEST(LoadMesh, BadFilesGiveErrorsNamingTheFile) {
    auto missing = LoadMesh(TempPath("does_not_exist.obj"));
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().Message().find("does_not_exist.obj"), std::string::npos);
    EXPECT_NE(missing.error().Message().find("no such file"), std::string::npos);

    auto empty = TempPath("empty.off");
    std::ofstream(empty).close();
    auto e = LoadMesh(empty);
    ASSERT_FALSE(e.ok());
    EXPECT_NE(e.error().Message().find("empty"), std::string::npos);

    auto garbage = TempPath("garbage.stl");
    std::ofstream(garbage) << "this is not a mesh at all \x01\x02\x03";
    EXPECT_FALSE(LoadMesh(garbage).ok());

    auto nan = TempPath("nan.obj");
    std::ofstream(nan) << "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n";
    auto n = LoadMesh(nan);
    EXPECT_FALSE(n.ok());

    auto degenerate = TempPath("degenerate.obj");
    std::ofstream(degenerate) << "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n";
    auto d = LoadMesh(degenerate);
    ASSERT_FALSE(d.ok());
    EXPECT_NE(d.error().Message().find("no triangles"), std::string::npos);
    for (auto& p : {empty, garbage, nan, degenerate}) std::filesystem::remove(p);
}

TEST(ValidateMesh, RejectsOutOfRangeIndices) {
    TriangleMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.triangles = {{0, 1, 7}};
    Status st = ValidateMesh(m, "m.off");
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().Message().find("out of range"), std::string::npos);
}

TEST(SampleSurface, AreaWeightedAndStratified) {
    // Two triangles, areas 1 and 3: samples split 1:3 to within one.
    TriangleMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {10, 0, 0}, {13, 0, 0}, {10, 2, 0}};
    m.triangles = {{0, 1, 2}, {3, 4, 5}};
    auto s = SampleSurface(m, 1000, 7);
    ASSERT_EQ(s.size(), 1000u);
    size_t onFirst = 0;
    for (const auto& x : s) {
        onFirst += x.triangle == 0;
        EXPECT_NEAR(x.normal.z, 1.0f, 1e-6);
        if (x.triangle == 0) {
            EXPECT_LE(x.position.x, 1.0f + 1e-6f);
            EXPECT_GE(x.position.x, -1e-6f);
        }
    }
    EXPECT_NEAR(double(onFirst), 250.0, 1.0);
    // Deterministic for a seed.
    auto again = SampleSurface(m, 1000, 7);
    for (size_t i = 0; i < s.size(); ++i) EXPECT_EQ(s[i].position, again[i].position);
}

}  // namespace

// PLY headers are read strictly and empty faces refused: fuzz_mesh found a garbled format name
// plus stray header lines for which assimp read the body differently from the check.
TEST(LoadMesh, PlyHeadersAreStrictAndFacesNonEmpty) {
    auto write = [](const std::string& name, const std::string& text) {
        auto p = TempPath(name);
        std::ofstream(p, std::ios::binary) << text;
        return p;
    };
    const std::string head =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n";
    const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    auto ok = LoadMesh(write("ok.ply", head + body));
    ASSERT_TRUE(ok.ok()) << ok.error().Message();
    struct Case {
        std::string name, text, expect;
    };
    auto replace = [&](std::string s, const std::string& from, const std::string& to) {
        s.replace(s.find(from), from.size(), to);
        return s;
    };
    const Case cases[] = {
        {"bad_format.ply",
         replace(head, "ascii",
                 "binary_little\xc6"
                 "endian") +
             body,
         "format"},
        {"no_format.ply", replace(head, "format ascii 1.0\n", "") + body, "no format line"},
        {"stray_line.ply", replace(head, "element face", "pr\nelement face") + body,
         "unknown keyword 'pr'"},
        {"short_property.ply", replace(head, "property float y", "property float") + body,
         "property needs"},
        {"empty_face.ply", head + replace(body, "3 0 1 2", "0"), "face 0 has no vertices"},
    };
    for (const Case& c : cases) {
        auto r = LoadMesh(write(c.name, c.text));
        ASSERT_FALSE(r.ok()) << c.name;
        EXPECT_NE(r.error().Message().find(c.expect), std::string::npos)
            << c.name << ": " << r.error().Message();
        EXPECT_NE(r.error().Message().find(c.name), std::string::npos) << r.error().Message();
        std::filesystem::remove(TempPath(c.name));
    }
    std::filesystem::remove(TempPath("ok.ply"));
}

}  // namespace sphocc
