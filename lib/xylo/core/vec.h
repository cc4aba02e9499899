// Small fixed-size vectors for the wood model (the model depends on nothing heavy).
#pragma once

#include <cmath>
#include <cstdint>

namespace xylo {

struct Vec3d {
    double x = 0, y = 0, z = 0;

    constexpr Vec3d() = default;
    constexpr Vec3d(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}

    constexpr double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }

    constexpr Vec3d operator+(const Vec3d& o) const { return {x + o.x, y + o.y, z + o.z}; }
    constexpr Vec3d operator-(const Vec3d& o) const { return {x - o.x, y - o.y, z - o.z}; }
    constexpr Vec3d operator-() const { return {-x, -y, -z}; }
    constexpr Vec3d operator*(double s) const { return {x * s, y * s, z * s}; }
    constexpr Vec3d operator/(double s) const { return {x / s, y / s, z / s}; }
    Vec3d& operator+=(const Vec3d& o) { x += o.x; y += o.y; z += o.z; return *this; }
    Vec3d& operator-=(const Vec3d& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
    Vec3d& operator*=(double s) { x *= s; y *= s; z *= s; return *this; }
    constexpr bool operator==(const Vec3d& o) const { return x == o.x && y == o.y && z == o.z; }
    constexpr bool operator!=(const Vec3d& o) const { return !(*this == o); }
};

inline constexpr Vec3d operator*(double s, const Vec3d& v) { return v * s; }
inline constexpr double dot(const Vec3d& a, const Vec3d& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline constexpr Vec3d cross(const Vec3d& a, const Vec3d& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(const Vec3d& v) { return std::sqrt(dot(v, v)); }
/// Unit vector along v; the zero vector stays zero (callers decide what a zero means).
inline Vec3d normalize(const Vec3d& v) {
    const double l = length(v);
    return l > 0 ? v * (1.0 / l) : Vec3d{};
}

struct Vec2d {
    double x = 0, y = 0;
};

/// An axis-aligned box in the log frame, millimetres; bounds included.
struct BoxMm {
    Vec3d lo, hi;
    bool contains(const Vec3d& p) const {
        return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z;
    }
    bool empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
};

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;

inline constexpr double kInvTwoPi = 1.0 / kTwoPi;

/// ⌊x⌋ as an integer, exact for |x| < 2⁶² (baseline x86-64 has no floor instruction, and
/// libm's is a call). NaN gives an unspecified value; callers never pass one.
inline int64_t floorToInt(double x) {
    const int64_t t = static_cast<int64_t>(x);  // truncates toward zero
    if (x >= 0) return t;                         // where the truncation is the floor
    return t - (static_cast<double>(t) > x ? 1 : 0);
}
inline double fastFloor(double x) { return static_cast<double>(floorToInt(x)); }

/// Wraps an angle into [0, 2π).
inline double wrapTwoPi(double a) {
    // Already there (most calls): the general path below returns a itself, a − 2π·0.
    if (a >= 0 && a < kTwoPi) return a;
    if (!std::isfinite(a)) return a;  // NaN and ±∞ stay what they are (floorToInt would not)
    double w = a - kTwoPi * fastFloor(a * kInvTwoPi);
    if (w < 0) w += kTwoPi;    // rounding at the edges of a period
    if (w >= kTwoPi) w -= kTwoPi;
    if (w < 0 || w >= kTwoPi) w = 0;
    return w;
}

/// Wraps an angle difference (a sinusoid's phase) into [−π, π); one already there is returned
/// as it is.
inline double wrapPi(double a) {
    if (a >= -kPi && a < kPi) return a;
    if (!std::isfinite(a)) return a;
    double w = a - kTwoPi * fastFloor((a + kPi) / kTwoPi);
    if (w < -kPi) w += kTwoPi;  // rounding at the edges of a period
    if (w >= kPi) w -= kTwoPi;
    if (w < -kPi || w >= kPi) w = -kPi;
    return w;
}

}  // namespace xylo
