// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Sphere-set files: exact round trip and clear errors for bad files.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <utility>
#include <vector>

#include <sphocc/core/file.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/spheres/sphere_file.h>

namespace sphocc {
namespace {

std::filesystem::path TempPath(const std::string& name) {
    return std::filesystem::temp_directory_path() /
           ("sphocc_spheres_" + std::to_string(::getpid()) + "_" + name);
}

TEST(SphereFile, RoundTripIsExact) {
    SphereFile f;
    f.mesh = "knot";
    f.parameters = {{"samples", 1000}, {"distance", "d2"}};
    f.spheres = {{{0.1f, -2.5f, 3.0e-7f}, 0.3f}, {{1e6f, 0.0f, -1.0f / 3.0f}, 1e-4f}};
    auto path = TempPath("roundtrip.json");
    ASSERT_TRUE(WriteSphereFile(path, f).ok());
    auto r = ReadSphereFile(path);
    ASSERT_TRUE(r.ok()) << r.error().Message();
    EXPECT_EQ(r->mesh, "knot");
    EXPECT_EQ(r->parameters["distance"], "d2");
    ASSERT_EQ(r->spheres.size(), 2u);
    for (size_t i = 0; i < 2; ++i) {
        EXPECT_EQ(r->spheres[i].centre, f.spheres[i].centre);
        EXPECT_EQ(r->spheres[i].radius, f.spheres[i].radius);
    }
    EXPECT_NE(FormatSphereFile(f).find("[0.1,-2.5,3e-07,0.3]"), std::string::npos);
    std::filesystem::remove(path);
}

void ExpectError(const std::string& text, const std::string& fragment) {
    auto r = ParseSphereFile(text, "f.json");
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.error().Message().find(fragment), std::string::npos) << r.error().Message();
    EXPECT_NE(r.error().Message().find("f.json"), std::string::npos);
}

TEST(SphereFile, BadFilesGiveErrorsNamingTheField) {
    const std::string head = R"({"format": "sphocc-spheres", "version": 1, )";
    ExpectError("{", "not valid JSON");
    ExpectError("[]", "JSON object");
    ExpectError(R"({"format": "other", "version": 1, "spheres": [[0,0,0,1]]})", "\"format\"");
    ExpectError(R"({"format": "sphocc-spheres", "version": 2, "spheres": [[0,0,0,1]]})",
                "unsupported version 2");
    ExpectError(R"({"format": "sphocc-spheres", "spheres": [[0,0,0,1]]})", "\"version\"");
    ExpectError(head + R"("spheres": []})", "is empty");
    ExpectError(head + R"("mesh": 3, "spheres": [[0,0,0,1]]})", "\"mesh\"");
    ExpectError(R"({"format": "sphocc-spheres", "version": 1})", "\"spheres\"");
    ExpectError(head + R"("spheres": {"a": 1}})", "\"spheres\"");
    ExpectError(head + R"("spheres": [[0,0,0,1], [0,0,1]]})", "\"spheres\"[1]");
    ExpectError(head + R"("spheres": [[0,0,0,-1]]})", "radius must be > 0");
    ExpectError(head + R"("spheres": [[0,0,0,0]]})", "radius must be > 0");
    ExpectError(head + R"("spheres": [[0,"a",0,1]]})", "four numbers");
    ExpectError(head + R"("spheres": [[0,1e300,0,1]]})", "out-of-range");
    ExpectError(head + R"("spheres": [[0,NaN,0,1]]})", "not valid JSON");
}

TEST(SphereFile, DuplicateKeysAreRefused) {
    const std::string head = R"({"format": "sphocc-spheres", "version": 1, )";
    ExpectError(head + R"("spheres": [[0,0,0,1]], "spheres": [[0,0,0,2]]})",
                "f.json: field \"spheres\": duplicate key");
    ExpectError(R"({"format": "sphocc-spheres", "format": "sphocc-spheres", "version": 1})",
                "field \"format\": duplicate key");
    ExpectError(head + R"("stats": {"a": {"b": 1, "b": 2}}, "spheres": [[0,0,0,1]]})",
                "field \"stats.a.b\": duplicate key");
}

TEST(SphereFile, MissingFileAndBadWrites) {
    auto r = ReadSphereFile(TempPath("does_not_exist.json"));
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().Message().find("does_not_exist"), std::string::npos);
    SphereFile f;
    EXPECT_FALSE(WriteSphereFile(TempPath("empty.json"), f).ok());
    f.spheres = {{{0, 0, 0}, std::nanf("")}};
    EXPECT_FALSE(WriteSphereFile(TempPath("nan.json"), f).ok());
    EXPECT_FALSE(std::filesystem::exists(TempPath("nan.json")));
}

