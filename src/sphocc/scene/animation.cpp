// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Keyframe interpolation and the scene at a frame, behind animation.h.
#include <algorithm>
#include <string>

#include <sphocc/scene/animation.h>

namespace sphocc {

namespace {

Vec3f Lerp(const Vec3f& a, const Vec3f& b, double u) {
    Vec3f v;
    for (int i = 0; i < 3; ++i) v[i] = float(double(a[i]) + (double(b[i]) - double(a[i])) * u);
    return v;
}

}  // namespace

Transform TransformAtFrame(std::span<const Keyframe> keys, int frame) {
    if (frame <= keys.front().frame) return keys.front().transform;
    if (frame >= keys.back().frame) return keys.back().transform;
    // The first key after the frame; the one before it is at or before the frame.
    const auto next = std::upper_bound(keys.begin(), keys.end(), frame,
                                       [](int f, const Keyframe& k) { return f < k.frame; });
    const Keyframe &a = *(next - 1), &b = *next;
    const double u = double(frame - a.frame) / double(b.frame - a.frame);
    Transform t;
    t.translate = Lerp(a.transform.translate, b.transform.translate, u);
    t.rotateDeg = Lerp(a.transform.rotateDeg, b.transform.rotateDeg, u);
    t.scale = Lerp(a.transform.scale, b.transform.scale, u);
    return t;
}

bool IsAnimated(const Scene& scene) {
    return std::any_of(scene.objects.begin(), scene.objects.end(),
                       [](const SceneObject& o) { return !o.animation.empty(); });
}

Result<Scene> SceneAtFrame(const Scene& scene, int frame) {
    Scene out = scene;
    for (SceneObject& o : out.objects) {
        if (o.animation.empty()) continue;
        o.transform = TransformAtFrame(o.animation, frame);
        if (o.objectMesh) o.mesh = *o.objectMesh;  // else `mesh` is in object coordinates
        ApplyTransform(o.mesh, o.transform);
        const size_t before = o.mesh.triangles.size();
        std::vector<uint32_t> kept;
        Status valid = ValidateMesh(o.mesh, o.name, nullptr, &kept);
        if (valid && o.surfaceAlbedo && kept.size() != before) {
            valid = MakeError(o.name,
                              "the transform makes triangles of zero area, which the "
                              "mesh's per-face albedo cannot follow");
        }
        if (!valid) {
            return MakeError(
                scene.file.string() + ": object '" + o.name + "' at frame " + std::to_string(frame),
                valid.error().Message());
        }
    }
    return out;
}

}  // namespace sphocc
