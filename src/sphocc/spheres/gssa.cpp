// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Random-line quality measurement of sphere sets (GSSA ratio and line Jaccard, paper 3.3.5).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <sphocc/math/rng.h>
#include <sphocc/math/sampling.h>
#include <sphocc/spheres/gssa.h>

namespace sphocc {

LineSet LineSet::Random(const Vec3d& centre, double radius, size_t nLines, uint64_t seed) {
    LineSet s;
    s.centre = centre;
    s.radius = radius;
    s.a.resize(nLines);
    s.b.resize(nLines);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nLines, 4096), [&](const auto& range) {
        for (size_t i = range.begin(); i < range.end(); ++i) {
            Rng rng(HashCombine(seed, 0x11e5ull), i);
            Vec3d p = centre + SampleUniformSphere(rng.UniformD(), rng.UniformD()) * radius;
            Vec3d q = centre + SampleUniformSphere(rng.UniformD(), rng.UniformD()) * radius;
            s.a[i] = Vec3f(p);
            s.b[i] = Vec3f(q);
        }
    });
    return s;
}

void EnclosingBall(const TriangleMesh& mesh, Vec3d* centre, double* radius) {
    Bounds3f b = mesh.Bounds();
    *centre = Vec3d(b.Centre());
    *radius = 0.5 * 1.01 * Length(Vec3d(b.Diagonal()));
}

namespace {

// Squared distance from c to segment a + t d, t in [0, 1].
inline float SegmentDistanceSquared(const Vec3f& a, const Vec3f& d, float invLen2, const Vec3f& c) {
    Vec3f v = c - a;
    float t = std::clamp(Dot(v, d) * invLen2, 0.0f, 1.0f);
    return LengthSquared(v - d * t);
}

// A static BVH over spheres for segment any-hit queries.
class SphereBvh {
  public:
    explicit SphereBvh(std::span<const Sphere> spheres) : spheres_(spheres.begin(), spheres.end()) {
        if (!spheres_.empty()) Build(0, uint32_t(spheres_.size()));
    }
    bool AnyHit(const Vec3f& a, const Vec3f& b) const {
        if (nodes_.empty()) return false;
        Vec3f d = b - a;
        float len2 = LengthSquared(d);
        float invLen2 = len2 > 0 ? 1.0f / len2 : 0.0f;
        Vec3f inv(1.0f / d.x, 1.0f / d.y, 1.0f / d.z);
        uint32_t stack[96];
        int top = 0;
        stack[top++] = 0;
        while (top > 0) {
            const Node& node = nodes_[stack[--top]];
            if (!SegmentHitsBox(a, inv, node.box)) continue;
            if (node.count > 0) {
                for (uint32_t i = node.first; i < node.first + node.count; ++i) {
                    const Sphere& s = spheres_[i];
                    if (SegmentDistanceSquared(a, d, invLen2, s.centre) <= s.radius * s.radius) {
                        return true;
                    }
                }
                continue;
            }
            uint32_t self = uint32_t(&node - nodes_.data());
            if (top + 2 <= 96) {
                stack[top++] = node.right;
                stack[top++] = self + 1;
            }
        }
        return false;
    }

  private:
    struct Node {
        Bounds3f box;
        uint32_t first = 0, count = 0, right = 0;
    };
    static bool SegmentHitsBox(const Vec3f& a, const Vec3f& inv, const Bounds3f& box) {
        float t0 = 0.0f, t1 = 1.0f;
        for (int k = 0; k < 3; ++k) {
            float lo = (box.lower[k] - a[k]) * inv[k], hi = (box.upper[k] - a[k]) * inv[k];
            if (lo > hi) std::swap(lo, hi);
            // NaN (0 * inf for an axis-parallel segment on a slab face) keeps the interval.
            t0 = lo > t0 ? lo : t0;
            t1 = hi < t1 ? hi : t1;
        }
        return t0 <= t1;
    }
    void Build(uint32_t begin, uint32_t end) {
        uint32_t index = uint32_t(nodes_.size());
        nodes_.push_back({});
        Bounds3f box, cbox;
        for (uint32_t i = begin; i < end; ++i) {
            const Sphere& s = spheres_[i];
            box.Extend(s.centre - Vec3f(s.radius));
            box.Extend(s.centre + Vec3f(s.radius));
            cbox.Extend(s.centre);
        }
        nodes_[index].box = box;
        if (end - begin <= 4) {
            nodes_[index].first = begin;
            nodes_[index].count = end - begin;
            return;
        }
        Vec3f ext = cbox.Diagonal();
        int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
        uint32_t mid = (begin + end) / 2;
        std::nth_element(
            spheres_.begin() + begin, spheres_.begin() + mid, spheres_.begin() + end,
            [axis](const Sphere& x, const Sphere& y) { return x.centre[axis] < y.centre[axis]; });
        Build(begin, mid);
        uint32_t right = uint32_t(nodes_.size());
        Build(mid, end);
        nodes_[index].right = right;
    }
    std::vector<Sphere> spheres_;
    std::vector<Node> nodes_;
};

}  // namespace