// spheretree's .sph -------------------------------------------------------------------------------

// A tree as spheretree's SphereTree::saveSphereTree writes one ("%d %d" levels and degree, then
// "%f %f %f %f %f" per node breadth first: x y z r occupancy; unused nodes r = -1; a node with an
// auxiliary sphere has five more numbers), written out by hand: 3 levels of degree 2 = 7 nodes.
const char* kSpheretreeExample =
    "3 2\n"
    "0.000000 0.000000 0.000000 2.000000 1.000000\n"
    "-1.000000 0.000000 0.000000 1.100000 1.000000\n"
    "1.000000 0.000000 0.000000 1.100000 1.000000 1.000000 0.000000 0.000000 1.200000 0.050000\n"
    "-1.500000 0.000000 0.000000 0.600000 1.000000\n"
    "-0.500000 0.000000 0.000000 0.600000 1.000000\n"
    "\n"
    "1.000000 0.000000 0.000000 1.000000 1.000000\n"
    "0.000000 0.000000 0.000000 -1.000000 1.000000\n";

TEST(SphFile, ReadsSpheretreesOwnLayoutLevelByLevel) {
    auto t = ParseSph(kSpheretreeExample, "tree.sph");
    ASSERT_TRUE(t.ok()) << t.error().Message();
    EXPECT_EQ(t->levels, 3);
    EXPECT_EQ(t->degree, 2);
    ASSERT_EQ(t->levelSpheres.size(), 3u);
    EXPECT_EQ(t->levelSpheres[0].size(), 1u);
    EXPECT_EQ(t->levelSpheres[1].size(), 2u);
    ASSERT_EQ(t->levelSpheres[2].size(), 3u);  // the unused node (r = -1) is left out
    EXPECT_EQ(t->levelSpheres[1][1].centre, Vec3f(1, 0, 0));
    EXPECT_EQ(t->levelSpheres[1][1].radius, 1.1f);  // x y z r of a line with an auxiliary sphere
    EXPECT_EQ(t->levelSpheres[2][0].centre, Vec3f(-1.5f, 0, 0));
    EXPECT_EQ(t->levelSpheres[2][0].radius, 0.6f);
    EXPECT_EQ(t->DeepestLevel(), 2u);
    // ReadSphereFile takes the deepest level of a .sph file (any case of the extension).
    auto path = TempPath("tree.SPH");
    ASSERT_TRUE(WriteFileAtomic(path, kSpheretreeExample).ok());
    auto f = ReadSphereFile(path);
    ASSERT_TRUE(f.ok()) << f.error().Message();
    ASSERT_EQ(f->spheres.size(), 3u);
    EXPECT_EQ(f->spheres[2].centre, Vec3f(1, 0, 0));
    EXPECT_EQ(f->parameters["level"], 2);
    EXPECT_EQ(f->parameters["format"], "sph");
    std::filesystem::remove(path);
}

TEST(SphFile, ReadsSpheretreesFlatSetsAndCrlf) {
    // SphereTree::saveSpheres: "2 N", the bounding sphere, the N spheres with four numbers each.
    auto t = ParseSph("2 3\r\n0 0 0 5\r\n1 2 3 0.5\r\n-1 -2 -3 1e-3\r\n+4 .5 6. 2\r\n", "flat.sph");
    ASSERT_TRUE(t.ok()) << t.error().Message();
    ASSERT_EQ(t->levelSpheres[1].size(), 3u);
    EXPECT_EQ(t->levelSpheres[1][1].radius, 1e-3f);
    EXPECT_EQ(t->levelSpheres[1][2].centre, Vec3f(4, 0.5f, 6));
}

TEST(SphFile, WriteReadRoundTripIsExactAndTheRootBoundsTheSet) {
    std::vector<Sphere> set = {{{0.1f, -2.5f, 3.0e-7f}, 0.3f},
                               {{1e6f, 0.0f, -1.0f / 3.0f}, 1e-4f},
                               {{-7.25f, 1e-20f, 2.0f}, 4.5f}};
    auto text = FormatSph(set, "out.sph");
    ASSERT_TRUE(text.ok()) << text.error().Message();
    EXPECT_EQ(text->rfind("2 3\n", 0), 0u);
    EXPECT_NE(text->find("\n0.1 -2.5 3e-07 0.3 1\n"), std::string::npos) << *text;
    auto t = ParseSph(*text, "out.sph");
    ASSERT_TRUE(t.ok()) << t.error().Message();
    ASSERT_EQ(t->levelSpheres[1].size(), set.size());
    for (size_t i = 0; i < set.size(); ++i) {
        EXPECT_EQ(t->levelSpheres[1][i].centre, set[i].centre);
        EXPECT_EQ(t->levelSpheres[1][i].radius, set[i].radius);
    }
    const Sphere root = t->levelSpheres[0][0];
    for (const Sphere& s : set) {
        EXPECT_LE(Length(Vec3d(s.centre) - Vec3d(root.centre)) + s.radius, double(root.radius));
    }
    auto path = TempPath("round.sph");
    SphereFile f;
    f.spheres = set;
    ASSERT_TRUE(WriteSphereSet(path, f).ok());
    auto back = ReadSphereFile(path);
    ASSERT_TRUE(back.ok()) << back.error().Message();
    ASSERT_EQ(back->spheres.size(), set.size());
    EXPECT_EQ(back->spheres[1].centre, set[1].centre);
    std::filesystem::remove(path);
}

