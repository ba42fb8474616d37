#pragma once

#include <cmath>

namespace dener::core {

// A 2-D point or vector. Standard layout: a std::vector<Vec2> is a contiguous [n][2] double array.
struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline double dist2(Vec2 a, Vec2 b) {
  const double dx = a.x - b.x, dy = a.y - b.y;
  return dx * dx + dy * dy;
}
inline double dist(Vec2 a, Vec2 b) { return std::sqrt(dist2(a, b)); }

}  // namespace dener::core
