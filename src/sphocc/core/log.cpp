// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The logger behind log.h.
#include <atomic>
#include <cstdio>
#include <mutex>
#include <string>
#include <utility>

#include <sphocc/core/log.h>

namespace sphocc {
namespace {
std::atomic<int> gLevel{static_cast<int>(LogLevel::Warning)};
std::atomic<int> gWarnings{0};
std::mutex gMutex;
LogSink gSink;  // guarded by gMutex

void Emit(LogLevel level, const char* prefix, const char* fmt, va_list args) {
    char buf[2048];
    std::vsnprintf(buf, sizeof(buf), fmt, args);
    std::lock_guard<std::mutex> lock(gMutex);
    if (gSink) {
        gSink(level, (std::string(prefix) + buf).c_str());
        return;
    }
    std::fprintf(stderr, "%s%s\n", prefix, buf);
}
}  // namespace

void SetLogLevel(LogLevel level) { gLevel = static_cast<int>(level); }
LogLevel GetLogLevel() { return static_cast<LogLevel>(gLevel.load()); }
void SetLogSink(LogSink sink) {
    std::lock_guard<std::mutex> lock(gMutex);
    gSink = std::move(sink);
}
int WarningCount() { return gWarnings.load(); }

void LogWarning(const char* fmt, ...) {
    ++gWarnings;
    if (gLevel < static_cast<int>(LogLevel::Warning)) return;
    va_list args;
    va_start(args, fmt);
    Emit(LogLevel::Warning, "sphocc: warning: ", fmt, args);
    va_end(args);
}

void LogInfo(const char* fmt, ...) {
    if (gLevel < static_cast<int>(LogLevel::Info)) return;
    va_list args;
    va_start(args, fmt);
    Emit(LogLevel::Info, "", fmt, args);
    va_end(args);
}

void LogVerbose(const char* fmt, ...) {
    if (gLevel < static_cast<int>(LogLevel::Verbose)) return;
    va_list args;
    va_start(args, fmt);
    Emit(LogLevel::Verbose, "", fmt, args);
    va_end(args);
}

}  // namespace sphocc
