// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Error values for expected failures (bad files, JSON, arguments) and CHECK for programming errors.
#pragma once

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace sphocc {

// An expected failure: `where` names the file (and line or field) and `what` says what was wrong.
// Message() gives the one-line text the CLI prints: "where: what".
struct Error {
    std::string where;
    std::string what;
    std::string Message() const { return where.empty() ? what : where + ": " + what; }
};

// A value or an Error. The library returns these for bad input; only `cli` turns them into exits.
template <typename T>
class [[nodiscard]] Result {
  public:
    Result(T value) : v_(std::move(value)) {}
    Result(Error error) : v_(std::move(error)) {}
    bool ok() const { return v_.index() == 0; }
    explicit operator bool() const { return ok(); }
    T& value() & { return std::get<0>(v_); }
    const T& value() const& { return std::get<0>(v_); }
    T&& value() && { return std::get<0>(std::move(v_)); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }
    const Error& error() const { return std::get<1>(v_); }

  private:
    std::variant<T, Error> v_;
};

// Result<void>.
class [[nodiscard]] Status {
  public:
    Status() = default;
    Status(Error error) : error_(std::move(error)), ok_(false) {}
    bool ok() const { return ok_; }
    explicit operator bool() const { return ok_; }
    const Error& error() const { return error_; }

  private:
    Error error_;
    bool ok_ = true;
};

// Control characters from the input (a JSON key with a newline, a mesh token) are written as
// \n, \r or \xHH, so that every message stays one line.
inline std::string EscapeControl(std::string s) {
    static const char* const kHex = "0123456789abcdef";
    if (std::none_of(s.begin(), s.end(), [](char c) {
            return (static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == '\x7f';
        })) {
        return s;
    }
    std::string out;
    out.reserve(s.size() + 8);
    for (char c : s) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '\n') {
            out += "\\n";
        } else if (c == '\r') {
            out += "\\r";
        } else if ((u < 0x20 && c != '\t') || u == 0x7f) {
            out += "\\x";
            out += kHex[u >> 4];
            out += kHex[u & 15];
        } else {
            out += c;
        }
    }
    return out;
}

// A short printable quote of bytes read from an input (a mesh token, a JSON key): at most `max`
// bytes of it, each outside printable ASCII written as \n, \r or \xHH, and "..." where it was cut.
// Messages quote input only through it, so they never echo a long or binary part of a file.
inline std::string Excerpt(std::string_view s, size_t max = 32) {
    static const char* const kHex = "0123456789abcdef";
    std::string out;
    for (size_t i = 0; i < s.size() && i < max; ++i) {
        const auto u = static_cast<unsigned char>(s[i]);
        if (u >= 0x20 && u < 0x7f) {
            out += s[i];
        } else if (u == '\n') {
            out += "\\n";
        } else if (u == '\r') {
            out += "\\r";
        } else {
            out += "\\x";
            out += kHex[u >> 4];
            out += kHex[u & 15];
        }
    }
    if (s.size() > max) out += "...";
    return out;
}

inline Error MakeError(std::string where, std::string what) {
    return Error{EscapeControl(std::move(where)), EscapeControl(std::move(what))};
}

[[noreturn]] inline void CheckFailed(const char* expr, const char* file, int line) {
    std::fprintf(stderr, "sphocc: internal error: CHECK(%s) failed at %s:%d\n", expr, file, line);
    std::abort();
}

}  // namespace sphocc

// Propagate an error: SPHOCC_TRY(auto x, Foo()); or SPHOCC_TRY_STATUS(Bar());
#define SPHOCC_CONCAT_INNER(a, b) a##b
#define SPHOCC_CONCAT(a, b) SPHOCC_CONCAT_INNER(a, b)
#define SPHOCC_TRY(decl, expr)                                                          \
    auto SPHOCC_CONCAT(_res_, __LINE__) = (expr);                                       \
    if (!SPHOCC_CONCAT(_res_, __LINE__)) return SPHOCC_CONCAT(_res_, __LINE__).error(); \
    decl = std::move(SPHOCC_CONCAT(_res_, __LINE__)).value()
#define SPHOCC_TRY_STATUS(expr)       \
    do {                              \
        auto _st = (expr);            \
        if (!_st) return _st.error(); \
    } while (0)

#define CHECK(x) ((x) ? (void)0 : ::sphocc::CheckFailed(#x, __FILE__, __LINE__))
#ifdef NDEBUG
#define DCHECK(x) ((void)0)
#else
#define DCHECK(x) CHECK(x)
#endif