std::vector<uint8_t> SphereHits(const LineSet& lines, std::span<const Sphere> spheres) {
    std::vector<uint8_t> hit(lines.Size(), 0);
    SphereBvh bvh(spheres);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, lines.Size(), 1024), [&](const auto& range) {
        for (size_t i = range.begin(); i < range.end(); ++i) {
            hit[i] = bvh.AnyHit(lines.a[i], lines.b[i]) ? 1 : 0;
        }
    });
    return hit;
}

GssaResult CompareHits(std::span<const uint8_t> meshHits, std::span<const uint8_t> sphereHits) {
    GssaResult r;
    r.nLines = std::min(meshHits.size(), sphereHits.size());
    for (size_t i = 0; i < r.nLines; ++i) {
        r.nMesh += meshHits[i];
        r.nSpheres += sphereHits[i];
        r.nBoth += meshHits[i] & sphereHits[i];
    }
    if (r.nLines > 0) {
        r.pMesh = double(r.nMesh) / double(r.nLines);
        r.pSpheres = double(r.nSpheres) / double(r.nLines);
    }
    r.ratio = r.nMesh > 0 ? double(r.nSpheres) / double(r.nMesh) : 0.0;
    size_t either = r.nMesh + r.nSpheres - r.nBoth;
    r.jaccard = either > 0 ? double(r.nBoth) / double(either) : 1.0;
    return r;
}

Result<GssaMeter> GssaMeter::Build(const TriangleMesh& mesh, size_t nLines, uint64_t seed,
                                   bool perComponent) {
    const TriangleMesh* meshes[] = {&mesh};
    SPHOCC_TRY(ExactScene scene, ExactScene::Build(meshes, BuildQuality::Medium));
    GssaMeter m;
    Vec3d centre;
    double radius;
    EnclosingBall(mesh, &centre, &radius);
    m.lines_ = LineSet::Random(centre, radius, nLines, seed);
    m.meshHits_.assign(nLines, 0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nLines, 1024), [&](const auto& range) {
        for (size_t i = range.begin(); i < range.end(); ++i) {
            const Vec3f& a = m.lines_.a[i];
            m.meshHits_[i] = scene.Occluded(a, m.lines_.b[i] - a, 0.0f, 1.0f) ? 1 : 0;
        }
    });
    if (perComponent) m.FindLineComponents(mesh, scene);
    return m;
}

void GssaMeter::FindLineComponents(const TriangleMesh& mesh, const ExactScene& scene) {
    components_ = FindComponents(mesh);
    const size_t n = lines_.Size();
    lineStart_.assign(n + 1, 0);
    lineComponents_.clear();
    if (components_.count <= 1) {
        // One component: every mesh line is its line.
        for (size_t i = 0; i < n; ++i) {
            if (meshHits_[i]) lineComponents_.push_back(0);
            lineStart_[i + 1] = uint32_t(lineComponents_.size());
        }
        return;
    }
    triangles_ = std::make_shared<const TriangleBvh>(mesh);
    // Fixed blocks of lines (the same for any thread count), concatenated in order.
    constexpr size_t kBlock = 4096;
    const size_t nBlocks = (n + kBlock - 1) / kBlock;
    std::vector<std::vector<uint32_t>> found(nBlocks), counts(nBlocks);
    tbb::parallel_for(size_t(0), nBlocks, [&](size_t block) {
        std::vector<uint32_t> hits;
        for (size_t i = block * kBlock; i < std::min(n, (block + 1) * kBlock); ++i) {
            hits.clear();
            if (meshHits_[i]) {
                // Successive closest hits, each search starting just past the last.
                const Vec3f a = lines_.a[i], d = lines_.b[i] - a;
                float t = 0.0f;
                for (int k = 0; k < kMaxLineHits; ++k) {
                    RayHit h = scene.Intersect(a, d, t, 1.0f);
                    if (!h.Hit()) break;
                    hits.push_back(components_.ofTriangle[h.primId]);
                    t = std::nextafter(h.t, 2.0f);
                }
                std::sort(hits.begin(), hits.end());
                hits.erase(std::unique(hits.begin(), hits.end()), hits.end());
            }
            counts[block].push_back(uint32_t(hits.size()));
            found[block].insert(found[block].end(), hits.begin(), hits.end());
        }
    });
    for (size_t block = 0, i = 0; block < nBlocks; ++block) {
        lineComponents_.insert(lineComponents_.end(), found[block].begin(), found[block].end());
        for (uint32_t c : counts[block]) {
            lineStart_[i + 1] = lineStart_[i] + c;
            ++i;
        }
    }
}

