// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The sphere-set cache: keys, file layout, validation and the load-or-generate policy.
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <string_view>
#include <system_error>

#include <sphocc/core/file.h>
#include <sphocc/core/hash.h>
#include <sphocc/core/log.h>
#include <sphocc/math/rng.h>
#include <sphocc/spheres/gssa.h>
#include <sphocc/spheres/sphere_file.h>
#include <sphocc/visibility/sphere_cache.h>

namespace sphocc {

namespace fs = std::filesystem;

namespace {

using Hasher = ContentHasher;  // core/hash.h

// The checksum of an entry: every byte before it (header and numbers), 8 bytes at a time (a
// cached tree of 20000 spheres is about 1.7 MB, checked on every hit).
std::string BodyChecksum(std::string_view body) {
    Hasher h;
    h.Words(body.data(), body.size());
    return h.Hex();
}

// Whether `dir` is (or can be made) a writable folder, creating at most its last `levels`
// components: the cache never creates a folder above its own (no $HOME or $XDG_CACHE_HOME that
// does not exist, no parents of a requested folder).
bool Writable(const fs::path& dir, int levels = 1) {
    std::error_code ec;
    fs::path existing = dir;
    for (int missing = 0; !fs::is_directory(existing, ec); ++missing) {
        if (missing == levels || existing.parent_path() == existing || existing.empty()) {
            return false;
        }
        existing = existing.parent_path();
    }
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir, ec)) return false;
    return bool(CheckWritable(dir / "probe"));
}

// The IEEE 754 bits a text entry writes as exactly `digits` lowercase hex digits (the factor's
// double, the cut's Jaccards and floats); false on any other spelling.
bool ParseHexBits(std::string_view v, size_t digits, uint64_t& bits) {
    if (v.size() != digits || v.find_first_not_of("0123456789abcdef") != std::string_view::npos) {
        return false;
    }
    bits = 0;
    for (char c : v) bits = bits * 16 + uint64_t(c <= '9' ? c - '0' : c - 'a' + 10);
    return true;
}

// A text entry's lines (views into `text`), each of which must end in '\n', after checking its
// head: line 1 "<format> <version>", at least minLines lines, line 2 "key <key>".
Result<std::vector<std::string_view>> EntryLines(const std::string& text, const std::string& where,
                                                 const std::string& format, int version,
                                                 const char* what, const std::string& key,
                                                 size_t minLines) {
    std::vector<std::string_view> lines;
    for (size_t at = 0; at < text.size();) {
        const size_t end = text.find('\n', at);
        if (end == std::string::npos) return MakeError(where, "truncated (no final newline)");
        lines.push_back(std::string_view(text).substr(at, end - at));
        at = end + 1;
    }
    if (lines.empty()) return MakeError(where, "empty");
    const std::string head = format + " ";
    if (lines[0].substr(0, head.size()) != head) {
        return MakeError(where, std::string("line 1: not a sphocc ") + what + " entry");
    }
    if (lines[0] != head + std::to_string(version)) {
        return MakeError(where, "line 1: version '" + std::string(lines[0].substr(head.size())) +
                                    "' is not " + std::to_string(version));
    }
    if (lines.size() < minLines) {
        return MakeError(where, "truncated after line " + std::to_string(lines.size()));
    }
    if (lines[1] != "key " + key) return MakeError(where, "line 2: key does not match");
    return lines;
}

// A cache entry's file (the trees' .bin, the factors' .factor and the cuts' .cut files), for the
// size bound.
bool IsCacheEntry(const fs::path& file) {
    const std::string name = file.filename().string(), ext = file.extension().string();
    return name.rfind("spheres-", 0) == 0 && (ext == ".bin" || ext == ".factor" || ext == ".cut");
}

}  // namespace

// Writes an entry and keeps the folder within SphereCacheMaxBytes(): an entry larger than the
// bound is not written at all.
void StoreCacheEntry(const fs::path& file, const std::string& bytes, const char* what) {
    const uint64_t maxBytes = SphereCacheMaxBytes();
    if (bytes.size() > maxBytes) {
        LogVerbose("not caching %s: %zu bytes, more than the cache's %llu-byte bound", what,
                   bytes.size(), (unsigned long long)maxBytes);
        return;
    }
    Status st = WriteFileAtomic(file, bytes);
    if (!st) {
        LogWarning("cannot cache %s: %s", what, st.error().Message().c_str());
        return;
    }
    TrimSphereCache(file.parent_path(), maxBytes, file);
}

