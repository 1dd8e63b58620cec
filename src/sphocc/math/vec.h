// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Small fixed-size vectors (Vec3f, Vec3d, Vec2f) and axis-aligned bounds.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace sphocc {

template <typename T>
struct Vec2 {
    T x = 0, y = 0;
    constexpr Vec2() = default;
    constexpr Vec2(T x_, T y_) : x(x_), y(y_) {}
};
using Vec2f = Vec2<float>;

template <typename T>
struct Vec3 {
    T x = 0, y = 0, z = 0;
    constexpr Vec3() = default;
    constexpr Vec3(T x_, T y_, T z_) : x(x_), y(y_), z(z_) {}
    constexpr explicit Vec3(T s) : x(s), y(s), z(s) {}
    template <typename U>
    constexpr explicit Vec3(const Vec3<U>& o) : x(T(o.x)), y(T(o.y)), z(T(o.z)) {}

    constexpr T operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr T& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
    constexpr Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
    constexpr Vec3 operator-() const { return {-x, -y, -z}; }
    constexpr Vec3 operator*(T s) const { return {x * s, y * s, z * s}; }
    constexpr Vec3 operator/(T s) const { return {x / s, y / s, z / s}; }
    constexpr Vec3 operator*(const Vec3& o) const { return {x * o.x, y * o.y, z * o.z}; }
    constexpr Vec3 operator/(const Vec3& o) const { return {x / o.x, y / o.y, z / o.z}; }
    // Compact one-line operators and helpers, kept as written.
    // clang-format off
    constexpr Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
    constexpr Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
    constexpr Vec3& operator*=(T s) { x *= s; y *= s; z *= s; return *this; }
    constexpr Vec3& operator*=(const Vec3& o) { x *= o.x; y *= o.y; z *= o.z; return *this; }
    constexpr Vec3& operator/=(T s) { x /= s; y /= s; z /= s; return *this; }
    constexpr bool operator==(const Vec3& o) const { return x == o.x && y == o.y && z == o.z; }
    constexpr bool operator!=(const Vec3& o) const { return !(*this == o); }
};
using Vec3f = Vec3<float>;
using Vec3d = Vec3<double>;

template <typename T>
constexpr Vec3<T> operator*(T s, const Vec3<T>& v) { return v * s; }
template <typename T>
constexpr T Dot(const Vec3<T>& a, const Vec3<T>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <typename T>
constexpr Vec3<T> Cross(const Vec3<T>& a, const Vec3<T>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename T>
constexpr T LengthSquared(const Vec3<T>& v) { return Dot(v, v); }
template <typename T>
T Length(const Vec3<T>& v) { return std::sqrt(Dot(v, v)); }
template <typename T>
T Distance(const Vec3<T>& a, const Vec3<T>& b) { return Length(a - b); }
template <typename T>
Vec3<T> Normalize(const Vec3<T>& v) { return v / Length(v); }
template <typename T>
constexpr Vec3<T> Min(const Vec3<T>& a, const Vec3<T>& b) {
    return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
template <typename T>
constexpr Vec3<T> Max(const Vec3<T>& a, const Vec3<T>& b) {
    return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}
template <typename T>
constexpr T MaxComponent(const Vec3<T>& v) { return std::max(v.x, std::max(v.y, v.z)); }
template <typename T>
bool IsFinite(const Vec3<T>& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Axis-aligned box; empty when lower > upper.
template <typename T>
struct Bounds3 {
    Vec3<T> lower{std::numeric_limits<T>::max()};
    Vec3<T> upper{std::numeric_limits<T>::lowest()};

    bool Empty() const { return lower.x > upper.x || lower.y > upper.y || lower.z > upper.z; }
    void Extend(const Vec3<T>& p) { lower = Min(lower, p); upper = Max(upper, p); }
    void Extend(const Bounds3& b) { lower = Min(lower, b.lower); upper = Max(upper, b.upper); }
    // clang-format on
    Vec3<T> Diagonal() const { return upper - lower; }
    Vec3<T> Centre() const { return (lower + upper) * T(0.5); }
};
using Bounds3f = Bounds3<float>;
using Bounds3d = Bounds3<double>;

// Orthonormal basis with z = n (Duff et al. 2017, branchless).
struct Frame {
    Vec3f x, y, z;
    static Frame FromZ(const Vec3f& n) {
        float sign = std::copysign(1.0f, n.z);
        float a = -1.0f / (sign + n.z);
        float b = n.x * n.y * a;
        return {Vec3f(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x),
                Vec3f(b, sign + n.y * n.y * a, -n.y), n};
    }
    Vec3f ToWorld(const Vec3f& v) const { return x * v.x + y * v.y + z * v.z; }
};

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr double kPiD = 3.14159265358979323846;

}  // namespace sphocc
