// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Coordinate descent on sphere centres and radii for line Jaccard (beyond the paper).
#include <algorithm>
#include <cmath>
#include <limits>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <sphocc/spheres/refine.h>

namespace sphocc {

namespace {

struct Counts {
    size_t both = 0, either = 0;
    double Jaccard() const { return either > 0 ? double(both) / double(either) : 1.0; }
};

// Every `stride`-th line from `first` as origin, direction and 1 / |d|^2, one array per
// coordinate so that the scan over the lines vectorises.
struct Lines {
    std::vector<float> ax, ay, az, dx, dy, dz, inv;
    std::vector<uint8_t> mesh;
    size_t Size() const { return mesh.size(); }

    Lines(const LineSet& lines, std::span<const uint8_t> hits, size_t first, size_t stride) {
        const size_t nAll = std::min(lines.Size(), hits.size());
        const size_t n = nAll > first ? (nAll - first + stride - 1) / stride : 0;
        for (auto* v : {&ax, &ay, &az, &dx, &dy, &dz, &inv}) v->resize(n);
        mesh.resize(n);
        for (size_t k = 0; k < n; ++k) {
            const size_t i = first + k * stride;
            const Vec3f a = lines.a[i], d = lines.b[i] - a;
            ax[k] = a.x, ay[k] = a.y, az[k] = a.z;
            dx[k] = d.x, dy[k] = d.y, dz[k] = d.z;
            const float len2 = LengthSquared(d);
            inv[k] = len2 > 0 ? 1.0f / len2 : 0.0f;
            mesh[k] = hits[i];
        }
    }

    // Whether segment k meets the closed ball: the arithmetic of SphereHits.
    bool Hits(size_t k, const Sphere& s) const {
        const float vx = s.centre.x - ax[k], vy = s.centre.y - ay[k], vz = s.centre.z - az[k];
        const float t = std::clamp((vx * dx[k] + vy * dy[k] + vz * dz[k]) * inv[k], 0.0f, 1.0f);
        const float ex = vx - dx[k] * t, ey = vy - dy[k] * t, ez = vz - dz[k] * t;
        return ex * ex + ey * ey + ez * ez <= s.radius * s.radius;
    }

    // The squared distance of segment k to c for k in [begin, end), times w, into out (op: store)
    // or folded into it by min (op: min). Raw pointers and no branches, so that it vectorises.
    template <bool kMin>
    void Distances(const Vec3f& c, float w, size_t begin, size_t end, float* out) const {
        const float* __restrict pax = ax.data();
        const float* __restrict pay = ay.data();
        const float* __restrict paz = az.data();
        const float* __restrict pdx = dx.data();
        const float* __restrict pdy = dy.data();
        const float* __restrict pdz = dz.data();
        const float* __restrict pinv = inv.data();
        float* __restrict o = out;
        for (size_t k = begin; k < end; ++k) {
            const float vx = c.x - pax[k], vy = c.y - pay[k], vz = c.z - paz[k];
            float t = (vx * pdx[k] + vy * pdy[k] + vz * pdz[k]) * pinv[k];
            t = t < 0.0f ? 0.0f : t;
            t = t > 1.0f ? 1.0f : t;
            const float ex = vx - pdx[k] * t, ey = vy - pdy[k] * t, ez = vz - pdz[k] * t;
            const float q = (ex * ex + ey * ey + ez * ez) * w;
            if constexpr (kMin) {
                o[k - begin] = q < o[k - begin] ? q : o[k - begin];
            } else {
                o[k - begin] = q;
            }
        }
    }

    // best[k] = min over the spheres of the squared distance of segment k to the centre / the
    // radius^2: the squared scale at which the line meets the set.
    void Scales(std::span<const Sphere> spheres, float* best) const {
        std::fill(best, best + Size(), std::numeric_limits<float>::infinity());
        for (const Sphere& s : spheres) {
            Distances<true>(s.centre, 1.0f / (s.radius * s.radius), 0, Size(), best);
        }
    }

