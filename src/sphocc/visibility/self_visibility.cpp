// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The precomputed self-visibility map (docs/visibility.md, "Self-visibility maps").
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <unordered_map>

#include <sphocc/core/file.h>
#include <sphocc/core/hash.h>
#include <sphocc/core/log.h>
#include <sphocc/occlusion/occluder_query.h>
#include <sphocc/simd/dispatch.h>
#include <sphocc/visibility/self_visibility.h>
#include <sphocc/visibility/sphere_cache.h>

namespace sphocc {

namespace {

float SignNotZero(float x) { return x < 0 ? -1.0f : 1.0f; }

// Directions this far below a probe's normal are not cast (stored as blocked): a shading point
// near the probe sees them below its own tangent plane.
constexpr float kBelowCos = -0.3f;

// The quantisation step of Build for a mesh and offset (Deserialize checks an entry's against it).
float MapScale(const TriangleMesh& mesh, float offset, uint16_t far) {
    const Bounds3f b = mesh.Bounds();
    const float diag = Length(b.upper - b.lower) + 4.0f * offset;
    return std::max(diag, 1e-30f) / float(far - 1);
}

struct Cluster {
    Vec3f normal{0.0f};
    double sx = 0, sy = 0, sz = 0;
    uint32_t count = 0;
    uint32_t rep = 0xffffffffu;
    float repD2 = 0;
};

// Vertex normals: area-weighted sums of the face normals.
std::vector<Vec3f> VertexNormals(const TriangleMesh& mesh) {
    std::vector<Vec3f> n(mesh.positions.size(), Vec3f(0.0f));
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        const Vec3f g = mesh.GeometricNormal(t);
        for (uint32_t v : mesh.triangles[t]) n[v] += g;
    }
    for (Vec3f& v : n) {
        const float len = Length(v);
        v = len > 0 ? v / len : Vec3f(0.0f);
    }
    return n;
}

// Groups vertices into at most maxProbes clusters: grid cells (doubling the cell until few
// enough) split by the octant of the normal, so both sides of a thin part stay apart.
std::vector<uint32_t> ClusterVertices(const TriangleMesh& mesh, const std::vector<Vec3f>& normals,
                                      size_t maxProbes, size_t* nClusters) {
    const size_t nv = mesh.positions.size();
    std::vector<uint32_t> of(nv);
    if (nv <= maxProbes) {
        for (size_t i = 0; i < nv; ++i) of[i] = uint32_t(i);
        *nClusters = nv;
        return of;
    }
    const Bounds3f b = mesh.Bounds();
    const float diag = Length(b.upper - b.lower);
    float cell = diag / 4096.0f;
    for (;;) {
        std::unordered_map<uint64_t, uint32_t> ids;
        ids.reserve(maxProbes * 2);
        bool fits = true;
        for (size_t i = 0; i < nv && fits; ++i) {
            const Vec3f q = (mesh.positions[i] - b.lower) / cell;
            const uint64_t key = (uint64_t(q.x) & 0x1fffff) | ((uint64_t(q.y) & 0x1fffff) << 21) |
                                 ((uint64_t(q.z) & 0x1fffff) << 42);
            const Vec3f& n = normals[i];
            const uint64_t oct = (n.x < 0) | ((n.y < 0) << 1) | ((n.z < 0) << 2);
            const uint64_t full = key ^ (oct << 61);
            auto [it, inserted] = ids.try_emplace(full, uint32_t(ids.size()));
            of[i] = it->second;
            fits = ids.size() <= maxProbes;
        }
        if (fits) {
            *nClusters = ids.size();
            return of;
        }
        cell *= 1.5f;
    }
}

}  // namespace

Vec3f SelfVisibilityMap::Decode(float u, float v) {
    float px = 2.0f * u - 1.0f, py = 2.0f * v - 1.0f;
    const float z = 1.0f - std::abs(px) - std::abs(py);
    if (z < 0) {
        const float ox = (1.0f - std::abs(py)) * SignNotZero(px);
        const float oy = (1.0f - std::abs(px)) * SignNotZero(py);
        px = ox;
        py = oy;
    }
    return Normalize(Vec3f(px, py, z));
}

double SelfVisibilityMap::CastDirections(const SelfVisibilityOptions& opt) {
    // A direction is cast when its cosine with the normal is at least kBelowCos: the fraction of
    // the sphere's directions (uniform in cosine) is (1 - kBelowCos) / 2.
    return 0.5 * (1.0 - double(kBelowCos)) * double(opt.resolution) * double(opt.resolution);
}

