// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The log sink: messages reach a set sink with their level and text, the level filter applies
// before it, and an empty sink restores stderr.
#include <gtest/gtest.h>
#include <string>
#include <utility>
#include <vector>

#include <sphocc/core/log.h>

namespace sphocc {
namespace {

TEST(LogSink, ReceivesFilteredMessagesWithLevelAndPrefix) {
    std::vector<std::pair<LogLevel, std::string>> got;
    SetLogSink([&](LogLevel level, const char* message) { got.emplace_back(level, message); });
    const int before = WarningCount();
    SetLogLevel(LogLevel::Info);
    LogWarning("odd %d", 7);
    LogInfo("note %s", "x");
    LogVerbose("hidden");  // above the level: not passed on
    SetLogLevel(LogLevel::Warning);
    SetLogSink(nullptr);
    ASSERT_EQ(got.size(), 2u);
    EXPECT_EQ(got[0].first, LogLevel::Warning);
    EXPECT_EQ(got[0].second, "sphocc: warning: odd 7");
    EXPECT_EQ(got[1].first, LogLevel::Info);
    EXPECT_EQ(got[1].second, "note x");
    EXPECT_EQ(WarningCount(), before + 1);
}

TEST(LogSink, EmptySinkWritesToStderr) {
    SetLogSink(nullptr);
    testing::internal::CaptureStderr();
    LogWarning("to stderr");
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "sphocc: warning: to stderr\n");
}

}  // namespace
}  // namespace sphocc
