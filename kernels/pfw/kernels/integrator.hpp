#pragma once
// Velocity Verlet (kick-drift-kick) for translation and rotation of spheres.
// Why this scheme: second order, symplectic (the energy error of conservative
// contacts stays bounded instead of drifting: tests/core check 1e-4 over
// 10,000 steps), one force evaluation per step, and the same scheme as LAMMPS
// fix nve/sphere and LIGGGHTS, so runs compare like with like. Spheres need no
// orientation for contact, so rotation is integrated for omega only.
// Velocity-dependent forces (damping, friction) see the half-step velocity, as
// in those codes; this makes the dissipative terms first order in dt.
#include "pfw/kernels/config.hpp"

namespace pfw::k {

// v <- v + (dt/2) a
PFW_HD inline double half_kick(double v, double accel, double dt_s) { return v + 0.5 * dt_s * accel; }
// x <- x + dt v
PFW_HD inline double drift(double x, double v, double dt_s) { return x + dt_s * v; }

// Moment of inertia of a solid sphere, kg m^2.
PFW_HD inline double solid_sphere_inertia(double mass_kg, double radius_m) {
  return 0.4 * mass_kg * radius_m * radius_m;
}

}  // namespace pfw::k