TEST(SphFile, BadFilesNameTheFileAndLineOnOneLine) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"", "t.sph: empty file"},
        {"\n  \n", "t.sph: empty file"},
        {"2\n0 0 0 1\n", "t.sph:1: expected the header \"levels degree\""},
        {"2 x\n", "t.sph:1: expected the header"},
        {"2 2.5\n", "t.sph:1: expected the header"},
        {"0 2\n", "t.sph:1: levels must be at least 1"},
        {"2 0\n0 0 0 1\n", "t.sph:1: degree must be at least 1"},
        {"-3 2\n", "t.sph:1: levels must be at least 1"},
        {"40 8\n", "t.sph:1: 40 levels of degree 8 make more than 134217728 nodes, the limit"},
        {"2 99999999999\n", "t.sph:1: 2 levels of degree 99999999999 make more than"},
        {"99999999999 1\n", "t.sph:1: levels must be at most 64"},
        {"99999999999999999999 1\n", "t.sph:1: expected the header"},
        {"2 2\n0 0 0 1\n1 0 0 1\n", "t.sph: ends after 2 of the 3 nodes"},
        {"1 1\n0 0 1\n", "t.sph:2: expected 4, 5, 9 or 10 numbers (x y z r ...), got 3 fields"},
        {"1 1\n0 0 0 1 1 1\n", "t.sph:2: expected 4, 5, 9 or 10 numbers"},
        {"1 1\n\n\n0 0 0 nan\n", "t.sph:4: field 4 (r) is not a finite number in float range"},
        {"1 1\n0 inf 0 1\n", "t.sph:2: field 2 (y) is not a finite number"},
        {"1 1\n0 0 0 1e39\n", "t.sph:2: field 4 (r) is not a finite number in float range"},
        {"1 1\n0 0 0 1 x\n", "t.sph:2: field 5 is not a finite number"},
        {"1 1\n0 0 0 1e\n", "t.sph:2: field 4 (r)"},
        {"1 1\n0x1 0 0 1\n", "t.sph:2: field 1 (x)"},
        {"1 1\n0 0 0 1\n0 0 0 1\n", "t.sph:3: more lines after the last of the 1 nodes"},
        {"2 2\n0 0 0 -1\n0 0 0 0\n1 1 1 -1\n", "t.sph: no sphere with r > 0 in any of the 3 nodes"},
        {std::string("1 1\n0 0\0 0 1\n", 14), "t.sph:2:"},
    };
    for (const auto& [text, expect] : cases) {
        auto r = ParseSph(text, "t.sph");
        ASSERT_FALSE(r.ok()) << text;
        const std::string m = r.error().Message();
        EXPECT_NE(m.find(expect), std::string::npos) << "input: " << text << "\ngot: " << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
    // Nothing invalid is written, and nothing is left behind.
    auto path = TempPath("bad.sph");
    SphereFile f;
    f.spheres = {{{0, 0, 0}, -1.0f}};
    EXPECT_FALSE(WriteSphereSet(path, f).ok());
    EXPECT_FALSE(std::filesystem::exists(path));
}

// Sphere sets as meshes
// ----------------------------------------------------------------------------

TEST(SphereMesh, IcospheresAreClosedOutwardAndInscribed) {
    std::vector<Sphere> set = {{{1, 2, 3}, 0.5f}, {{-4, 0, 0}, 2.0f}};
    TriangleMesh m = SpheresAsMesh(set);
    EXPECT_EQ(m.triangles.size(), 2u * kIcosphereTriangles);
    EXPECT_EQ(m.positions.size(), 2u * 162u);
    // Vertices on the spheres; the volume a bit below the balls' (inscribed polyhedra).
    for (size_t i = 0; i < m.positions.size(); ++i) {
        const Sphere& s = set[i / 162];
        EXPECT_NEAR(Length(m.positions[i] - s.centre), s.radius, 1e-5f * (1 + s.radius));
    }
    const double balls = 4.0 / 3.0 * 3.14159265358979 * (0.125 + 8.0);
    const double v = SignedVolume(m);
    EXPECT_LT(v, balls);
    EXPECT_GT(v, 0.95 * balls);
    // Closed: every edge is used once in each direction.
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    for (const auto& t : m.triangles)
        for (int k = 0; k < 3; ++k) edges[{t[k], t[(k + 1) % 3]}]++;
    for (const auto& [e, n] : edges) {
        EXPECT_EQ(n, 1);
        EXPECT_EQ(edges.count({e.second, e.first}), 1u);
    }
}

