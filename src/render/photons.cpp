// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Photon tracing from the emitters into VPLs (paper section 1, indirect photon mapping).
#include "render/photons.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "math/rng.h"
#include "math/sampling.h"

namespace sphocc {

namespace {
constexpr uint64_t kPhotonStream = 0x70686f746f6e73ull;  // "photons"
}  // namespace

std::vector<Vpl> TracePhotons(const RenderScene& rs, int nPhotons, int maxBounces, uint64_t seed) {
    if (nPhotons <= 0 || !rs.HasEmitters() || maxBounces <= 0) return {};
    const float eps = rs.Offset();
    const double invN = 1.0 / nPhotons;
    std::vector<std::vector<Vpl>> perPath(static_cast<size_t>(nPhotons));

    tbb::parallel_for(tbb::blocked_range<int>(0, nPhotons, 16), [&](const tbb::blocked_range<int>& r) {
        for (int i = r.begin(); i != r.end(); ++i) {
            Rng rng(HashCombine(seed, kPhotonStream, uint64_t(i)), kPhotonStream);
            std::vector<Vpl>& out = perPath[size_t(i)];

            // Emission: y by area x radiance (stratified across paths), cosine direction about
            // the front normal. Flux = Le cos / (pdf(y) pdf(w)) / N = Le pi W / weight(Le) / N.
            double u = std::min((i + rng.UniformD()) * invN, 0x1.fffffffffffffp-1);
            EmitterSample y = rs.SampleEmitter(u, rng.Uniform());
            Vec3f flux = y.radianceOverPdf * float(kPiD * invN);
            Vec3f dir = Frame::FromZ(y.n).ToWorld(SampleCosineHemisphere(rng.Uniform(), rng.Uniform()));
            Vec3f org = y.p + y.n * eps;

            // Diffuse bounces: every hit is a VPL re-emitting flux x albedo.
            for (int depth = 1; depth <= maxBounces; ++depth) {
                SurfaceHit hit;
                if (!rs.Trace(org, dir, &hit)) break;
                Vec3f n = Dot(hit.ng, dir) > 0 ? -hit.ng : hit.ng;
                const Vec3f& albedo = rs.MaterialOf(hit.object).albedo;
                Vec3f power = flux * albedo;
                if (MaxComponent(power) > 0) out.push_back({hit.p, n, power, hit.object, depth});
                if (depth == maxBounces) break;
                // Russian roulette by the largest albedo component; survivors carry flux x albedo / q.
                float q = std::min(1.0f, MaxComponent(albedo));
                if (!(q > 0) || rng.Uniform() >= q) break;
                flux = power / q;
                dir = Frame::FromZ(n).ToWorld(SampleCosineHemisphere(rng.Uniform(), rng.Uniform()));
                org = hit.p + n * eps;
            }
        }
    });

    size_t total = 0;
    for (const auto& v : perPath) total += v.size();
    std::vector<Vpl> vpls;
    vpls.reserve(total);
    for (const auto& v : perPath) vpls.insert(vpls.end(), v.begin(), v.end());
    return vpls;
}

}  // namespace sphocc
