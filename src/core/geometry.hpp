#pragma once
// Plain 2D/3D vectors for the module interfaces (no Eigen or CGAL in public headers).

#include <cmath>

namespace pdw {

struct Vec2 {
    double x = 0, y = 0;
    friend Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
    friend Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
    friend Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
    friend Vec2 operator*(Vec2 a, double s) { return {s * a.x, s * a.y}; }
    friend bool operator==(Vec2 a, Vec2 b) = default;
};

inline double dot(Vec2 a, Vec2 b) {
    return a.x * b.x + a.y * b.y;
}
inline double cross(Vec2 a, Vec2 b) {
    return a.x * b.y - a.y * b.x;
}
inline double norm(Vec2 a) {
    return std::hypot(a.x, a.y);
}
inline Vec2 normalized(Vec2 a) {
    double n = norm(a);
    return n > 0 ? Vec2{a.x / n, a.y / n} : Vec2{};
}
/// The coordinates (u, w) of v in the basis a1, a2: v = u a1 + w a2 (a1, a2 independent).
inline Vec2 lattice_coordinates(Vec2 v, Vec2 a1, Vec2 a2) {
    const double det = cross(a1, a2);
    return {cross(v, a2) / det, cross(a1, v) / det};
}
inline Vec2 rotated(Vec2 a, double angle_rad) {
    double c = std::cos(angle_rad), s = std::sin(angle_rad);
    return {c * a.x - s * a.y, s * a.x + c * a.y};
}

struct Vec3 {
    double x = 0, y = 0, z = 0;
    friend bool operator==(Vec3 a, Vec3 b) = default;
    friend Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
    friend Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
    friend Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
};

inline double norm(Vec3 a) {
    return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
}

/// Axis-aligned 2D box.
struct Box2 {
    double x_min = 0, y_min = 0, x_max = 0, y_max = 0;
    /// A box that contains nothing; expand() it with points.
    static Box2 empty() { return {1e300, 1e300, -1e300, -1e300}; }
    bool is_empty() const { return x_min > x_max; }
    void expand(Vec2 p) {
        x_min = p.x < x_min ? p.x : x_min;
        y_min = p.y < y_min ? p.y : y_min;
        x_max = p.x > x_max ? p.x : x_max;
        y_max = p.y > y_max ? p.y : y_max;
    }
    bool contains(Vec2 p, double margin = 0) const {
        return p.x >= x_min + margin && p.x <= x_max - margin && p.y >= y_min + margin &&
               p.y <= y_max - margin;
    }
};

constexpr double PI = 3.14159265358979323846;

} // namespace pdw
