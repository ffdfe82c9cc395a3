// SPDX-License-Identifier: MIT
// Plane geometry value types and free functions shared by every layer.
#pragma once

#include <cmath>

namespace dynchan {

/// A point or vector in the plane, metres (or m/s for velocities).
struct Vec2 {
  double x = 0.0;
  double y = 0.0;

  constexpr Vec2() = default;
  constexpr Vec2(double x_, double y_) : x(x_), y(y_) {}

  constexpr Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  constexpr Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  constexpr Vec2 operator-() const { return {-x, -y}; }
  constexpr Vec2 operator*(double s) const { return {x * s, y * s}; }
  constexpr Vec2 operator/(double s) const { return {x / s, y / s}; }
  constexpr Vec2& operator+=(Vec2 o) { x += o.x; y += o.y; return *this; }
  constexpr Vec2& operator-=(Vec2 o) { x -= o.x; y -= o.y; return *this; }
  constexpr Vec2& operator*=(double s) { x *= s; y *= s; return *this; }
  constexpr bool operator==(const Vec2&) const = default;
};

constexpr Vec2 operator*(double s, Vec2 v) { return v * s; }

/// Dot product.
constexpr double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
/// 2-D cross product (z of a × b): > 0 when b is counter-clockwise from a.
constexpr double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
/// Squared Euclidean norm.
constexpr double norm_sq(Vec2 a) { return dot(a, a); }
/// Euclidean norm. (Plain sqrt, not hypot: coordinates are bounded far below overflow, and this is
/// on the planner's hot path.)
inline double norm(Vec2 a) { return std::sqrt(a.x * a.x + a.y * a.y); }
/// Distance between two points.
inline double distance(Vec2 a, Vec2 b) { return norm(a - b); }
/// The vector turned a quarter turn counter-clockwise.
constexpr Vec2 perp(Vec2 a) { return {-a.y, a.x}; }
/// Unit vector along a; the zero vector stays zero.
inline Vec2 normalized(Vec2 a) {
  const double n = norm(a);
  return n > 0.0 ? a / n : Vec2{};
}
/// True when both coordinates are finite.
inline bool is_finite(Vec2 a) { return std::isfinite(a.x) && std::isfinite(a.y); }
/// Linear interpolation a + (b - a) * s.
constexpr Vec2 lerp(Vec2 a, Vec2 b, double s) { return a + (b - a) * s; }
/// Distance from point p to the segment [a, b].
inline double distance_to_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len_sq = norm_sq(ab);
  double s = len_sq > 0.0 ? dot(p - a, ab) / len_sq : 0.0;
  s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
  return distance(p, a + ab * s);
}

/// A circle (or closed disk): centre and radius in metres.
struct Circle {
  Vec2 center;
  double radius = 0.0;
};

}  // namespace dynchan
