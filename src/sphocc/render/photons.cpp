// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Photon tracing from the emitters into VPLs (paper section 1, indirect photon mapping).
#include <algorithm>
#include <cmath>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <utility>

#include <sphocc/math/hilbert.h>
#include <sphocc/math/rng.h>
#include <sphocc/math/sampling.h>
#include <sphocc/render/photons.h>
#include <sphocc/render/punctual_light.h>

namespace sphocc {

namespace {

constexpr uint64_t kPhotonStream = 0x70686f746f6e73ull;  // "photons"

// Radical inverse of i in a prime base (the Halton/Hammersley coordinates), in [0, 1).
double RadicalInverse(uint32_t base, uint64_t i) {
    const double inv = 1.0 / base;
    double f = inv, r = 0;
    while (i > 0) {
        r += double(i % base) * f;
        i /= base;
        f *= inv;
    }
    return std::min(r, 0x1.fffffffffffffp-1);
}

// x + shift modulo 1 (Cranley-Patterson rotation), kept below 1.
double Rotate(double x, double shift) {
    double r = x + shift;
    if (r >= 1.0) r -= 1.0;
    return std::min(r, 0x1.fffffffffffffp-1);
}

// How photons are shared between the area lights and the punctual lights, by emitted flux (in
// EmitterWeight units): the first coordinate u picks the area lights for u total < areaWeight
// (remapped to u total / areaWeight for their CDF), else a punctual light through `dist`.
struct PhotonSources {
    double areaWeight = 0, total = 0;
    std::vector<Vec3d> flux;  // PunctualFlux of each punctual light
    Distribution1D dist;      // over EmitterWeight(flux)
};

PhotonSources SharePhotons(const RenderScene& rs) {
    PhotonSources s;
    s.areaWeight = kPiD * rs.EmitterWeightTotal();
    std::vector<double> weights;
    for (const PunctualLight& l : rs.Punctual()) {
        s.flux.push_back(PunctualFlux(l));
        const Vec3d& f = s.flux.back();
        weights.push_back((f.x + f.y + f.z) / 3.0);
    }
    s.dist = Distribution1D(weights);
    s.total = s.areaWeight + s.dist.Total();
    return s;
}

}  // namespace

std::vector<Vpl> TracePhotons(const RenderScene& rs, int nPhotons, int maxBounces, uint64_t seed) {
    if (nPhotons <= 0 || !rs.HasLights() || maxBounces <= 0) return {};
    const double invN = 1.0 / nPhotons;
    std::vector<std::vector<Vpl>> perPath(static_cast<size_t>(nPhotons));

    // The photons' emission coordinates (emitter CDF, point in the triangle, two for the
    // direction) form a Hammersley point set, i / N and the radical inverses of i in bases 2, 3
    // and 5, randomly shifted per seed (Cranley-Patterson rotation: each photon stays uniformly
    // distributed, so the estimate stays unbiased). As in Keller's instant radiosity, the
    // first-bounce VPLs then cover the scene far more evenly than independent samples would;
    // on the Cornell box it cuts the noise of the faces lit only indirectly several times.
    Rng shiftRng(HashCombine(seed, kPhotonStream), kPhotonStream);
    double shift[4];
    for (double& s : shift) s = shiftRng.UniformD();
    const PhotonSources sources = SharePhotons(rs);
    const bool punctual = !rs.Punctual().empty();

    tbb::parallel_for(
        tbb::blocked_range<int>(0, nPhotons, 16), [&](const tbb::blocked_range<int>& r) {
            for (int i = r.begin(); i != r.end(); ++i) {
                Rng rng(HashCombine(seed, kPhotonStream, uint64_t(i)), kPhotonStream);
                std::vector<Vpl>& out = perPath[size_t(i)];

                // Emission: y by area x radiance, cosine direction about the front normal.
                // Flux = Le cos / (pdf(y) pdf(w)) / N = Le pi W / weight(Le) / N.
                const double u = Rotate((i + 0.5) * invN, shift[0]);
                const float u2 = float(Rotate(RadicalInverse(2, uint64_t(i)), shift[1]));
                const float u3 = float(Rotate(RadicalInverse(3, uint64_t(i)), shift[2]));
                const float u4 = float(Rotate(RadicalInverse(5, uint64_t(i)), shift[3]));
                Vec3f flux, dir, org;
                const double target = u * sources.total;
                if (!punctual || target < sources.areaWeight) {
                    const double share = punctual ? sources.areaWeight / sources.total : 1.0;
                    const double uArea =
                        punctual ? std::min(target / sources.areaWeight, 0x1.fffffffffffffp-1) : u;
                    EmitterSample y = rs.SampleEmitter(uArea, std::min(u2, 0x1.fffffep-1f));
                    flux = y.radianceOverPdf * float(kPiD * invN / share);
                    dir = Frame::FromZ(y.n).ToWorld(SampleCosineHemisphere(
                        std::min(u3, 0x1.fffffep-1f), std::min(u4, 0x1.fffffep-1f)));
                    org = y.p;  // lifted off the emitter (SampleEmitter)
                } else {
                    // A punctual light by flux, a direction by its intensity: the photon carries
                    // flux / pdf(light) / N (docs/rendering.md, "Punctual lights").
                    const double uP = std::min((target - sources.areaWeight) / sources.dist.Total(),
                                               0x1.fffffffffffffp-1);
                    const size_t k = sources.dist.Sample(uP);
                    const PunctualLight& light = rs.Punctual()[k];
                    const double pdf = sources.dist.Pdf(k) * sources.dist.Total() / sources.total;
                    flux = Vec3f(sources.flux[k] * (invN / pdf));
                    dir = SamplePunctualDirection(light, std::min(u3, 0x1.fffffep-1f),
                                                  std::min(u4, 0x1.fffffep-1f));
                    org = light.position;
                }

                // Diffuse bounces: every hit is a VPL re-emitting flux x albedo.
                for (int depth = 1; depth <= maxBounces; ++depth) {
                    SurfaceHit hit;
                    if (!rs.Trace(org, dir, &hit)) break;
                    Vec3f n = Dot(hit.ng, dir) > 0 ? -hit.ng : hit.ng;
                    // The VPL and the next segment's origin: the hit lifted off its surface by its
                    // offset, to the side the photon arrived from.
                    const Vec3f lifted = hit.p + n * rs.OffsetAt(hit.object, hit.prim);
                    const Vec3f albedo = rs.AlbedoAt(hit);
                    Vec3f power = flux * albedo;
                    if (MaxComponent(power) > 0)
                        out.push_back({lifted, n, power, hit.object, depth});
                    if (depth == maxBounces) break;
                    // Russian roulette by the largest albedo component; survivors carry flux x
                    // albedo / q.
                    float q = std::min(1.0f, MaxComponent(albedo));
                    if (!(q > 0) || rng.Uniform() >= q) break;
                    flux = power / q;
                    dir = Frame::FromZ(n).ToWorld(
                        SampleCosineHemisphere(rng.Uniform(), rng.Uniform()));
                    org = lifted;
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

void OrderVplsSpatially(std::vector<Vpl>& vpls) {
    if (vpls.size() < 2) return;
    constexpr int kBits = 21;
    constexpr float kCells = float((1u << kBits) - 1);
    Bounds3f box;
    for (const Vpl& v : vpls) box.Extend(v.p);
    const Vec3f lo = box.lower, ext = box.upper - box.lower;
    auto cell = [&](float p, float l, float e) {
        if (!(e > 0)) return uint32_t(0);
        const float c = (p - l) / e * kCells;  // in [0, kCells] up to rounding
        return uint32_t(std::clamp(c, 0.0f, kCells));
    };
    std::vector<std::pair<uint64_t, uint32_t>> order(vpls.size());
    for (size_t i = 0; i < vpls.size(); ++i) {
        const Vec3f& p = vpls[i].p;
        order[i] = {HilbertKey3(cell(p.x, lo.x, ext.x), cell(p.y, lo.y, ext.y),
                                cell(p.z, lo.z, ext.z), kBits),
                    uint32_t(i)};
    }
    std::sort(order.begin(), order.end());  // (key, index): a total order, so ties stay in order
    std::vector<Vpl> sorted;
    sorted.reserve(vpls.size());
    for (const auto& [key, i] : order) sorted.push_back(vpls[i]);
    vpls = std::move(sorted);
}

}  // namespace sphocc
