// Small fixed-size vector math used across the core. Header-only, no dependencies.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace rb {

using Index = int32_t;

struct Vec3 {
  double x = 0, y = 0, z = 0;
  Vec3() = default;
  Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}
  double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec3 operator-() const { return {-x, -y, -z}; }
  Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  Vec3 operator/(double s) const { return {x / s, y / s, z / s}; }
  Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
  Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  Vec3& operator*=(double s) { x *= s; y *= s; z *= s; return *this; }
};
inline Vec3 operator*(double s, const Vec3& v) { return v * s; }
inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double sqnorm(const Vec3& a) { return dot(a, a); }
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline double distance(const Vec3& a, const Vec3& b) { return norm(a - b); }
inline Vec3 normalized(const Vec3& a) {
  double n = norm(a);
  return n > 0 ? a / n : Vec3{0, 0, 0};
}
// Component-wise min/max. Plain comparisons, not std::fmin/fmax: those are out-of-line calls on
// the AABB tree's hot path, and coordinates are finite by precondition (NaN is rejected at the
// boundary), so their NaN handling buys nothing.
inline Vec3 vmin(const Vec3& a, const Vec3& b) {
  return {a.x < b.x ? a.x : b.x, a.y < b.y ? a.y : b.y, a.z < b.z ? a.z : b.z};
}
inline Vec3 vmax(const Vec3& a, const Vec3& b) {
  return {a.x > b.x ? a.x : b.x, a.y > b.y ? a.y : b.y, a.z > b.z ? a.z : b.z};
}

// std::fmax's value for every input, inline: GCC calls libm's fmax out of line (its NaN rule),
// millions of times per run through triangle_quality. As glibc's x86-64 fmax (maxsd): a NaN
// operand yields the other one, otherwise the larger, and the second when they compare equal.
inline double fmax_exact(double a, double b) {
  if (std::isnan(a)) return b;
  if (std::isnan(b)) return a;
  return a > b ? a : b;
}

// Twice the area vector of triangle (a, b, c): direction = normal, length = 2 * area.
inline Vec3 triangle_cross(const Vec3& a, const Vec3& b, const Vec3& c) { return cross(b - a, c - a); }
inline double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * norm(triangle_cross(a, b, c));
}
// Cotangent of the angle at a in triangle (a, b, c); large finite value for degenerate corners.
inline double cotangent(const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 u = b - a, v = c - a;
  double s = norm(cross(u, v));
  double d = dot(u, v);
  if (s < 1e-300) return d >= 0 ? 1e12 : -1e12;
  return d / s;
}
// Angle at a in triangle (a, b, c), radians, robust (atan2 form).
inline double corner_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 u = b - a, v = c - a;
  return std::atan2(norm(cross(u, v)), dot(u, v));
}
// Triangle quality of the paper's Eq. 9: 6/sqrt(3) * area / (half-perimeter * longest edge).
inline double triangle_quality(const Vec3& a, const Vec3& b, const Vec3& c) {
  double la = distance(b, c), lb = distance(a, c), lc = distance(a, b);
  double p = 0.5 * (la + lb + lc);
  double h = fmax_exact(la, fmax_exact(lb, lc));
  if (p <= 0 || h <= 0) return 0.0;
  return 6.0 / std::sqrt(3.0) * triangle_area(a, b, c) / (p * h);
}

// A triangle mesh as plain arrays: the exchange format between the core's stages.
struct TriMesh {
  std::vector<Vec3> V;
  std::vector<std::array<Index, 3>> F;
  Index nv() const { return static_cast<Index>(V.size()); }
  Index nf() const { return static_cast<Index>(F.size()); }
};

}  // namespace rb
