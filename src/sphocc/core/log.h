// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The library's only way to print: a process-wide logger with a level, writing to stderr or to a
// sink the embedding program sets.
#pragma once

#include <cstdarg>
#include <functional>
#include <string>

namespace sphocc {

enum class LogLevel { Quiet = 0, Warning = 1, Info = 2, Verbose = 3 };

void SetLogLevel(LogLevel level);
LogLevel GetLogLevel();

// printf-style; a newline is appended. Warnings are prefixed "sphocc: warning: ".
void LogWarning(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
void LogInfo(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
void LogVerbose(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

// Where messages go: the sink gets each message's level and its text (warnings with their
// "sphocc: warning: " prefix, no newline), under a lock, one call at a time. An empty sink (the
// default) writes the text and a newline to stderr. The level filter applies before the sink.
using LogSink = std::function<void(LogLevel level, const char* message)>;
void SetLogSink(LogSink sink);

// Number of warnings logged so far (tests use it to check that a warning was given).
int WarningCount();

}  // namespace sphocc
