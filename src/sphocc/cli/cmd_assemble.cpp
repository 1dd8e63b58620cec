// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// `sphocc assemble TILES... -o OUT.exr|OUT.png`: joins the EXR tiles of one render (sphocc render
// --pixel-bounds or --tile) into the whole image, after checking that they come from the same
// render, do not overlap and leave no pixel out; merges their stats files (docs/distributed.md).
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <sphocc/cli/command.h>
#include <sphocc/cli/render_tiles.h>
#include <sphocc/core/file.h>
#include <sphocc/core/log.h>
#include <sphocc/image/image_io.h>

namespace sphocc::cli {

namespace {

struct AssembleArgs {
    std::vector<std::string> tiles, tileStats;
    std::string output, stats;
    float exposure = 0;
};

struct Tile {
    std::string file;
    ExrLayout layout;
    Image image;
};

std::string Range(const PixelBounds& b) {
    return "[" + std::to_string(b.x0) + "," + std::to_string(b.x1) + ") x [" +
           std::to_string(b.y0) + "," + std::to_string(b.y1) + ")";
}

std::string Size(const PixelBounds& b) {
    return std::to_string(b.Width()) + " x " + std::to_string(b.Height());
}

// Reads a tile and checks that it is one: the identity attributes, a display window at (0,0).
Result<Tile> ReadTile(const std::string& file) {
    Tile t;
    t.file = file;
    SPHOCC_TRY(t.image, ReadExr(file, &t.layout));
    for (const char* key : kIdentityAttrs) {
        if (!t.layout.attributes.count(key)) {
            return MakeError(file, std::string("not a sphocc tile (no '") + key +
                                       "' attribute; render it with --pixel-bounds or --tile)");
        }
    }
    if (t.layout.display.x0 != 0 || t.layout.display.y0 != 0) {
        return MakeError(file, "the display window must start at pixel (0,0)");
    }
    return t;
}

// Checks that `t` belongs to the render of `first`: the same identity and image size.
Status CheckSameRender(const Tile& t, const Tile& first) {
    for (const char* key : kIdentityAttrs) {
        const std::string &mine = t.layout.attributes.at(key),
                          &theirs = first.layout.attributes.at(key);
        if (mine != theirs) {
            return MakeError(t.file, std::string("not from the same render as ") + first.file +
                                         ": " + key + " is '" + mine + "' here, '" + theirs +
                                         "' there");
        }
    }
    if (!(t.layout.display == first.layout.display)) {
        return MakeError(t.file, "the image is " + Size(t.layout.display) + " here, " +
                                     Size(first.layout.display) + " in " + first.file);
    }
    return {};
}

// Checks that the tiles cover the image once: no two overlap, no pixel is left out.
Status CheckCoverage(const std::vector<Tile>& tiles) {
    const PixelBounds full = tiles[0].layout.display;
    long long covered = 0;
    for (size_t i = 0; i < tiles.size(); ++i) {
        const PixelBounds& a = tiles[i].layout.data;
        for (size_t j = 0; j < i; ++j) {
            const PixelBounds& b = tiles[j].layout.data;
            if (tiles[i].file == tiles[j].file) return MakeError(tiles[i].file, "listed twice");
            if (a.Overlaps(b)) {
                return MakeError(tiles[i].file, "pixels " + Range(a) + " overlap " + tiles[j].file +
                                                    "'s " + Range(b));
            }
        }
        covered += (long long)a.Width() * a.Height();
    }
    const long long total = (long long)full.Width() * full.Height();
    if (covered == total) return {};
    // A hole: name its first pixel in row order.
    std::vector<uint8_t> mask(size_t(total), 0);
    for (const Tile& t : tiles) {
        const PixelBounds& b = t.layout.data;
        for (int y = b.y0; y < b.y1; ++y) {
            std::fill_n(mask.begin() + (size_t(y) * full.x1 + b.x0), b.Width(), uint8_t(1));
        }
    }
    const size_t hole = size_t(std::find(mask.begin(), mask.end(), 0) - mask.begin());
    return MakeError("assemble", "tiles are missing: " + std::to_string(total - covered) +
                                     " of the " + Size(full) + " pixels are in no tile, the " +
                                     "first at (" + std::to_string(hole % full.x1) + ", " +
                                     std::to_string(hole / full.x1) + ")");
}

bool Summed(const std::string& key) {
    auto ends = [&](const char* s) {
        const std::string suffix(s);
        return key.size() >= suffix.size() &&
               key.compare(key.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    return key.rfind("time_", 0) == 0 || ends("_queries") || ends("_rays") || ends("_hits") ||
           ends("_misses") || key == "threads";
}

// Adds `add` into `sum` (both stats objects): counts and times summed, the rest required equal.
Status MergeInto(nlohmann::json& sum, const nlohmann::json& add, const std::string& file,
                 const std::string& path) {
    for (auto it = add.begin(); it != add.end(); ++it) {
        const std::string& key = it.key();
        const std::string where = path.empty() ? key : path + "." + key;
        if (key == "output" || key == "pixel_bounds" || key == "blocked_fraction" ||
            key == "visibility_share" || key == "visibility_queries_per_s") {
            continue;
        }
        if (!sum.contains(key)) return MakeError(file, where + ": not in the other stats files");
        nlohmann::json& s = sum[key];
        if (it->is_object() && s.is_object() && key == "visibility") {
            SPHOCC_TRY_STATUS(MergeInto(s, *it, file, where));
        } else if (Summed(key) && it->is_number() && s.is_number()) {
            s = s.get<double>() + it->get<double>();
            if (it->is_number_integer() && s.get<double>() == double(uint64_t(s.get<double>()))) {
                s = uint64_t(s.get<double>());
            }
        } else if (*it != s) {
            return MakeError(file, where + ": " + it->dump() + " differs from " + s.dump() +
                                       " in the first stats file: not the same render");
        }
    }
    return {};
}

Result<nlohmann::json> MergeStats(const std::vector<std::string>& files) {
    nlohmann::json sum;
    for (size_t i = 0; i < files.size(); ++i) {
        SPHOCC_TRY(std::string text, ReadFile(files[i], size_t(1) << 24));
        nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
        if (!j.is_object() || j.value("format", "") != "sphocc-render-stats") {
            return MakeError(files[i], "not a sphocc render stats file");
        }
        if (!j.contains("pixel_bounds")) {
            return MakeError(files[i], "not the stats of a tile (no pixel_bounds)");
        }
        if (i == 0) {
            sum = j;
            sum.erase("output");
            sum.erase("pixel_bounds");
        } else {
            SPHOCC_TRY_STATUS(MergeInto(sum, j, files[i], ""));
        }
    }
    auto ratio = [](const nlohmann::json& a, const nlohmann::json& b) {
        return b.get<double>() > 0 ? a.get<double>() / b.get<double>() : 0.0;
    };
    sum["tiles"] = files.size();
    sum["blocked_fraction"] = ratio(sum["blocked_queries"], sum["visibility_queries"]);
    sum["visibility_share"] = ratio(sum["time_visibility_s"], sum["time_shading_thread_s"]);
    sum["visibility_queries_per_s"] = ratio(sum["visibility_queries"], sum["time_visibility_s"]);
    return sum;
}

int RunAssemble(const AssembleArgs& a) {
    auto format = FormatFromExtension(a.output);
    if (!format) return UsageError("-o " + a.output + ": " + format.error().what);
    if (!a.stats.empty() && a.tileStats.empty()) {
        return UsageError("--stats " + a.stats + ": needs the tiles' stats files (--tile-stats)");
    }
    if (Status st = CheckWritable(a.output); !st) return Fail(st.error());
    if (!a.stats.empty()) {
        if (Status st = CheckWritable(a.stats); !st) return Fail(st.error());
    }
    std::vector<RolePath> inputs;
    for (const std::string& t : a.tiles) inputs.push_back({"tile", t});
    for (const std::string& t : a.tileStats) inputs.push_back({"--tile-stats", t});
    if (Status st = CheckDistinctPaths(inputs, {{"-o", a.output}, {"--stats", a.stats}}); !st) {
        return Fail(st.error());
    }

    // Every check before anything is written.
    std::vector<Tile> tiles;
    for (const std::string& file : a.tiles) {
        auto t = ReadTile(file);
        if (!t) return Fail(t.error());
        if (!tiles.empty()) {
            if (Status st = CheckSameRender(*t, tiles[0]); !st) return Fail(st.error());
        }
        tiles.push_back(std::move(t).value());
    }
    if (Status st = CheckCoverage(tiles); !st) return Fail(st.error());
    nlohmann::json stats;
    if (!a.tileStats.empty()) {
        auto merged = MergeStats(a.tileStats);
        if (!merged) return Fail(merged.error());
        stats = std::move(merged).value();
        stats["output"] = a.output;
    }

    const PixelBounds full = tiles[0].layout.display;
    Image image(full.Width(), full.Height());
    for (const Tile& t : tiles) {
        const PixelBounds& b = t.layout.data;
        for (int y = b.y0; y < b.y1; ++y) {
            for (int x = b.x0; x < b.x1; ++x) image.Set(x, y, t.image.At(x - b.x0, y - b.y0));
        }
    }
    // The image and the stats are renamed into place together, once both are written.
    StagedOutputs staged;
    if (Status st = staged.Add([&] { return WriteImage(a.output, image, a.exposure); }); !st) {
        return Fail(st.error());
    }
    if (!a.stats.empty()) {
        if (Status st = staged.Add(a.stats, stats.dump(2) + "\n"); !st) return Fail(st.error());
    }
    if (Status st = staged.Commit(); !st) return Fail(st.error());
    LogInfo("sphocc: wrote %s (%dx%d from %zu tiles)", a.output.c_str(), image.width, image.height,
            tiles.size());
    return kExitOk;
}

const CommandRegistrar kRegisterAssemble(
    15, "assemble", "Join the EXR tiles of one render into the whole image (docs/distributed.md)",
    [](CLI::App& sub) -> std::function<int()> {
        auto a = std::make_shared<AssembleArgs>();
        sub.add_option("tiles", a->tiles,
                       "EXR tiles written by 'sphocc render --pixel-bounds' or "
                       "'--tile', together covering the image once")
            ->required();
        sub.add_option("-o,--output", a->output, "Output image: .exr (linear float) or .png (sRGB)")
            ->required();
        sub.add_option("--exposure", a->exposure, "PNG exposure in stops (pixels x 2^E)")
            ->check(CLI::Range(-64.0f, 64.0f));
        sub.add_option("--tile-stats", a->tileStats,
                       "The tiles' --stats files, comma-separated, to merge into --stats")
            ->delimiter(',');
        sub.add_option("--stats", a->stats,
                       "Write the merged stats JSON here: counts and times summed");
        return [a] { return RunAssemble(*a); };
    });

}  // namespace

}  // namespace sphocc::cli