// A hit makes its entry the most recently used one (the modification time, which TrimSphereCache
// orders by; access times are not kept on many file systems).
void TouchCacheEntry(const fs::path& file) {
    std::error_code ec;
    fs::last_write_time(file, fs::file_time_type::clock::now(), ec);
}

void HashMesh(ContentHasher& h, const TriangleMesh& mesh) {
    static_assert(sizeof(Vec3f) == 12 && sizeof(mesh.triangles[0]) == 12);
    h.Value(uint64_t(mesh.positions.size()));
    if (!mesh.positions.empty()) h.Words(mesh.positions.data(), mesh.positions.size() * 12);
    h.Value(uint64_t(mesh.triangles.size()));
    if (!mesh.triangles.empty()) h.Words(mesh.triangles.data(), mesh.triangles.size() * 12);
}

std::string SphereCacheKey(const TriangleMesh& mesh, const SphereGenParams& params) {
    Hasher h;
    h.String(kSphereCacheFormat);
    h.Value(kSphereCacheVersion);
    h.Value(kSphereFormatVersion);
    HashMesh(h, mesh);
    h.Value(uint64_t(params.nSamples));
    h.Value(int(params.distance));
    h.Value(int(params.area));
    h.Value(params.seed);
    h.Value(params.protrusion);
    h.Value(uint8_t(params.insideTest));
    h.Value(uint8_t(params.capHoles));
    h.Value(uint8_t(params.refine));
    h.Value(uint8_t(params.adaptiveSampling));
    // calibrate / calibrationLines: applied to each cut (CalibrateCut), not part of the tree.
    return h.Hex();
}

fs::path ResolveSphereCacheDir(const fs::path& requested, const fs::path& sceneFile) {
    if (!requested.empty()) return Writable(requested) ? requested : fs::path();
    if (const char* env = std::getenv("SPHOCC_CACHE_DIR"); env && *env) {
        return Writable(env) ? fs::path(env) : fs::path();
    }
    if (!sceneFile.empty()) {
        fs::path dir = sceneFile.parent_path();
        if (dir.empty()) dir = ".";
        dir /= ".sphocc-cache";
        if (Writable(dir)) return dir;
    }
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
        fs::path dir = fs::path(xdg) / "sphocc";
        if (Writable(dir)) return dir;
    }
    if (const char* home = std::getenv("HOME"); home && *home) {
        fs::path dir = fs::path(home) / ".cache" / "sphocc";
        if (Writable(dir, 2)) return dir;
    }
    return {};
}

uint64_t SphereCacheMaxBytes() {
    const char* env = std::getenv("SPHOCC_CACHE_MAX");
    if (!env || !*env) return kDefaultSphereCacheMaxBytes;
    const std::string_view text(env);
    uint64_t n = 0;
    auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
    int shift = 0;
    if (ec == std::errc() && p + 1 == text.data() + text.size()) {
        shift = *p == 'K' ? 10 : *p == 'M' ? 20 : *p == 'G' ? 30 : -1;
    } else if (ec != std::errc() || p != text.data() + text.size()) {
        shift = -1;
    }
    if (shift < 0 || n > (UINT64_MAX >> shift)) {
        static bool warned = false;
        if (!warned) {
            LogWarning(
                "SPHOCC_CACHE_MAX: expected bytes, or a number with K, M or G, got '%s'; "
                "using %llu bytes",
                EscapeControl(std::string(text.substr(0, 40))).c_str(),
                (unsigned long long)kDefaultSphereCacheMaxBytes);
            warned = true;
        }
        return kDefaultSphereCacheMaxBytes;
    }
    return n << shift;
}

