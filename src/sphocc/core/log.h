// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The library's only way to print: a process-wide logger with a level, writing to stderr.
#pragma once

#include <cstdarg>
#include <string>

namespace sphocc {

enum class LogLevel { Quiet = 0, Warning = 1, Info = 2, Verbose = 3 };

void SetLogLevel(LogLevel level);
LogLevel GetLogLevel();

// printf-style; a newline is appended. Warnings are prefixed "sphocc: warning: ".
void LogWarning(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
void LogInfo(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
void LogVerbose(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

// Number of warnings logged so far (tests use it to check that a warning was given).
int WarningCount();

}  // namespace sphocc