// Each mesh file read back through LoadMesh (assimp): the same triangles in the same places.
TEST(SphereMesh, ObjPlyAndGlbReadBackThroughAssimp) {
    std::vector<Sphere> set = {{{1, 2, 3}, 0.5f}, {{-4, 0.25f, 0}, 2.0f}, {{0, -3, 1}, 0.125f}};
    SphereFile f;
    f.spheres = set;
    const TriangleMesh expect = SpheresAsMesh(set);
    const Bounds3f box = expect.Bounds();
    for (const char* ext : {".obj", ".ply", ".glb"}) {
        SCOPED_TRACE(ext);
        auto path = TempPath(std::string("mesh") + ext);
        ASSERT_TRUE(WriteSphereSet(path, f).ok());
        auto m = LoadMesh(path);
        ASSERT_TRUE(m.ok()) << m.error().Message();
        EXPECT_EQ(m->triangles.size(), expect.triangles.size());
        const Bounds3f b = m->Bounds();
        for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(b.lower[k], box.lower[k], 1e-5f);
            EXPECT_NEAR(b.upper[k], box.upper[k], 1e-5f);
        }
        EXPECT_NEAR(SignedVolume(*m), SignedVolume(expect), 1e-4 * SignedVolume(expect));
        std::filesystem::remove(path);
    }
    EXPECT_EQ(SphereOutputKindOf("a/b.GLB"), SphereOutputKind::Glb);
    EXPECT_EQ(SphereOutputKindOf("a/b.sph"), SphereOutputKind::Sph);
    EXPECT_EQ(SphereOutputKindOf("a/b"), SphereOutputKind::Json);
    EXPECT_EQ(SphereOutputKindOf("a/b.spheres"), SphereOutputKind::Json);
}

TEST(SphereMesh, GlbIsAValidContainer) {
    SphereFile f;
    f.spheres = {{{1, 2, 3}, 0.5f}, {{-4, 0.25f, 0}, 2.0f}};
    auto path = TempPath("layout.glb");
    ASSERT_TRUE(WriteSphereSet(path, f).ok());
    auto bytes = ReadFile(path, 1 << 20);
    ASSERT_TRUE(bytes.ok());
    const std::string& b = *bytes;
    auto u32 = [&](size_t at) {
        uint32_t v = 0;
        for (int i = 3; i >= 0; --i) v = (v << 8) | uint8_t(b[at + i]);
        return v;
    };
    ASSERT_GE(b.size(), 28u);
    EXPECT_EQ(b.substr(0, 4), "glTF");
    EXPECT_EQ(u32(4), 2u);
    EXPECT_EQ(u32(8), b.size());
    const uint32_t jsonLength = u32(12);
    EXPECT_EQ(jsonLength % 4, 0u);
    EXPECT_EQ(b.substr(16, 4), "JSON");
    const size_t binAt = 20 + jsonLength;
    EXPECT_EQ(u32(binAt) % 4, 0u);
    EXPECT_EQ(b.substr(binAt + 4, 4), std::string("BIN\0", 4));
    EXPECT_EQ(binAt + 8 + u32(binAt), b.size());
    auto doc = nlohmann::json::parse(b.substr(20, jsonLength));
    EXPECT_EQ(doc["asset"]["version"], "2.0");
    EXPECT_EQ(doc["buffers"][0]["byteLength"].get<uint32_t>(), u32(binAt));
    ASSERT_EQ(doc["nodes"].size(), 3u);
    EXPECT_EQ(doc["nodes"][1]["name"], "sphere_1");
    EXPECT_EQ(doc["nodes"][1]["translation"], nlohmann::json::array({-4, 0.25, 0}));
    EXPECT_EQ(doc["nodes"][1]["scale"], nlohmann::json::array({2, 2, 2}));
    EXPECT_EQ(doc["accessors"][0]["count"], 162);
    EXPECT_TRUE(doc["accessors"][0].contains("min"));
    std::filesystem::remove(path);
}

}  // namespace
}  // namespace sphocc