void TrimSphereCache(const fs::path& dir, uint64_t maxBytes, const fs::path& keep) {
    struct Entry {
        fs::file_time_type used;
        std::string name;
        uint64_t bytes;
    };
    std::vector<Entry> entries;
    uint64_t total = 0;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        std::error_code fec;
        if (!IsCacheEntry(it->path()) || !it->is_regular_file(fec)) continue;
        const uint64_t bytes = it->file_size(fec);
        if (fec) continue;
        const fs::file_time_type used = it->last_write_time(fec);
        if (fec) continue;
        entries.push_back({used, it->path().filename().string(), bytes});
        total += bytes;
    }
    if (total <= maxBytes) return;
    // Least recently used first; ties by name, so the order does not depend on the folder's.
    std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
        return a.used != b.used ? a.used < b.used : a.name < b.name;
    });
    size_t removed = 0;
    for (const Entry& e : entries) {
        if (total <= maxBytes) break;
        if (!keep.empty() && e.name == keep.filename().string()) continue;
        std::error_code rec;
        if (fs::remove(dir / e.name, rec) || !fs::exists(dir / e.name, rec)) {
            total -= e.bytes;  // removed here, or by another process meanwhile
            ++removed;
        }
    }
    LogVerbose("sphere cache %s: removed %zu least recently used entries (bound %llu bytes)",
               dir.string().c_str(), removed, (unsigned long long)maxBytes);
}

fs::path SphereCachePath(const fs::path& dir, const std::string& key) {
    return dir / ("spheres-" + key + ".bin");
}

