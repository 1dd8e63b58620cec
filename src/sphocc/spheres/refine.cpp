// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Coordinate descent on sphere centres and radii for line Jaccard (beyond the paper).
#include <algorithm>
#include <cmath>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <sphocc/spheres/refine.h>

namespace sphocc {

namespace {

// Whether segment a + t d, t in [0, 1], meets the closed ball: the arithmetic of SphereHits.
inline bool Hits(const Vec3f& a, const Vec3f& d, float invLen2, const Sphere& s) {
    Vec3f v = s.centre - a;
    float t = std::clamp(Dot(v, d) * invLen2, 0.0f, 1.0f);
    return LengthSquared(v - d * t) <= s.radius * s.radius;
}

struct Counts {
    size_t both = 0, either = 0;
    double Jaccard() const { return either > 0 ? double(both) / double(either) : 1.0; }
};

// Jaccard over the lines with index parity `parity` (0 even, 1 odd).
double ParityJaccard(std::span<const uint8_t> meshHits, std::span<const uint8_t> sphereHits,
                     size_t parity) {
    Counts c;
    for (size_t i = parity; i < meshHits.size(); i += 2) {
        c.both += meshHits[i] & sphereHits[i];
        c.either += meshHits[i] | sphereHits[i];
    }
    return c.Jaccard();
}

std::vector<Sphere> Calibrated(const LineSet& lines, std::span<const Sphere> spheres,
                               double target) {
    std::vector<Sphere> out(spheres.begin(), spheres.end());
    const double f = RadiusFactor(lines, out, target);
    for (Sphere& s : out) s.radius = float(s.radius * f);
    return out;
}

}  // namespace

std::vector<Sphere> RefineSpheres(const LineSet& lines, std::span<const uint8_t> meshHits,
                                  std::span<const Sphere> spheres, double targetProbability,
                                  const RefineOptions& options, RefineReport* report) {
    RefineReport rep;
    std::vector<Sphere> base = Calibrated(lines, spheres, targetProbability);
    const size_t nAll = std::min(lines.Size(), meshHits.size());
    if (base.empty() || nAll < 2) {
        if (report) *report = rep;
        return base;
    }
    // The training lines (even indices) as origin, direction and 1 / |d|^2.
    const size_t n = (nAll + 1) / 2;
    std::vector<Vec3f> a(n), d(n);
    std::vector<float> inv(n);
    std::vector<uint8_t> mesh(n);
    for (size_t k = 0; k < n; ++k) {
        a[k] = lines.a[2 * k];
        d[k] = lines.b[2 * k] - a[k];
        const float len2 = LengthSquared(d[k]);
        inv[k] = len2 > 0 ? 1.0f / len2 : 0.0f;
        mesh[k] = meshHits[2 * k];
    }
    std::vector<Sphere> s = base;
    std::vector<uint32_t> cover(n, 0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const auto& range) {
        for (size_t k = range.begin(); k < range.end(); ++k) {
            for (const Sphere& x : s) cover[k] += Hits(a[k], d[k], inv[k], x) ? 1 : 0;
        }
    });
    Counts c;
    for (size_t k = 0; k < n; ++k) {
        c.both += mesh[k] && cover[k] > 0;
        c.either += mesh[k] || cover[k] > 0;
    }
    rep.trainBefore = c.Jaccard();

    // A move's effect needs only the lines that the sphere meets before or after it: those
    // within `reach` of its centre when its candidate list was built.
    std::vector<uint32_t> cand;
    double step = options.step;
    for (int pass = 0; pass < options.passes; ++pass, step *= 0.5) {
        for (Sphere& sj : s) {
            const Sphere built = sj;
            const float reach = float(built.radius * (1.0 + 4.0 * step));
            cand.clear();
            for (size_t k = 0; k < n; ++k) {
                Sphere grown{built.centre, reach};
                if (Hits(a[k], d[k], inv[k], grown)) cand.push_back(uint32_t(k));
            }
            const float r = built.radius, h = float(step) * r;
            const Vec3f moves[] = {{h, 0, 0},  {-h, 0, 0}, {0, h, 0},
                                   {0, -h, 0}, {0, 0, h},  {0, 0, -h}};
            auto tryMove = [&](const Sphere& next) {
                // Stay inside the candidate reach.
                if (!(next.radius > 0) || !std::isfinite(next.radius) || !IsFinite(next.centre) ||
                    Length(next.centre - built.centre) + next.radius > reach) {
                    return false;
                }
                Counts t = c;
                for (uint32_t k : cand) {
                    const bool was = Hits(a[k], d[k], inv[k], sj);
                    const bool now = Hits(a[k], d[k], inv[k], next);
                    if (was == now) continue;
                    const uint32_t after = cover[k] + (now ? 1 : 0) - (was ? 1 : 0);
                    const bool oldHit = cover[k] > 0, newHit = after > 0;
                    if (oldHit == newHit) continue;
                    const int delta = newHit ? 1 : -1;
                    if (mesh[k]) {
                        t.both += delta;
                    } else {
                        t.either += delta;
                    }
                }
                // Strictly better (compared exactly as fractions).
                if (double(t.both) * double(c.either) <= double(c.both) * double(t.either)) {
                    return false;
                }
                for (uint32_t k : cand) {
                    const bool was = Hits(a[k], d[k], inv[k], sj);
                    const bool now = Hits(a[k], d[k], inv[k], next);
                    cover[k] = cover[k] + (now ? 1 : 0) - (was ? 1 : 0);
                }
                sj = next;
                c = t;
                rep.moves++;
                return true;
            };
            tryMove({sj.centre, float(sj.radius * (1.0 + step))}) ||
                tryMove({sj.centre, float(sj.radius * (1.0 - step))});
            for (const Vec3f& m : moves) tryMove({sj.centre + m, sj.radius});
        }
    }
    rep.trainAfter = c.Jaccard();

    // Calibrate again and keep the result only if the held-back lines agree.
    std::vector<Sphere> refined = Calibrated(lines, s, targetProbability);
    std::span<const uint8_t> meshAll = meshHits.subspan(0, nAll);
    rep.heldBefore = ParityJaccard(meshAll, SphereHits(lines, base), 1);
    rep.heldRefined = ParityJaccard(meshAll, SphereHits(lines, refined), 1);
    rep.accepted = rep.heldRefined >= rep.heldBefore;
    rep.heldAfter = rep.accepted ? rep.heldRefined : rep.heldBefore;
    if (report) *report = rep;
    return rep.accepted ? refined : base;
}

}  // namespace sphocc
