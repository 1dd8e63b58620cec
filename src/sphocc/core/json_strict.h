// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Strict JSON reading shared by the scene and sphere-file parsers: duplicate keys and nesting
// depth checked while nlohmann parses, and its error texts cut to a short excerpt of the input.
#pragma once

#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

namespace sphocc {

// A field error inside a JSON document: `path` is the field path ("camera.width", "objects[2]").
struct JsonFieldError {
    std::string path;
    std::string what;
};

std::string JsonPathJoin(const std::string& parent, const std::string& key);
std::string JsonPathIndex(const std::string& parent, size_t i);

// The readers' one way to refuse a field: throws JsonFieldError{path, what}.
[[noreturn]] void JsonFail(const std::string& path, const std::string& what);
// A number as messages print it ("%.9g").
std::string JsonNumber(double v);
// obj's member `key`, or null when obj is not an object or has no such member.
const nlohmann::json* JsonFind(const nlohmann::json& obj, const char* key);

// Parser callback for nlohmann::json::parse: nlohmann keeps the last of duplicate keys silently
// and builds documents of any depth, so this throws JsonFieldError for a duplicate key ("duplicate
// key") or for containers nested deeper than `maxDepth` levels.
class JsonParseWatcher {
  public:
    explicit JsonParseWatcher(int maxDepth) : maxDepth_(maxDepth) {}
    bool operator()(int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed);

  private:
    struct Frame {
        bool array;
        size_t next;
        std::string key;
        std::set<std::string> keys;
    };
    void CountElement();
    // The path of the value being parsed in the innermost open container.
    std::string Path() const;
    int maxDepth_;
    std::vector<Frame> frames_;
};

// nlohmann's error text with the input it quotes ("last read: '...'", which can be any length)
// cut to a short printable excerpt.
std::string ShortenJsonError(std::string what);

}  // namespace sphocc
