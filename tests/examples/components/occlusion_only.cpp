// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Links sphocc::occlusion alone (find_package(sphocc COMPONENTS occlusion)): one sphere between
// a point and a light blocks it, a light beside it does not.
#include <cstdio>

#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/occlusion/occluder_set.h>

int main() {
    using namespace sphocc;
    const Sphere spheres[] = {{Vec3f{0.0f, 0.0f, 0.0f}, 1.0f}};
    auto set = OccluderSet::Create(spheres);
    if (!set.ok()) {
        std::fprintf(stderr, "error: %s\n", set.error().Message().c_str());
        return 1;
    }
    OccluderQuery q(*set, Vec3f{0.0f, 0.0f, -5.0f}, Vec3f{0.0f, 0.0f, 0.0f});
    const bool behind = q.Occluded(Vec3f{0.0f, 0.0f, 5.0f});
    const bool beside = q.Occluded(Vec3f{5.0f, 0.0f, 5.0f});
    std::printf("behind the sphere: %s, beside it: %s\n", behind ? "blocked" : "free",
                beside ? "blocked" : "free");
    return behind && !beside ? 0 : 1;
}
