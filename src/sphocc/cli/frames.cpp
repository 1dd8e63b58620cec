// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Frame lists and frame file names, behind frames.h.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

#include <sphocc/cli/frames.h>
#include <sphocc/scene/limits.h>

namespace sphocc::cli {

namespace {

// A frame number: decimal digits, at most kMaxFrame.
bool ParseFrame(const std::string& s, int* frame) {
    if (s.empty() || s.size() > 6 || !std::all_of(s.begin(), s.end(), ::isdigit)) return false;
    *frame = std::stoi(s);
    return *frame <= kMaxFrame;
}

}  // namespace

Result<std::vector<int>> ParseFrameList(const std::string& text) {
    const std::string where = "--frames " + text;
    std::vector<int> frames;
    std::set<int> seen;
    std::string part;
    std::istringstream in(text);
    bool any = false;
    while (std::getline(in, part, ',')) {
        any = true;
        const size_t dash = part.find('-');
        int a = 0, b = 0;
        const bool ok = dash == std::string::npos ? ParseFrame(part, &a) && ParseFrame(part, &b)
                                                  : ParseFrame(part.substr(0, dash), &a) &&
                                                        ParseFrame(part.substr(dash + 1), &b);
        if (!ok) {
            return MakeError(where, "expected frames A-B or C separated by commas, each 0 .. " +
                                        std::to_string(kMaxFrame) + " (got '" + part + "')");
        }
        if (b < a) return MakeError(where, "the range " + part + " runs backwards");
        if (size_t(b - a) + frames.size() >= 100000) {
            return MakeError(where, "more than 100000 frames");
        }
        for (int f = a; f <= b; ++f) {
            if (!seen.insert(f).second) {
                return MakeError(where, "frame " + std::to_string(f) + " is listed twice");
            }
            frames.push_back(f);
        }
    }
    if (!any || text.back() == ',') {
        return MakeError(where, "expected frames A-B or C separated by commas");
    }
    return frames;
}

bool HasFramePattern(const std::string& path) {
    return std::filesystem::path(path).filename().string().find('#') != std::string::npos;
}

std::string FramePath(const std::string& path, int frame) {
    const size_t nameStart = path.size() - std::filesystem::path(path).filename().string().size();
    const size_t last = path.rfind('#');
    if (last == std::string::npos || last < nameStart) return path;
    size_t first = last;
    while (first > nameStart && path[first - 1] == '#') --first;
    char digits[16];
    std::snprintf(digits, sizeof digits, "%0*d", int(last - first + 1), frame);
    return path.substr(0, first) + digits + path.substr(last + 1);
}

}  // namespace sphocc::cli
