// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Per-component quality of a sphere set (GssaMeter::MeasureComponents) as `sphocc gssa --json`
// and `sphocc spheres --stats` write it, and the warnings for missed components.
#pragma once

#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include <sphocc/core/log.h>
#include <sphocc/spheres/gssa.h>

namespace sphocc::cli {

inline nlohmann::json ComponentsJson(std::span<const ComponentQuality> components) {
    nlohmann::json a = nlohmann::json::array();
    for (const ComponentQuality& q : components) {
        a.push_back({{"component", q.component},
                     {"triangles", q.triangles},
                     {"bounds",
                      {{q.bounds.lower.x, q.bounds.lower.y, q.bounds.lower.z},
                       {q.bounds.upper.x, q.bounds.upper.y, q.bounds.upper.z}}},
                     {"lines", q.nLines},
                     {"lines_both", q.nBoth},
                     {"false_hits", q.nFalse},
                     {"spheres", q.nSpheres},
                     {"share", q.share},
                     {"miss_rate", q.missRate},
                     {"jaccard", q.jaccard},
                     {"missed", ComponentMissed(q)}});
    }
    return a;
}

// One warning line per missed component (ComponentMissed); the number of them.
inline size_t WarnMissedComponents(const std::string& object,
                                   std::span<const ComponentQuality> components) {
    size_t n = 0;
    for (const ComponentQuality& q : components) {
        if (!ComponentMissed(q)) continue;
        LogWarning("%s", MissedComponentWarning(object, q, components.size()).c_str());
        ++n;
    }
    return n;
}

}  // namespace sphocc::cli
