// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The Python module `sphocc` (docs/python.md): numpy arrays in and out of the embedding API
// (src/sphocc/api/sphocc.h) and the renderer. Every argument is checked before any work (a
// TypeError for a wrong type or dtype, a ValueError for a wrong shape, NaN, an empty array or
// anything the library reports as an Error); the work runs with the GIL released; arrays whose
// layout the library can read in place are not copied, and results are handed over without a
// copy. Library warnings become Python warnings (warnings.warn) when the call returns.
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <string>
#include <utility>
#include <vector>

#include <sphocc/api/sphocc.h>
#include <sphocc/core/log.h>
#include <sphocc/image/image_io.h>
#include <sphocc/mesh/triangle_mesh.h>
#include <sphocc/render/render.h>
#include <sphocc/render/render_scene.h>
#include <sphocc/scene/limits.h>
#include <sphocc/scene/scene_json.h>
#include <sphocc/visibility/visibility_factory.h>

namespace py = pybind11;

namespace sphocc::python {
namespace {

// Warnings logged while the GIL was released, given to Python's warnings module afterwards.
std::mutex gWarningsMutex;
std::vector<std::string> gWarnings;

void EmitWarnings() {
    std::vector<std::string> pending;
    {
        std::lock_guard<std::mutex> lock(gWarningsMutex);
        pending.swap(gWarnings);
    }
    if (pending.empty()) return;
    py::object warn = py::module_::import("warnings").attr("warn");
    for (const std::string& w : pending)
        warn(w, py::module_::import("builtins").attr("RuntimeWarning"));
}

// Runs f without the GIL, then reports the warnings it logged.
template <typename F>
auto WithoutGil(F&& f) {
    std::optional<decltype(f())> out;
    {
        py::gil_scoped_release release;
        out.emplace(f());
    }
    EmitWarnings();
    return std::move(*out);
}

[[noreturn]] void Raise(const Error& e) { throw py::value_error(e.Message()); }

template <typename T>
T Take(Result<T> r) {
    if (!r) Raise(r.error());
    return std::move(r).value();
}

std::string ShapeText(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) {
        if (i) s += ", ";
        s += std::to_string(a.shape(i));
    }
    return s + (a.ndim() == 1 ? ",)" : ")");
}

py::array AsArray(py::handle obj, const std::string& name) {
    if (obj.is_none()) throw py::type_error(name + ": expected an array, got None");
    return py::module_::import("numpy").attr("asarray")(obj);
}

// Checks a 2-d (n, columns) array of numbers; returns its dtype kind ('f', 'i' or 'u').
char CheckRows(const py::array& a, const std::string& name, py::ssize_t columns, bool integers) {
    const char kind = a.dtype().kind();
    const bool ok =
        integers ? (kind == 'i' || kind == 'u') : (kind == 'f' || kind == 'i' || kind == 'u');
    if (!ok) {
        throw py::type_error(name + ": expected " + (integers ? "integers" : "numbers (float32)") +
                             ", got dtype " + std::string(py::str(a.dtype())));
    }
    if (a.ndim() != 2 || a.shape(1) != columns) {
        throw py::value_error(name + ": expected shape (n, " + std::to_string(columns) + "), got " +
                              ShapeText(a));
    }
    if (a.shape(0) == 0) throw py::value_error(name + ": empty (no rows)");
    return kind;
}

// Whether the library can read rows of `a` in place: each row's values contiguous, items
// aligned, rows at a non-zero stride.
bool ReadableInPlace(const py::array& a, py::ssize_t itemsize) {
    const bool aligned = py::bool_(a.attr("flags").attr("aligned"));
    return aligned && a.strides(1) == itemsize && (a.strides(0) != 0 || a.shape(0) == 1) &&
           a.dtype().itemsize() == itemsize;
}

// A float32 (n, N) array as a strided view; `keep` holds the memory (the caller's array when it
// is float32 with contiguous rows, else a float32 copy).
template <size_t N>
struct FloatRows {
    py::array keep;
    api::StridedView<float, N> view;
};

template <size_t N>
FloatRows<N> Floats(py::handle obj, const std::string& name) {
    py::array a = AsArray(obj, name);
    CheckRows(a, name, N, false);
    if (!(a.dtype().is(py::dtype::of<float>()) && ReadableInPlace(a, 4))) {
        a = py::module_::import("numpy").attr("ascontiguousarray")(a, "float32");
    }
    FloatRows<N> out;
    out.view = {static_cast<const float*>(a.data()), size_t(a.shape(0)), a.strides(0)};
    out.keep = std::move(a);
    return out;
}

struct TriangleRows {
    py::array keep;
    api::TriangleArray view;
};

TriangleRows Triangles(py::handle obj) {
    py::array a = AsArray(obj, "triangles");
    CheckRows(a, "triangles", 3, true);
    py::module_ np = py::module_::import("numpy");
    if (a.dtype().kind() == 'i' && py::int_(a.attr("min")()).cast<long long>() < 0) {
        throw py::value_error("triangles: negative vertex index");
    }
    const bool in32 = a.dtype().itemsize() == 4 && ReadableInPlace(a, 4);
    if (!in32) {
        if (py::int_(a.attr("max")()).cast<unsigned long long>() >
            std::numeric_limits<uint32_t>::max()) {
            throw py::value_error("triangles: vertex index beyond 32 bits");
        }
        a = np.attr("ascontiguousarray")(a, "uint32");
    }
    TriangleRows out;
    out.view = {static_cast<const uint32_t*>(a.data()), size_t(a.shape(0)), a.strides(0)};
    out.keep = std::move(a);
    return out;
}

// A vector handed to numpy without a copy: the array owns it through a capsule.
template <typename T, typename Elem>
py::array Own(std::vector<T>&& v, std::vector<py::ssize_t> shape) {
    auto* heap = new std::vector<T>(std::move(v));
    py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
    return py::array_t<Elem>(shape, reinterpret_cast<Elem*>(heap->data()), owner);
}

int Threads(int threads) {
    if (threads < 0) throw py::value_error("threads: expected 0 (all cores) or more");
    return threads;
}

// load_mesh ---------------------------------------------------------------------------------------

py::tuple LoadMeshPy(py::object path) {
    std::string file = py::str(py::module_::import("os").attr("fspath")(path));
    TriangleMesh mesh = Take(WithoutGil([&] { return LoadMesh(file); }));
    const auto nv = py::ssize_t(mesh.positions.size()), nt = py::ssize_t(mesh.triangles.size());
    static_assert(sizeof(Vec3f) == 12 && sizeof(std::array<uint32_t, 3>) == 12);
    return py::make_tuple(
        Own<Vec3f, float>(std::move(mesh.positions), {nv, 3}),
        Own<std::array<uint32_t, 3>, int32_t>(std::move(mesh.triangles), {nt, 3}));
}

// spheres -----------------------------------------------------------------------------------------

std::vector<size_t> Counts(py::handle counts) {
    std::vector<size_t> out;
    auto one = [&](py::handle h) {
        if (!py::isinstance<py::int_>(h) && !py::hasattr(h, "__index__")) {
            throw py::type_error("counts: expected positive integers");
        }
        long long n = py::int_(h.attr("__index__")()).cast<long long>();
        if (n < 1)
            throw py::value_error("counts: expected positive integers, got " + std::to_string(n));
        out.push_back(size_t(n));
    };
    if (py::hasattr(counts, "__index__")) {
        one(counts);
    } else {
        for (py::handle h : py::iter(counts)) one(h);
    }
    if (out.empty()) throw py::value_error("counts: empty");
    return out;
}

py::dict SpheresPy(py::handle vertices, py::handle triangles, py::handle counts, uint64_t seed,
                   int threads, long long samples, bool calibrate) {
    FloatRows<3> v = Floats<3>(vertices, "vertices");
    TriangleRows t = Triangles(triangles);
    std::vector<size_t> ns = Counts(counts);
    if (samples < 0) throw py::value_error("samples: expected 0 (the default) or at least 4");
    api::SphereOptions options;
    options.seed = seed;
    options.threads = Threads(threads);
    options.samples = size_t(samples);
    options.calibrate = calibrate;
    auto sets = WithoutGil([&]() -> Result<std::vector<std::vector<Sphere>>> {
        SPHOCC_TRY(api::SphereSets generated, api::SphereSets::Generate({v.view, t.view}, options));
        std::vector<std::vector<Sphere>> out;
        for (size_t n : ns) {
            if (n > generated.InitialCount()) {
                LogWarning(
                    "only %zu initial spheres, fewer than the %zu asked for; returning all of them",
                    generated.InitialCount(), n);
            }
            out.push_back(generated.Spheres(n));
        }
        return out;
    });
    std::vector<std::vector<Sphere>> cut = Take(std::move(sets));
    EmitWarnings();
    static_assert(sizeof(Sphere) == 16);
    py::dict out;
    for (size_t i = 0; i < ns.size(); ++i) {
        const auto n = py::ssize_t(cut[i].size());
        out[py::int_(ns[i])] = Own<Sphere, float>(std::move(cut[i]), {n, 4});
    }
    return out;
}

// gssa --------------------------------------------------------------------------------------------

py::dict GssaPy(py::handle vertices, py::handle triangles, py::handle spheres, long long lines,
                uint64_t seed) {
    FloatRows<3> v = Floats<3>(vertices, "vertices");
    TriangleRows t = Triangles(triangles);
    FloatRows<4> s = Floats<4>(spheres, "spheres");
    if (lines < 1 || lines > 100'000'000) {
        throw py::value_error("lines: expected 1 to 100000000, got " + std::to_string(lines));
    }
    api::GssaOptions options{size_t(lines), seed};
    api::Gssa g = Take(WithoutGil([&] {
        return api::MeasureGssa({v.view, t.view}, s.view, options);
    }));
    py::dict out;
    out["ratio"] = g.ratio;
    out["jaccard"] = g.jaccard;
    out["p_mesh"] = g.pMesh;
    out["p_spheres"] = g.pSpheres;
    return out;
}

// occluded ----------------------------------------------------------------------------------------

py::array OccludedPy(py::handle spheres, py::handle points, py::handle lights, py::handle normals,
                     int threads) {
    FloatRows<4> s = Floats<4>(spheres, "spheres");
    FloatRows<3> p = Floats<3>(points, "points");
    FloatRows<3> l = Floats<3>(lights, "lights");
    FloatRows<3> n;
    if (!normals.is_none()) {
        n = Floats<3>(normals, "normals");
        if (n.view.count != p.view.count) {
            throw py::value_error("normals: expected one per point (" +
                                  std::to_string(p.view.count) + "), got " +
                                  std::to_string(n.view.count));
        }
    }
    api::QueryOptions options;
    options.threads = Threads(threads);
    const auto np = py::ssize_t(p.view.count), nl = py::ssize_t(l.view.count);
    py::array_t<bool> out({np, nl});
    static_assert(sizeof(bool) == 1);
    auto* bytes = reinterpret_cast<uint8_t*>(out.mutable_data());
    Status st = WithoutGil([&] {
        auto occluders = api::Occluders::Create(s.view);
        if (!occluders) return Status(occluders.error());
        return occluders->Occluded(p.view, n.view, l.view, {bytes, size_t(np * nl)}, options);
    });
    if (!st) Raise(st.error());
    return out;
}

// render ------------------------------------------------------------------------------------------

template <typename T>
void Override(const std::optional<long long>& v, T* field, const char* name, long long lo,
              long long hi) {
    if (!v) return;
    if (*v < lo || *v > hi) {
        throw py::value_error(std::string(name) + ": expected " + std::to_string(lo) + " to " +
                              std::to_string(hi) + ", got " + std::to_string(*v));
    }
    *field = T(*v);
}

py::array RenderPy(py::object sceneArg, std::optional<long long> width,
                   std::optional<long long> height, const std::string& visibility,
                   std::optional<long long> spheres, std::optional<long long> photons,
                   std::optional<long long> lightSamples, std::optional<long long> spp,
                   std::optional<uint64_t> seed, int threads, py::object output) {
    Result<Scene> loaded = Error{};
    if (py::isinstance<py::dict>(sceneArg)) {
        std::string text = py::str(py::module_::import("json").attr("dumps")(sceneArg));
        loaded = WithoutGil([&] { return ParseScene(text, ""); });
    } else if (py::isinstance<py::str>(sceneArg) || py::hasattr(sceneArg, "__fspath__")) {
        std::string file = py::str(py::module_::import("os").attr("fspath")(sceneArg));
        loaded = WithoutGil([&] { return LoadScene(file); });
    } else {
        throw py::type_error("scene: expected a path or a dict in the scene JSON format");
    }
    Scene scene = Take(std::move(loaded));
    // One side given: the other follows the camera's aspect ratio, as in sphocc render.
    int newWidth = 0, newHeight = 0;
    Override(width, &newWidth, "width", 1, kMaxImageSide);
    Override(height, &newHeight, "height", 1, kMaxImageSide);
    SetImageSize(scene.camera, newWidth, newHeight, kMaxImageSide);
    Override(photons, &scene.render.photons, "photons", 0, kMaxPhotons);
    Override(lightSamples, &scene.render.lightSamples, "light_samples", 0, kMaxLightSamples);
    Override(spp, &scene.render.spp, "spp", 1, kMaxSpp);
    if (seed) scene.render.seed = *seed;
    VisibilityOptions vis;
    vis.mode = Take(ParseVisibilityMode(visibility));
    Override(spheres, &vis.spheresOverride, "spheres", 0, kMaxSpheresPerObject);
    vis.seed = scene.render.seed;
    RenderOptions options;
    options.threads = Threads(threads);
    const std::string where = scene.file.empty() ? std::string("scene") : scene.file.string();
    if (Status st = ValidateSceneSettings(scene, where); !st) Raise(st.error());
    Image image = Take(WithoutGil([&]() -> Result<Image> {
        SPHOCC_TRY(std::shared_ptr<const RenderScene> rs,
                   PrepareScene(scene, RenderSceneQuality(vis.mode)));
        SPHOCC_TRY(std::unique_ptr<Visibility> v, MakeVisibility(rs, scene, vis));
        return Render(scene, rs, *v, options);
    }));
    if (!output.is_none()) {
        std::string file = py::str(py::module_::import("os").attr("fspath")(output));
        if (Status st = WithoutGil([&] { return WriteImage(file, image); }); !st) Raise(st.error());
    }
    const py::ssize_t h = image.height, w = image.width;
    return Own<float, float>(std::move(image.rgb), {h, w, 3});
}

}  // namespace
}  // namespace sphocc::python

