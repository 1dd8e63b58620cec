// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Rigid animation: keyframe interpolation, the scene at a frame, and bad "animation" input.
#include <cmath>
#include <gtest/gtest.h>
#include <string>

#include <sphocc/scene/animation.h>
#include <sphocc/scene/scene_json.h>

namespace sphocc {
namespace {

Keyframe Key(int frame, Vec3f translate, Vec3f rotate, float scale) {
    Keyframe k;
    k.frame = frame;
    k.transform.translate = translate;
    k.transform.rotateDeg = rotate;
    k.transform.scale = Vec3f(scale);
    return k;
}

TEST(Animation, InterpolatesLinearlyAndHoldsTheNearestKeyOutside) {
    const std::vector<Keyframe> keys = {Key(2, Vec3f(0, 0, 0), Vec3f(0, 10, 0), 1),
                                        Key(6, Vec3f(4, -8, 2), Vec3f(90, 30, -20), 3),
                                        Key(10, Vec3f(4, 0, 2), Vec3f(90, 30, -20), 3)};
    Transform t = TransformAtFrame(keys, 3);  // u = 1/4 between frames 2 and 6
    EXPECT_EQ(t.translate, Vec3f(1, -2, 0.5f));
    EXPECT_EQ(t.rotateDeg, Vec3f(22.5f, 15, -5));
    EXPECT_EQ(t.scale, Vec3f(1.5f));
    t = TransformAtFrame(keys, 8);  // halfway between frames 6 and 10
    EXPECT_EQ(t.translate, Vec3f(4, -4, 2));
    // On a key, and outside the keys: that key.
    EXPECT_EQ(TransformAtFrame(keys, 6).translate, Vec3f(4, -8, 2));
    EXPECT_EQ(TransformAtFrame(keys, 0).translate, Vec3f(0, 0, 0));
    EXPECT_EQ(TransformAtFrame(keys, 1000).rotateDeg, Vec3f(90, 30, -20));
    // One key: every frame.
    EXPECT_EQ(TransformAtFrame(std::span(keys).first(1), 7).scale, Vec3f(1));
}

const char* kCamera = R"("camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]})";

std::string Animated(const std::string& animation, const std::string& extra = "", int version = 3) {
    return "{\"version\": " + std::to_string(version) + ", " + kCamera +
           R"(, "objects": [{"builtin": "quad", "emission": 1}, {"name": "q", "builtin": "quad",
           "transform": {"translate": [0, 0, -1], "scale": 2}, "animation": )" +
           animation + "}]" + extra + "}";
}

TEST(Animation, SceneAtFrameEqualsTheStaticSceneAtThatTransform) {
    auto animated = ParseScene(Animated(R"([{"frame": 0, "translate": [0, 0, -1]},
        {"frame": 8, "translate": [2, 0, -1], "rotate_deg": [0, 0, 90]}])",
                                        R"(, "frames": {"start": 0, "end": 8})"),
                               "a.json");
    ASSERT_TRUE(animated.ok()) << animated.error().Message();
    ASSERT_TRUE(animated->frames.has_value());
    EXPECT_EQ(animated->frames->end, 8);
    EXPECT_TRUE(IsAnimated(*animated));
    auto at = SceneAtFrame(*animated, 2);
    ASSERT_TRUE(at.ok()) << at.error().Message();
    // Frame 2: translate [0.5, 0, -1], rotate [0, 0, 22.5], the scale 2 of "transform".
    auto still = ParseScene(std::string("{") + kCamera +
                                R"(, "objects": [{"builtin": "quad", "emission": 1},
        {"name": "q", "builtin": "quad", "transform": {"translate": [0.5, 0, -1],
         "rotate_deg": [0, 0, 22.5], "scale": 2}}]})",
                            "s.json");
    ASSERT_TRUE(still.ok()) << still.error().Message();
    const SceneObject &a = at->objects[1], &s = still->objects[1];
    EXPECT_EQ(a.transform.translate, s.transform.translate);
    EXPECT_EQ(a.transform.rotateDeg, s.transform.rotateDeg);
    EXPECT_EQ(a.transform.scale, s.transform.scale);
    ASSERT_EQ(a.mesh.positions.size(), s.mesh.positions.size());
    for (size_t i = 0; i < a.mesh.positions.size(); ++i) {
        EXPECT_EQ(a.mesh.positions[i], s.mesh.positions[i]) << i;
    }
    EXPECT_EQ(a.mesh.triangles, s.mesh.triangles);
}

TEST(Animation, BadKeysAreRefusedNamingTheField) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {Animated(R"([{"frame": 4}, {"frame": 2}])"),
         "objects[1].animation[1].frame: frame 2 comes after frame 4"},
        {Animated(R"([{"frame": 4}, {"frame": 4}])"),
         "objects[1].animation[1].frame: frame 4 is given twice"},
        {Animated(R"([{"translate": [0, 0, 0]}])"), "objects[1].animation[0]: needs a \"frame\""},
        {Animated(R"([{"frame": 0, "translate": [2e9, 0, 0]}])"),
         "objects[1].animation[0].translate[0]"},
        {Animated(R"([{"frame": 0, "scale": -1}])"), "objects[1].animation[0].scale"},
        {Animated(R"([{"frame": -1}])"), "objects[1].animation[0].frame"},
        {Animated(R"([{"frame": 0, "spin": 1}])"), "objects[1].animation[0].spin: unknown key"},
        {Animated("[]"), "objects[1].animation: expected a non-empty array"},
        {Animated(R"([{"frame": 0}])", "", 2), "objects[1].animation: needs \"version\": 3"},
        {Animated(R"([{"frame": 0}])", R"(, "frames": {"start": 5, "end": 2})"),
         "frames.end: must not be before frames.start"},
        {Animated(R"([{"frame": 0}])", R"(, "frames": {"start": 5})"), "frames: needs \"end\""},
    };
    for (const auto& [text, message] : cases) {
        auto scene = ParseScene(text, "bad.json");
        ASSERT_FALSE(scene.ok()) << message;
        EXPECT_NE(scene.error().Message().find(message), std::string::npos)
            << scene.error().Message();
    }
    // A matrix and keys together.
    auto both = ParseScene(std::string("{\"version\": 3, ") + kCamera +
                               R"(, "objects": [{"builtin": "quad", "emission": 1},
        {"builtin": "quad", "matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]],
         "animation": [{"frame": 0}]}]})",
                           "bad.json");
    ASSERT_FALSE(both.ok());
    EXPECT_NE(both.error().Message().find("objects[1].animation: give either \"matrix\" or"),
              std::string::npos)
        << both.error().Message();
    // NaN is not JSON: the parser refuses it.
    EXPECT_FALSE(ParseScene(Animated(R"([{"frame": 0, "scale": NaN}])"), "bad.json").ok());
}

}  // namespace
}  // namespace sphocc
