// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
#include <functional>
#include <gtest/gtest.h>
#include <string>

#include <sphocc/core/error.h>
#include <sphocc/core/json_strict.h>

namespace sphocc {
namespace {

// The error a document gets from the watcher ("" when it parses).
std::string WatchError(const std::string& text, int maxDepth = 32) {
    try {
        JsonParseWatcher watcher(maxDepth);
        nlohmann::json parsed = nlohmann::json::parse(text, std::ref(watcher));
        (void)parsed;
    } catch (const JsonFieldError& e) {
        return e.path + ": " + e.what;
    }
    return "";
}

TEST(JsonParseWatcher, RefusesDuplicateKeysAtAnyLevel) {
    EXPECT_EQ(WatchError(R"({"a": 1, "b": 2})"), "");
    EXPECT_EQ(WatchError(R"({"a": 1, "a": 2})"), "a: duplicate key");
    EXPECT_EQ(WatchError(R"({"p": {"seed": 1, "seed": 2}})"), "p.seed: duplicate key");
    EXPECT_EQ(WatchError(R"({"o": [{"x": 1}, {"x": 1, "x": 2}]})"), "o[1].x: duplicate key");
    // The same key in sibling objects is fine.
    EXPECT_EQ(WatchError(R"([{"x": 1}, {"x": 2}])"), "");
}

TEST(JsonParseWatcher, RefusesDeepNesting) {
    EXPECT_EQ(WatchError("[[[1]]]", 3), "");
    EXPECT_NE(WatchError("[[[[1]]]]", 3).find("deeper than the limit of 3 levels"),
              std::string::npos);
}

TEST(ShortenJsonError, QuotesAShortExcerptOfTheInput) {
    std::string what;
    try {
        nlohmann::json parsed =
            nlohmann::json::parse("{\"a\": \"" + std::string(5000, 'x') + "\x01\"}");
        (void)parsed;
    } catch (const nlohmann::json::parse_error& e) {
        what = e.what();
    }
    ASSERT_GT(what.size(), 5000u);
    const std::string s = ShortenJsonError(what);
    EXPECT_LT(s.size(), 300u) << s;
    EXPECT_NE(s.find("last read: '\"xxxx"), std::string::npos) << s;
    EXPECT_NE(s.find("...'"), std::string::npos) << s;
    EXPECT_EQ(ShortenJsonError("no quote here"), "no quote here");
}

TEST(Excerpt, KeepsShortPrintableTextAndEscapesTheRest) {
    EXPECT_EQ(Excerpt("OFF"), "OFF");
    EXPECT_EQ(Excerpt("a\nb\r\x01\xff"), "a\\nb\\r\\x01\\xff");
    EXPECT_EQ(Excerpt("root:x:0:0:root:/root:/bin/bash", 10), "root:x:0:0...");
    EXPECT_EQ(Excerpt(std::string(32, 'a')), std::string(32, 'a'));
    EXPECT_EQ(Excerpt(std::string(33, 'a')), std::string(32, 'a') + "...");
}

}  // namespace
}  // namespace sphocc
