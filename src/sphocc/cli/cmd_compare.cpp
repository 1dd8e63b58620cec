// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// `sphocc compare A B`: RMSE, relMSE and SSIM of image A against reference B, and the paper's
// figure 11 style inverted difference image.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include <sphocc/cli/command.h>
#include <sphocc/core/file.h>
#include <sphocc/image/image_io.h>
#include <sphocc/image/metrics.h>

namespace sphocc::cli {

namespace {

struct CompareArgs {
    std::string a, b, diff;
    bool json = false;
    float scale = 4.0f;
};

int RunCompare(const CompareArgs& args) {
    if (!args.diff.empty()) {
        auto format = FormatFromExtension(args.diff);
        if (!format || *format != ImageFormat::Png) {
            return UsageError("--diff " + args.diff + ": the difference image must be a .png");
        }
    }
    if (Status st =
            CheckDistinctPaths({{"image A", args.a}, {"image B", args.b}}, {{"--diff", args.diff}});
        !st) {
        return Fail(st.error());
    }
    auto a = ReadImage(args.a);
    if (!a) return Fail(a.error());
    auto b = ReadImage(args.b);
    if (!b) return Fail(b.error());
    auto m = CompareImages(*a, *b, args.a, args.b);
    if (!m) return Fail(m.error());
    if (!args.diff.empty()) {
        PngWriteOptions png;
        png.encodeSrgb = false;
        if (Status st = WritePng(args.diff, DifferenceImage(*a, *b, args.scale), png); !st) {
            return Fail(st.error());
        }
    }
    if (args.json) {
        nlohmann::json j;
        j["format"] = "sphocc-compare";
        j["version"] = 1;
        j["a"] = args.a;
        j["b"] = args.b;
        j["width"] = a->width;
        j["height"] = a->height;
        j["rmse"] = m->rmse;
        j["relmse"] = m->relMse;
        j["relmse_epsilon"] = kRelMseEpsilon;
        j["ssim"] = m->ssim;
        j["max_abs"] = m->maxAbs;
        j["mean_a"] = m->meanA;
        j["mean_b"] = m->meanB;
        if (!args.diff.empty()) j["diff"] = args.diff;
        std::printf("%s\n", j.dump(2).c_str());
    } else {
        std::printf("%s vs %s (%dx%d)\n", args.a.c_str(), args.b.c_str(), a->width, a->height);
        std::printf("RMSE    %.6g\n", m->rmse);
        std::printf("relMSE  %.6g\n", m->relMse);
        std::printf("SSIM    %.6f\n", m->ssim);
        std::printf("max|A-B| %.6g   mean A %.6g   mean B %.6g\n", m->maxAbs, m->meanA, m->meanB);
        if (!args.diff.empty()) std::printf("difference image: %s\n", args.diff.c_str());
    }
    return kExitOk;
}

const CommandRegistrar kRegisterCompare(
    20, "compare", "Compare image A against reference B: RMSE, relMSE, SSIM, difference image",
    [](CLI::App& sub) -> std::function<int()> {
        auto a = std::make_shared<CompareArgs>();
        sub.add_option("A", a->a, "Test image (EXR or PNG)")->required();
        sub.add_option("B", a->b, "Reference image (EXR or PNG), same size")->required();
        sub.add_option("--diff", a->diff,
                       "Write the inverted difference image (white = equal) to this PNG");
        sub.add_option("--diff-scale", a->scale,
                       "Difference image gain: grey = 1 - min(1, scale x |sRGB(A) - sRGB(B)|)")
            ->check(CLI::Range(0.0f, 1e6f))
            ->capture_default_str();
        sub.add_flag("--json", a->json, "Print the metrics as JSON");
        return [a] { return RunCompare(*a); };
    });

}  // namespace

}  // namespace sphocc::cli
