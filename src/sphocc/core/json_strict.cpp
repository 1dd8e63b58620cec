// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Duplicate keys, nesting depth and short error texts for the JSON parsers (json_strict.h).
#include <cstdio>

#include <sphocc/core/error.h>
#include <sphocc/core/json_strict.h>

namespace sphocc {

std::string JsonPathJoin(const std::string& parent, const std::string& key) {
    return parent.empty() ? key : parent + "." + key;
}

std::string JsonPathIndex(const std::string& parent, size_t i) {
    return parent + "[" + std::to_string(i) + "]";
}

void JsonFail(const std::string& path, const std::string& what) {
    throw JsonFieldError{path, what};
}

std::string JsonNumber(double v) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.9g", v);
    return buf;
}

const nlohmann::json* JsonFind(const nlohmann::json& obj, const char* key) {
    if (!obj.is_object()) return nullptr;
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
}

bool JsonParseWatcher::operator()(int, nlohmann::json::parse_event_t event,
                                  nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    switch (event) {
        case Event::object_start:
        case Event::array_start:
            CountElement();
            frames_.push_back({event == Event::array_start, 0, {}, {}});
            if (int(frames_.size()) > maxDepth_) {
                throw JsonFieldError{Path(), "JSON nested deeper than the limit of " +
                                                 std::to_string(maxDepth_) + " levels"};
            }
            break;
        case Event::object_end:
        case Event::array_end:
            if (!frames_.empty()) frames_.pop_back();
            break;
        case Event::key: {
            Frame& top = frames_.back();
            std::string key = parsed.get<std::string>();
            if (!top.keys.insert(key).second) {
                throw JsonFieldError{JsonPathJoin(Path(), key), "duplicate key"};
            }
            top.key = key;
            break;
        }
        case Event::value:
            CountElement();
            break;
    }
    return true;
}

void JsonParseWatcher::CountElement() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().next;
}

std::string JsonParseWatcher::Path() const {
    std::string path;
    for (size_t i = 0; i + 1 < frames_.size(); ++i) {
        const Frame& f = frames_[i];
        path = f.array ? JsonPathIndex(path, f.next - 1) : JsonPathJoin(path, f.key);
    }
    return path;
}

std::string ShortenJsonError(std::string what) {
    static const std::string kLastRead = "last read: '";
    const size_t start = what.find(kLastRead);
    if (start == std::string::npos) return what;
    const size_t from = start + kLastRead.size();
    size_t end = what.rfind("'; expected ");
    if (end == std::string::npos || end < from) end = what.rfind('\'');
    if (end == std::string::npos || end < from) end = what.size();
    return what.substr(0, from) + Excerpt(std::string_view(what).substr(from, end - from)) +
           what.substr(end);
}

}  // namespace sphocc
