#pragma once
// The wheel as the DEM sees it: the charge of spheres, the rim (a driven
// rigid mesh) and the carcass (a deformable mesh for the chainmail model, a
// driven rigid mesh for the rigid one), built in the reference pose (hub at
// the origin, axle along +z, angle 0) and placed at the start pose.
#include <cstdint>
#include <memory>
#include <vector>

#include "core/simulation.hpp"
#include "core/time_step.hpp"
#include "wheel/carcass.hpp"
#include "wheel/carcass_mesh.hpp"
#include "wheel/wheel_config.hpp"

namespace pfw::wheel {

struct WheelModel {
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<Carcass> carcass;
  CarcassMesh mesh;
  std::size_t rim_wall = 0, carcass_wall = 1;  // indices in sim->walls()
  TimeStepChoice time_step;                    // after rounding to whole steps per sensor sample
  int steps_per_sample = 1;
  double sphere_radius_m = 0, sphere_mass_kg = 0, charge_mass_kg = 0;
  std::int64_t spheres = 0;
  std::int64_t fill_sites = 0;                 // lattice sites that fit: the fill's capacity (random: the fill)
  int fill_relaxation_sweeps = 0;              // fill.placement random: the packing's sweeps
};

// Geometry of the wheel in the reference pose.
CarcassGeometry carcass_geometry(const WheelRunConfig& cfg);

// The sphere radius of a fill: sphere_radius_m scaled so that max_count
// spheres take the volume that 21,053 of sphere_radius_m take.
double fill_sphere_radius_m(const FillConfig& f);

// Builds everything at the start pose (the rim turning at the drop's rpm,
// the charge and carcass with the rim's rigid motion). Throws InputError
// (file cfg.source_file) when the fill does not fit or a material is unknown.
WheelModel build_wheel(const WheelRunConfig& cfg, const RimPose& start);

// Spheres whose centre has left the carcass: outside the closed meridian
// section (carcass nodes of the two nearest meridians and the rim line
// between the beads) at the sphere's angle, in the rim frame.
std::int64_t count_escaped(const Particles& p, const Carcass& carcass, const CarcassMesh& mesh,
                           double rim_radius_m, const RimPose& pose);

}  // namespace pfw::wheel
