#pragma once
// Rigid motion of a wall: a rotation about an axis of fixed direction, whose
// axis line may translate. Two ways to move it:
//   - prescribed: a constant rate about a fixed axis line from start_s on (at
//     rest before it), the pose computed from the elapsed angle (Rodrigues'
//     formula), never accumulated step by step, so it carries no drift over
//     long runs (drums, mills);
//   - driven: the pose (axis point, angle) and its rates are set from outside
//     every step (the wheel's rim, moved by the rig).
// The geometry of a wall is kept in its body frame at t = 0 (angle 0, axis
// through axis_point0_m); place_point() carries it to the current pose.
#include <cmath>

#include "pfw/kernels/vec3.hpp"

namespace pfw {

struct RigidRotation {
  k::Vec3 axis_point0_m;   // the axis point at t = 0 (reference pose)
  k::Vec3 axis{0, 0, 1};   // unit, fixed in space
  double omega_radps = 0;  // right-handed about axis, now
  bool driven = false;
  // Prescribed: the rate, rad/s, from start_s on (omega_radps is 0 before).
  double rate_radps = 0, start_s = 0;
  // Current pose and rate of the axis point.
  k::Vec3 axis_point_m;
  double angle_rad = 0;
  k::Vec3 velocity_mps;

  // Prescribed motion: moves the pose to time t (a driven motion keeps the
  // pose it was given).
  void advance_to(double t_s) {
    if (driven) return;
    axis_point_m = axis_point0_m;
    const bool turning = t_s >= start_s;
    omega_radps = turning ? rate_radps : 0.0;
    angle_rad = turning ? rate_radps * (t_s - start_s) : 0.0;
  }
  // Driven motion: the pose of this step.
  void set_pose(k::Vec3 axis_point, double angle, k::Vec3 velocity, double omega) {
    axis_point_m = axis_point; angle_rad = angle; velocity_mps = velocity; omega_radps = omega;
  }

  // Rotates a vector by the angle th about the axis.
  k::Vec3 rotate_by(k::Vec3 v, double th) const {
    const double c = std::cos(th), s = std::sin(th);
    return c * v + s * k::cross(axis, v) + ((1.0 - c) * k::dot(axis, v)) * axis;
  }
  // Rotates a vector (not a point) by the current angle.
  k::Vec3 rotate_vector(k::Vec3 v) const { return rotate_by(v, angle_rad); }
  // Moves a point given in the reference pose to its current place.
  k::Vec3 place_point(k::Vec3 p0) const { return axis_point_m + rotate_vector(p0 - axis_point0_m); }
  // Velocity of the wall's material point at p (lab frame).
  k::Vec3 velocity_at(k::Vec3 p) const { return velocity_mps + omega_radps * k::cross(axis, p - axis_point_m); }
  k::Vec3 angular_velocity() const { return omega_radps * axis; }
  // Whether it ever moves (a wall that starts later counts).
  bool moves() const { return driven || rate_radps != 0.0; }
};

}  // namespace pfw