Result<SelfVisibilityMap> SelfVisibilityMap::Build(const TriangleMesh& mesh, const ExactScene& own,
                                                   float offset, const SelfVisibilityOptions& opt) {
    const std::string where = mesh.name.empty() ? std::string("mesh") : mesh.name;
    if (opt.resolution < 2 || opt.resolution > 64) {
        return MakeError(where, "self-visibility map resolution must be in [2, 64]");
    }
    SelfVisibilityMap m;
    m.res_ = opt.resolution;
    const std::vector<Vec3f> vn = VertexNormals(mesh);
    size_t nProbes = 0;
    const std::vector<uint32_t> probeOf =
        ClusterVertices(mesh, vn, std::max<size_t>(1, opt.maxProbes), &nProbes);
    // Per triangle corner, its vertex's probe: what a query needs, one lookup away.
    m.cornerProbes_.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) {
        m.cornerProbes_.push_back({probeOf[t[0]], probeOf[t[1]], probeOf[t[2]]});
    }

    // Per cluster: the mean position and normal, and the vertex nearest the mean stands for it.
    std::vector<Cluster> cl(nProbes);
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        Cluster& c = cl[probeOf[i]];
        const Vec3f& p = mesh.positions[i];
        c.sx += p.x;
        c.sy += p.y;
        c.sz += p.z;
        c.normal += vn[i];
        ++c.count;
    }
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        Cluster& c = cl[probeOf[i]];
        const Vec3f mean(float(c.sx / c.count), float(c.sy / c.count), float(c.sz / c.count));
        const float d2 = LengthSquared(mesh.positions[i] - mean);
        if (c.rep == 0xffffffffu || d2 < c.repD2) {
            c.rep = uint32_t(i);
            c.repD2 = d2;
        }
    }
    m.probeNormal_.resize(nProbes);
    for (size_t k = 0; k < nProbes; ++k) {
        const float len = Length(cl[k].normal);
        m.probeNormal_[k] = len > 0 ? cl[k].normal / len : Vec3f(0.0f);
    }

    m.scale_ = MapScale(mesh, offset, kFar);
    const size_t texels = size_t(m.res_) * size_t(m.res_);
    m.words_.assign(nProbes * texels, 0);
    m.distAt_ = 0;
    std::vector<Vec3f> dirs(texels);
    for (int j = 0; j < m.res_; ++j) {
        for (int i = 0; i < m.res_; ++i) {
            dirs[size_t(j) * m.res_ + i] =
                Decode((float(i) + 0.5f) / float(m.res_), (float(j) + 0.5f) / float(m.res_));
        }
    }
    const float inf = std::numeric_limits<float>::infinity();
    auto probe = [&](size_t k) {
        const Vec3f n = m.probeNormal_[k];
        uint16_t* out = m.words_.data() + k * texels;
        if (!(LengthSquared(n) > 0)) return;  // no normal: every direction blocked (unused)
        const Vec3f org = mesh.positions[cl[k].rep] + n * offset;
        // The directions above kBelowCos, cast in one batch.
        thread_local std::vector<Vec3f> cast;
        thread_local std::vector<uint32_t> which;
        thread_local std::vector<float> hit;
        cast.clear();
        which.clear();
        for (size_t t = 0; t < texels; ++t) {
            if (Dot(dirs[t], n) < kBelowCos) continue;
            cast.push_back(dirs[t]);
            which.push_back(uint32_t(t));
        }
        hit.resize(cast.size());
        own.IntersectBatch(org, cast, 0.0f, inf, hit);
        for (size_t c = 0; c < cast.size(); ++c) {
            out[which[c]] =
                !(hit[c] < inf)
                    ? kFar
                    : uint16_t(std::min<float>(float(kFar - 1), std::floor(hit[c] / m.scale_)));
        }
    };
    auto run = [&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, nProbes, 16),
                          [&](const tbb::blocked_range<size_t>& r) {
                              for (size_t k = r.begin(); k < r.end(); ++k) probe(k);
                          });
    };
    if (opt.threads > 0) {
        tbb::task_arena arena(opt.threads);
        arena.execute(run);
    } else {
        run();
    }
    return m;
}

bool SelfVisibilityMap::Occluded(uint32_t prim, float u, float v, const Vec3f& n, const Vec3f& org,
                                 std::span<const Vec3f> lights, std::span<uint8_t> blocked,
                                 float nearLimit2, uint64_t* looked) const {
    // The loops are self_visibility_kernels.cpp's, compiled for the active instruction set.
    return AtActiveWidth([&](auto w) {
        return OccludedAt<decltype(w)::value>(prim, u, v, n, org, lights, blocked, nearLimit2,
                                              looked);
    });
}

