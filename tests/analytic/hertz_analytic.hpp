#pragma once
// Closed-form results the DEM tests compare against (Drake's habit: analytic
// solutions kept as a library beside the code, not inside each test).
#include <cmath>

namespace pfw::analytic {

// Head-on elastic Hertz impact of effective mass m*, radius R*, modulus E* at
// relative speed v (Johnson 1985, section 11.4).
struct HertzImpact {
  double m_eff_kg, r_eff_m, e_eff_pa, speed_mps;
  double k() const { return (4.0 / 3.0) * e_eff_pa * std::sqrt(r_eff_m); }
  // delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)
  double max_overlap_m() const {
    return std::pow(15.0 * m_eff_kg * speed_mps * speed_mps / (16.0 * e_eff_pa * std::sqrt(r_eff_m)), 0.4);
  }
  double peak_force_n() const { return k() * std::pow(max_overlap_m(), 1.5); }
  // t_c = 2 (delta_max / v) * integral_0^1 dx / sqrt(1 - x^(5/2)); the
  // integral (1.47162...) is computed here by Gauss-Chebyshev-free midpoint
  // quadrature after the substitution x = 1 - s^2 that removes the endpoint
  // singularity, so no rounded constant (2.87 or 2.94) is trusted.
  double contact_time_s() const { return 2.0 * max_overlap_m() / speed_mps * duration_integral(); }
  static double duration_integral() {
    // x = 1 - s^2, dx = -2 s ds: integral_0^1 2 s / sqrt(1 - (1 - s^2)^2.5) ds
    const int n = 200000;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const double s = (i + 0.5) / n;
      sum += 2.0 * s / std::sqrt(1.0 - std::pow(1.0 - s * s, 2.5));
    }
    return sum / n;
  }
};

// Static Hertz overlap of a sphere of weight W on a plane: W = (4/3) E* sqrt(R) d^(3/2).
inline double static_overlap_m(double weight_n, double r_eff_m, double e_eff_pa) {
  return std::pow(weight_n / ((4.0 / 3.0) * e_eff_pa * std::sqrt(r_eff_m)), 2.0 / 3.0);
}

// Effective modulus of two materials (physics.md).
inline double e_eff(double e1, double nu1, double e2, double nu2) {
  return 1.0 / ((1 - nu1 * nu1) / e1 + (1 - nu2 * nu2) / e2);
}
inline double g_eff(double e1, double nu1, double e2, double nu2) {
  return 1.0 / (2 * (2 - nu1) * (1 + nu1) / e1 + 2 * (2 - nu2) * (1 + nu2) / e2);
}

}  // namespace pfw::analytic