PYBIND11_MODULE(sphocc, m) {
    using namespace sphocc::python;
    namespace api = sphocc::api;
    m.doc() =
        "Sphere occluders: sphere sets from meshes, the occluder test, rendering (docs/python.md)";
    sphocc::SetLogSink([](sphocc::LogLevel, const char* message) {
        std::lock_guard<std::mutex> lock(gWarningsMutex);
        gWarnings.emplace_back(message);
    });
    m.def("load_mesh", &LoadMeshPy, py::arg("path"),
          "Reads a mesh file: (vertices float32 (V, 3), triangles int32 (T, 3)).");
    m.def("spheres", &SpheresPy, py::arg("vertices"), py::arg("triangles"), py::arg("counts"),
          py::kw_only(), py::arg("seed") = 1, py::arg("threads") = 0, py::arg("samples") = 0,
          py::arg("calibrate") = true,
          "Sphere sets cut from one merge tree: {count: float32 (N, 4) x, y, z, r}, as `sphocc "
          "spheres` writes for the same seed.");
    m.def("gssa", &GssaPy, py::arg("vertices"), py::arg("triangles"), py::arg("spheres"),
          py::kw_only(), py::arg("lines") = 100000, py::arg("seed") = 1,
          "Random-line quality of a sphere set: {'ratio', 'jaccard', 'p_mesh', 'p_spheres'}.");
    m.def("occluded", &OccludedPy, py::arg("spheres"), py::arg("points"), py::arg("lights"),
          py::kw_only(), py::arg("normals") = py::none(), py::arg("threads") = 0,
          "bool (P, L): whether the segment from each point to each light is blocked by the "
          "spheres (the renderer's occluder test).");
    m.def("render", &RenderPy, py::arg("scene"), py::kw_only(), py::arg("width") = py::none(),
          py::arg("height") = py::none(), py::arg("visibility") = "exact",
          py::arg("spheres") = py::none(), py::arg("photons") = py::none(),
          py::arg("light_samples") = py::none(), py::arg("spp") = py::none(),
          py::arg("seed") = py::none(), py::arg("threads") = 0, py::arg("output") = py::none(),
          "Renders a scene (a path or a dict in the scene JSON format): float32 (H, W, 3) linear "
          "radiance, as `sphocc render` for the same scene and options; output: also write it "
          "(.exr or .png, as `sphocc render -o`).");
}
