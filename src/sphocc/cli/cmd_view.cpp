// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// `sphocc view`: a picture of a mesh and/or its sphere set, like the paper's figures 7 and 8
// (RenderPreview, render/preview.h).
#include <cctype>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <sphocc/cli/command.h>
#include <sphocc/core/file.h>
#include <sphocc/core/log.h>
#include <sphocc/image/image_io.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/render/preview.h>
#include <sphocc/spheres/sphere_file.h>

namespace sphocc::cli {
namespace {

struct ViewArgs {
    std::string mesh;
    std::string spheres;
    std::string out;
    PreviewOptions preview;
};

// A positional argument that names a sphere set rather than a mesh: a .json or .sph file.
bool IsSphereSetName(const std::string& name) {
    std::string ext = std::filesystem::path(name).extension().string();
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    return ext == ".json" || ext == ".sph";
}

int Run(ViewArgs a) {
    // `view SPHERES -o out.png`: the sphere set alone.
    if (a.spheres.empty() && IsSphereSetName(a.mesh)) std::swap(a.mesh, a.spheres);
    if (a.mesh.empty() && a.spheres.empty()) return UsageError("needs a MESH or a SPHERES file");
    const PreviewOptions& o = a.preview;
    if (Status st = CheckPreviewOptions(o); !st) return UsageError(st.error().Message());
    if (o.sideBySide && a.spheres.empty()) {
        return UsageError("--side-by-side needs a SPHERES file");
    }
    if (o.sideBySide && a.mesh.empty()) return UsageError("--side-by-side needs a MESH");
    auto fmt = FormatFromExtension(a.out);
    if (!fmt) return UsageError(fmt.error().Message());
    if (Status st = CheckDistinctPaths({{"the mesh", a.mesh}, {"the sphere file", a.spheres}},
                                       {{"-o", a.out}});
        !st) {
        return Fail(st.error());
    }
    if (Status st = CheckWritable(a.out); !st) return Fail(st.error());
    TriangleMesh mesh;  // none: the spheres alone frame the view
    if (!a.mesh.empty()) {
        auto loaded = LoadMesh(a.mesh);
        if (!loaded) return Fail(loaded.error());
        mesh = std::move(*loaded);
    }
    std::vector<Sphere> spheres;
    if (!a.spheres.empty()) {
        auto f = ReadSphereFile(a.spheres);
        if (!f) return Fail(f.error());
        if (Status st = CheckPreviewSpheres(f->spheres.size(), a.spheres); !st) {
            return Fail(st.error());
        }
        spheres = std::move(f->spheres);
    }
    auto img = RenderPreview(mesh, spheres, o);
    if (!img) return Fail(img.error());
    if (Status st = WriteImage(a.out, *img); !st) return Fail(st.error());
    LogInfo("wrote %s (%d x %d)", a.out.c_str(), img->width, img->height);
    return kExitOk;
}

const CommandRegistrar registrar(
    32, "view", "Render a mesh and/or its sphere set to an image (like the paper's figures 7, 8)",
    [](CLI::App& sub) {
        auto a = std::make_shared<ViewArgs>();
        PreviewOptions& o = a->preview;
        sub.add_option("MESH", a->mesh,
                       "Triangle mesh (frames the view); a .json or .sph file given alone is a "
                       "sphere set, drawn without a mesh");
        sub.add_option("SPHERES", a->spheres,
                       "Sphere file (.json, or spheretree's .sph); without it the mesh is drawn");
        sub.add_option("-o,--output", a->out, "Output image (.png or .exr)")->required();
        sub.add_option("--width", o.width, "Width of one panel in pixels")->capture_default_str();
        sub.add_option("--height", o.height, "Height in pixels")->capture_default_str();
        sub.add_flag("--side-by-side", o.sideBySide,
                     "Mesh on the left, spheres on the right (output twice as wide)");
        sub.add_option("--azimuth", o.azimuthDeg, "Camera azimuth about +y, degrees")
            ->capture_default_str();
        sub.add_option("--elevation", o.elevationDeg, "Camera elevation, degrees")
            ->capture_default_str();
        return [a]() { return Run(*a); };
    });

}  // namespace
}  // namespace sphocc::cli