// Binary layout (native byte order: the cache is local to the machine), docs/visibility.md:
//   "SPHOCCSC" | u32 version | u32 0 | key (32 ASCII hex) | u8 distance | u8 area | 6 x u8 0 |
//   u64 nInitial | u64 nMerges | nInitial x (4 f64: centre, radius) |
//   nMerges x (u32 a | u32 b | 5 f64: centre, radius, distance) | checksum (32 ASCII hex)
namespace {

constexpr char kMagic[8] = {'S', 'P', 'H', 'O', 'C', 'C', 'S', 'C'};
constexpr size_t kHeaderBytes = 8 + 4 + 4 + 32 + 8 + 8 + 8;
constexpr size_t kInitialBytes = 4 * 8, kMergeBytes = 4 + 4 + 5 * 8, kChecksumBytes = 32;

template <typename T>
void Put(std::string& out, const T& v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

class Reader {
  public:
    explicit Reader(const std::string& bytes) : s_(bytes) {}
    template <typename T>
    T Get() {
        T v;
        std::memcpy(&v, s_.data() + at_, sizeof(T));
        at_ += sizeof(T);
        return v;
    }
    std::string Bytes(size_t n) {
        std::string v = s_.substr(at_, n);
        at_ += n;
        return v;
    }

  private:
    const std::string& s_;
    size_t at_ = 0;
};

}  // namespace

std::string FormatSphereCache(const MergeTree& tree, const std::string& key,
                              const std::string& /*meshName*/) {
    std::string out;
    out.reserve(kHeaderBytes + tree.InitialCount() * kInitialBytes +
                tree.NumMerges() * kMergeBytes + kChecksumBytes);
    out.append(kMagic, 8);
    Put(out, uint32_t(kSphereCacheVersion));
    Put(out, uint32_t(0));
    std::string k = key;
    k.resize(32, '0');
    out += k;
    Put(out, uint8_t(tree.Distance()));
    Put(out, uint8_t(tree.Area()));
    out.append(6, '\0');
    Put(out, uint64_t(tree.InitialCount()));
    Put(out, uint64_t(tree.NumMerges()));
    for (const SphereD& sp : tree.Initial()) {
        Put(out, sp.centre.x), Put(out, sp.centre.y), Put(out, sp.centre.z), Put(out, sp.radius);
    }
    for (const MergeTree::Merge& m : tree.Merges()) {
        Put(out, m.a), Put(out, m.b);
        Put(out, m.result.centre.x), Put(out, m.result.centre.y), Put(out, m.result.centre.z);
        Put(out, m.result.radius), Put(out, m.distance);
    }
    out += BodyChecksum(out);
    return out;
}

Result<MergeTree> ParseSphereCache(const std::string& bytes, const std::string& key,
                                   const std::string& where) {
    if (bytes.size() < kHeaderBytes + kChecksumBytes) return MakeError(where, "truncated");
    if (std::memcmp(bytes.data(), kMagic, 8) != 0) {
        return MakeError(where, "not a sphocc sphere cache entry");
    }
    Reader r(bytes);
    r.Bytes(8);
    uint32_t version = r.Get<uint32_t>();
    r.Get<uint32_t>();
    if (version != uint32_t(kSphereCacheVersion)) {
        return MakeError(where, "version " + std::to_string(version) + " is not " +
                                    std::to_string(kSphereCacheVersion));
    }
    if (r.Bytes(32) != key) return MakeError(where, "key does not match");
    uint8_t distance = r.Get<uint8_t>(), area = r.Get<uint8_t>();
    r.Bytes(6);
    if (distance > uint8_t(MergeDistance::D2) || area > uint8_t(AreaEstimator::Exact)) {
        return MakeError(where, "unknown merge distance or area estimator");
    }
    uint64_t nInitial = r.Get<uint64_t>(), nMerges = r.Get<uint64_t>();
    // Sizes first, in a form that cannot overflow, then the numbers.
    const uint64_t room = bytes.size() - kHeaderBytes - kChecksumBytes;
    if (nInitial > room / kInitialBytes || nMerges > room / kMergeBytes ||
        nInitial * kInitialBytes + nMerges * kMergeBytes != room) {
        return MakeError(where, "size does not match its sphere and merge counts");
    }
    if (nInitial > 0 && nMerges >= nInitial) return MakeError(where, "more merges than spheres");
    std::vector<SphereD> initial(nInitial);
    for (SphereD& sp : initial) {
        sp.centre.x = r.Get<double>(), sp.centre.y = r.Get<double>();
        sp.centre.z = r.Get<double>(), sp.radius = r.Get<double>();
        if (!IsFinite(sp.centre) || !(sp.radius >= 0)) {
            return MakeError(where, "non-finite sphere or negative radius");
        }
    }
    std::vector<MergeTree::Merge> merges(nMerges);
    for (uint64_t k = 0; k < nMerges; ++k) {
        MergeTree::Merge& m = merges[k];
        m.a = r.Get<uint32_t>(), m.b = r.Get<uint32_t>();
        m.result.centre.x = r.Get<double>(), m.result.centre.y = r.Get<double>();
        m.result.centre.z = r.Get<double>(), m.result.radius = r.Get<double>();
        m.distance = r.Get<double>();
        if (m.a >= nInitial + k || m.b >= nInitial + k || m.a == m.b) {
            return MakeError(where, "merges[" + std::to_string(k) + "]: sphere id out of range");
        }
        if (!IsFinite(m.result.centre) || !(m.result.radius >= 0)) {
            return MakeError(where, "merges[" + std::to_string(k) + "]: non-finite sphere");
        }
    }
    MergeTree tree(std::move(initial), std::move(merges), MergeDistance(distance),
                   AreaEstimator(area));
    if (r.Bytes(kChecksumBytes) !=
        BodyChecksum(std::string_view(bytes).substr(0, bytes.size() - kChecksumBytes))) {
        return MakeError(where, "checksum mismatch");
    }
    return tree;
}

// The bounds follow from how GenerateSpheres builds the tree (src/sphocc/spheres/generate.cpp,
// estimators.cpp): an initial sphere passes through four surface samples and its centre lies in
// the mesh's bounding box (the "outside box" filter), so its radius is at most the box's
// diagonal; a merge's centre is a weighted mean of its two children's (inside the box too), and
// its radius lies between the larger child's radius and the two radii plus their centres'
// distance (every area estimator is at most that of the spheres' enclosing sphere). A relative
// slack of 1% of the diagonal covers rounding.
Status CheckSphereTreePlausible(const MergeTree& tree, const TriangleMesh& mesh,
                                const std::string& where) {
    const Bounds3f b = mesh.Bounds();
    const Vec3d lower(b.lower), upper(b.upper);
    const double diagonal = Length(upper - lower), slack = 0.01 * diagonal + 1e-30;
    auto inBox = [&](const Vec3d& c) {
        return c.x >= lower.x - slack && c.y >= lower.y - slack && c.z >= lower.z - slack &&
               c.x <= upper.x + slack && c.y <= upper.y + slack && c.z <= upper.z + slack;
    };
    const auto initial = tree.Initial();
    for (size_t i = 0; i < initial.size(); ++i) {
        if (!inBox(initial[i].centre) || !(initial[i].radius <= diagonal + slack)) {
            return MakeError(where, "initial sphere " + std::to_string(i) +
                                        " lies beyond what the mesh's bounds allow");
        }
    }
    const auto merges = tree.Merges();
    auto sphere = [&](uint32_t id) -> const SphereD& {
        return id < initial.size() ? initial[id] : merges[id - initial.size()].result;
    };
    for (size_t k = 0; k < merges.size(); ++k) {
        const MergeTree::Merge& m = merges[k];
        const SphereD &a = sphere(m.a), &c = sphere(m.b), &r = m.result;
        const double big = std::max(a.radius, c.radius);
        const double most = a.radius + c.radius + Length(a.centre - c.centre);
        if (!inBox(r.centre) || !(r.radius >= big * (1 - 1e-9)) ||
            !(r.radius <= most * (1 + 1e-9) + slack) || !std::isfinite(m.distance)) {
            return MakeError(
                where, "merges[" + std::to_string(k) + "]: a sphere its two parts cannot give");
        }
    }
    return {};
}

// RadiusFactor's range (src/sphocc/spheres/gssa.cpp): 1 (too few mesh hits to calibrate), or the
// k-th smallest per-line scale min_j dist(line, c_j) / r_j over lines whose ends lie on the
// sphere of EnclosingBall(mesh) (centre O, radius R), with k >= kMinCalibrationHits.
// Above: every point of such a line is within |c_j - O| + R of c_j, so no scale exceeds
// min_j (|c_j - O| + R) / r_j. Below: the lines are isotropic chords of the ball, and a chord
// meets a sphere of radius rho with probability at most rho^2 / R^2 (the ratio of their surface
// areas), so at scale s the expected number of hits is at most n s^2 sum_j r_j^2 / R^2; at half
// the scale where that equals kMinCalibrationHits it is a quarter of it, and kMinCalibrationHits
// hits there are beyond any real chance. Float rounding of the lines is covered by 0.1%.
Status CheckRadiusFactorPlausible(double factor, const TriangleMesh& mesh,
                                  const SphereGenParams& params, std::span<const Sphere> cut,
                                  const std::string& where) {
    if (factor == 1.0) return {};
    Vec3d centre;
    double radius = 0;
    EnclosingBall(mesh, &centre, &radius);
    double highest = std::numeric_limits<double>::infinity(), sumR2 = 0;
    for (const Sphere& s : cut) {
        if (!(s.radius > 0)) continue;
        const double r = s.radius;
        highest = std::min(highest, (Length(Vec3d(s.centre) - centre) + radius) / r);
        sumR2 += r * r;
    }
    highest *= 1.001;
    const double lowest =
        0.5 * radius *
        std::sqrt(double(kMinCalibrationHits) / (double(params.calibrationLines) * sumR2));
    if (!(factor >= lowest && factor <= highest)) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "radius factor %.17g is outside [%.6g, %.6g], the range the calibration "
                      "can give for this cut",
                      factor, lowest, highest);
        return MakeError(where, buf);
    }
    return {};
}

