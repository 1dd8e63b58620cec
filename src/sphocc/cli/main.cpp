// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The `sphocc` tool: parses the command line, runs one subcommand, maps errors to exit codes.
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <sphocc/cli/command.h>
#include <sphocc/core/file.h>
#include <sphocc/core/log.h>
#include <sphocc/simd/isa.h>

namespace sphocc::cli {
namespace {

struct Registered {
    int order;
    std::string name, description;
    CommandSetup setup;
};

std::vector<Registered>& Registry() {
    static std::vector<Registered> registry;
    return registry;
}

GlobalOptions gGlobals;

// CLI11 reads integers with strtoll/strtoull in base 0: it takes "0x10" and "010" (octal 8), and
// for an unsigned option "-1" becomes 2^64 - 1 and a number beyond 64 bits its maximum. Integer
// options take decimal digits only (and a leading '-' where signed, for the range checks to
// refuse); the value goes on without leading zeros, so that CLI11 reads the same number.
std::string CheckDecimal(std::string& value, bool isSigned) {
    std::string_view digits = value;
    const bool negative = isSigned && !digits.empty() && digits[0] == '-';
    if (negative) digits.remove_prefix(1);
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string_view::npos) {
        return std::string("expected a ") + (isSigned ? "" : "non-negative ") +
               "decimal integer, got '" + Excerpt(value) + "'";
    }
    while (digits.size() > 1 && digits[0] == '0') digits.remove_prefix(1);
    std::string canonical = (negative && digits != "0" ? "-" : "") + std::string(digits);
    bool fits = false;
    if (isSigned) {
        long long v = 0;
        auto [end, ec] = std::from_chars(canonical.data(), canonical.data() + canonical.size(), v);
        fits = ec == std::errc();
    } else {
        unsigned long long v = 0;
        auto [end, ec] = std::from_chars(canonical.data(), canonical.data() + canonical.size(), v);
        fits = ec == std::errc();
    }
    if (!fits) return "value " + Excerpt(value) + " is out of range (beyond 64 bits)";
    value = canonical;
    return {};
}

// Adds CheckDecimal, first, to every integer option of `app` (CLI11 names their types INT, UINT).
void RequireDecimalIntegers(CLI::App& app) {
    for (CLI::Option* opt : app.get_options()) {
        const std::string type = opt->get_type_name();
        const bool isSigned = type == "INT" || type.rfind("INT:", 0) == 0;
        if (!isSigned && type != "UINT" && type.rfind("UINT:", 0) != 0) continue;
        opt->transform(CLI::Validator(
            [isSigned](std::string& value) { return CheckDecimal(value, isSigned); }, ""));
    }
}

}  // namespace

const GlobalOptions& Globals() { return gGlobals; }

CommandRegistrar::CommandRegistrar(int order, std::string name, std::string description,
                                   CommandSetup setup) {
    Registry().push_back({order, std::move(name), std::move(description), std::move(setup)});
}

int Fail(const Error& error) {
    std::fprintf(stderr, "sphocc: error: %s\n", error.Message().c_str());
    return kExitFailure;
}

int UsageError(const std::string& message) {
    std::fprintf(stderr, "sphocc: error: %s\n", message.c_str());
    return kExitUsage;
}

}  // namespace sphocc::cli

int main(int argc, char** argv) {
    using namespace sphocc;
    using namespace sphocc::cli;
    InstallInterruptCleanup();
    if (const std::string isaError = IsaSettingError(); !isaError.empty()) {
        return UsageError(isaError);
    }

    CLI::App app{
        "sphocc: diffuse global illumination with spherical occluders "
        "(Szecsi & Szirmay-Kalos, WSCG 2004).\n"
        "Renders with exact Embree shadow rays or with sphere-set visibility, generates sphere "
        "sets from meshes, and measures their quality.",
        "sphocc"};
    app.require_subcommand(1);
    // The version line names the SIMD kernels this process runs (SPHOCC_ISA, docs/api.md).
    app.set_version_flag("--version",
                         std::string("sphocc 0.1.0 (kernels: ") + IsaName(ActiveIsa()) + ")");
    app.add_flag("-q,--quiet", gGlobals.quiet, "No progress bar, warnings or informational output");
    app.add_flag("-v,--verbose", gGlobals.verbose, "More informational output");
    app.footer(
        "Run 'sphocc COMMAND --help' for a command's options. Docs: docs/ in the source tree.");

    auto& registry = Registry();
    std::sort(registry.begin(), registry.end(),
              [](const Registered& a, const Registered& b) { return a.order < b.order; });
    std::vector<std::pair<CLI::App*, std::function<int()>>> commands;
    for (auto& r : registry) {
        CLI::App* sub = app.add_subcommand(r.name, r.description);
        sub->fallthrough();
        commands.emplace_back(sub, r.setup(*sub));
        RequireDecimalIntegers(*sub);
    }

    // CLI11 reports an unknown command as "A subcommand is required"; name it instead.
    for (int i = 1; i < argc; ++i) {
        std::string arg = argv[i];
        if (!arg.empty() && arg[0] == '-') continue;
        bool known = std::any_of(registry.begin(), registry.end(),
                                 [&](const Registered& r) { return r.name == arg; });
        if (!known) return UsageError("unknown command '" + arg + "' (see 'sphocc --help')");
        break;
    }

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::string what = e.what();
        std::replace(what.begin(), what.end(), '\n', ' ');
        std::fprintf(stderr, "sphocc: error: %s (see 'sphocc --help')\n", what.c_str());
        return kExitUsage;
    }
    SetLogLevel(gGlobals.quiet ? LogLevel::Quiet
                               : (gGlobals.verbose ? LogLevel::Verbose : LogLevel::Info));

    for (auto& [sub, run] : commands) {
        if (sub->parsed()) {
            try {
                return run();
            } catch (const std::bad_alloc&) {
                std::fprintf(stderr, "sphocc: error: out of memory\n");
                return kExitFailure;
            } catch (const std::exception& e) {
                std::fprintf(stderr, "sphocc: error: %s\n", e.what());
                return kExitFailure;
            }
        }
    }
    return kExitUsage;
}