    // out[k] = segment k meets the ball, for k in [begin, end); scratch holds end - begin floats.
    void Mask(const Sphere& s, size_t begin, size_t end, uint8_t* out, float* scratch) const {
        Distances<false>(s.centre, 1.0f, begin, end, scratch);
        const float r2 = s.radius * s.radius;
        for (size_t k = begin; k < end; ++k) out[k - begin] = scratch[k - begin] <= r2;
    }
};

// The descent's state: the spheres, how many of them each line meets, the Jaccard counts.
class Descent {
  public:
    Descent(const Lines& lines, std::vector<Sphere>& spheres)
        : l_(lines), s_(spheres), cover_(lines.Size(), 0) {
        const size_t n = l_.Size();
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 2048), [&](const auto& range) {
            std::vector<uint8_t> mask(range.size());
            std::vector<float> scratch(range.size());
            for (const Sphere& x : s_) {
                l_.Mask(x, range.begin(), range.end(), mask.data(), scratch.data());
                for (size_t k = range.begin(); k < range.end(); ++k) {
                    cover_[k] += mask[k - range.begin()];
                }
            }
        });
        for (size_t k = 0; k < n; ++k) {
            c_.both += l_.mesh[k] && cover_[k] > 0;
            c_.either += l_.mesh[k] || cover_[k] > 0;
        }
    }

    double Jaccard() const { return c_.Jaccard(); }

    // Passes of coordinate descent over the spheres `movable` (indices), each radius kept in
    // [lo[i], hi[i]] (i: the position in `movable`). Returns the accepted moves.
    size_t Run(std::span<const uint32_t> movable, std::span<const float> lo,
               std::span<const float> hi, const RefineOptions& options) {
        size_t moves = 0;
        std::vector<uint8_t> mask(l_.Size());
        double step = options.step;
        for (int pass = 0; pass < options.passes; ++pass, step *= 0.5) {
            for (size_t m = 0; m < movable.size(); ++m) {
                moves += Move(movable[m], lo[m], hi[m], step, mask);
            }
        }
        return moves;
    }

  private:
    // A move's effect needs only the lines that the sphere meets before or after it: those
    // within `reach` of its centre when its candidate list was built.
    size_t Move(uint32_t j, float lo, float hi, double step, std::vector<uint8_t>& mask) {
        Sphere& sj = s_[j];
        const Sphere built = sj;
        const float reach = float(built.radius * (1.0 + 4.0 * step));
        scratch_.resize(l_.Size());
        l_.Mask({built.centre, reach}, 0, l_.Size(), mask.data(), scratch_.data());
        cand_.clear();
        for (size_t k = 0; k < l_.Size(); ++k) {
            if (mask[k]) cand_.push_back(uint32_t(k));
        }
        size_t moves = 0;
        auto tryMove = [&](const Sphere& next) {
            if (!(next.radius > 0) || !std::isfinite(next.radius) || !IsFinite(next.centre) ||
                next.radius < lo || next.radius > hi ||
                Length(next.centre - built.centre) + next.radius > reach) {
                return false;
            }
            Counts t = c_;
            for (uint32_t k : cand_) {
                const bool was = l_.Hits(k, sj), now = l_.Hits(k, next);
                if (was == now) continue;
                const uint32_t after = cover_[k] + (now ? 1 : 0) - (was ? 1 : 0);
                const bool oldHit = cover_[k] > 0, newHit = after > 0;
                if (oldHit == newHit) continue;
                const int delta = newHit ? 1 : -1;
                if (l_.mesh[k]) {
                    t.both += delta;
                } else {
                    t.either += delta;
                }
            }
            // Strictly better (compared exactly as fractions).
            if (double(t.both) * double(c_.either) <= double(c_.both) * double(t.either)) {
                return false;
            }
            for (uint32_t k : cand_) {
                const bool was = l_.Hits(k, sj), now = l_.Hits(k, next);
                cover_[k] = cover_[k] + (now ? 1 : 0) - (was ? 1 : 0);
            }
            sj = next;
            c_ = t;
            moves++;
            return true;
        };
        tryMove({sj.centre, float(sj.radius * (1.0 + step))}) ||
            tryMove({sj.centre, float(sj.radius * (1.0 - step))});
        const float h = float(step) * built.radius;
        const Vec3f shifts[] = {{h, 0, 0},  {-h, 0, 0}, {0, h, 0},
                                {0, -h, 0}, {0, 0, h},  {0, 0, -h}};
        for (const Vec3f& m : shifts) tryMove({sj.centre + m, sj.radius});
        return moves;
    }