Result<MergeTree> CachedSphereTree(const TriangleMesh& mesh, const SphereGenParams& params,
                                   const fs::path& dir, const SphereGenerator& generate, bool* hit,
                                   std::string* keyOut) {
    if (hit) *hit = false;
    const std::string key = SphereCacheKey(mesh, params);
    if (keyOut) *keyOut = key;
    fs::path file;
    if (!dir.empty()) {
        file = SphereCachePath(dir, key);
        std::error_code ec;
        if (fs::exists(file, ec)) {
            Result<std::string> text = ReadFile(file);
            Result<MergeTree> tree = text ? ParseSphereCache(*text, key, file.string())
                                          : Result<MergeTree>(text.error());
            if (tree) {
                if (Status plausible = CheckSphereTreePlausible(*tree, mesh, file.string());
                    !plausible) {
                    tree = plausible.error();
                }
            }
            if (tree) {
                TouchCacheEntry(file);
                if (hit) *hit = true;
                LogVerbose("sphere cache hit: %s", file.string().c_str());
                return tree;
            }
            LogWarning("ignoring a bad sphere cache entry (%s); regenerating",
                       tree.error().Message().c_str());
        }
    }
    SPHOCC_TRY(MergeTree tree, generate(mesh, params));
    if (!file.empty()) StoreCacheEntry(file, FormatSphereCache(tree, key, mesh.name), "spheres");
    return tree;
}

std::string CalibrationCacheKey(const std::string& treeKey, const SphereGenParams& params,
                                std::span<const Sphere> cut) {
    Hasher h;
    h.String(kCalibrationCacheFormat);
    h.Value(kCalibrationCacheVersion);
    h.String(treeKey);  // the mesh and the seed (and the tree the cut came from)
    h.Value(params.seed);
    h.Value(uint64_t(params.calibrationLines));
    h.Value(uint64_t(cut.size()));
    for (const Sphere& s : cut) {
        h.Value(s.centre.x), h.Value(s.centre.y), h.Value(s.centre.z), h.Value(s.radius);
    }
    return h.Hex();
}

