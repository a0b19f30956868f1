#include "core/time_step.hpp"

#include <cmath>
#include <cstdio>

#include "common/input_error.hpp"
#include "common/units.hpp"

namespace pfw {

double rayleigh_time_s(const MaterialConfig& m, double radius_m) {
  const double pi = units::kPi;
  const double g = m.youngs_modulus_pa / (2.0 * (1.0 + m.poisson_ratio));
  return pi * radius_m * std::sqrt(m.density_kg_per_m3 / g) / (0.1631 * m.poisson_ratio + 0.8766);
}

double hertz_contact_time_s(double m_eff_kg, double r_eff_m, double e_eff_pa, double speed_mps) {
  return 2.87 * std::pow(m_eff_kg * m_eff_kg / (r_eff_m * e_eff_pa * e_eff_pa * speed_mps), 0.2);
}

TimeStepChoice choose_time_step(double requested_step_s, double rayleigh_fraction,
                                const MaterialConfig& particle_material, double radius_m,
                                const std::string& config_file) {
  TimeStepChoice c;
  c.rayleigh_time_s = rayleigh_time_s(particle_material, radius_m);
  char buf[256];
  if (requested_step_s > 0.0) {
    if (requested_step_s > c.rayleigh_time_s) {
      std::snprintf(buf, sizeof buf, "%.6g", requested_step_s);
      char rule[256];
      std::snprintf(rule, sizeof rule,
                    "above the stable limit: the Rayleigh time T_R = %.4g s of material '%s' "
                    "(radius %.4g m); use at most %.4g s (default 0.15 T_R = %.4g s)",
                    c.rayleigh_time_s, particle_material.name.c_str(), radius_m,
                    c.rayleigh_time_s, 0.15 * c.rayleigh_time_s);
      throw InputError(config_file, "time.step_s", buf, rule);
    }
    c.step_s = requested_step_s;
  } else {
    c.step_s = rayleigh_fraction * c.rayleigh_time_s;
  }
  c.fraction = c.step_s / c.rayleigh_time_s;
  std::snprintf(buf, sizeof buf, "time step %.4g s = %.3f x Rayleigh time %.4g s (%s)", c.step_s,
                c.fraction, c.rayleigh_time_s, requested_step_s > 0.0 ? "set in config" : "safety factor");
  c.explanation = buf;
  return c;
}

}  // namespace pfw
