#pragma once
// A 3-vector of doubles for the kernels: a plain aggregate (no Eigen, no
// allocation) so the same code compiles for host and device.
#include <cmath>

#include "pfw/kernels/config.hpp"

namespace pfw::k {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

PFW_HD inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
PFW_HD inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
PFW_HD inline Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
PFW_HD inline Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
PFW_HD inline Vec3 operator*(Vec3 a, double s) { return {s * a.x, s * a.y, s * a.z}; }
PFW_HD inline Vec3& operator+=(Vec3& a, Vec3 b) { a.x += b.x; a.y += b.y; a.z += b.z; return a; }
PFW_HD inline Vec3& operator-=(Vec3& a, Vec3 b) { a.x -= b.x; a.y -= b.y; a.z -= b.z; return a; }
PFW_HD inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
PFW_HD inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
PFW_HD inline double norm2(Vec3 a) { return dot(a, a); }
PFW_HD inline double norm(Vec3 a) { return std::sqrt(dot(a, a)); }

}  // namespace pfw::k
