#pragma once
// Prescribed rigid rotation of a wall about a fixed axis at a constant rate.
// The pose is computed from the elapsed angle (Rodrigues' formula), never
// accumulated step by step, so it carries no drift over long runs.
#include "pfw/kernels/vec3.hpp"

namespace pfw {

struct RigidRotation {
  k::Vec3 axis_point_m;
  k::Vec3 axis{0, 0, 1};   // unit
  double omega_radps = 0;  // right-handed about axis

  // Rotates a vector (not a point) by the angle reached at time t.
  k::Vec3 rotate_vector(k::Vec3 v, double t_s) const {
    const double th = omega_radps * t_s;
    const double c = std::cos(th), s = std::sin(th);
    return c * v + s * k::cross(axis, v) + ((1.0 - c) * k::dot(axis, v)) * axis;
  }
  // Moves a point given at t = 0 to its place at time t.
  k::Vec3 place_point(k::Vec3 p0, double t_s) const {
    return axis_point_m + rotate_vector(p0 - axis_point_m, t_s);
  }
  // Velocity of the wall's material point at p (lab frame).
  k::Vec3 velocity_at(k::Vec3 p) const { return omega_radps * k::cross(axis, p - axis_point_m); }
  k::Vec3 angular_velocity() const { return omega_radps * axis; }
};

}  // namespace pfw
