// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// How a subcommand plugs into the `sphocc` tool: each cmd_<name>.cpp registers itself with a
// static CommandRegistrar; main.cpp parses and runs the chosen one.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include <sphocc/core/error.h>

namespace sphocc::cli {

// Exit statuses: 0 success, 1 bad input or failure, 2 bad command-line usage.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// Options every subcommand shares (filled by main.cpp before the command runs).
struct GlobalOptions {
    bool quiet = false;
    bool verbose = false;
};
const GlobalOptions& Globals();

// A command adds its options to `sub` and returns the function that runs it after parsing.
using CommandSetup = std::function<std::function<int()>(CLI::App& sub)>;

struct CommandRegistrar {
    // `order` sorts the commands in --help.
    CommandRegistrar(int order, std::string name, std::string description, CommandSetup setup);
};

// Prints "sphocc: error: <message>" on one line and returns kExitFailure.
int Fail(const Error& error);
// Prints "sphocc: error: <message>" and returns kExitUsage.
int UsageError(const std::string& message);

}  // namespace sphocc::cli
