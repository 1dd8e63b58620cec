// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Scenes and helpers shared by the visibility tests.
#pragma once

#include <atomic>
#include <filesystem>
#include <gtest/gtest.h>
#include <string>
#include <unistd.h>
#include <vector>

#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/scene/scene.h>
#include <sphocc/spheres/sphere_file.h>

namespace sphocc::test {

namespace fs = std::filesystem;

// A fresh empty directory under the build tree, removed by the destructor.
class TempDir {
  public:
    explicit TempDir(const std::string& name) {
        static std::atomic<int> counter{0};
        path_ = fs::path(SPHOCC_BINARY_DIR) / "tests-tmp" /
                ("visibility-" + name + "-" + std::to_string(::getpid()) + "-" +
                 std::to_string(counter++));
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    const fs::path& Path() const { return path_; }

  private:
    fs::path path_;
};

inline SceneObject Object(const std::string& name, TriangleMesh mesh, OccluderMode occluder,
                          const Transform& t = {}) {
    SceneObject o;
    o.name = name;
    ApplyTransform(mesh, t);
    o.mesh = std::move(mesh);
    o.transform = t;
    o.occluder = occluder;
    return o;
}

// A floor quad [-s, s]^2 at y = 0 facing up (exact occluder).
inline SceneObject Floor(float s) {
    Transform t;
    t.scale = Vec3f(2 * s, 1, 2 * s);
    return Object("floor", Quad(), OccluderMode::Exact, t);
}

// A small emitting quad high above, facing down, casting nothing.
inline SceneObject Lamp(float height) {
    Transform t;
    t.rotateDeg = Vec3f(180, 0, 0);
    t.scale = Vec3f(0.5f);
    t.translate = Vec3f(0, height, 0);
    SceneObject o = Object("lamp", Quad(), OccluderMode::None, t);
    o.emission = Vec3f(10.0f);
    return o;
}

// Writes a sphere file (mesh coordinates) and returns its path.
inline fs::path WriteSpheres(const fs::path& dir, const std::string& name,
                             const std::vector<Sphere>& spheres) {
    SphereFile f;
    f.mesh = name;
    f.spheres = spheres;
    fs::path p = dir / (name + ".json");
    Status st = WriteSphereFile(p, f);
    EXPECT_TRUE(st.ok()) << (st.ok() ? "" : st.error().Message());
    return p;
}

// A tessellated sphere object of centre c and radius r whose sphere file is the unit sphere in
// mesh coordinates (so the world-space sphere comes from the object's transform).
inline SceneObject Ball(const fs::path& dir, const std::string& name, Vec3f c, float r,
                        int stacks = 64) {
    Transform t;
    t.scale = Vec3f(r);
    t.translate = c;
    SceneObject o = Object(name, UvSphere(stacks, 2 * stacks), OccluderMode::Spheres, t);
    o.spheresFile = WriteSpheres(dir, name, {{Vec3f(0.0f), 1.0f}});
    return o;
}

}  // namespace sphocc::test
