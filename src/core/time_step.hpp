#pragma once
// The time step: Rayleigh criterion times a safety factor.
//   T_R = pi r sqrt(rho / G) / (0.1631 nu + 0.8766),  G = E / (2 (1 + nu))
// (physics.md; Li, Xu & Thornton 2005). T_R is the time a Rayleigh wave needs
// to cross a particle; a step above it lets contact forces jump faster than
// elastic waves carry them, so pfwheel refuses it (the stable limit) and
// defaults to 0.15 T_R, the peers' deck's choice.
#include <string>

#include "core/materials.hpp"

namespace pfw {

// Rayleigh time of a sphere of this material and radius, s.
double rayleigh_time_s(const MaterialConfig& m, double radius_m);

// Hertz head-on contact duration, s: t_c = 2.87 (m*^2 / (R* E*^2 v))^(1/5).
double hertz_contact_time_s(double m_eff_kg, double r_eff_m, double e_eff_pa, double speed_mps);

struct TimeStepChoice {
  double step_s = 0;
  double rayleigh_time_s = 0;   // the smallest over the particle materials
  double fraction = 0;          // step / T_R
  std::string explanation;      // the line printed at start
};

// Chooses (requested_step_s == 0) or checks the step; throws InputError
// (config_file, "time.step_s") for a step above the stable limit.
TimeStepChoice choose_time_step(double requested_step_s, double rayleigh_fraction,
                                const MaterialConfig& particle_material, double radius_m,
                                const std::string& config_file);

}  // namespace pfw