    const Lines& l_;
    std::vector<Sphere>& s_;
    std::vector<uint32_t> cover_;
    std::vector<uint32_t> cand_;
    std::vector<float> scratch_;
    Counts c_;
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
    const Lines train(lines, meshHits, 0, 2);
    std::vector<Sphere> s = base;
    Descent descent(train, s);
    rep.trainBefore = descent.Jaccard();
    std::vector<uint32_t> all(s.size());
    for (size_t i = 0; i < all.size(); ++i) all[i] = uint32_t(i);
    std::vector<float> lo(s.size(), 0.0f), hi(s.size(), std::numeric_limits<float>::infinity());
    rep.moves = descent.Run(all, lo, hi, options);
    rep.trainAfter = descent.Jaccard();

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

void RefineTree(MergeTree& tree, const LineSet& lines, std::span<const uint8_t> meshHits,
                const TreeRefineOptions& options, TreeRefineReport* report) {
    TreeRefineReport rep;
    const size_t n0 = tree.InitialCount(), nIds = n0 + tree.NumMerges();
    const size_t nAll = std::min(lines.Size(), meshHits.size());
    if (n0 == 0 || nAll < 2) {
        if (report) *report = rep;
        return;
    }
    // The tree's shape: parents and children by id.
    constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
    std::vector<uint32_t> parent(nIds, kNone);
    const auto& merges = tree.Merges();
    for (size_t k = 0; k < merges.size(); ++k) {
        parent[merges[k].a] = parent[merges[k].b] = uint32_t(n0 + k);
    }
    auto children = [&](uint32_t id) { return merges[id - n0]; };
    // The bounds the sphere cache checks, without its tolerance: a merge's sphere at least its
    // larger part's radius and at most the parts' radii plus their distance.
    auto mergeOk = [&](uint32_t id) {
        if (id == kNone || id < n0) return true;
        const SphereD &a = tree.Node(children(id).a), &b = tree.Node(children(id).b);
        const SphereD& r = tree.Node(id);
        return r.radius >= std::max(a.radius, b.radius) &&
               r.radius <= a.radius + b.radius + Length(a.centre - b.centre) &&
               std::isfinite(r.radius) && IsFinite(r.centre);
    };
    Vec3d boxLo = tree.Node(0).centre, boxHi = boxLo;
    for (const SphereD& s : tree.Initial()) {
        boxLo = Min(boxLo, s.centre);
        boxHi = Max(boxHi, s.centre);
    }

    std::span<const uint8_t> hitsAll = meshHits.subspan(0, nAll);
    const Lines train(lines, hitsAll, 0, 2), held(lines, hitsAll, 1, 2);
    // The squared radius factor of a cut on a half (the squared scale that the half's mesh hit
    // count of its lines reach), and the cut's Jaccard on the held-back half calibrated on itself.
    std::vector<float> scales(std::max(train.Size(), held.Size()));
    auto factor2 = [&](const Lines& half, std::span<const Sphere> cut) {
        size_t k = 0;
        for (uint8_t h : half.mesh) k += h;
        half.Scales(cut, scales.data());
        if (k == 0) return 1.0f;
        std::vector<float> sorted(scales.begin(), scales.begin() + half.Size());
        std::nth_element(sorted.begin(), sorted.begin() + (k - 1), sorted.end());
        const float f2 = sorted[k - 1];
        return std::isfinite(f2) && f2 > 0 ? f2 : 1.0f;
    };
    auto heldJaccard = [&](std::span<const Sphere> cut) {
        const float f2 = factor2(held, cut);  // leaves held's scales in `scales`
        Counts c;
        for (size_t k = 0; k < held.Size(); ++k) {
            const bool hit = scales[k] <= f2;
            c.both += held.mesh[k] && hit;
            c.either += held.mesh[k] || hit;
        }
        return c.Jaccard();
    };
    auto cutOf = [&](std::span<const uint32_t> ids) {
        std::vector<Sphere> out(ids.size());
        for (size_t i = 0; i < ids.size(); ++i) {
            const SphereD& s = tree.Node(ids[i]);
            out[i] = {Vec3f(s.centre), float(s.radius)};
        }
        return out;
    };

    std::vector<uint8_t> done(nIds, 0);
    const size_t top = std::min(std::max<size_t>(options.maxCount, 1), n0);
    std::vector<size_t> rungs;
    for (size_t c = std::max<size_t>(tree.MinCount(), 1);;) {
        rungs.push_back(c);
        if (c >= top) break;
        c = std::min(top, std::max(c + 1, size_t(std::ceil(double(c) * options.ladder))));
    }
    if (options.fineFirst) std::reverse(rungs.begin(), rungs.end());
    for (size_t c : rungs) {
        const std::vector<uint32_t> ids = tree.CutIds(c);
        std::vector<uint32_t> movable;  // positions in ids
        for (size_t i = 0; i < ids.size(); ++i) {
            if (!done[ids[i]]) movable.push_back(uint32_t(i));
            done[ids[i]] = 1;
        }
        if (!movable.empty()) {
            rep.rungs++;
            std::vector<Sphere> cut = cutOf(ids);
            const double heldBefore = heldJaccard(cut);
            const double f = std::sqrt(double(factor2(train, cut)));
            for (Sphere& s : cut) s.radius = float(s.radius * f);
            // Radius bounds: the larger child's (children are not refined yet) and the parent's
            // (refined at a smaller rung, or the root's none), at the cut's scale.
            std::vector<float> lo(movable.size()), hi(movable.size());
            for (size_t m = 0; m < movable.size(); ++m) {
                const uint32_t id = ids[movable[m]];
                double l = 0, h = std::numeric_limits<double>::infinity();
                if (id >= n0) {
                    l = std::max(tree.Node(children(id).a).radius,
                                 tree.Node(children(id).b).radius);
                }
                if (parent[id] != kNone) h = tree.Node(parent[id]).radius;
                // Inward by a float step, so the double written back stays within the bounds.
                lo[m] = std::nextafter(float(l * f), std::numeric_limits<float>::infinity());
                hi[m] = std::nextafter(float(h * f), 0.0f);
            }
            std::vector<Sphere> before = cut;
            Descent descent(train, cut);
            rep.moves += descent.Run(movable, lo, hi, options.descent);

            // Back into the tree, then put back any node that breaks a merge bound.
            std::vector<std::pair<uint32_t, SphereD>> saved;
            for (uint32_t m : movable) {
                if (cut[m].centre == before[m].centre && cut[m].radius == before[m].radius) {
                    continue;
                }
                const uint32_t id = ids[m];
                saved.emplace_back(id, tree.Node(id));
                SphereD s;
                s.centre = Min(Max(Vec3d(cut[m].centre), boxLo), boxHi);
                s.radius = double(cut[m].radius) / f;
                tree.SetNode(id, s);
            }
            for (bool again = true; again;) {
                again = false;
                for (auto& [id, old] : saved) {
                    if (id == kNone) continue;
                    if (mergeOk(id) && mergeOk(parent[id])) continue;
                    tree.SetNode(id, old);
                    id = kNone;
                    rep.nodesReverted++;
                    again = true;
                }
            }
            size_t kept = 0;
            for (const auto& [id, old] : saved) kept += id != kNone;
            if (kept > 0 && heldJaccard(cutOf(ids)) < heldBefore) {
                for (const auto& [id, old] : saved) {
                    if (id != kNone) tree.SetNode(id, old);
                }
                rep.rungsRejected++;
            } else {
                rep.nodesMoved += kept;
            }
        }
    }
    if (report) *report = rep;
}

}  // namespace sphocc