fs::path CalibrationCachePath(const fs::path& dir, const std::string& treeKey,
                              const std::string& factorKey) {
    return dir / ("spheres-" + treeKey + "-" + factorKey + ".factor");
}

// Text layout, four lines of "name value" with '\n' after each (docs/visibility.md):
//   sphocc-radius-factor <version>
//   key <32 hex digits>
//   bits <16 hex digits: the factor's IEEE 754 double bit for bit>
//   factor <the same double as a C hex float (%a), for people; must equal bits>
std::string FormatCalibrationCache(double factor, const std::string& key) {
    char bits[17], hex[64];
    std::snprintf(bits, sizeof bits, "%016llx",
                  (unsigned long long)std::bit_cast<uint64_t>(factor));
    std::snprintf(hex, sizeof hex, "%a", factor);
    return std::string(kCalibrationCacheFormat) + " " + std::to_string(kCalibrationCacheVersion) +
           "\nkey " + key + "\nbits " + bits + "\nfactor " + hex + "\n";
}

Result<double> ParseCalibrationCache(const std::string& text, const std::string& key,
                                     const std::string& where) {
    SPHOCC_TRY(std::vector<std::string_view> lines,
               EntryLines(text, where, kCalibrationCacheFormat, kCalibrationCacheVersion,
                          "radius factor", key, 4));
    if (lines.size() > 4) return MakeError(where, "line 5: unexpected content after the factor");
    // The bits: exactly 16 lowercase hex digits.
    const std::string_view b = lines[2];
    uint64_t bits = 0;
    if (b.substr(0, 5) != "bits " || !ParseHexBits(b.substr(5), 16, bits)) {
        return MakeError(where, "line 3: expected 'bits' and 16 hex digits");
    }
    const double factor = std::bit_cast<double>(bits);
    // The hex float, read back whole; it must be the same double.
    const std::string f(lines[3]);
    if (f.compare(0, 7, "factor ") != 0 || f.size() == 7) {
        return MakeError(where, "line 4: expected 'factor' and a hex float");
    }
    char* end = nullptr;
    const double shown = std::strtod(f.c_str() + 7, &end);
    if (end != f.c_str() + f.size() ||
        std::bit_cast<uint64_t>(shown) != std::bit_cast<uint64_t>(factor)) {
        return MakeError(where, "line 4: the factor does not match its bits");
    }
    if (!std::isfinite(factor) || !(factor > 0)) {
        return MakeError(where, "line 3: the factor is not finite and positive");
    }
    // Anything else off the canonical form (another spelling of the same numbers).
    if (text != FormatCalibrationCache(factor, key)) {
        return MakeError(where, "not in the form this version writes");
    }
    return factor;
}

Status CalibrateCut(const TriangleMesh& mesh, const SphereGenParams& params,
                    std::vector<Sphere>& spheres, const fs::path& dir, const std::string& treeKey,
                    CalibrationSource* source) {
    if (source) *source = CalibrationSource::None;
    if (!params.calibrate || spheres.empty()) return {};
    // The cache entry, keyed by the cut before scaling.
    fs::path file;
    std::string key;
    if (!dir.empty()) {
        const std::string tree = treeKey.empty() ? SphereCacheKey(mesh, params) : treeKey;
        key = CalibrationCacheKey(tree, params, spheres);
        file = CalibrationCachePath(dir, tree, key);
        std::error_code ec;
        if (fs::exists(file, ec)) {
            Result<std::string> text = ReadFile(file, 4096);
            Result<double> factor = text ? ParseCalibrationCache(*text, key, file.string())
                                         : Result<double>(text.error());
            if (factor) {
                if (Status plausible =
                        CheckRadiusFactorPlausible(*factor, mesh, params, spheres, file.string());
                    !plausible) {
                    factor = plausible.error();
                }
            }
            if (factor) {
                TouchCacheEntry(file);
                ScaleRadii(spheres, *factor);
                if (source) *source = CalibrationSource::Cached;
                LogVerbose("radius factor cache hit: %s", file.string().c_str());
                return {};
            }
            LogWarning("ignoring a bad radius factor cache entry (%s); recomputing",
                       factor.error().Message().c_str());
        }
    }
    // The same lines GenerateSpheres builds, so the factor is GeneratedSpheres::Spheres' one.
    SPHOCC_TRY(GssaMeter meter,
               GssaMeter::Build(mesh, params.calibrationLines, HashCombine(params.seed, 0xca1ull)));
    const double factor = RadiusFactor(meter.Lines(), spheres, meter.MeshProbability());
    ScaleRadii(spheres, factor);
    if (source) *source = CalibrationSource::Computed;
    if (!file.empty())
        StoreCacheEntry(file, FormatCalibrationCache(factor, key), "the radius factor");
    return {};
}