// The cache entry (CachedSelfVisibilityMap). Layout, native byte order:
//   8 bytes   magic "SPHOCCSV"
//   u32       kSelfVisibilityCacheVersion
//   32 bytes  the key (hex digits)
//   i32 res, f32 scale, u64 probes P, u64 triangles T
//   P x 3 f32 probe normals, P x res^2 u16 distances, T x 3 u32 corner probes
//   u64       checksum: ContentHasher::Low64 of every byte before it (Words)
namespace {

constexpr char kMapMagic[8] = {'S', 'P', 'H', 'O', 'C', 'C', 'S', 'V'};
constexpr size_t kMapHeaderBytes = 8 + 4 + 32 + 4 + 4 + 8 + 8;

template <typename T>
void Put(std::string& out, const T& v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

// A cache entry read whole into 16-bit words (*nBytes: its size in bytes), one buffer that the
// map then keeps: a map of several megabytes is not copied a second time. Errors are
// OpenRegularFile's, a read error, a file over 2 GiB or one that grew while it was read.
Result<std::vector<uint16_t>> ReadEntryWords(const std::filesystem::path& file, size_t* nBytes) {
    const std::string where = file.string();
    uint64_t size = 0;
    SPHOCC_TRY(FileDescriptor fd, OpenRegularFile(file, "file", &size));
    if (size > (uint64_t(1) << 31)) return MakeError(where, "file is over 2 GiB");
    std::vector<uint16_t> words((size_t(size) + 1) / 2);
    // Shorter if the file shrank meanwhile (then refused by its size).
    SPHOCC_TRY(size_t got,
               ReadUpTo(fd, reinterpret_cast<char*>(words.data()), size_t(size), where));
    char more = 0;
    SPHOCC_TRY(size_t extra, ReadUpTo(fd, &more, 1, where));
    if (extra > 0) return MakeError(where, "the file grew while it was read");
    *nBytes = got;
    return words;
}

}  // namespace

std::string SelfVisibilityMap::CacheKey(const TriangleMesh& mesh, float offset,
                                        const SelfVisibilityOptions& opt) {
    ContentHasher h;
    h.String("sphocc-self-visibility-cache");
    h.Value(kSelfVisibilityCacheVersion);
    HashMesh(h, mesh);
    h.Value(offset);
    h.Value(opt.resolution);
    h.Value(uint64_t(opt.maxProbes));
    h.Value(kBelowCos);
    h.Value(kFar);
    return h.Hex();
}

std::string SelfVisibilityMap::Serialize(const std::string& key) const {
    std::string out;
    const uint64_t nProbes = probeNormal_.size(), nTriangles = cornerProbes_.size();
    const size_t nDist = nProbes * size_t(res_) * size_t(res_);
    out.reserve(kMapHeaderBytes + nProbes * 12 + nDist * 2 + nTriangles * 12 + 8);
    out.append(kMapMagic, 8);
    Put(out, uint32_t(kSelfVisibilityCacheVersion));
    out.append(key.data(), std::min<size_t>(key.size(), 32));
    out.append(32 - std::min<size_t>(key.size(), 32), '\0');
    Put(out, int32_t(res_));
    Put(out, scale_);
    Put(out, nProbes);
    Put(out, nTriangles);
    out.append(reinterpret_cast<const char*>(probeNormal_.data()), nProbes * 12);
    out.append(reinterpret_cast<const char*>(Dist()), nDist * 2);
    out.append(reinterpret_cast<const char*>(cornerProbes_.data()), nTriangles * 12);
    ContentHasher h;
    h.Words(out.data(), out.size());
    Put(out, h.Low64());
    return out;
}

Result<SelfVisibilityMap> SelfVisibilityMap::Deserialize(std::string_view bytes,
                                                         const std::string& key,
                                                         const TriangleMesh& mesh, float offset,
                                                         const std::string& where) {
    std::vector<uint16_t> words((bytes.size() + 1) / 2);
    if (!bytes.empty()) std::memcpy(words.data(), bytes.data(), bytes.size());
    return FromEntry(std::move(words), bytes.size(), key, mesh, offset, where);
}

Result<SelfVisibilityMap> SelfVisibilityMap::FromEntry(std::vector<uint16_t>&& words, size_t nBytes,
                                                       const std::string& key,
                                                       const TriangleMesh& mesh, float offset,
                                                       const std::string& where) {
    if (nBytes > words.size() * 2) nBytes = words.size() * 2;
    // The entry's bytes (a char view of the words is allowed).
    const std::string_view bytes(reinterpret_cast<const char*>(words.data()), nBytes);
    auto bad = [&](const std::string& what) {
        return MakeError(where, "self-visibility map cache entry: " + what);
    };
    if (bytes.size() < kMapHeaderBytes + 8) return bad("truncated");
    size_t at = 0;
    auto get = [&](auto& v) {
        std::memcpy(&v, bytes.data() + at, sizeof(v));
        at += sizeof(v);
    };
    if (std::memcmp(bytes.data(), kMapMagic, 8) != 0) return bad("not a map entry");
    at = 8;
    uint32_t version = 0;
    get(version);
    if (version != uint32_t(kSelfVisibilityCacheVersion)) {
        return bad("version " + std::to_string(version) + ", expected " +
                   std::to_string(kSelfVisibilityCacheVersion));
    }
    if (key.size() != 32 || bytes.substr(at, 32) != key) return bad("another key");
    at += 32;
    int32_t res = 0;
    float scale = 0;
    uint64_t nProbes = 0, nTriangles = 0;
    get(res), get(scale), get(nProbes), get(nTriangles);
    if (res < 2 || res > 64) return bad("resolution " + std::to_string(res));
    if (nTriangles != mesh.triangles.size()) return bad("triangle count does not fit the mesh");
    if (nProbes > mesh.positions.size() || (nProbes == 0 && nTriangles > 0)) {
        return bad("probe count does not fit the mesh");
    }
    const uint64_t texels = uint64_t(res) * uint64_t(res);
    const uint64_t want =
        kMapHeaderBytes + nProbes * 12 + nProbes * texels * 2 + nTriangles * 12 + 8;
    if (bytes.size() != want)
        return bad("size " + std::to_string(bytes.size()) + " bytes, expected " +
                   std::to_string(want));
    uint64_t checksum = 0;
    std::memcpy(&checksum, bytes.data() + want - 8, 8);
    ContentHasher h;
    h.Words(bytes.data(), want - 8);
    if (h.Low64() != checksum) return bad("checksum mismatch");
    if (!(scale == MapScale(mesh, offset, kFar))) return bad("scale does not fit the mesh");
    SelfVisibilityMap m;
    m.res_ = res;
    m.scale_ = scale;
    m.probeNormal_.resize(nProbes);
    std::memcpy(m.probeNormal_.data(), bytes.data() + at, nProbes * 12);
    at += nProbes * 12;
    for (const Vec3f& n : m.probeNormal_) {
        const float l2 = LengthSquared(n);
        if (!IsFinite(n) || !(l2 == 0 || std::abs(l2 - 1.0f) < 1e-3f)) {
            return bad("a probe normal is not a unit vector");
        }
    }
    // The distances stay where they are: the header and the normals take an even number of
    // bytes (kMapHeaderBytes and 12 per probe), so they start on a word.
    static_assert(kMapHeaderBytes % 2 == 0);
    const size_t distAt = at / 2;
    at += nProbes * texels * 2;
    m.cornerProbes_.resize(nTriangles);
    std::memcpy(m.cornerProbes_.data(), bytes.data() + at, nTriangles * 12);
    for (const auto& c : m.cornerProbes_) {
        if (c[0] >= nProbes || c[1] >= nProbes || c[2] >= nProbes) {
            return bad("a probe index is out of range");
        }
    }
    m.words_ = std::move(words);
    m.distAt_ = distAt;
    return m;
}

Result<SelfVisibilityMap> CachedSelfVisibilityMap(const TriangleMesh& mesh, const ExactScene& own,
                                                  float offset, const SelfVisibilityOptions& opt,
                                                  const std::filesystem::path& dir, bool* hit) {
    namespace fs = std::filesystem;
    if (hit) *hit = false;
    if (dir.empty()) return SelfVisibilityMap::Build(mesh, own, offset, opt);
    const std::string key = SelfVisibilityMap::CacheKey(mesh, offset, opt);
    const fs::path file = dir / ("spheres-map-" + key + ".bin");
    std::error_code ec;
    if (fs::is_regular_file(file, ec)) {
        size_t nBytes = 0;
        Result<std::vector<uint16_t>> bytes = ReadEntryWords(file, &nBytes);
        if (bytes) {
            Result<SelfVisibilityMap> m = SelfVisibilityMap::FromEntry(
                std::move(*bytes), nBytes, key, mesh, offset, file.string());
            if (m) {
                TouchCacheEntry(file);
                if (hit) *hit = true;
                return m;
            }
            LogWarning("%s; rebuilding it", m.error().Message().c_str());
        } else {
            LogWarning("%s; rebuilding the self-visibility map", bytes.error().Message().c_str());
        }
    }
    SPHOCC_TRY(SelfVisibilityMap map, SelfVisibilityMap::Build(mesh, own, offset, opt));
    StoreCacheEntry(file, map.Serialize(key), "the self-visibility map");
    return map;
}

}  // namespace sphocc