std::string MissedComponentWarning(const std::string& object, const ComponentQuality& q,
                                   size_t nComponents) {
    const Bounds3f& b = q.bounds;
    char line[1024];
    std::snprintf(line, sizeof line,
                  "%s: component %zu of %zu (%zu triangles, box (%.4g, %.4g, %.4g) - (%.4g, "
                  "%.4g, %.4g)) is left uncovered: %.1f%% of the %zu lines meeting it miss every "
                  "sphere (it takes %.1f%% of the mesh's line hits; %zu spheres near it)",
                  object.c_str(), q.component, nComponents, q.triangles, b.lower.x, b.lower.y,
                  b.lower.z, b.upper.x, b.upper.y, b.upper.z, 100.0 * q.missRate, q.nLines,
                  100.0 * q.share, q.nSpheres);
    return line;
}

std::vector<ComponentQuality> GssaMeter::MeasureComponents(std::span<const Sphere> spheres) const {
    std::vector<ComponentQuality> q(components_.count);
    if (q.empty()) return q;
    const size_t n = lines_.Size();
    std::vector<uint8_t> sphereHits = SphereHits(lines_, spheres);
    // The spheres of each component: that of the triangle nearest the centre.
    std::vector<std::vector<Sphere>> own(q.size());
    for (const Sphere& s : spheres) {
        uint32_t c =
            triangles_ ? components_.ofTriangle[triangles_->NearestTriangle(Vec3d(s.centre))] : 0;
        own[c].push_back(s);
    }
    std::vector<SphereBvh> bvhs;
    bvhs.reserve(q.size());
    for (const auto& set : own) bvhs.emplace_back(set);
    size_t nMesh = 0;
    std::vector<size_t> falseHits(q.size(), 0);
    std::vector<uint32_t> falseLines;
    for (size_t i = 0; i < n; ++i) {
        nMesh += meshHits_[i];
        for (uint32_t k = lineStart_[i]; k < lineStart_[i + 1]; ++k) {
            ComponentQuality& c = q[lineComponents_[k]];
            c.nLines++;
            c.nBoth += sphereHits[i];
        }
        if (sphereHits[i] && !meshHits_[i]) falseLines.push_back(uint32_t(i));
    }
    // A false hit counts for every component whose spheres the line meets.
    for (size_t c = 0; c < q.size(); ++c) {
        if (own[c].empty()) continue;
        for (uint32_t i : falseLines) q[c].nFalse += bvhs[c].AnyHit(lines_.a[i], lines_.b[i]);
    }
    for (size_t c = 0; c < q.size(); ++c) {
        ComponentQuality& r = q[c];
        r.component = c;
        r.triangles = components_.triangles[c];
        r.bounds = components_.bounds[c];
        r.nSpheres = own[c].size();
        r.share = nMesh > 0 ? double(r.nLines) / double(nMesh) : 0.0;
        r.missRate = r.nLines > 0 ? double(r.nLines - r.nBoth) / double(r.nLines) : 0.0;
        size_t either = r.nLines + r.nFalse;
        r.jaccard = either > 0 ? double(r.nBoth) / double(either) : 1.0;
    }
    return q;
}

GssaResult GssaMeter::Measure(std::span<const Sphere> spheres) const {
    return CompareHits(meshHits_, SphereHits(lines_, spheres));
}

double GssaMeter::MeshProbability() const {
    size_t n = std::accumulate(meshHits_.begin(), meshHits_.end(), size_t(0));
    return meshHits_.empty() ? 0.0 : double(n) / double(meshHits_.size());
}

double RadiusFactor(const LineSet& lines, std::span<const Sphere> spheres,
                    double targetProbability) {
    size_t n = lines.Size();
    const size_t k = size_t(std::llround(std::clamp(targetProbability, 0.0, 1.0) * double(n)));
    if (n == 0 || spheres.empty() || k < kMinCalibrationHits) return 1.0;
    // Per line, the smallest scale at which it meets a sphere.
    std::vector<float> scale(n);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 256), [&](const auto& range) {
        for (size_t i = range.begin(); i < range.end(); ++i) {
            Vec3f a = lines.a[i], d = lines.b[i] - a;
            float len2 = LengthSquared(d);
            float invLen2 = len2 > 0 ? 1.0f / len2 : 0.0f;
            float best = std::numeric_limits<float>::infinity();
            for (const Sphere& s : spheres) {
                float q = SegmentDistanceSquared(a, d, invLen2, s.centre) / (s.radius * s.radius);
                best = std::min(best, q);
            }
            scale[i] = std::sqrt(best);
        }
    });
    std::nth_element(scale.begin(), scale.begin() + (k - 1), scale.end());
    double s = scale[k - 1];
    return std::isfinite(s) && s > 0 ? s : 1.0;
}

}  // namespace sphocc