std::string CutCacheKey(const std::string& treeKey, size_t count, const SphereGenParams& params) {
    Hasher h;
    h.String(kCutCacheFormat);
    h.Value(kCutCacheVersion);
    h.Value(kCalibrationCacheVersion);
    h.String(treeKey);  // the mesh and every tree parameter
    h.Value(uint64_t(count));
    h.Value(uint8_t(params.calibrate ? 1 : 0));
    h.Value(uint64_t(params.calibrationLines));
    h.Value(params.seed);
    return h.Hex();
}

fs::path CutCachePath(const fs::path& dir, const std::string& treeKey, const std::string& cutKey) {
    return dir / ("spheres-" + treeKey + "-" + cutKey + ".cut");
}

// Text layout, '\n' after each line (docs/visibility.md):
//   sphocc-sphere-cut <version>
//   key <32 hex digits>
//   spheres <k> of <available>
//   jaccard <cut> <best>: each double's IEEE 754 bits as 16 lowercase hex digits
//   then k lines "<x> <y> <z> <r>": each float's IEEE 754 bits as 8 lowercase hex digits.
std::string FormatCutCache(const CachedCut& cut, const std::string& key) {
    std::string out = std::string(kCutCacheFormat) + " " + std::to_string(kCutCacheVersion) +
                      "\nkey " + key + "\nspheres " + std::to_string(cut.spheres.size()) + " of " +
                      std::to_string(cut.available) + "\n";
    char line[64];
    std::snprintf(line, sizeof line, "jaccard %016llx %016llx\n",
                  static_cast<unsigned long long>(std::bit_cast<uint64_t>(cut.jaccard)),
                  static_cast<unsigned long long>(std::bit_cast<uint64_t>(cut.bestJaccard)));
    out += line;
    for (const Sphere& s : cut.spheres) {
        std::snprintf(line, sizeof line, "%08x %08x %08x %08x\n",
                      std::bit_cast<uint32_t>(s.centre.x), std::bit_cast<uint32_t>(s.centre.y),
                      std::bit_cast<uint32_t>(s.centre.z), std::bit_cast<uint32_t>(s.radius));
        out += line;
    }
    return out;
}

Result<CachedCut> ParseCutCache(const std::string& text, const std::string& key,
                                const std::string& where) {
    SPHOCC_TRY(std::vector<std::string_view> lines,
               EntryLines(text, where, kCutCacheFormat, kCutCacheVersion, "sphere cut", key, 4));
    unsigned long long k = 0, available = 0;
    char tail = 0;
    const std::string counts(lines[2]);
    if (std::sscanf(counts.c_str(), "spheres %llu of %llu%c", &k, &available, &tail) != 2) {
        return MakeError(where, "line 3: expected 'spheres K of N'");
    }
    constexpr size_t kHead = 4;  // lines before the spheres
    if (k != lines.size() - kHead) {
        return MakeError(where, "holds " + std::to_string(lines.size() - kHead) +
                                    " sphere lines, line 3 says " + std::to_string(k));
    }
    CachedCut cut;
    cut.available = size_t(available);
    const std::string_view q = lines[3];
    uint64_t jBits = 0, bBits = 0;
    if (q.size() != 41 || q.substr(0, 8) != "jaccard " ||
        !ParseHexBits(q.substr(8, 16), 16, jBits) || q[24] != ' ' ||
        !ParseHexBits(q.substr(25, 16), 16, bBits)) {
        return MakeError(where, "line 4: expected 'jaccard' and two numbers of 16 hex digits");
    }
    cut.jaccard = std::bit_cast<double>(jBits);
    cut.bestJaccard = std::bit_cast<double>(bBits);
    if (!(cut.jaccard >= 0 && cut.jaccard <= 1 && cut.bestJaccard >= 0 && cut.bestJaccard <= 1)) {
        return MakeError(where, "line 4: a line Jaccard outside [0, 1]");
    }
    cut.spheres.reserve(size_t(k));
    for (size_t i = kHead; i < lines.size(); ++i) {
        const std::string_view l = lines[i];
        uint64_t b[4];
        bool ok = l.size() == 35;
        for (int j = 0; ok && j < 4; ++j) {
            ok = ParseHexBits(l.substr(size_t(9 * j), 8), 8, b[j]) &&
                 (j == 3 || l[size_t(9 * j + 8)] == ' ');
        }
        if (!ok) {
            return MakeError(
                where, "line " + std::to_string(i + 1) + ": expected 4 numbers of 8 hex digits");
        }
        auto f = [&b](int j) { return std::bit_cast<float>(uint32_t(b[j])); };
        cut.spheres.push_back({Vec3f(f(0), f(1), f(2)), f(3)});
    }
    if (text != FormatCutCache(cut, key)) {
        return MakeError(where, "not in the form this version writes");
    }
    return cut;
}

