// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// KHR_lights_punctual: a glTF node's point or spot light.
#include <cmath>
#include <cstdio>

#include <sphocc/core/error.h>
#include <sphocc/core/json_strict.h>
#include <sphocc/scene/gltf_lights.h>

namespace sphocc {
using nlohmann::json;

namespace {

// A number in [lo, hi] (open at lo when `open`).
double Number(const json& v, const std::string& path, double lo, double hi, bool open = false) {
    if (!v.is_number()) JsonFail(path, "expected a finite number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) JsonFail(path, "expected a finite number");
    if (open ? !(x > lo) || x > hi : x < lo || x > hi) {
        JsonFail(path, JsonNumber(x) + " is outside " + (open ? "(" : "[") + JsonNumber(lo) + ", " +
                           JsonNumber(hi) + "]");
    }
    return x;
}

}  // namespace

GltfLight ReadGltfLight(const json& root, const json& ext, const std::array<double, 16>& world,
                        const std::string& nodePath, const std::string& nodeName) {
    const std::string ep =
        JsonPathJoin(JsonPathJoin(nodePath, "extensions"), "KHR_lights_punctual");
    if (!ext.is_object()) JsonFail(ep, "expected an object");
    const json* index = JsonFind(ext, "light");
    if (!index) JsonFail(JsonPathJoin(ep, "light"), "missing");
    const json* doc = JsonFind(root, "extensions");
    doc = doc ? JsonFind(*doc, "KHR_lights_punctual") : nullptr;
    const json* lights = doc ? JsonFind(*doc, "lights") : nullptr;
    const std::string lightsPath = "extensions.KHR_lights_punctual.lights";
    if (lights && !lights->is_array()) JsonFail(lightsPath, "expected an array");
    const size_t n = lights ? lights->size() : 0;
    if (!index->is_number_integer() && !index->is_number_unsigned()) {
        JsonFail(JsonPathJoin(ep, "light"), "expected an index");
    }
    const long long i = index->get<long long>();
    if (i < 0 || size_t(i) >= n) {
        JsonFail(JsonPathJoin(ep, "light"), "index " + std::to_string(i) + " is not in [0, " +
                                                std::to_string(n) + ") (" + lightsPath + ")");
    }
    const std::string lp = JsonPathIndex(lightsPath, size_t(i));
    const json& l = (*lights)[size_t(i)];
    if (!l.is_object()) JsonFail(lp, "expected an object");

    GltfLight out;
    const json* name = JsonFind(l, "name");
    out.name = name && name->is_string() ? EscapeControl(name->get<std::string>()) : nodeName;
    const json* type = JsonFind(l, "type");
    if (!type || !type->is_string()) JsonFail(JsonPathJoin(lp, "type"), "missing or not a string");
    const std::string kind = type->get<std::string>();
    if (kind != "point" && kind != "spot" && kind != "directional") {
        JsonFail(JsonPathJoin(lp, "type"),
                 "\"" + EscapeControl(kind) + "\" is not one of: directional, point, spot");
    }
    // Colour x intensity, in double, rounded to float once.
    std::array<double, 3> colour{1, 1, 1};
    if (const json* c = JsonFind(l, "color")) {
        if (!c->is_array() || c->size() != 3) {
            JsonFail(JsonPathJoin(lp, "color"), "expected an array of 3 numbers");
        }
        for (size_t k = 0; k < 3; ++k) {
            colour[k] = Number((*c)[k], JsonPathIndex(JsonPathJoin(lp, "color"), k), 0, 1);
        }
    }
    double intensity = 1;
    if (const json* x = JsonFind(l, "intensity")) {
        intensity = Number(*x, JsonPathJoin(lp, "intensity"), 0, 1e15);
    }
    if (const json* r = JsonFind(l, "range")) {
        Number(*r, JsonPathJoin(lp, "range"), 0, 1e30, true);
        out.range = true;
    }
    PunctualLight light;
    light.name = out.name;
    if (kind == "spot") {
        light.kind = PunctualKind::Spot;
        const json* spot = JsonFind(l, "spot");
        const std::string sp = JsonPathJoin(lp, "spot");
        if (!spot || !spot->is_object())
            JsonFail(sp, "missing or not an object (a spot light needs one)");
        double inner = 0, outer = M_PI / 4;
        if (const json* x = JsonFind(*spot, "innerConeAngle")) {
            inner = Number(*x, JsonPathJoin(sp, "innerConeAngle"), 0, M_PI / 2);
        }
        if (const json* x = JsonFind(*spot, "outerConeAngle")) {
            outer = Number(*x, JsonPathJoin(sp, "outerConeAngle"), 0, M_PI / 2, true);
        }
        light.innerConeRad = float(inner);
        light.outerConeRad = float(outer);
        if (!(light.innerConeRad < light.outerConeRad)) {
            JsonFail(JsonPathJoin(sp, "innerConeAngle"), JsonNumber(inner) +
                                                             " must be less than outerConeAngle (" +
                                                             JsonNumber(outer) + ")");
        }
    } else if (JsonFind(l, "spot")) {
        JsonFail(JsonPathJoin(lp, "spot"), "is only for spot lights");
    }
    if (kind == "directional") return out;  // not supported: the caller warns

    // The node's origin and -Z (a spot's direction; scale does not change the intensity).
    const std::array<double, 16>& w = world;
    light.position = Vec3f(float(w[3]), float(w[7]), float(w[11]));
    const Vec3d down(-w[2], -w[6], -w[10]);
    if (light.kind == PunctualKind::Spot) {
        if (!(Length(down) > 0)) {
            JsonFail(nodePath, "spot light \"" + out.name + "\": its node's transform is singular");
        }
        light.direction = Vec3f(Normalize(down));
    }
    light.intensity = Vec3f(float(colour[0] * intensity), float(colour[1] * intensity),
                            float(colour[2] * intensity));
    out.light = light;
    return out;
}

}  // namespace sphocc
