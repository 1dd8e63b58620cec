// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Sphere-set files: exact round trip and clear errors for bad files.
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace sphocc