Status CheckCutPlausible(const CachedCut& cut, size_t count, const TriangleMesh& mesh,
                         const std::string& where) {
    const size_t want = std::min(count, cut.available);
    if (cut.spheres.empty() || cut.spheres.size() != want) {
        return MakeError(where, std::to_string(cut.spheres.size()) + " spheres for a cut of " +
                                    std::to_string(count) + " from " +
                                    std::to_string(cut.available));
    }
    const Bounds3f box = mesh.Bounds();
    const float diag = Length(box.Diagonal());
    if (box.Empty() || !std::isfinite(diag)) {
        return MakeError(where, "the mesh has no finite bounding box");
    }
    const Vec3f glo = box.lower - Vec3f(diag), ghi = box.upper + Vec3f(diag);
    for (size_t i = 0; i < cut.spheres.size(); ++i) {
        const Sphere& s = cut.spheres[i];
        const Vec3f c = s.centre;
        const bool inside = c.x >= glo.x && c.y >= glo.y && c.z >= glo.z && c.x <= ghi.x &&
                            c.y <= ghi.y && c.z <= ghi.z;
        if (!inside || !(s.radius > 0) || !(s.radius <= 10 * diag)) {
            return MakeError(where, "sphere " + std::to_string(i) +
                                        " does not fit the mesh (centre outside its box grown "
                                        "by its diagonal, or a radius outside (0, 10 diagonals])");
        }
    }
    return {};
}

std::optional<CachedCut> ReadCutCache(const fs::path& dir, const std::string& treeKey, size_t count,
                                      const SphereGenParams& params, const TriangleMesh& mesh) {
    if (dir.empty()) return std::nullopt;
    const std::string key = CutCacheKey(treeKey, count, params);
    const fs::path file = CutCachePath(dir, treeKey, key);
    std::error_code ec;
    if (!fs::exists(file, ec) && !fs::is_symlink(file, ec)) return std::nullopt;
    Result<std::string> text = ReadFile(file, size_t(1) << 26);
    Result<CachedCut> cut =
        text ? ParseCutCache(*text, key, file.string()) : Result<CachedCut>(text.error());
    if (cut) {
        if (Status plausible = CheckCutPlausible(*cut, count, mesh, file.string()); !plausible) {
            cut = plausible.error();
        }
    }
    if (!cut) {
        LogWarning("ignoring a bad sphere cut cache entry (%s); cutting again",
                   cut.error().Message().c_str());
        return std::nullopt;
    }
    TouchCacheEntry(file);
    LogVerbose("sphere cut cache hit: %s", file.string().c_str());
    return std::move(*cut);
}

void StoreCutCache(const fs::path& dir, const std::string& treeKey, size_t count,
                   const SphereGenParams& params, const CachedCut& cut) {
    if (dir.empty() || cut.spheres.empty()) return;
    const std::string key = CutCacheKey(treeKey, count, params);
    StoreCacheEntry(CutCachePath(dir, treeKey, key), FormatCutCache(cut, key), "the sphere cut");
}

Result<MergeTree> GenerateSphereTree(const TriangleMesh& mesh, const SphereGenParams& params) {
    SphereGenParams treeOnly = params;
    treeOnly.calibrate = false;  // the calibration is per cut (CalibrateCut), not in the tree
    SPHOCC_TRY(GeneratedSpheres gen, GenerateSpheres(mesh, treeOnly));
    return std::move(gen.tree);
}

}  // namespace sphocc
